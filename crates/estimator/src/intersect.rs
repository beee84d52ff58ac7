//! Intersection test of two zonotopes with its margin.
//!
//! <c_a, G_a> and <c_b, G_b> meet iff c_b - c_a = G_a b_a - G_b b_b for some |b| <= 1, i.e.
//! iff t* = min { t : G_a b_a - G_b b_b = c_b - c_a, ||(b_a, b_b)||_inf <= t } <= 1
//! (an LP: facet enumeration for few generators in 2-D and 3-D, otherwise the dual simplex of
//! the private `simplex` module, clarabel as its fallback). Cheap pre-checks answer the clear cases.

use std::borrow::Borrow;

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use crate::error::{check_dim, EstimatorError, Result};
use crate::facets::{exact_scale, ratio};
use crate::lp::{min_scale, scale_bounds, Solver, MARGIN_TOLERANCE};
use crate::zonotope::{hcat, Zonotope};

/// Which test decided an intersection query.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Decision {
    /// Pre-check: the interval hulls are disjoint (no intersection).
    IntervalHull,
    /// Pre-check: the direction of the centre difference separates the sets (no
    /// intersection).
    CentreDirection,
    /// Pre-check: the least-norm solution of G b = c_b - c_a already has |b|_inf <= 1
    /// (intersection).
    LeastNorm,
    /// 2-D with up to 100 and 3-D with up to 24 generators in all (flat sets included): the
    /// LP's dual solved exactly by enumerating facet normals
    /// (t* = max over facet normals nu of |nu^T d| / sum_j |nu^T g_j|).
    FacetEnumeration,
    /// The LP solved by the dual simplex, with certified bounds.
    Simplex,
    /// The clarabel LP ran (the simplex failed or left the bounds open).
    Lp,
}

impl Decision {
    /// True for the cheap pre-checks (everything but the exact tests).
    pub fn is_precheck(&self) -> bool {
        matches!(
            self,
            Decision::IntervalHull | Decision::CentreDirection | Decision::LeastNorm
        )
    }
}

/// Outcome of [`intersects`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intersection {
    /// True when the sets share a point (t* <= 1 up to [`MARGIN_TOLERANCE`]).
    pub intersects: bool,
    /// The margin t* (dimensionless). Exact for `FacetEnumeration` when the sets intersect;
    /// for `Simplex` and `Lp` exact up to the gap of the certified bounds (normally
    /// rounding; when the bounds straddle the limit, the lower bound) when the sets
    /// intersect, a lower bound (> 1) when they do not (the simplex stops at the first basis
    /// that shows t* above the limit); a lower bound (> 1) for the separating tests; an upper
    /// bound (<= 1) for `LeastNorm`. Infinite when no scaling of the sets makes them meet.
    pub margin: f64,
    /// The test that decided.
    pub decided_by: Decision,
}

/// Decides whether `a` and `b` intersect: the pre-checks first (interval hulls, least-norm
/// feasible point, centre direction; in 2-D and 3-D without allocation but for each set's
/// Gram matrix, computed once per set), then the exact
/// facet enumeration for few generators in 2-D and 3-D, the certified dual simplex otherwise
/// (clarabel when that fails). Both sets must have the same dimension.
pub fn intersects(a: &Zonotope, b: &Zonotope) -> Result<Intersection> {
    check_dim("intersects", a.dim(), b.dim())?;
    let (ca, cb) = (a.center(), b.center());
    let (ga, gb) = (a.generators(), b.generators());
    let limit = 1.0 + MARGIN_TOLERANCE;
    // Any direction nu bounds t* from below by |nu^T d| / sum_j |nu^T g_j| (weak duality),
    // d = c_b - c_a. Coordinate axes first: the interval hull test.
    let axis_bound = hull_bound(a, b);
    if axis_bound > limit {
        return Ok(separated(axis_bound, Decision::IntervalHull));
    }
    let precheck = match a.dim() {
        2 => precheck_fixed::<2>(a, b, limit),
        3 => precheck_fixed::<3>(a, b, limit),
        _ => precheck_general(a, b, limit),
    };
    match precheck {
        Precheck::Separated(t) => return Ok(separated(t, Decision::CentreDirection)),
        Precheck::Reached(t) => {
            return Ok(Intersection {
                intersects: true,
                margin: t,
                decided_by: Decision::LeastNorm,
            })
        }
        Precheck::Open => {}
    }
    let d = cb - ca;
    let g = hcat(ga, &(-gb));
    if let Some(t) = exact_scale(&g, &d, limit) {
        return Ok(Intersection {
            intersects: t <= limit,
            margin: t,
            decided_by: Decision::FacetEnumeration,
        });
    }
    // The LP gives certified bounds lower <= t* <= upper. "Disjoint" needs the lower bound
    // above the limit; when the bounds straddle it (only possible when the simplex failed and
    // then within clarabel's default accuracy of the limit) the answer is "intersect": estimates of one road user always
    // intersect, so a wrong "disjoint" would split it, while a wrong "intersect" at that
    // margin merges sets that miss each other by a scaling of 1e-8.
    let (bounds, solver) = scale_bounds(&g, &d, Some(limit))?;
    let intersects = bounds.lower <= limit;
    let margin = if bounds.upper.is_infinite() || (intersects && bounds.upper > limit) {
        bounds.lower
    } else {
        bounds.value()
    };
    Ok(Intersection {
        intersects,
        margin,
        decided_by: match solver {
            Solver::Simplex => Decision::Simplex,
            Solver::Clarabel => Decision::Lp,
        },
    })
}

/// max_i |d_i| / (sum_j |G_a,ij| + sum_j |G_b,ij|): the interval-hull lower bound on t*.
/// Allocation-free; the 3-D case keeps its sums in registers.
fn hull_bound(a: &Zonotope, b: &Zonotope) -> f64 {
    let (ca, cb) = (a.center(), b.center());
    if ca.len() == 3 {
        // Two independent accumulator chains (one per set) run in parallel.
        let sums = |z: &Zonotope| {
            cols(z, 3).fold([0.0f64; 3], |r, c| {
                [r[0] + c[0].abs(), r[1] + c[1].abs(), r[2] + c[2].abs()]
            })
        };
        let (ra, rb) = (sums(a), sums(b));
        return (0..3)
            .map(|i| ratio((cb[i] - ca[i]).abs(), ra[i] + rb[i]))
            .fold(0.0, f64::max);
    }
    let n = ca.len();
    (0..n)
        .map(|i| {
            let r: f64 = cols(a, n).chain(cols(b, n)).map(|c| c[i].abs()).sum();
            ratio((cb[i] - ca[i]).abs(), r)
        })
        .fold(0.0, f64::max)
}

/// The generators of `z` as slices of length `n`.
fn cols(z: &Zonotope, n: usize) -> std::slice::ChunksExact<'_, f64> {
    z.generators().as_slice().chunks_exact(n)
}

fn separated(margin: f64, decided_by: Decision) -> Intersection {
    Intersection {
        intersects: false,
        margin,
        decided_by,
    }
}

/// Whether all of `sets` (of one dimension) share a point: two by [`intersects`]; more by the
/// LP of the module documentation stacked, x = c_0 + G_0 b_0 = c_i + G_i b_i for every i,
/// i.e. [G_0, -G_i in block i] b = c_i - c_0 with ||b||_inf <= 1. Sets that meet pairwise
/// may miss all together (three strips of a triangle): what a group of estimates that each
/// meet the others, one of them wrong, looks like. As for two sets, bounds that straddle the
/// limit answer "intersect".
pub fn all_intersect<Z: Borrow<Zonotope>>(sets: &[Z]) -> Result<bool> {
    let sets: Vec<&Zonotope> = sets.iter().map(Borrow::borrow).collect();
    match &sets[..] {
        [] => Err(EstimatorError::Empty {
            what: "all_intersect",
        }),
        [_] => Ok(true),
        [a, b] => Ok(intersects(a, b)?.intersects),
        [first, rest @ ..] => {
            let n = first.dim();
            for z in rest {
                check_dim("all_intersect", n, z.dim())?;
            }
            // Cheap and sufficient for "no": some pair misses.
            let hulls: Vec<_> = sets.iter().map(|z| z.interval_hull()).collect();
            for (i, a) in hulls.iter().enumerate() {
                if hulls[i + 1..].iter().any(|b| a.is_disjoint(b)) {
                    return Ok(false);
                }
            }
            let columns: usize = sets.iter().map(|z| z.generators().ncols()).sum();
            let rows = n * rest.len();
            let mut g = DMatrix::zeros(rows, columns);
            let mut d = DVector::zeros(rows);
            let g0 = first.generators();
            let mut column = g0.ncols();
            for (block, z) in rest.iter().enumerate() {
                let row = block * n;
                g.view_mut((row, 0), (n, g0.ncols())).copy_from(g0);
                let gi = z.generators();
                g.view_mut((row, column), (n, gi.ncols())).copy_from(&(-gi));
                column += gi.ncols();
                d.rows_mut(row, n).copy_from(&(z.center() - first.center()));
            }
            // A certificate first: the least-norm solution within the unit box is a common
            // point; the LP only when it is not.
            if least_norm(&g, &d).is_some_and(|beta| beta.amax() <= 1.0) {
                return Ok(true);
            }
            let (bounds, _) = scale_bounds(&g, &d, Some(1.0 + MARGIN_TOLERANCE))?;
            Ok(bounds.lower <= 1.0 + MARGIN_TOLERANCE)
        }
    }
}

/// The exact margin t* by the LP (dual simplex, clarabel as the fallback), without
/// pre-checks.
pub fn intersection_margin(a: &Zonotope, b: &Zonotope) -> Result<f64> {
    check_dim("intersection_margin", a.dim(), b.dim())?;
    let d = b.center() - a.center();
    min_scale(&hcat(a.generators(), &(-b.generators())), &d)
}

/// The least-norm solution b = G^T (G G^T)^-1 d of G b = d, or `None` when G G^T is singular
/// or the residual is not tiny (the solve is exact only up to rounding).
fn least_norm(g: &DMatrix<f64>, d: &DVector<f64>) -> Option<DVector<f64>> {
    let chol = (g * g.transpose()).cholesky()?;
    let beta = g.transpose() * chol.solve(d);
    ((g * &beta - d).norm() <= RESIDUAL_TOLERANCE * (1.0 + d.norm())).then_some(beta)
}

/// Outcome of the centre-direction and least-norm pre-checks.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Precheck {
    /// The centre difference separates the sets: this lower bound on t* exceeds the limit.
    Separated(f64),
    /// The least-norm solution reaches d with this ||b||_inf <= 1 (an upper bound on t*).
    Reached(f64),
    /// Neither.
    Open,
}

/// The pre-checks after the interval hull, any dimension: the centre difference d as the
/// direction (|d|^2 / sum_j |g_j^T d| <= t*), then ||b||_inf for the least-norm solution
/// b = G^T (G G^T)^-1 d of G b = d, G = [G_a, -G_b] (rejected when G G^T is singular or
/// the residual is not tiny).
fn precheck_general(a: &Zonotope, b: &Zonotope, limit: f64) -> Precheck {
    let d = b.center() - a.center();
    let (ga, gb) = (a.generators(), b.generators());
    let width = |g: &DMatrix<f64>| -> f64 { g.column_iter().map(|c| c.dot(&d).abs()).sum() };
    let dir_bound = ratio(d.norm_squared(), width(ga) + width(gb));
    if dir_bound > limit {
        return Precheck::Separated(dir_bound);
    }
    let g = hcat(ga, &(-gb));
    let Some(beta) = least_norm(&g, &d) else {
        return Precheck::Open;
    };
    match beta.amax() {
        t if t <= 1.0 => Precheck::Reached(t),
        _ => Precheck::Open,
    }
}

/// Residual of the least-norm solution accepted by the pre-check, relative to 1 + ||d||.
const RESIDUAL_TOLERANCE: f64 = 1e-9;

/// [`precheck_general`] in dimension `N`, without building [G_a, -G_b] (G G^T = sum_j g_j
/// g_j^T and |b_j| = |g_j^T z| are the same for g_j and -g_j). G G^T is the sum of the sets'
/// cached Gram matrices ([`Zonotope::gram`]). The least-norm test runs first (one dot per
/// generator, stopping at the first |b_j| > 1): when it reaches d, t* <= 1 and the centre
/// direction could not separate, so its pass is skipped. The residual is G G^T z - d, plus
/// an a-priori bound (e + N) eps trace(G G^T) ||z|| on how far the rounded Gram matrix is
/// from the exact one, so that it bounds sum_j (g_j^T z) g_j - d as the general version
/// measures it.
fn precheck_fixed<const N: usize>(a: &Zonotope, b: &Zonotope, limit: f64) -> Precheck {
    let (ca, cb) = (a.center().as_slice(), b.center().as_slice());
    let d: [f64; N] = std::array::from_fn(|i| cb[i] - ca[i]);
    let (gram_a, gram_b) = (a.gram(), b.gram());
    let gram = SMatrix::<f64, N, N>::from_fn(|i, k| gram_a[(i, k)] + gram_b[(i, k)]);
    let d_vec = SVector::<f64, N>::from(d);
    // The closed-form inverse (one division) in place of a Cholesky solve (N square roots
    // and 2 N divisions in one dependency chain): the residual test below catches a poor z
    // either way.
    if let Some(inverse) = gram.try_inverse() {
        let z = inverse * d_vec;
        let e = a.num_generators() + b.num_generators();
        let gram_rounding = (e + N) as f64 * f64::EPSILON * gram.trace() * z.norm();
        let residual = (gram * z - d_vec).norm() + gram_rounding;
        // Written so that a NaN in z (through the residual) leaves the test open.
        if residual <= RESIDUAL_TOLERANCE * (1.0 + d_vec.norm()) {
            let z: [f64; N] = z.into();
            if let (Some((_, amax_a)), Some((_, amax_b))) =
                (abs_dots(a, &z, 1.0), abs_dots(b, &z, 1.0))
            {
                return Precheck::Reached(amax_a.max(amax_b));
            }
        }
    }
    let width = |set| abs_dots(set, &d, f64::INFINITY).map_or(f64::INFINITY, |w| w.0);
    let dir_bound = ratio(dot(&d, &d), width(a) + width(b));
    if dir_bound > limit {
        Precheck::Separated(dir_bound)
    } else {
        Precheck::Open
    }
}

/// (sum_j |g_j^T v|, max_j |g_j^T v|) over the generators of `set`, two at a time into
/// independent accumulators (the latency of one running sum, not the arithmetic, would bound
/// the loop); `None` as soon as some |g_j^T v| exceeds `stop_above`.
fn abs_dots<const N: usize>(set: &Zonotope, v: &[f64; N], stop_above: f64) -> Option<(f64, f64)> {
    let mut pairs = set.generators().as_slice().chunks_exact(2 * N);
    let (mut sum, mut max) = ([0.0f64; 2], [0.0f64; 2]);
    let mut add = |lane: usize, c: &[f64]| {
        let p = dot(c, v).abs();
        sum[lane] += p;
        max[lane] = if p > max[lane] { p } else { max[lane] };
        p <= stop_above
    };
    for pair in &mut pairs {
        let (c0, c1) = pair.split_at(N);
        // Both lanes, then the test: `&` does not short-circuit.
        if !(add(0, c0) & add(1, c1)) {
            return None;
        }
    }
    if !pairs.remainder().is_empty() && !add(0, pairs.remainder()) {
        return None;
    }
    Some((sum[0] + sum[1], max[0].max(max[1])))
}

/// The dot product of a generator slice with a fixed-size vector.
#[inline]
fn dot<const N: usize>(c: &[f64], v: &[f64; N]) -> f64 {
    c.iter().zip(v).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    fn unit_box(cx: f64, cy: f64) -> Zonotope {
        Zonotope::from_box(dvector![cx, cy], &dvector![1.0, 1.0]).unwrap()
    }

    /// The strip |x . n - offset| <= 0.5 (n the unit normal at `angle_deg`), 20 long, as a
    /// 2-D zonotope.
    fn strip(angle_deg: f64, offset: f64) -> Zonotope {
        let (s, c) = angle_deg.to_radians().sin_cos();
        Zonotope::new(
            dvector![c * offset, s * offset],
            dmatrix![0.5 * c, -10.0 * s; 0.5 * s, 10.0 * c],
        )
        .unwrap()
    }

    #[test]
    fn sets_that_meet_pairwise_can_miss_all_together() {
        // Three strips around a triangle: each pair crosses, but no point is in all three
        // (each strip lies 2 from the origin, on the far side of a different edge).
        let around = [strip(90.0, 2.0), strip(210.0, 2.0), strip(330.0, 2.0)];
        for (i, a) in around.iter().enumerate() {
            for b in &around[i + 1..] {
                assert!(intersects(a, b).unwrap().intersects);
            }
        }
        assert!(!all_intersect(&around).unwrap());
        // Through a common point they all meet.
        let through = [strip(90.0, 0.2), strip(210.0, 0.2), strip(330.0, 0.2)];
        assert!(all_intersect(&through).unwrap());
        assert!(all_intersect(&through[..1]).unwrap());
        assert_eq!(
            all_intersect(&around[..2]).unwrap(),
            intersects(&around[0], &around[1]).unwrap().intersects
        );
        assert!(all_intersect::<Zonotope>(&[]).is_err());
    }

    #[test]
    fn far_apart_boxes_are_decided_by_the_hull() {
        let r = intersects(&unit_box(0.0, 0.0), &unit_box(5.0, 0.0)).unwrap();
        assert!(!r.intersects);
        assert_eq!(r.decided_by, Decision::IntervalHull);
        assert!((r.margin - 2.5).abs() < 1e-12);
    }

    #[test]
    fn the_fixed_size_prechecks_agree_with_the_general_ones() {
        use rand::{rngs::StdRng, RngExt, SeedableRng};
        let mut rng = StdRng::seed_from_u64(7);
        let mut next = || rng.random_range(-1.0..1.0);
        let limit = 1.0 + MARGIN_TOLERANCE;
        let mut outcomes = [0usize; 3];
        for (dim, na, nb) in [(2, 3, 4), (3, 5, 7), (3, 20, 20), (3, 1, 2), (2, 1, 0)] {
            for spread in [0.2, 1.0, 3.0] {
                let mut random = |k: usize| {
                    let c = DVector::from_fn(dim, |_, _| spread * next());
                    Zonotope::new(c, DMatrix::from_fn(dim, k, |_, _| next())).unwrap()
                };
                let (a, b) = (random(na), random(nb));
                let general = precheck_general(&a, &b, limit);
                let fixed = if dim == 2 {
                    precheck_fixed::<2>(&a, &b, limit)
                } else {
                    precheck_fixed::<3>(&a, &b, limit)
                };
                let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * (1.0 + x);
                match (general, fixed) {
                    (Precheck::Separated(x), Precheck::Separated(y)) => {
                        assert!(close(x, y), "{x} vs {y}");
                        outcomes[0] += 1;
                    }
                    (Precheck::Reached(x), Precheck::Reached(y)) => {
                        assert!(close(x, y), "{x} vs {y}");
                        outcomes[1] += 1;
                    }
                    (Precheck::Open, Precheck::Open) => outcomes[2] += 1,
                    (x, y) => panic!("{dim}-D {na}+{nb}, spread {spread}: {x:?} vs {y:?}"),
                }
            }
        }
        assert!(outcomes.iter().all(|&k| k > 0), "{outcomes:?}");
    }

    #[test]
    fn overlapping_boxes_are_decided_by_least_norm() {
        let r = intersects(&unit_box(0.0, 0.0), &unit_box(1.0, 0.5)).unwrap();
        assert!(r.intersects);
        assert_eq!(r.decided_by, Decision::LeastNorm);
        assert!(r.margin <= 1.0);
    }

    #[test]
    fn diagonal_strips_need_the_lp() {
        // Two thin diagonal bars whose hulls overlap but which pass each other.
        let a = Zonotope::from_columns(&[0.0, 0.0], &[&[2.0, 2.0], &[0.1, -0.1]]).unwrap();
        let b = Zonotope::from_columns(&[1.0, -1.0], &[&[2.0, 2.0], &[0.1, -0.1]]).unwrap();
        let r = intersects(&a, &b).unwrap();
        assert!(!r.intersects);
        // Separation along (1,-1): d = 2, half-widths 0.2 + 0.2, so t* = 5; the centre
        // direction finds it.
        assert_eq!(r.decided_by, Decision::CentreDirection);
        assert!((r.margin - 5.0).abs() < 1e-9);
        let t = intersection_margin(&a, &b).unwrap();
        assert!((t - 5.0).abs() < 1e-6, "t* = {t}");
    }

    #[test]
    fn exact_test_decides_when_least_norm_is_too_wide() {
        // a = <0, [(1,0), (0,1), (0.1,0)]>, b = the point (1.05, 0). The hull and the centre
        // direction give 1.05 / 1.1 < 1; the least-norm b is (1.04, 0, 0.104), too wide; the
        // LP spreads evenly: beta_1 = beta_3 = t, 1.1 t = 1.05.
        let a =
            Zonotope::from_columns(&[0.0, 0.0], &[&[1.0, 0.0], &[0.0, 1.0], &[0.1, 0.0]]).unwrap();
        let b = Zonotope::point(dvector![1.05, 0.0]).unwrap();
        let r = intersects(&a, &b).unwrap();
        assert_eq!(r.decided_by, Decision::FacetEnumeration);
        assert!(r.intersects);
        assert!((r.margin - 1.05 / 1.1).abs() < 1e-12, "t* = {}", r.margin);
        assert!((intersection_margin(&a, &b).unwrap() - 1.05 / 1.1).abs() < 1e-6);
    }

    #[test]
    fn the_simplex_decides_in_four_dimensions() {
        // Unit boxes in 4-D, 1.5 apart along the diagonal of the first two axes.
        let a = Zonotope::from_box(DVector::zeros(4), &DVector::from_element(4, 1.0)).unwrap();
        let b = Zonotope::from_box(dvector![1.5, 1.5, 0.0, 0.0], &DVector::from_element(4, 0.5))
            .unwrap();
        let r = intersects(&a, &b).unwrap();
        // Hull and centre direction: 1.5 / 1.5 = 1, not > 1; least norm: b spreads 1.5 over
        // two generators per axis in proportion 1 : 0.5 / (1 + 0.25) -> 1.2 > 1.
        assert_eq!(r.decided_by, Decision::Simplex);
        assert!(r.intersects);
        assert!((r.margin - 1.0).abs() < 1e-6, "t* = {}", r.margin);
    }

    /// Exact 2-D margin by duality: t* = max_nu |nu^T d| / sum_j |nu^T g_j|, attained at a
    /// normal of one of the generators.
    fn margin_2d_by_duality(a: &Zonotope, b: &Zonotope) -> f64 {
        let d = b.center() - a.center();
        let g = hcat(a.generators(), b.generators());
        g.column_iter()
            .map(|gj| {
                let nu = [-gj[1], gj[0]];
                let num = (nu[0] * d[0] + nu[1] * d[1]).abs();
                let den: f64 = g
                    .column_iter()
                    .map(|gk| (nu[0] * gk[0] + nu[1] * gk[1]).abs())
                    .sum();
                ratio(num, den)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn margins_and_bounds_agree_with_exact_2d_duality() {
        use rand::{rngs::StdRng, RngExt, SeedableRng};
        let mut rng = StdRng::seed_from_u64(5);
        let mut paths = std::collections::HashMap::new();
        for _ in 0..300 {
            let mut random = |k: usize, spread: f64| {
                let c = [
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                ];
                let gens: Vec<[f64; 2]> = (0..k)
                    .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
                    .collect();
                let cols: Vec<&[f64]> = gens.iter().map(|g| g.as_slice()).collect();
                Zonotope::from_columns(&c, &cols).unwrap()
            };
            let a = random(3, 3.0);
            let b = random(4, 3.0);
            let exact = margin_2d_by_duality(&a, &b);
            let r = intersects(&a, &b).unwrap();
            *paths.entry(r.decided_by).or_insert(0) += 1;
            assert_eq!(r.intersects, exact <= 1.0, "exact {exact}, got {r:?}");
            match r.decided_by {
                Decision::FacetEnumeration if r.intersects => {
                    assert!((r.margin - exact).abs() < 1e-9 * (1.0 + exact))
                }
                Decision::LeastNorm => assert!(r.margin >= exact - 1e-9),
                _ => assert!(r.margin <= exact + 1e-9 && r.margin > 1.0),
            }
            let lp = intersection_margin(&a, &b).unwrap();
            assert!(
                (lp - exact).abs() < 1e-6 * (1.0 + exact),
                "lp {lp}, exact {exact}"
            );
        }
        // Every 2-D path is exercised by this mix.
        assert_eq!(paths.len(), 4, "{paths:?}");
        assert!(!paths.contains_key(&Decision::Lp));
    }

    #[test]
    fn flat_3d_sets_with_many_generators_go_to_the_simplex_in_their_plane() {
        use rand::{rngs::StdRng, RngExt, SeedableRng};
        let mut rng = StdRng::seed_from_u64(6);
        let mut paths = std::collections::HashMap::new();
        for _ in 0..100 {
            // Sets in the plane z = 0 with 15 generators each (30 > the 3-D enumeration's
            // 24), and their 2-D shadows.
            let mut random = |spread: f64| {
                let c = [rng.random_range(-spread..spread), 0.5, 0.0];
                let gens: Vec<[f64; 3]> = (0..15)
                    .map(|_| {
                        [
                            rng.random_range(-0.3..0.3),
                            rng.random_range(-0.3..0.3),
                            0.0,
                        ]
                    })
                    .collect();
                let cols: Vec<&[f64]> = gens.iter().map(|g| g.as_slice()).collect();
                let flat = Zonotope::from_columns(&c, &cols).unwrap();
                let shadow = flat.project(&[0, 1]).unwrap();
                (flat, shadow)
            };
            let ((a, a2), (b, b2)) = (random(4.0), random(4.0));
            let exact = margin_2d_by_duality(&a2, &b2);
            let r = intersects(&a, &b).unwrap();
            *paths.entry(r.decided_by).or_insert(0) += 1;
            assert_eq!(r.intersects, exact <= 1.0, "exact {exact}, got {r:?}");
            if r.decided_by == Decision::Simplex {
                assert!(
                    (r.margin - exact).abs() <= 1e-9 * (1.0 + exact),
                    "{exact}: {r:?}"
                );
            }
        }
        assert!(paths.contains_key(&Decision::Simplex), "{paths:?}");
    }

    #[test]
    fn points_intersect_only_when_equal() {
        let p = Zonotope::point(dvector![1.0, 1.0]).unwrap();
        let q = Zonotope::point(dvector![1.0, 2.0]).unwrap();
        assert!(intersects(&p, &p).unwrap().intersects);
        assert!(!intersects(&p, &q).unwrap().intersects);
        assert!(intersects(&p, &Zonotope::point(dvector![1.0]).unwrap()).is_err());
    }
}
