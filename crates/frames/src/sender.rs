//! A reporting station resolved into the origin's ENU frame: where its reference point is,
//! how its axes lie, and how uncertain all of that is (as hard bounds).

use std::f64::consts::PI;

use nalgebra::{Matrix2, Rotation2, Vector2};

use crate::config::StationBounds;
use crate::error::{finite_all, FramesError};
use crate::geodesy::{LocalAxes, LocalTangentFrame, WGS84_A_M, WGS84_E2};
use v2xgw_estimator::HeadingInterval;

use crate::heading::yaw_rad_from_heading_deg;
use v2xgw_estimator::LengthInterval;

use crate::pose::{bound_or, StationPose};
use crate::strip::Fallbacks;

/// A sender (or ego) station in the origin's ENU frame, with hard bounds on its pose.
///
/// Built once per message by [`SenderFrame::resolve`] and shared by all its perceived objects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SenderFrame {
    /// The pose as reported (validated).
    pub pose: StationPose,
    /// The bounds that applied (those of the sender's station type).
    pub bounds: StationBounds,
    /// Reported reference position, metres east/north of the origin.
    pub reference_enu_m: Vector2<f64>,
    /// The sender's local east/north/up axes in the origin's frame.
    pub axes: LocalAxes,
    /// Reported yaw in the sender's local east/north plane, radians (0 if heading unavailable).
    pub local_yaw_rad: f64,
    /// Bound on the sender's heading error in its local east/north plane, radians (pi when the
    /// heading is unavailable).
    pub heading_bound_rad: f64,
    /// Bound on the rotation of the sender's body axes (heading bound plus the meridian
    /// convergence over the position bound), radians; pi when the heading is unavailable.
    pub body_rotation_bound_rad: f64,
    /// Bound on the rotation of the sender's local east/north axes (meridian convergence over
    /// the position bound only), radians.
    pub north_rotation_bound_rad: f64,
    /// Shape matrix `E` (m^2) of the hard position-error ellipse of the reference point, in the
    /// origin's east/north axes: support along `h` is `sqrt(h^T E h)`.
    pub position_shape_m2: Matrix2<f64>,
    /// Bound (m) on how far the position error and the vertical offset move in the origin's
    /// east/north plane because they lie in the local axes at the *true* position, not at the
    /// reported one: those axes differ by a rotation of at most
    /// `r (2 + |tan lat|) / (a (1 - e^2))` (`r` the position radius), and the error vector is
    /// at most `r + vertical_offset_m` long. Added to every position strip's half-width
    /// (micrometres: 6e-5 m for a 6 m radius).
    pub axes_shift_m: f64,
    /// Reported speed along the heading, m/s (0 if unavailable).
    pub speed_mps: f64,
    /// Hard bound on the speed error, m/s.
    pub speed_bound_mps: f64,
    /// Length interval of the sender, metres.
    pub length: LengthInterval,
    /// Width interval of the sender, metres.
    pub width: LengthInterval,
    /// Which of the sender's inputs fell back.
    pub fallbacks: Fallbacks,
}

impl SenderFrame {
    /// Resolves a reported pose in `frame` with the sender type's `bounds`.
    ///
    /// Errors on a NaN, infinite or negative input; unavailable inputs fall back (flagged).
    pub fn resolve(
        pose: &StationPose,
        frame: &LocalTangentFrame,
        bounds: &StationBounds,
    ) -> Result<Self, FramesError> {
        pose.validate()?;
        bounds.validate()?;
        let mut fallbacks = Fallbacks::default();
        let scale = bounds.confidence_scale;
        let enu = frame.enu_from_geodetic(&pose.position);
        let axes = frame.local_axes_at(&pose.position);

        let local_shape = match &pose.position_confidence {
            Some(pc) => pc.shape_matrix(scale),
            None => {
                fallbacks.sender_position_confidence = true;
                Matrix2::identity() * bounds.fallback_position_m.powi(2)
            }
        };
        let position_shape_m2 = axes.east_north * local_shape * axes.east_north.transpose();
        // Largest semi-axis of the hard position bound (sqrt of the trace bounds it).
        let position_radius_m = local_shape.trace().max(0.0).sqrt();
        // Meridian convergence: moving the station by de east turns its local north by
        // de tan(lat) / N; moving it north by dn changes that by dlon cos(lat) dn / M, with
        // |dlon| small within 20 km of the origin. Bounded by r (|tan lat| + 1) / (a (1 - e^2)),
        // since both radii of curvature N and M are >= a (1 - e^2).
        let lat = pose.position.lat_deg.to_radians();
        let min_radius_m = WGS84_A_M * (1.0 - WGS84_E2);
        let north_rotation_bound_rad = position_radius_m * (lat.tan().abs() + 1.0) / min_radius_m;
        // The local frames at two points r apart differ by a rotation of angle
        // sqrt(dlat^2 + dlon^2) <= r (1 + 1 / cos lat) / (a (1 - e^2))
        // <= r (2 + |tan lat|) / (a (1 - e^2)), and a rotation by t moves a vector by at most t
        // times its length.
        let axes_rotation_bound_rad = north_rotation_bound_rad + position_radius_m / min_radius_m;
        let axes_shift_m = axes_rotation_bound_rad * (position_radius_m + bounds.vertical_offset_m);

        let (local_yaw_rad, heading_bound_rad) = match pose.heading_deg {
            Some(h) => {
                let (b_deg, fell_back) = bound_or(
                    "pose.heading_confidence_deg",
                    pose.heading_confidence_deg,
                    scale,
                    bounds.fallback_heading_deg,
                )?;
                fallbacks.sender_heading_confidence = fell_back;
                (yaw_rad_from_heading_deg(h), b_deg.to_radians())
            }
            None => {
                // An RSU has no heading to report; only a vehicle's missing heading is a loss.
                fallbacks.sender_heading = !pose.station_type.is_rsu();
                (0.0, PI)
            }
        };
        let body_rotation_bound_rad = (heading_bound_rad + north_rotation_bound_rad).min(PI);

        let (speed_mps, speed_bound_mps) = match pose.speed_mps {
            Some(s) => {
                let (b, fell_back) = bound_or(
                    "pose.speed_confidence_mps",
                    pose.speed_confidence_mps,
                    scale,
                    bounds.fallback_speed_mps,
                )?;
                fallbacks.sender_speed_confidence = fell_back;
                (s, b)
            }
            None => {
                fallbacks.sender_speed = !pose.station_type.is_rsu() || bounds.max_speed_mps > 0.0;
                (0.0, bounds.max_speed_mps)
            }
        };

        // CAM sizes carry no confidence: `size_error_m` bounds their error.
        let size = |value: Option<f64>, max_m: f64| match value {
            Some(v) => (LengthInterval::around(v, bounds.size_error_m), false),
            None => (
                LengthInterval {
                    lo_m: 0.0,
                    hi_m: max_m,
                },
                true,
            ),
        };
        let (length, no_length) = size(pose.length_m, bounds.max_length_m);
        let (width, no_width) = size(pose.width_m, bounds.max_width_m);
        let has_size = pose.station_type.may_have_front_reference_point();
        fallbacks.sender_length = no_length && has_size;
        fallbacks.sender_width = no_width && has_size;

        // Finite but huge inputs (a confidence of 1e308 times the scale, a length near f64::MAX)
        // can overflow here; no infinite bound may leave this function.
        finite_all(
            "sender (overflow)",
            [
                enu.x,
                enu.y,
                position_shape_m2[(0, 0)],
                position_shape_m2[(0, 1)],
                position_shape_m2[(1, 1)],
                axes_shift_m,
                heading_bound_rad,
                speed_bound_mps,
                length.hi_m,
                width.hi_m,
            ],
        )?;
        Ok(Self {
            pose: *pose,
            bounds: *bounds,
            reference_enu_m: Vector2::new(enu.x, enu.y),
            axes,
            local_yaw_rad,
            heading_bound_rad,
            body_rotation_bound_rad,
            north_rotation_bound_rad,
            position_shape_m2,
            axes_shift_m,
            speed_mps,
            speed_bound_mps,
            length,
            width,
            fallbacks,
        })
    }

    /// Map from the sender's body axes (x forward, y left) to the origin's east/north, at the
    /// reported heading.
    pub fn body_to_enu(&self) -> Matrix2<f64> {
        self.axes.east_north * Rotation2::new(self.local_yaw_rad).matrix()
    }

    /// Map from the sender's local east/north axes to the origin's east/north.
    pub fn local_to_enu(&self) -> Matrix2<f64> {
        self.axes.east_north
    }

    /// A direction given in the sender's local east/north plane (`local_yaw_rad`, error bound
    /// `local_bound_rad`) as a heading interval in the origin's frame: the centre is the exact
    /// image of the direction; the bound grows by the meridian convergence and by the angle
    /// distortion of projecting the tilted local plane (at most tilt^2 / 2, we add |up|^2).
    pub fn heading_in_enu(&self, local_yaw_rad: f64, local_bound_rad: f64) -> HeadingInterval {
        let (s, c) = local_yaw_rad.sin_cos();
        let v = self.axes.east_north * Vector2::new(c, s);
        HeadingInterval::clamped(
            v.y.atan2(v.x),
            local_bound_rad + self.north_rotation_bound_rad + self.axes.up.norm_squared(),
        )
    }

    /// Reported yaw of the sender's body x axis in the origin's ENU frame, radians.
    pub fn yaw_enu_rad(&self) -> f64 {
        let a = self.body_to_enu();
        a[(1, 0)].atan2(a[(0, 0)])
    }

    /// The reported reference point's vector to the sender's box centre, in body axes: half a
    /// length backwards for vehicles (reference point = centre of the front), anywhere from 0
    /// to half a length backwards for an unknown station type, zero otherwise; returned as
    /// (nominal, half-width of the error box), metres.
    pub fn reference_to_centre_body(&self) -> (Vector2<f64>, Vector2<f64>) {
        let station_type = self.pose.station_type;
        let (nominal_m, half_m) = if station_type.has_front_reference_point() {
            (-0.5 * self.length.mid_m(), 0.5 * self.length.half_m())
        } else if station_type.may_have_front_reference_point() {
            (-0.25 * self.length.hi_m, 0.25 * self.length.hi_m)
        } else {
            (0.0, 0.0)
        };
        (Vector2::new(nominal_m, 0.0), Vector2::new(half_m, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geodesy::Geodetic;
    use v2xgw_its::StationType;

    fn frame() -> LocalTangentFrame {
        LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 0.0).unwrap()).unwrap()
    }

    #[test]
    fn unavailable_heading_means_any_rotation_and_is_flagged() {
        let pose = StationPose::at(StationType::PassengerCar, frame().origin());
        let s = SenderFrame::resolve(&pose, &frame(), &StationBounds::vehicle_default()).unwrap();
        assert!(s.fallbacks.sender_heading);
        assert!(s.fallbacks.sender_position_confidence);
        assert!(s.fallbacks.sender_length);
        assert_eq!(s.body_rotation_bound_rad, PI);
    }

    #[test]
    fn heading_north_puts_body_x_along_north() {
        let mut pose = StationPose::at(StationType::PassengerCar, frame().origin());
        pose.heading_deg = Some(0.0);
        pose.heading_confidence_deg = Some(1.0);
        let s = SenderFrame::resolve(&pose, &frame(), &StationBounds::vehicle_default()).unwrap();
        let a = s.body_to_enu();
        assert!((a.column(0) - Vector2::new(0.0, 1.0)).norm() < 1e-12);
        assert!((a.column(1) - Vector2::new(-1.0, 0.0)).norm() < 1e-12);
        assert!(!s.fallbacks.sender_heading_confidence);
        assert!((s.body_rotation_bound_rad - 2.0_f64.to_radians()).abs() < 1e-5);
    }

    #[test]
    fn rsu_without_speed_or_heading_is_not_flagged() {
        let pose = StationPose::at(StationType::RoadSideUnit, frame().origin());
        let s = SenderFrame::resolve(&pose, &frame(), &StationBounds::rsu_default()).unwrap();
        assert!(!s.fallbacks.sender_speed);
        assert!(!s.fallbacks.sender_heading);
        assert_eq!(s.reference_to_centre_body().0, Vector2::zeros());
    }
}
