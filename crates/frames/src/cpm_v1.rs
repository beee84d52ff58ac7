//! CPM v1 (ETSI TR 103 562 V2.1.1) perceived objects -> measurements in ENU.
//!
//! Conventions, checked against the standard. The module in
//! `asn1-reference/cpm-tr103562-v2.1.1/TR103562v211-CPM.asn` carries no comments, so the
//! semantics come from the TR's data-element descriptions:
//! - `xDistance`/`yDistance`: "distance to detected object from the ITS-S's reference point in
//!   x-direction ... For a vehicle, the distance is reported in a body-fixed coordinate system
//!   as provided by ISO 8855. For a RSU, the distance is reported in a coordinate system in
//!   which the y-axis corresponds to the North direction, the x-axis to the East direction".
//!   ISO 8855: x forward (along the heading), y left, z up. Unit 0.01 m.
//! - `xSpeed`/`ySpeed`: same axes, "Relative speed of detected object from the ITS-S's
//!   reference point in x-direction" (the TR's words; "speed of the object relative to the
//!   origin of the station's reference system", quoted here before, is from a TS 103 324
//!   draft model): for a moving vehicle we add the sender's own velocity (speed along its
//!   heading) to get the ground velocity. The turn of the sender's axes (its yaw rate times
//!   the object's distance) is not added: the TR does not say whether "relative" includes it,
//!   and the senders that write relative speeds subtract ground velocities without it.
//! - `yawAngle` (`CartesianAngleValue`, 0.1 deg): "positive values considering the object
//!   orientation turning counter-clockwise around the z-axis", from the frame's x axis.
//! - `planarObjectDimension1`: "contained in the plane which is oriented perpendicular to the
//!   direction of the angle indicated by the yawAngle": the width (across the yaw).
//!   `planarObjectDimension2`: "contained in the plane oriented in the direction of the angle
//!   indicated by the yawAngle": the length (along the yaw).
//! - `objectRefPoint ::= INTEGER {mid(0), bottomLeft(1), midLeft(2), topLeft(3), bottomMid(4),
//!   topMid(5), bottomRight(6), midRight(7), topRight(8)}`, default `mid`: the point on the
//!   object the distances refer to. We read the TR's figure as the box seen from above with its
//!   front (along the yaw) at the top and its left (ISO 8855 +y) on the left: `top` = front,
//!   `bottom` = rear. See [`offset_signs`].
//! - `timeOfMeasurement` (ms, -1500..1500): "time difference from the message's generation
//!   delta time to the time of the measurement of the object"; passed through as
//!   `time_offset_s = t_measurement - t_generation`.
//!
//! Those are the literal readings ([`CpmConventions::default`]). Senders in the field write
//! several of these fields otherwise; [`CpmConventions`] says how one sender does, and
//! [`crate::measure_object`] reads its objects accordingly (see [`crate::convention`];
//! [`crate::read_object`] reads them every way still possible, see [`crate::trial`]).

use std::f64::consts::PI;

use nalgebra::Vector2;
use v2xgw_its::{ObjectRefPoint, ObjectVelocity, ObjectView};

use crate::convention::{
    CpmConventions, DimensionOrder, ReferencePointPolicy, VelocityConvention, YawConvention,
};
use crate::error::{finite, FramesError};
use crate::object::{
    confidence_box, motion_heading, object_footprint, object_position, object_yaw, ObjectParts,
    ReportedSize,
};
use crate::relative::{RelativePosition, VelocityBound};
use crate::sender::SenderFrame;
use crate::strip::Fallbacks;

/// Where a CPM v1 reference point lies on the object's box, in the object's axes (x along its
/// yaw, y left), as multiples of half the length and half the width: `top` = +1 (front),
/// `bottom` = -1 (rear), `left` = +1, `right` = -1.
///
/// The ASN.1 gives only the names and codes, so the geometry is an assumption: the box seen
/// from above with its front (along `yawAngle`) at the top and its left (ISO 8855 +y) on the
/// left. Reviewed and judged plausible, not verified against the TR's figure: it is the usual
/// way ISO 8855 draws a vehicle (x up the page, y to the left), and the codes then run over a
/// grid in order, left column rear to front (1, 2, 3), middle column (4, 0, 5), right column
/// (6, 7, 8). The other readings (top = left side, or top = rear) have no such order. If it is
/// wrong, the box-centre offset is off by up to a full length or width, so check it against
/// the TR 103 562 figure (or a real sender) before trusting corner reference points; `Mid`,
/// the default, is unaffected.
pub fn offset_signs(point: ObjectRefPoint) -> (f64, f64) {
    use ObjectRefPoint::*;
    match point {
        Mid => (0.0, 0.0),
        BottomLeft => (-1.0, 1.0),
        MidLeft => (0.0, 1.0),
        TopLeft => (1.0, 1.0),
        BottomMid => (-1.0, 0.0),
        TopMid => (1.0, 0.0),
        BottomRight => (-1.0, -1.0),
        MidRight => (0.0, -1.0),
        TopRight => (1.0, -1.0),
    }
}

/// What a CPM v1 object (in [`v2xgw_its::ObjectFrame::SenderReferencePoint`]) says, in ENU,
/// read with the sender's `conventions`, before its strips are computed.
pub(crate) fn parts(
    object: &ObjectView,
    sender: &SenderFrame,
    conventions: &CpmConventions,
) -> Result<ObjectParts, FramesError> {
    let b = &sender.bounds;
    let mut fallbacks = sender.fallbacks;
    let (d, offset_half_m, fell_back) = object_position(object, b)?;
    fallbacks.object_distance_confidence = fell_back;

    // RSU: east/north axes; vehicle: body axes at the reported heading.
    let rsu = sender.pose.station_type.is_rsu();
    let (to_enu, frame_rotation_bound_rad) = if rsu {
        (sender.local_to_enu(), sender.north_rotation_bound_rad)
    } else {
        (sender.body_to_enu(), sender.body_rotation_bound_rad)
    };
    // The reporting frame's x axis in the sender's local plane: yaw and its error bound.
    let frame = if rsu {
        LocalAxis::EAST
    } else {
        LocalAxis {
            yaw_rad: sender.local_yaw_rad,
            bound_rad: sender.heading_bound_rad,
        }
    };

    // The view reads dimension 1 as the width and dimension 2 as the length.
    let (length, width) = match conventions.dimensions {
        DimensionOrder::WidthLength => (
            ReportedSize::length_of(object),
            ReportedSize::width_of(object),
        ),
        DimensionOrder::LengthWidth => (
            ReportedSize::width_of(object),
            ReportedSize::length_of(object),
        ),
    };
    let footprint = object_footprint(b, length, width, &mut fallbacks)?;
    let velocity_axes = match conventions.velocity {
        VelocityConvention::GroundEastNorth => LocalAxis::EAST,
        VelocityConvention::Relative | VelocityConvention::GroundBody => frame,
    };
    let own_velocity = !rsu && conventions.velocity == VelocityConvention::Relative;
    let velocity = velocity(object, sender, velocity_axes, own_velocity, &mut fallbacks)?;

    // Yaw in the reporting frame and its bound, and the heading in ENU. Without a yaw the
    // heading interval is the velocity direction (flagged), but the box itself may point
    // anywhere (a reversing car, a pedestrian stepping sideways): the reference-point offset
    // turns freely.
    let (yaw_rad, yaw_bound_rad, heading) = match object_yaw(object, b, &mut fallbacks)? {
        Some((reported, bound)) => {
            // The yaw in the reporting frame, and the heading from the yaw in the sender's
            // local plane (its bound includes the frame's where the yaw is relative to it).
            // From east, the object's orientation errs by at most the yaw's own bound, which
            // the frame-plus-yaw rotation bound of the offset to the box centre covers.
            let relative_bound = frame.bound_rad + bound;
            let (in_frame, heading) = match conventions.yaw {
                YawConvention::CounterClockwise => (
                    reported,
                    sender.heading_in_enu(frame.yaw_rad + reported, relative_bound),
                ),
                YawConvention::Clockwise => (
                    -reported,
                    sender.heading_in_enu(frame.yaw_rad - reported, relative_bound),
                ),
                YawConvention::EastCounterClockwise => (
                    reported - frame.yaw_rad,
                    sender.heading_in_enu(reported, bound),
                ),
            };
            (in_frame, bound, heading)
        }
        None => (0.0, PI, motion_heading(velocity, sender)),
    };

    // Reported point -> box centre, in the object's axes: minus the point's offset, or,
    // with the point unknown, anywhere within half the largest length and width.
    let (to_centre_m, to_centre_half_m) = match conventions.reference_point {
        ReferencePointPolicy::Trust => {
            let (sx, sy) = offset_signs(object.reference_point);
            let (length, width) = (footprint.length, footprint.width);
            (
                Vector2::new(-sx * 0.5 * length.mid_m(), -sy * 0.5 * width.mid_m()),
                Vector2::new(
                    sx.abs() * 0.5 * length.half_m(),
                    sy.abs() * 0.5 * width.half_m(),
                ),
            )
        }
        ReferencePointPolicy::Unknown => (
            Vector2::zeros(),
            0.5 * Vector2::new(footprint.length.hi_m, footprint.width.hi_m),
        ),
    };
    let position = RelativePosition {
        to_enu,
        frame_rotation_bound_rad,
        offset_m: d,
        offset_half_m,
        to_centre_m,
        to_centre_half_m,
        yaw_rad,
        yaw_bound_rad,
    };
    Ok(ObjectParts {
        position,
        velocity,
        heading,
        footprint,
        fallbacks,
    })
}

/// A direction in the sender's local east/north plane: yaw counter-clockwise from local east
/// and the bound on its error, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LocalAxis {
    yaw_rad: f64,
    bound_rad: f64,
}

impl LocalAxis {
    /// Local east itself.
    const EAST: LocalAxis = LocalAxis {
        yaw_rad: 0.0,
        bound_rad: 0.0,
    };
}

/// Ground velocity bound in the sender's local east/north axes from x/y speeds along `axes`,
/// plus the sender's own velocity when they are relative to it (`own_velocity`); `None` when
/// the speeds are unavailable.
fn velocity(
    object: &ObjectView,
    sender: &SenderFrame,
    axes: LocalAxis,
    own_velocity: bool,
    fallbacks: &mut Fallbacks,
) -> Result<Option<VelocityBound>, FramesError> {
    let b = &sender.bounds;
    let (x_mps, y_mps) = match object.velocity {
        None => {
            fallbacks.object_velocity = true;
            return Ok(None);
        }
        Some(ObjectVelocity::Cartesian { x_mps, y_mps }) => (x_mps, y_mps),
        Some(ObjectVelocity::Polar { .. }) => {
            return Err(FramesError::FrameMismatch {
                field: "object.velocity",
                expected: "x/y speeds (CPM v1 sends no polar velocity)",
            })
        }
    };
    let vx = finite("object.velocity.x_mps", x_mps.value)?;
    let vy = finite("object.velocity.y_mps", y_mps.value)?;
    let (reported_half_mps, fell_back) = confidence_box(
        [
            "object.velocity.x_mps.confidence",
            "object.velocity.y_mps.confidence",
        ],
        [x_mps.confidence, y_mps.confidence],
        b.confidence_scale,
        b.fallback_object_speed_mps,
    )?;
    fallbacks.object_velocity_confidence = fell_back;
    // Ground velocity along the axes: the reported one, plus the sender's own velocity (its
    // speed along its x axis) when the reported one is relative. The speed error is a box
    // (sender speed error along x, reported errors per axis) along the axes.
    let (own_speed, own_bound) = if own_velocity {
        (sender.speed_mps, sender.speed_bound_mps)
    } else {
        (0.0, 0.0)
    };
    let v = Vector2::new(own_speed + vx, vy);
    let half = reported_half_mps + Vector2::new(own_bound, 0.0);
    Ok(Some(VelocityBound::from_box(
        v,
        half,
        axes.yaw_rad,
        axes.bound_rad,
    )))
}
