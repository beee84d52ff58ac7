//! Measurement strips S_i = { x : |h_i^T x - y_i| <= r_i } and the all-at-once correction of
//! a zonotope by them (paper, Algorithm 1 steps 2-3; Le et al., Automatica 2013, with the
//! F-radius optimal gain in closed form).

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::error::{check_dim, check_finite, EstimatorError, Result};
use crate::zonotope::Zonotope;

/// A measurement strip |h^T x - y| <= r: row `h` of H, measured value `y` and bound `r` >= 0,
/// in the units of h^T x (m for a position row, m/s for a speed row).
#[derive(Debug, Clone, PartialEq)]
pub struct Strip {
    h: DVector<f64>,
    y: f64,
    r: f64,
}

impl Strip {
    /// Builds a strip; fails on non-finite values, a zero row or a negative bound.
    pub fn new(h: DVector<f64>, y: f64, r: f64) -> Result<Self> {
        check_finite(h.iter(), "strip row h")?;
        check_finite([y, r].iter(), "strip value or bound")?;
        if r < 0.0 {
            return Err(EstimatorError::InvalidParameter {
                name: "r",
                reason: "a strip bound must be >= 0",
            });
        }
        if h.iter().all(|v| *v == 0.0) {
            return Err(EstimatorError::InvalidParameter {
                name: "h",
                reason: "a strip row must not be zero",
            });
        }
        Ok(Self { h, y, r })
    }

    /// The strip |x_i - y| <= r on coordinate `i` of an n-dimensional state.
    pub fn axis(n: usize, i: usize, y: f64, r: f64) -> Result<Self> {
        if i >= n {
            return Err(EstimatorError::DimensionMismatch {
                what: "Strip::axis (coordinate index)",
                expected: n,
                found: i,
            });
        }
        let mut h = DVector::zeros(n);
        h[i] = 1.0;
        Self::new(h, y, r)
    }

    /// The row h (a direction in state space).
    pub fn h(&self) -> &DVector<f64> {
        &self.h
    }

    /// The measured value y.
    pub fn y(&self) -> f64 {
        self.y
    }

    /// The bound r.
    pub fn r(&self) -> f64 {
        self.r
    }

    /// The narrowest strip with the same row holding both (their union), or `None` when
    /// the rows differ (the union of strips along different directions is no strip).
    pub fn hull(&self, other: &Strip) -> Option<Strip> {
        if self.h != other.h {
            return None;
        }
        let lo = (self.y - self.r).min(other.y - other.r);
        let hi = (self.y + self.r).max(other.y + other.r);
        Some(Strip {
            h: self.h.clone(),
            y: 0.5 * (lo + hi),
            r: 0.5 * (hi - lo),
        })
    }

    /// `|h^T x - y| - r`: non-positive exactly when `x` lies in the strip (in the units of y).
    pub fn excess(&self, x: &DVector<f64>) -> f64 {
        (self.h.dot(x) - self.y).abs() - self.r
    }

    /// True when the state `x` satisfies the strip (boundary included).
    pub fn contains(&self, x: &DVector<f64>) -> bool {
        x.len() == self.h.len() && (self.h.dot(x) - self.y).abs() <= self.r
    }

    /// This strip cut down to the slab `z` spans along `h` (the two meet: [`Strip::gap`]
    /// <= 0): Z ∩ S is the same set, but a gain update ([`correct_with`]) can only narrow
    /// the set along `h` to the strip's width, so the narrower strip corrects more. A strip
    /// as wide as the set but off its centre cuts the set down to their overlap this way; as
    /// it is, it would cut nothing. The slab is widened by a rounding margin (1e-9 relative),
    /// so that a state on the set's edge stays inside.
    fn within(&self, z: &Zonotope) -> Strip {
        let centre = self.h.dot(z.center());
        let half = z.half_width_along(self.h.as_slice());
        let margin = 1e-9 * (centre.abs() + half + self.y.abs() + self.r);
        let lo = (self.y - self.r).max(centre - half - margin);
        let hi = (self.y + self.r).min(centre + half + margin);
        if lo > hi {
            // Only when rounding puts the two apart although `gap` found them meeting.
            return self.clone();
        }
        Strip {
            h: self.h.clone(),
            y: 0.5 * (lo + hi),
            r: 0.5 * (hi - lo),
        }
    }

    /// The gap between the strip and the set: |h^T c - y| - (sum_j |h^T g_j| + r), in the
    /// units of y. Positive means they are disjoint (the strip is inconsistent with the set).
    pub fn gap(&self, z: &Zonotope) -> Result<f64> {
        check_dim("Strip::gap", z.dim(), self.h.len())?;
        let centre_distance = (self.h.dot(z.center()) - self.y).abs();
        Ok(centre_distance - z.half_width_along(self.h.as_slice()) - self.r)
    }
}

/// A strip the correction refused because it misses the predicted set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inconsistency {
    /// Index of the strip in the slice passed to [`correct`].
    pub index: usize,
    /// Distance between the strip and the set, > 0, in the units of the strip's y.
    pub gap: f64,
}

/// Result of [`correct`].
#[derive(Debug, Clone, PartialEq)]
pub struct Correction {
    /// The corrected set; contains (set ∩ consistent strips).
    pub set: Zonotope,
    /// Strips that did not intersect the set and were not applied.
    pub inconsistent: Vec<Inconsistency>,
}

/// How the correction gain L = P H^T (H P H^T + diag(r^2))^-1 chooses P. Every choice is
/// sound (see [`correct_with`]); they differ in the size of the result.
///
/// The default is [`Gain::GeneratorScaled`], not the design's F-radius gain, on this
/// evidence (`tests/monte_carlo.rs`, `monte_carlo_million_steps_is_sound`: 1,668 scenarios,
/// 2,297,546 corrected and 1,000,493 fused steps, the same scenarios for both gains, strips
/// cut to the predicted set first): mean corrected position area 1.132 m^2 against
/// 5.040 m^2, mean fused area 0.927 m^2 against 3.740 m^2, zero misses for both, every lie
/// detected and no false alarm for both; over a 20,000 s single track the area settles at
/// 1.55 m^2 against 6.89 m^2.
/// The F-radius gain minimises ||G'||_F, a 2-norm proxy that undercounts how many small
/// generators add up in the worst case, so it is not the gain that minimises area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Gain {
    /// P = G G^T: the L that minimises the F-radius of G' (design, Le et al. 2013).
    FRadius,
    /// P = kappa G G^T with kappa = (sum_j ||g_j||)^2 / sum_j ||g_j||^2 (>= 1). G G^T
    /// measures the generators in the 2-norm, but their worst case adds up linearly; with many
    /// small generators the F-radius gain trusts the prior too much. kappa rescales P so that
    /// its trace is the squared total generator length. The default (see [`Gain`]).
    #[default]
    GeneratorScaled,
}

/// Corrects `z` with all consistent `strips` at once, with the default gain
/// ([`Gain::GeneratorScaled`]); see [`correct_with`].
pub fn correct(z: &Zonotope, strips: &[Strip]) -> Result<Correction> {
    correct_with(z, strips, Gain::default())
}

/// Corrects `z` with all consistent `strips` at once:
/// L = P H^T (H P H^T + diag(r^2))^-1 with P = G G^T (scaled per `gain`),
/// c' = c + L (y - H c), G' = [(I - L H) G, L diag(r)].
///
/// Sound for any L: for x = c + G b in Z with h_i^T x = y_i + r_i v_i (|v_i| <= 1),
/// x = c + L (y - H c) + (I - L H) G b + L diag(r) v. This L minimises the F-radius of G'
/// (d/dL ||G'||_F^2 = 0). When H P H^T + diag(r^2) is singular (exact strips on a flat
/// set) the pseudo-inverse is used, which is still sound by the identity above.
///
/// Each consistent strip is first cut to the slab Z spans along its h (Z ∩ S unchanged): the
/// update narrows the set along h to at most the strip's width, so a strip as wide as the set
/// would otherwise cut nothing off however far off-centre it lies (docs/tightening.md).
///
/// A strip with gap > 0 ([`Strip::gap`]) cannot contain a point of Z, so the true state
/// violates it (or the set is wrong): it is reported in `inconsistent` and left out.
pub fn correct_with(z: &Zonotope, strips: &[Strip], gain: Gain) -> Result<Correction> {
    let n = z.dim();
    let mut inconsistent = Vec::new();
    let mut tightened = Vec::with_capacity(strips.len());
    for (index, s) in strips.iter().enumerate() {
        let gap = s.gap(z)?;
        if gap > 0.0 {
            inconsistent.push(Inconsistency { index, gap });
        } else {
            tightened.push(s.within(z));
        }
    }
    let used: Vec<&Strip> = tightened.iter().collect();
    if used.is_empty() {
        return Ok(Correction {
            set: z.clone(),
            inconsistent,
        });
    }
    let g = z.generators();
    let kappa = match gain {
        Gain::FRadius => 1.0,
        Gain::GeneratorScaled => generator_scale(g),
    };
    if n == 3 && used.len() <= 3 {
        if let Some(set) = correct_3d(z, &used, kappa) {
            let set = set.checked("strip correction")?;
            return Ok(Correction { set, inconsistent });
        }
    }
    let k = used.len();
    let mut h = DMatrix::zeros(k, n);
    let mut y = DVector::zeros(k);
    let mut r = DVector::zeros(k);
    for (i, s) in used.iter().enumerate() {
        h.row_mut(i).copy_from(&s.h.transpose());
        y[i] = s.y;
        r[i] = s.r;
    }
    let hg = &h * g;
    // P H^T = kappa G (H G)^T, computed without forming P.
    let pht = g * hg.transpose() * kappa;
    // S = H P H^T + diag(r^2)
    let mut s = &hg * hg.transpose() * kappa;
    for i in 0..k {
        s[(i, i)] += r[i] * r[i];
    }
    // L = P H^T S^-1, i.e. L S = P H^T, S symmetric: L^T = S^-1 (P H^T)^T.
    let l = match s.clone().cholesky() {
        Some(chol) => chol.solve(&pht.transpose()).transpose(),
        None => {
            let s_pinv = s
                .pseudo_inverse(1e-12)
                .map_err(|_| EstimatorError::Singular { what: "strip gain" })?;
            &pht * s_pinv
        }
    };
    // c' = c + L (y - H c)
    let c = z.center() + &l * (&y - &h * z.center());
    // G' = [(I - L H) G, L diag(r)] = [G - L (H G), L diag(r)]
    let e = g.ncols();
    let mut g_new = DMatrix::zeros(n, e + k);
    g_new.columns_mut(0, e).copy_from(&(g - &l * &hg));
    for i in 0..k {
        g_new.column_mut(e + i).copy_from(&(l.column(i) * r[i]));
    }
    let set = Zonotope::from_parts(c, g_new).checked("strip correction")?;
    Ok(Correction { set, inconsistent })
}

/// The same correction for the 3-D state and at most 3 strips on fixed-size matrices (the hot
/// path of the track filter). Unused strip slots are padded: zero rows of H and a unit
/// diagonal in S, which leaves the corresponding columns of L zero. `None` when S is not
/// positive definite; the general path then uses the pseudo-inverse.
fn correct_3d(z: &Zonotope, used: &[&Strip], kappa: f64) -> Option<Zonotope> {
    let k = used.len();
    let mut h = Matrix3::zeros();
    let mut y = Vector3::zeros();
    let mut r = Vector3::zeros();
    for (i, s) in used.iter().enumerate() {
        for j in 0..3 {
            h[(i, j)] = s.h[j];
        }
        y[i] = s.y;
        r[i] = s.r;
    }
    let g = z.generators();
    let column = |j: usize| Vector3::new(g[(0, j)], g[(1, j)], g[(2, j)]);
    // S = kappa (H G)(H G)^T + diag(r^2), P H^T = kappa G (H G)^T
    let mut s = Matrix3::zeros();
    let mut pht = Matrix3::zeros();
    for j in 0..g.ncols() {
        let gj = column(j);
        let hgj = h * gj;
        s += hgj * hgj.transpose();
        pht += gj * hgj.transpose();
    }
    s *= kappa;
    pht *= kappa;
    for i in 0..3 {
        s[(i, i)] += if i < k { r[i] * r[i] } else { 1.0 };
    }
    // L^T = S^-1 (P H^T)^T
    let l = s.cholesky()?.solve(&pht.transpose()).transpose();
    // c' = c + L (y - H c)
    let c = Vector3::new(z.center()[0], z.center()[1], z.center()[2]);
    let c_new = c + l * (y - h * c);
    // G' = [(I - L H) G, L diag(r)]
    let lh = l * h;
    let e = g.ncols();
    let mut out = DMatrix::zeros(3, e + k);
    for j in 0..e {
        let gj = column(j);
        out.column_mut(j).copy_from(&(gj - lh * gj));
    }
    for i in 0..k {
        out.column_mut(e + i).copy_from(&(l.column(i) * r[i]));
    }
    Some(Zonotope::from_parts(
        DVector::from_column_slice(c_new.as_slice()),
        out,
    ))
}

/// kappa = (sum_j ||g_j||)^2 / sum_j ||g_j||^2, 1 for no generators.
fn generator_scale(g: &DMatrix<f64>) -> f64 {
    let (l1, l2) = g.column_iter().fold((0.0, 0.0), |(a, b), c| {
        let sq = c.norm_squared();
        (a + sq.sqrt(), b + sq)
    });
    if l2 > 0.0 {
        l1 * l1 / l2
    } else {
        1.0
    }
}

impl Zonotope {
    /// The parallelotope { x : |h_i^T x - y_i| <= r_i, i = 1..n } of exactly n strips with
    /// an invertible H: <H^-1 y, H^-1 diag(r)>. Used to start a track from one measurement.
    pub fn from_strips(strips: &[Strip]) -> Result<Zonotope> {
        let n = strips.first().ok_or(EstimatorError::Empty {
            what: "Zonotope::from_strips",
        })?;
        let n = n.h.len();
        check_dim("Zonotope::from_strips (number of strips)", n, strips.len())?;
        let mut h = DMatrix::zeros(n, n);
        let mut y = DVector::zeros(n);
        let mut r = DMatrix::zeros(n, n);
        for (i, s) in strips.iter().enumerate() {
            check_dim("Zonotope::from_strips (strip row)", n, s.h.len())?;
            h.row_mut(i).copy_from(&s.h.transpose());
            y[i] = s.y;
            r[(i, i)] = s.r;
        }
        let hinv = h.try_inverse().ok_or(EstimatorError::Singular {
            what: "Zonotope::from_strips",
        })?;
        Zonotope::new(&hinv * y, hinv * r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    fn unit_square() -> Zonotope {
        Zonotope::from_box(dvector![0.0, 0.0], &dvector![1.0, 1.0]).unwrap()
    }

    #[test]
    fn one_axis_strip_on_a_square_matches_hand_computation() {
        // G = I, strip |x - 0.5| <= 0.5: S = 1 + 0.25, L = (1/1.25, 0)^T = (0.8, 0)^T.
        // c' = (0.8 * 0.5, 0) = (0.4, 0); G' = [[0.2, 0, 0.4], [0, 1, 0]].
        let z = unit_square();
        let s = Strip::axis(2, 0, 0.5, 0.5).unwrap();
        let out = correct_with(&z, &[s], Gain::FRadius).unwrap();
        assert!(out.inconsistent.is_empty());
        assert!((out.set.center() - dvector![0.4, 0.0]).amax() < 1e-12);
        let expected = dmatrix![0.2, 0.0, 0.4; 0.0, 1.0, 0.0];
        assert!((out.set.generators() - expected).amax() < 1e-12);
        // The x-extent is [0.4 - 0.6, 0.4 + 0.6] = [-0.2, 1.0] ⊇ [0, 1] = square ∩ strip.
        let hull = out.set.interval_hull();
        assert!((hull.lo[0] + 0.2).abs() < 1e-12 && (hull.hi[0] - 1.0).abs() < 1e-12);
        assert!(out.set.f_radius() < z.f_radius());
    }

    #[test]
    fn missing_strip_is_reported_with_its_gap_and_not_applied() {
        let z = unit_square();
        let far = Strip::axis(2, 0, 5.0, 0.5).unwrap();
        let near = Strip::axis(2, 1, 0.0, 0.1).unwrap();
        assert!(near.contains(&dvector![0.3, 0.05]) && !near.contains(&dvector![0.3, 0.2]));
        let out = correct(&z, &[far.clone(), near.clone()]).unwrap();
        assert_eq!(out.inconsistent.len(), 1);
        assert_eq!(out.inconsistent[0].index, 0);
        assert!((out.inconsistent[0].gap - 3.5).abs() < 1e-12);
        let only_near = correct(&z, &[near]).unwrap();
        assert_eq!(out.set, only_near.set);
        // Nothing consistent: the set is returned unchanged.
        let out = correct(&z, &[far]).unwrap();
        assert_eq!(out.set, z);
    }

    #[test]
    fn exact_strips_on_a_flat_set_use_the_pseudo_inverse() {
        // A segment on the x-axis and the exact strip y = 0 along it: S = 0.
        let z = Zonotope::from_columns(&[0.0, 0.0], &[&[1.0, 0.0]]).unwrap();
        let s = Strip::axis(2, 1, 0.0, 0.0).unwrap();
        let out = correct(&z, &[s]).unwrap();
        assert!(out.set.contains(&dvector![1.0, 0.0]).unwrap());
        assert!(out.set.contains(&dvector![-1.0, 0.0]).unwrap());
    }

    #[test]
    fn parallelotope_from_rotated_strips() {
        let (c, s) = (0.6, 0.8);
        let strips = [
            Strip::new(dvector![c, s], 2.0, 0.5).unwrap(),
            Strip::new(dvector![-s, c], 1.0, 0.25).unwrap(),
        ];
        let z = Zonotope::from_strips(&strips).unwrap();
        // Rotation: x = R^T (y) = (0.6*2 - 0.8*1, 0.8*2 + 0.6*1) = (0.4, 2.2).
        assert!((z.center() - dvector![0.4, 2.2]).amax() < 1e-12);
        assert!((z.area().unwrap() - 4.0 * 0.5 * 0.25).abs() < 1e-12);
        assert!(Zonotope::from_strips(&strips[..1]).is_err());
        assert!(Zonotope::from_strips(&[]).is_err());
    }

    #[test]
    fn generator_scaled_gain_trusts_a_many_generator_prior_less() {
        // Prior: 4 equal generators along x (extent 4, F-radius 2); strip |x| <= 1.
        let one: &[f64] = &[1.0, 0.0];
        let z = Zonotope::from_columns(&[0.0, 0.0], &[one; 4]).unwrap();
        let s = [Strip::axis(2, 0, 0.0, 1.0).unwrap()];
        // F-radius: S = 4 + 1, L = 4/5: x half-width 4 * (1 - 4/5) + 4/5 = 1.6.
        let f = correct_with(&z, &s, Gain::FRadius).unwrap().set;
        assert!((f.interval_hull().hi[0] - 1.6).abs() < 1e-12);
        // kappa = 16 / 4 = 4: S = 16 + 1, L = 16/17: half-width 4/17 + 16/17 = 20/17.
        let k = correct_with(&z, &s, Gain::GeneratorScaled).unwrap().set;
        assert!((k.interval_hull().hi[0] - 20.0 / 17.0).abs() < 1e-12);
        assert_eq!(generator_scale(&DMatrix::zeros(2, 0)), 1.0);
    }

    #[test]
    fn fixed_size_path_matches_the_general_one() {
        let z = Zonotope::from_columns(
            &[1.0, 2.0, 3.0],
            &[
                &[1.0, 0.2, 0.1],
                &[-0.3, 0.8, 0.0],
                &[0.1, 0.1, 0.5],
                &[0.4, -0.2, 0.3],
            ],
        )
        .unwrap();
        let strips = [
            Strip::new(dvector![0.6, 0.8, 0.0], 2.0, 0.5).unwrap(),
            Strip::new(dvector![-0.8, 0.6, 0.0], 0.5, 0.3).unwrap(),
            Strip::axis(3, 2, 3.2, 0.2).unwrap(),
        ];
        // Four strips (one repeated) take the general path; the repeat changes the gain, so
        // compare the 3-strip fixed path with the same three strips in 4-D instead.
        let fast = correct(&z, &strips).unwrap().set;
        let lift = |s: &Strip| {
            let h = dvector![s.h()[0], s.h()[1], s.h()[2], 0.0];
            Strip::new(h, s.y(), s.r()).unwrap()
        };
        let z4 = z
            .linear_map(&dmatrix![1.0, 0.0, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 1.0; 0.0, 0.0, 0.0])
            .unwrap();
        let lifted: Vec<Strip> = strips.iter().map(lift).collect();
        let general = correct(&z4, &lifted).unwrap().set;
        assert!((fast.center() - general.center().rows(0, 3)).amax() < 1e-12);
        assert!((fast.generators() - general.generators().rows(0, 3)).amax() < 1e-12);
    }

    #[test]
    fn bad_strips_are_errors() {
        assert!(Strip::new(dvector![1.0, 0.0], f64::NAN, 1.0).is_err());
        assert!(Strip::new(dvector![1.0, 0.0], 0.0, -1.0).is_err());
        assert!(Strip::new(dvector![0.0, 0.0], 0.0, 1.0).is_err());
        assert!(Strip::axis(2, 2, 0.0, 1.0).is_err());
        let s3 = Strip::axis(3, 0, 0.0, 1.0).unwrap();
        assert!(correct(&unit_square(), &[s3]).is_err());
    }
}
