//! Baseline for the benches, measured in the same run: the intersection test (`src/intersect.rs`) as it was before the
//! bounded-variable simplex (branch est-lp), copied unchanged except for paths, visibility
//! and the dimension check (an assertion).

#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use super::facets::{exact_scale, ratio};
use super::lp::{min_scale, scale_bounds, MARGIN_TOLERANCE};
use v2xgw_estimator::{Result, Zonotope};

/// Which test decided (the crate's enum as it was).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    IntervalHull,
    CentreDirection,
    LeastNorm,
    FacetEnumeration,
    Lp,
}

/// Outcome of [`intersects`] (the crate's struct as it was).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intersection {
    pub intersects: bool,
    pub margin: f64,
    pub decided_by: Decision,
}

impl Decision {
    /// True for the cheap pre-checks.
    pub fn is_precheck(&self) -> bool {
        matches!(
            self,
            Decision::IntervalHull | Decision::CentreDirection | Decision::LeastNorm
        )
    }
}

/// [a b].
fn hcat(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut g = DMatrix::zeros(a.nrows(), a.ncols() + b.ncols());
    g.columns_mut(0, a.ncols()).copy_from(a);
    g.columns_mut(a.ncols(), b.ncols()).copy_from(b);
    g
}

/// Decides whether `a` and `b` intersect: the pre-checks first (interval hulls, centre
/// direction, least-norm feasible point; no allocation for the first two), then the exact
/// facet enumeration in 2-D and 3-D, the clarabel LP otherwise. Both sets must have the same
/// dimension.
pub fn intersects(a: &Zonotope, b: &Zonotope) -> Result<Intersection> {
    assert_eq!(a.dim(), b.dim());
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
    // above the limit; when the bounds straddle it (only possible within clarabel's default
    // accuracy of the limit) the answer is "intersect": estimates of one road user always
    // intersect, so a wrong "disjoint" would split it, while a wrong "intersect" at that
    // margin merges sets that miss each other by a scaling of 1e-8.
    let bounds = scale_bounds(&g, &d, Some(limit))?;
    let intersects = bounds.lower <= limit;
    let margin = if intersects && bounds.upper > limit {
        bounds.lower
    } else {
        bounds.value()
    };
    Ok(Intersection {
        intersects,
        margin,
        decided_by: Decision::Lp,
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

/// The exact margin t* by the clarabel LP, without pre-checks.
pub fn intersection_margin(a: &Zonotope, b: &Zonotope) -> Result<f64> {
    assert_eq!(a.dim(), b.dim());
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
