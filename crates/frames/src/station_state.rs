//! A station's own report (CAM, or CPM originating-station data) as a measurement of its box
//! centre: the reference point is the centre of the front of a vehicle's box (EN 302 637-2), so
//! the centre is half a length behind it along the heading; RSUs have no offset.

use nalgebra::Vector2;

use v2xgw_estimator::Footprint;

use crate::error::FramesError;
use crate::relative::{speed_strip, RelativePosition};
use crate::sender::SenderFrame;
use crate::strip::{Observation, StripAxes};

/// The station's own state as an observation: position strips along its body axes (or
/// `axes`), its speed, heading and footprint. `time_offset_s` is 0 (the message time).
///
/// Errors only if a huge (finite) input overflowed.
pub fn station_observation(
    sender: &SenderFrame,
    axes: StripAxes,
) -> Result<Observation, FramesError> {
    let (to_centre_m, to_centre_half_m) = sender.reference_to_centre_body();
    let rel = RelativePosition {
        to_enu: sender.body_to_enu(),
        frame_rotation_bound_rad: sender.body_rotation_bound_rad,
        offset_m: Vector2::zeros(),
        offset_half_m: Vector2::zeros(),
        to_centre_m,
        to_centre_half_m,
        yaw_rad: 0.0,
        yaw_bound_rad: 0.0,
    };
    let [s1, s2] = rel.strips(sender, axes)?;
    let s = sender.speed_mps.abs();
    let lo = (s - sender.speed_bound_mps).max(0.0);
    let hi = s + sender.speed_bound_mps;
    let speed = speed_strip(lo, hi)?;
    Observation {
        strips: [s1, s2, speed],
        heading: sender.heading_in_enu(sender.local_yaw_rad, sender.heading_bound_rad),
        footprint: Footprint {
            length: sender.length,
            width: sender.width,
        },
        time_offset_s: 0.0,
        fallbacks: sender.fallbacks,
    }
    .checked()
}
