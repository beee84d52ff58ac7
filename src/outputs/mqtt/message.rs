//! The uplink's JSON: one fused road user in its-client's envelope (`message_type`,
//! `source_uuid`, `timestamp`, `version`, `message`), with what a receiver needs to place it:
//! the ENU origin its sets are expressed at and the position of its occupancy centre.
//! `docs/mqtt-fused.schema.json` describes it.

use serde::Serialize;
use v2xgw_frames::geodesy::{Geodetic, LocalTangentFrame};

use crate::pipeline::clock::unix_ms_from_its_ms;
use crate::pipeline::publish::FusedObject;

/// `message_type` and the topic's type level of fused road users.
pub const FUSED_MESSAGE_TYPE: &str = "fused";

/// Version of the fused envelope's format (`docs/mqtt-fused.schema.json`).
pub const FUSED_VERSION: &str = "1.0.0";

/// One fused road user as published.
#[derive(Debug, Serialize)]
pub struct FusedEnvelope<'a> {
    /// Always [`FUSED_MESSAGE_TYPE`].
    pub message_type: &'static str,
    /// The gateway's client id.
    pub source_uuid: &'a str,
    /// Time of validity of the sets, Unix ms.
    pub timestamp: i64,
    /// Always [`FUSED_VERSION`].
    pub version: &'static str,
    /// Origin of the ENU frame of `message`'s `_enu` sets.
    pub origin: Geodetic,
    /// The centre of the occupancy set, on the origin's tangent plane.
    pub position: Geodetic,
    /// The fused road user, as in NDJSON (`docs/fused-object.schema.json`).
    pub message: &'a FusedObject,
}

impl<'a> FusedEnvelope<'a> {
    /// The envelope of `object` from `source_uuid`, whose sets are in `frame`.
    pub fn new(object: &'a FusedObject, source_uuid: &'a str, frame: &LocalTangentFrame) -> Self {
        let centre = &object.occupancy_enu.centre;
        let east_north_up = nalgebra::Vector3::new(
            centre.first().copied().unwrap_or_default(),
            centre.get(1).copied().unwrap_or_default(),
            0.0,
        );
        Self {
            message_type: FUSED_MESSAGE_TYPE,
            source_uuid,
            timestamp: unix_ms_from_its_ms(object.time_its_ms),
            version: FUSED_VERSION,
            origin: frame.origin(),
            position: frame.geodetic_from_enu(&east_north_up),
            message: object,
        }
    }

    /// The JSON text.
    pub fn to_json(&self) -> String {
        // Plain structs of numbers and strings: serialising cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }
}
