//! The ITS-Container v2 (TS 102 894-2 V1.3.1) data frames CAM and DENM share.

use serde_json::Value;

use super::json_object::{array, integer, measured, reference_position_of, Object};
use crate::asn1::its_v2::its_container as its;

/// A reference position.
pub(super) fn reference_position(position: &its::ReferencePosition) -> Value {
    reference_position_of!(position).into()
}

/// A position relative to another (0.1 micro-degree, cm).
pub(super) fn delta_position(delta: &its::DeltaReferencePosition) -> Value {
    Object::new()
        .with("delta_latitude", delta.delta_latitude.0)
        .with("delta_longitude", delta.delta_longitude.0)
        .with("delta_altitude", delta.delta_altitude.0)
        .into()
}

/// A path history: its points, each a position relative to the previous one.
pub(super) fn path_history(path: &its::PathHistory) -> Value {
    array(&path.0, |point| {
        Object::new()
            .with("path_position", delta_position(&point.path_position))
            .maybe("path_delta_time", point.path_delta_time.as_ref(), |t| {
                integer(&t.0)
            })
            .into()
    })
}

/// A cause and its sub-cause.
pub(super) fn cause_code(cause: &its::CauseCode) -> Value {
    Object::new()
        .with("cause", cause.cause_code.0)
        .with("subcause", cause.sub_cause_code.0)
        .into()
}

/// A heading (0.1 degree from north) with its confidence.
pub(super) fn heading(heading: &its::Heading) -> Value {
    measured(heading.heading_value.0, heading.heading_confidence.0)
}

/// A speed (0.01 m/s) with its confidence.
pub(super) fn speed(speed: &its::Speed) -> Value {
    measured(speed.speed_value.0, speed.speed_confidence.0)
}
