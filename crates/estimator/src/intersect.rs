//! Intersection test of two zonotopes with its margin.
//!
//! <c_a, G_a> and <c_b, G_b> meet iff c_b - c_a = G_a b_a - G_b b_b for some |b| <= 1, i.e.
//! iff t* = min { t : G_a b_a - G_b b_b = c_b - c_a, ||(b_a, b_b)||_inf <= t } <= 1
//! (an LP: facet enumeration for few generators in 2-D and 3-D, otherwise the dual simplex of
//! [`crate::simplex`], clarabel as its fallback). Cheap pre-checks answer the clear cases.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use crate::error::{check_dim, Result};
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
    /// for `Simplex` and `Lp` exact up to the gap of the certified bounds (normally rounding; when the
    /// bounds straddle the limit, the lower bound); a lower bound (> 1) for the separating
    /// tests; an upper bound (<= 1) for `LeastNorm`. Infinite when no scaling of the sets
    /// makes them meet.
    pub margin: f64,
    /// The test that decided.
    pub decided_by: Decision,
}

/// Decides whether `a` and `b` intersect: the pre-checks first (interval hulls, centre
/// direction, least-norm feasible point; no allocation for the first two), then the exact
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
    // The centre difference itself as the direction.
    let d = cb - ca;
    let width = |g: &DMatrix<f64>| -> f64 { g.column_iter().map(|c| c.dot(&d).abs()).sum() };
    let dir_bound = ratio(d.norm_squared(), width(ga) + width(gb));
    if dir_bound > limit {
        return Ok(separated(dir_bound, Decision::CentreDirection));
    }
    let least_norm = match a.dim() {
        2 => least_norm_scale_fixed::<2>(ga, gb, &d),
        3 => least_norm_scale_fixed::<3>(ga, gb, &d),
        _ => least_norm_scale(&hcat(ga, &(-gb)), &d),
    };
    if let Some(t) = least_norm {
        if t <= 1.0 {
            return Ok(Intersection {
                intersects: true,
                margin: t,
                decided_by: Decision::LeastNorm,
            });
        }
    }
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
    let margin = if intersects && bounds.upper > limit {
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

/// The exact margin t* by the LP (dual simplex, clarabel as the fallback), without
/// pre-checks.
pub fn intersection_margin(a: &Zonotope, b: &Zonotope) -> Result<f64> {
    check_dim("intersection_margin", a.dim(), b.dim())?;
    let d = b.center() - a.center();
    min_scale(&hcat(a.generators(), &(-b.generators())), &d)
}

/// ||b||_inf for the least-norm solution b = G^T (G G^T)^-1 d, an upper bound on t*;
/// `None` when G G^T is singular.
fn least_norm_scale(g: &DMatrix<f64>, d: &DVector<f64>) -> Option<f64> {
    let chol = (g * g.transpose()).cholesky()?;
    let z = chol.solve(d);
    let b = g.transpose() * z;
    // The solve is exact only up to rounding: reject when the residual is not tiny.
    let residual = (g * &b - d).norm();
    if residual > 1e-9 * (1.0 + d.norm()) {
        return None;
    }
    Some(b.amax())
}

/// [`least_norm_scale`] for [G_a, -G_b] in dimension `N`, without building the matrix or
/// allocating: G G^T = sum_j g_j g_j^T is the same for g_j and -g_j, and so are |b_j| =
/// |g_j^T z| and the residual sum_j (g_j^T z) g_j - d.
fn least_norm_scale_fixed<const N: usize>(
    ga: &DMatrix<f64>,
    gb: &DMatrix<f64>,
    d: &DVector<f64>,
) -> Option<f64> {
    let columns = || {
        ga.column_iter()
            .chain(gb.column_iter())
            .map(|c| SVector::<f64, N>::from_iterator(c.iter().copied()))
    };
    let gram = columns().fold(SMatrix::<f64, N, N>::zeros(), |m, g| m + g * g.transpose());
    let d = SVector::<f64, N>::from_iterator(d.iter().copied());
    let z = gram.cholesky()?.solve(&d);
    let (amax, reached) = columns().fold((0.0f64, SVector::<f64, N>::zeros()), |(m, r), g| {
        let b = g.dot(&z);
        (m.max(b.abs()), r + g * b)
    });
    if (reached - d).norm() > 1e-9 * (1.0 + d.norm()) {
        return None;
    }
    Some(amax)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dvector;

    fn unit_box(cx: f64, cy: f64) -> Zonotope {
        Zonotope::from_box(dvector![cx, cy], &dvector![1.0, 1.0]).unwrap()
    }

    #[test]
    fn far_apart_boxes_are_decided_by_the_hull() {
        let r = intersects(&unit_box(0.0, 0.0), &unit_box(5.0, 0.0)).unwrap();
        assert!(!r.intersects);
        assert_eq!(r.decided_by, Decision::IntervalHull);
        assert!((r.margin - 2.5).abs() < 1e-12);
    }

    #[test]
    fn the_fixed_size_least_norm_agrees_with_the_general_one() {
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for (dim, na, nb) in [(2, 3, 4), (3, 5, 7), (3, 1, 2), (2, 1, 0)] {
            let ga = DMatrix::from_fn(dim, na, |_, _| next());
            let gb = DMatrix::from_fn(dim, nb, |_, _| next());
            let d = DVector::from_fn(dim, |_, _| next());
            let general = least_norm_scale(&hcat(&ga, &(-&gb)), &d);
            let fixed = if dim == 2 {
                least_norm_scale_fixed::<2>(&ga, &gb, &d)
            } else {
                least_norm_scale_fixed::<3>(&ga, &gb, &d)
            };
            match (general, fixed) {
                (Some(x), Some(y)) => assert!((x - y).abs() <= 1e-9 * (1.0 + x), "{x} vs {y}"),
                (x, y) => assert_eq!(x.is_some(), y.is_some(), "{dim}-D {na}+{nb}"),
            }
        }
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
    fn points_intersect_only_when_equal() {
        let p = Zonotope::point(dvector![1.0, 1.0]).unwrap();
        let q = Zonotope::point(dvector![1.0, 2.0]).unwrap();
        assert!(intersects(&p, &p).unwrap().intersects);
        assert!(!intersects(&p, &q).unwrap().intersects);
        assert!(intersects(&p, &Zonotope::point(dvector![1.0]).unwrap()).is_err());
    }
}
