//! CPM v2 (ETSI TS 103 324 V2.1.1 with CDD TS 102 894-2 V2.1.1) perceived objects ->
//! measurements in ENU.
//!
//! Conventions, checked against the ASN.1 comments:
//! - `CPM-PerceivedObjectContainer.asn`, `PerceivedObjects`: "a list of perceived objects
//!   represented in the coordinate system in which the y-axis corresponds to the North
//!   direction, the x-axis to the East direction, and the z- axis to the vertical direction",
//!   for every sender type (vehicle and RSU alike); its origin is the management container's
//!   `referencePosition`: "the reference position for all position related information in the
//!   CPM" (`CPM-PDU-Descriptions.asn`). So the axes are the sender's *local* east/north, which
//!   we rotate into the origin's frame (meridian convergence, up to 0.3 deg at 20 km).
//! - CDD `PerceivedObject.position`: "the position of the geometric centre of the object's
//!   bounding box within the pre-defined coordinate system": no reference-point offset.
//! - `velocity` (`Velocity3dWithConfidence`): `cartesianVelocity` (x east, y north components,
//!   `VelocityComponentValue` 0.01 m/s) or `polarVelocity` (`velocityMagnitude` as `Speed`,
//!   `velocityDirection` a `CartesianAngle`: "counted positive in a right-hand local coordinate
//!   system from the abscissa", i.e. counter-clockwise from east). Taken as ground velocity:
//!   the frame is fixed at the reference position, not moving with the sender.
//! - `angles.zAngle`: "measured with positive values considering the object orientation
//!   turning around the z-axis using the right-hand rule, starting from the x-axis":
//!   counter-clockwise from east.
//! - `objectDimensionX`/`Y`: "measured along the direction of the x-axis [y-axis] after all the
//!   rotations have been applied": X is the length along `zAngle`, Y the width.
//! - `measurementDeltaTime` (ms): "time difference from a reference time to the time of the
//!   measurement ... Negative values indicate that the provided object state refers to a point
//!   in time before the reference time": `time_offset_s = t_measurement - t_reference`.
//! - Confidences (`CoordinateConfidence`, `SpeedConfidence`, `AngleConfidence`,
//!   `ObjectDimensionConfidence`) are 95 % values, scaled by `confidence_scale`.

use nalgebra::Vector2;
use v2xgw_its::{ObjectVelocity, ObjectView};

use crate::error::{finite, non_negative, FramesError};
use crate::object::{
    confidence_box, motion_heading, object_footprint, object_position, object_yaw, ObjectParts,
    ReportedSize,
};
use crate::pose::bound_or;
use crate::relative::{RelativePosition, VelocityBound};
use crate::sender::SenderFrame;
use crate::strip::Fallbacks;

/// What a CPM v2 object (in [`v2xgw_its::ObjectFrame::EastNorthAtReference`]) says, in ENU,
/// before its strips are computed.
pub(crate) fn parts(object: &ObjectView, sender: &SenderFrame) -> Result<ObjectParts, FramesError> {
    let b = &sender.bounds;
    let mut fallbacks = sender.fallbacks;
    let (d, offset_half_m, fell_back) = object_position(object, b)?;
    fallbacks.object_distance_confidence = fell_back;
    // objectDimensionX is the length, objectDimensionY the width (the view's reading).
    let footprint = object_footprint(
        b,
        ReportedSize::length_of(object),
        ReportedSize::width_of(object),
        &mut fallbacks,
    )?;

    let velocity = velocity(object, sender, &mut fallbacks)?;
    let heading = match object_yaw(object, b, &mut fallbacks)? {
        Some((yaw, bound)) => sender.heading_in_enu(yaw, bound),
        None => motion_heading(velocity, sender),
    };

    // The box centre itself is reported: no reference-point offset.
    let position = RelativePosition {
        to_enu: sender.local_to_enu(),
        frame_rotation_bound_rad: sender.north_rotation_bound_rad,
        offset_m: d,
        offset_half_m,
        to_centre_m: Vector2::zeros(),
        to_centre_half_m: Vector2::zeros(),
        yaw_rad: 0.0,
        yaw_bound_rad: 0.0,
    };
    Ok(ObjectParts {
        position,
        velocity,
        heading,
        footprint,
        fallbacks,
    })
}

/// Ground velocity bound in the sender's local east/north axes, or `None` if absent.
fn velocity(
    object: &ObjectView,
    sender: &SenderFrame,
    fallbacks: &mut Fallbacks,
) -> Result<Option<VelocityBound>, FramesError> {
    let b = &sender.bounds;
    let scale = b.confidence_scale;
    match object.velocity {
        None => {
            fallbacks.object_velocity = true;
            Ok(None)
        }
        Some(ObjectVelocity::Cartesian { x_mps, y_mps }) => {
            let v = Vector2::new(
                finite("object.velocity.x_mps", x_mps.value)?,
                finite("object.velocity.y_mps", y_mps.value)?,
            );
            let (half_mps, fell_back) = confidence_box(
                [
                    "object.velocity.x_mps.confidence",
                    "object.velocity.y_mps.confidence",
                ],
                [x_mps.confidence, y_mps.confidence],
                scale,
                b.fallback_object_speed_mps,
            )?;
            fallbacks.object_velocity_confidence = fell_back;
            Ok(Some(VelocityBound::from_box(v, half_mps, 0.0, 0.0)))
        }
        Some(ObjectVelocity::Polar {
            speed_mps,
            direction_deg,
        }) => {
            let s = non_negative("object.velocity.speed_mps", speed_mps.value)?;
            let dir = finite("object.velocity.direction_deg", direction_deg.value)?;
            let (ds, fs) = bound_or(
                "object.velocity.speed_mps.confidence",
                speed_mps.confidence,
                scale,
                b.fallback_object_speed_mps,
            )?;
            let (dd, fd) = bound_or(
                "object.velocity.direction_deg.confidence",
                direction_deg.confidence,
                scale,
                b.fallback_object_yaw_deg,
            )?;
            fallbacks.object_velocity_confidence = fs || fd;
            Ok(Some(VelocityBound::polar(
                s,
                ds,
                dir.to_radians(),
                dd.to_radians(),
            )))
        }
    }
}
