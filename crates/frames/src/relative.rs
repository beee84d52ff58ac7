//! The core shared by CPM v1, CPM v2 and a station's own report: a position given relative to
//! a sender's reference point in some reporting frame, turned into two strips in ENU, and a
//! velocity turned into a speed strip and a direction.
//!
//! True position: `p = p_s + A R(delta) (d + R(alpha) k)`, with `p_s` the sender's reference
//! point (error in its confidence ellipse), `A` the reporting frame's axes in ENU at the
//! reported heading, `delta` the frame's rotation error (sender heading, meridian convergence),
//! `d` the reported offset (error in a box of the reported confidences), `k` the vector from
//! the reported point on the road user to its box centre in the road user's axes, rotated by
//! its yaw `alpha` in the reporting frame. Along a unit direction `h` in ENU:
//! `h.p = h.p_s + w^T R(delta) d + w'^T R(delta + d_alpha) k`, `w = A^T h`, `w' = R(-alpha) w`,
//! and each term's range is exact (ellipse support, [`rotated_box_range`]); the strip is their
//! sum (recentred), plus the vertical leak `|h.up| * vertical_offset_m` and
//! [`SenderFrame::axes_shift_m`] (the sender's error lies in its true local axes, which the
//! reported position only approximates).

use std::f64::consts::PI;

use nalgebra::{Matrix2, Rotation2, Vector2};

use crate::pose::ellipse_support;
use crate::rotation::rotated_box_range;
use crate::sender::SenderFrame;
use v2xgw_estimator::HeadingInterval;
use v2xgw_estimator::Strip;

use crate::error::FramesError;
use crate::strip::{strip, StripAxes};

/// A position reported relative to a sender, with everything needed to bound it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RelativePosition {
    /// Reporting frame axes in the origin's east/north (`A`).
    pub to_enu: Matrix2<f64>,
    /// Bound on the rotation of the reporting frame (`|delta|`), radians.
    pub frame_rotation_bound_rad: f64,
    /// Reported offset of the reported point from the sender's reference point (`d`), metres.
    pub offset_m: Vector2<f64>,
    /// Half-widths of the box of errors on `offset_m`, metres.
    pub offset_half_m: Vector2<f64>,
    /// Reported point -> box centre in the road user's own axes (`k`), metres.
    pub to_centre_m: Vector2<f64>,
    /// Half-widths of the box of errors on `to_centre_m`, metres.
    pub to_centre_half_m: Vector2<f64>,
    /// Road user's yaw in the reporting frame (`alpha`), radians.
    pub yaw_rad: f64,
    /// Bound on the error of `yaw_rad`, radians.
    pub yaw_bound_rad: f64,
}

impl RelativePosition {
    /// Strip along the unit ENU direction `h` (see the module documentation).
    pub fn strip_along(
        &self,
        sender: &SenderFrame,
        h: &Vector2<f64>,
    ) -> Result<Strip, FramesError> {
        let w = self.to_enu.transpose() * h;
        let (lo1, hi1) = rotated_box_range(
            &w,
            &self.offset_m,
            &self.offset_half_m,
            self.frame_rotation_bound_rad,
        );
        let w_obj = Rotation2::new(-self.yaw_rad) * w;
        let (lo2, hi2) = rotated_box_range(
            &w_obj,
            &self.to_centre_m,
            &self.to_centre_half_m,
            (self.frame_rotation_bound_rad + self.yaw_bound_rad).min(PI),
        );
        let nominal =
            h.dot(&sender.reference_enu_m) + w.dot(&self.offset_m) + w_obj.dot(&self.to_centre_m);
        let sender_support = ellipse_support(&sender.position_shape_m2, h);
        let vertical = h.dot(&sender.axes.up).abs() * sender.bounds.vertical_offset_m;
        strip(
            [h.x, h.y, 0.0],
            nominal + 0.5 * (lo1 + hi1 + lo2 + hi2),
            0.5 * (hi1 - lo1 + hi2 - lo2) + sender_support + vertical + sender.axes_shift_m,
        )
    }

    /// The two position strips: along the reporting frame's axes in ENU (the unit-normalised
    /// rows of `A^-1`, exact even where the local axes are not orthogonal in the origin's
    /// plane) or along east and north.
    pub fn strips(&self, sender: &SenderFrame, axes: StripAxes) -> Result<[Strip; 2], FramesError> {
        let rows = match axes {
            StripAxes::Sender => {
                // A is a rotation up to a cos(tilt) ~ 1 - 5e-6 factor: always invertible.
                let inv = self
                    .to_enu
                    .try_inverse()
                    .unwrap_or_else(Matrix2::identity)
                    .transpose();
                [inv.column(0).normalize(), inv.column(1).normalize()]
            }
            StripAxes::EastNorth => [Vector2::x(), Vector2::y()],
        };
        Ok([
            self.strip_along(sender, &rows[0])?,
            self.strip_along(sender, &rows[1])?,
        ])
    }
}

/// A velocity bound: a speed interval and a direction interval in the sender's local
/// east/north axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct VelocityBound {
    /// Speed interval `(lo, hi)`, m/s.
    pub speed_mps: (f64, f64),
    /// Nominal direction, radians counter-clockwise from the sender's local east.
    pub direction_local_rad: f64,
    /// Bound on the direction error, radians (pi or more: any direction).
    pub direction_bound_rad: f64,
}

impl VelocityBound {
    /// From a velocity `v` reported in a frame whose x axis has local yaw `frame_yaw_rad`
    /// (error bounded by `frame_yaw_bound_rad` in the local plane), with a box of errors
    /// `|e_j| <= half_j` in that frame. The speed interval is exact over the box (rotation does
    /// not change a norm); the direction error is `asin(|half| / |v|)` plus the frame's.
    pub fn from_box(
        v_mps: Vector2<f64>,
        half_mps: Vector2<f64>,
        frame_yaw_rad: f64,
        frame_yaw_bound_rad: f64,
    ) -> Self {
        let far = Vector2::new(v_mps.x.abs() + half_mps.x, v_mps.y.abs() + half_mps.y);
        let near = Vector2::new(
            (v_mps.x.abs() - half_mps.x).max(0.0),
            (v_mps.y.abs() - half_mps.y).max(0.0),
        );
        let s = v_mps.norm();
        let e = half_mps.norm();
        let direction_bound_rad = if e < s {
            (e / s).asin() + frame_yaw_bound_rad
        } else {
            PI
        };
        Self {
            speed_mps: (near.norm(), far.norm()),
            direction_local_rad: frame_yaw_rad + v_mps.y.atan2(v_mps.x),
            direction_bound_rad,
        }
    }

    /// From a polar report: magnitude with its bound, local direction with its bound (in the
    /// sender's local plane).
    pub fn polar(
        magnitude_mps: f64,
        magnitude_bound_mps: f64,
        direction_local_rad: f64,
        direction_bound_rad: f64,
    ) -> Self {
        Self {
            speed_mps: (
                (magnitude_mps - magnitude_bound_mps).max(0.0),
                magnitude_mps + magnitude_bound_mps,
            ),
            direction_local_rad,
            direction_bound_rad,
        }
    }

    /// The speed strip on the state's third component.
    pub fn speed_strip(&self) -> Result<Strip, FramesError> {
        let (lo, hi) = self.speed_mps;
        speed_strip(lo, hi)
    }

    /// The direction of motion as a heading interval in ENU (any heading if unbounded or the
    /// speed may be zero).
    pub fn direction(&self, sender: &SenderFrame) -> HeadingInterval {
        if self.direction_bound_rad >= PI || self.speed_mps.0 <= 0.0 {
            return HeadingInterval::unknown();
        }
        sender.heading_in_enu(self.direction_local_rad, self.direction_bound_rad)
    }
}

/// Speed strip covering `[0, max_mps]` (velocity unavailable).
pub(crate) fn unknown_speed_strip(max_mps: f64) -> Result<Strip, FramesError> {
    strip([0.0, 0.0, 1.0], 0.5 * max_mps, 0.5 * max_mps)
}

/// Speed strip covering `[lo_mps, hi_mps]`.
pub(crate) fn speed_strip(lo_mps: f64, hi_mps: f64) -> Result<Strip, FramesError> {
    strip(
        [0.0, 0.0, 1.0],
        0.5 * (lo_mps + hi_mps),
        0.5 * (hi_mps - lo_mps),
    )
}
