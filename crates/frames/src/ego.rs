//! ENU sets into the ego frame (ISO 8855: x forward, y left, origin at the ego's box centre).
//!
//! A set `<c, G>` (centre and generator columns; rows `[east, north, ...]`, further rows such as
//! speed unchanged) maps by `x_ego = R(-psi) (p - c_ego)`. With an uncertain ego pose, the true
//! map uses `c_ego + e` (`e` in the ego position zonotope `<0, G_ego>`) and `psi + delta`
//! (`|delta| <= T`): `R(-psi - delta) q = R(-psi) q + R(-psi) (R(-delta) - I) q`, and
//! `|(R(-delta) - I) q| <= 2 sin(T/2) |q|`, so the result is
//! `<R(-psi) (c - c_ego), [R(-psi) G, -R(-psi) G_ego, octagon(2 sin(T/2) max|q|)]>`, with
//! `max|q| <= |c - c_ego| + sum |g_i| + sum |g_ego,j|` over the position rows. The disc is
//! covered by the regular octagon of 4 generators of length `rho tan(pi/8)`.

use std::f64::consts::PI;

use nalgebra::{DMatrix, Matrix2, Matrix2xX, Rotation2, Vector2};
use v2xgw_estimator::Zonotope;

use crate::error::{finite_all, FramesError};
use crate::rotation::rotated_box_range;
use crate::sender::SenderFrame;
use v2xgw_estimator::HeadingInterval;

/// The ego vehicle's pose in the origin's ENU frame with hard bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct EgoPose {
    /// Nominal ego box centre, metres east/north of the origin.
    pub centre_enu_m: Vector2<f64>,
    /// Nominal ego yaw, radians counter-clockwise from east.
    pub yaw_rad: f64,
    /// Bound on the yaw error, radians.
    pub yaw_bound_rad: f64,
    /// Generators (columns, metres) of the zonotope of ego centre errors, in ENU.
    pub position_generators_m: Matrix2xX<f64>,
}

impl EgoPose {
    /// An exactly known pose (no uncertainty).
    pub fn exact(centre_enu_m: Vector2<f64>, yaw_rad: f64) -> Self {
        Self {
            centre_enu_m,
            yaw_rad,
            yaw_bound_rad: 0.0,
            position_generators_m: Matrix2xX::zeros(0),
        }
    }

    /// The ego pose from its own resolved station report: box centre half a length behind the
    /// reference point (vehicles); position errors = the confidence ellipse's bounding box,
    /// widened by [`SenderFrame::axes_shift_m`] (2 generators along its axes), the exact box of
    /// centre-offset errors in body axes (2 generators) and the altitude error's leak into the
    /// origin's east/north plane (`up * vertical_offset_m`, 1 generator). The yaw bound is that
    /// of the ego's heading as seen in the origin's plane ([`SenderFrame::heading_in_enu`]).
    pub fn from_station(ego: &SenderFrame) -> Self {
        let a = ego.body_to_enu();
        let (k, k_half) = ego.reference_to_centre_body();
        let t = ego.body_rotation_bound_rad;
        // Offset errors along body x and y (exact ranges, recentred).
        let (lo_x, hi_x) = rotated_box_range(&Vector2::x(), &k, &k_half, t);
        let (lo_y, hi_y) = rotated_box_range(&Vector2::y(), &k, &k_half, t);
        let body_centre = k + Vector2::new(0.5 * (lo_x + hi_x), 0.5 * (lo_y + hi_y));
        let centre_enu_m = ego.reference_enu_m + a * body_centre;
        // Ellipse bounding box: eigen-decomposition of the shape matrix E = V diag(l) V^T.
        let eig = ego.position_shape_m2.symmetric_eigen();
        let mut gens = Matrix2xX::zeros(5);
        for i in 0..2 {
            let half_axis_m = eig.eigenvalues[i].max(0.0).sqrt() + ego.axes_shift_m;
            gens.set_column(i, &(eig.eigenvectors.column(i) * half_axis_m));
        }
        gens.set_column(2, &(a.column(0) * (0.5 * (hi_x - lo_x))));
        gens.set_column(3, &(a.column(1) * (0.5 * (hi_y - lo_y))));
        gens.set_column(4, &(ego.axes.up * ego.bounds.vertical_offset_m));
        let heading = ego.heading_in_enu(ego.local_yaw_rad, ego.heading_bound_rad);
        Self {
            centre_enu_m,
            yaw_rad: heading.theta(),
            yaw_bound_rad: heading.half_width(),
            position_generators_m: gens,
        }
    }

    /// Maps the set `z` (rows `[east_m, north_m, ...]`) into the ego frame, adding the ego
    /// pose uncertainty as extra generators (see the module documentation). A zonotope is
    /// finite by construction; the pose is checked.
    pub fn to_ego(&self, z: &Zonotope) -> Result<Zonotope, FramesError> {
        let (centre, generators) = (z.center(), z.generators());
        let n = centre.len();
        if n < 2 {
            return Err(FramesError::Dimension {
                expected: "a set of dimension >= 2 (east, north, ...)",
                rows: generators.nrows(),
                centre: n,
            });
        }
        // The pose itself is public data (and `from_station` of a huge report can overflow).
        finite_all(
            "ego pose",
            [
                self.centre_enu_m.x,
                self.centre_enu_m.y,
                self.yaw_rad,
                self.yaw_bound_rad,
            ]
            .into_iter()
            .chain(self.position_generators_m.iter().copied()),
        )?;
        let rot: Matrix2<f64> = *Rotation2::new(-self.yaw_rad).matrix();
        let q = Vector2::new(centre[0], centre[1]) - self.centre_enu_m;
        let mut out_c = centre.clone();
        out_c.fixed_rows_mut::<2>(0).copy_from(&(rot * q));

        let n_set = generators.ncols();
        let n_ego = self.position_generators_m.ncols();
        let rotates = self.yaw_bound_rad > 0.0;
        let n_extra = n_ego + if rotates { 4 } else { 0 };
        let mut out_g = DMatrix::zeros(n, n_set + n_extra);
        let mut q_max = q.norm();
        for j in 0..n_set {
            let g = generators.column(j);
            let gp = Vector2::new(g[0], g[1]);
            q_max += gp.norm();
            out_g.column_mut(j).copy_from(&g);
            out_g.fixed_view_mut::<2, 1>(0, j).copy_from(&(rot * gp));
        }
        for j in 0..n_ego {
            let g = self.position_generators_m.column(j).into_owned();
            q_max += g.norm();
            out_g
                .fixed_view_mut::<2, 1>(0, n_set + j)
                .copy_from(&(-(rot * g)));
        }
        if rotates {
            let rho = 2.0 * (0.5 * self.yaw_bound_rad.min(PI)).sin() * q_max;
            let len = rho * (PI / 8.0).tan();
            for i in 0..4 {
                let (s, c) = (i as f64 * PI / 4.0).sin_cos();
                out_g
                    .fixed_view_mut::<2, 1>(0, n_set + n_ego + i)
                    .copy_from(&Vector2::new(c * len, s * len));
            }
        }
        Ok(Zonotope::new(out_c, out_g)?)
    }

    /// Maps an ENU heading interval into the ego frame (yaw relative to the ego's x axis),
    /// widened by the ego yaw bound.
    pub fn heading_to_ego(&self, heading: &HeadingInterval) -> HeadingInterval {
        HeadingInterval::clamped(
            heading.theta() - self.yaw_rad,
            heading.half_width() + self.yaw_bound_rad,
        )
    }
}
