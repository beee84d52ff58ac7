//! The one LP the estimator solves: the smallest scaling of a centred zonotope that reaches
//! a point, t* = min { ||beta||_inf : G beta = d }.
//!
//! Intersection of <c_a, G_a> and <c_b, G_b> is t* for G = [G_a, -G_b], d = c_b - c_a
//! (they meet iff t* <= 1); containment of p in <c, G> is t* for d = p - c. In 2-D and 3-D
//! with few generators the same t* comes from the exact enumeration of [`crate::facets`];
//! the LP serves the rest and [`crate::intersection_margin`].
//!
//! Solvers (issue 5). The bounded-variable dual simplex of [`crate::simplex`] solves it in
//! O(n e) per pivot and a handful of pivots. clarabel (interior point) is the fallback when
//! the simplex fails (iteration cap, numerically singular basis) or leaves the bounds open:
//! it costs about 10 us per iteration at 40 generators plus about 40 us of setup, so it is
//! set up once per thread and problem shape and only its values are updated
//! ([`DefaultSolver::update_A`]), and runs with loose tolerances and without iterative
//! refinement. Neither answer is trusted as such: each is turned into two certificates
//! computed in our own arithmetic (weak duality),
//! - a lower bound |d^T y| / sum_j |g_j^T y| <= t* from the dual vector y, and
//! - an upper bound ||beta||_inf >= t* from a primal beta repaired to G beta = d exactly,
//!
//! For an optimal simplex basis they agree to rounding. clarabel's are sharpened by a polish
//! that tries the facet normals orthogonal to n - 1 of the generators the dual y is nearly
//! orthogonal to (a vertex of the dual polytope), with the primal that saturates every other
//! generator; that usually closes the gap to rounding. When the bounds still straddle the
//! caller's threshold, a second, tight clarabel solve (fresh solver, clarabel's default
//! tolerances, refinement on) is certified the same way; the caller decides "intersect" if
//! even that leaves it open (see [`crate::intersects`]).

use std::cell::RefCell;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

use crate::error::{EstimatorError, Result};
use crate::facets::ratio;
use crate::simplex::ray_shoot;

/// Absolute slack on t* when deciding t* <= 1: an intersection is reported when the certified
/// lower bound on t* is at most 1 + this.
pub const MARGIN_TOLERANCE: f64 = 1e-6;

/// Certified bounds lower <= t* <= upper on the LP's optimum (dimensionless; both infinite
/// when d is not in the range of G).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ScaleBounds {
    /// A lower bound on t*, from a dual certificate.
    pub lower: f64,
    /// An upper bound on t*, from a primal certificate.
    pub upper: f64,
}

impl ScaleBounds {
    /// No information: 0 <= t* <= infinity.
    const UNKNOWN: Self = Self {
        lower: 0.0,
        upper: f64::INFINITY,
    };

    fn exact(t: f64) -> Self {
        Self { lower: t, upper: t }
    }

    /// True when the bounds decide t* <= `limit` one way or the other.
    fn decides(&self, limit: f64) -> bool {
        self.upper <= limit || self.lower > limit
    }

    /// A single value for t*: the midpoint (the bounds are normally equal to rounding).
    pub fn value(&self) -> f64 {
        if self.lower == self.upper || self.upper.is_infinite() {
            self.upper
        } else {
            0.5 * (self.lower + self.upper)
        }
    }

    fn tighten(&mut self, other: ScaleBounds) {
        self.lower = self.lower.max(other.lower);
        self.upper = self.upper.min(other.upper);
    }
}

/// t* = min { ||beta||_inf : G beta = d } (infinity when d is not in the range of G, up to a
/// relative 1e-9; 0 when d = 0): the midpoint of [`scale_bounds`] run to convergence.
pub(crate) fn min_scale(g: &DMatrix<f64>, d: &DVector<f64>) -> Result<f64> {
    Ok(scale_bounds(g, d, None)?.0.value())
}

/// Certified bounds on t* = min { ||beta||_inf : G beta = d }. With `Some(limit)` the work
/// stops as soon as the bounds decide t* <= limit; with `None` when they agree to 1e-9
/// relative. The dual simplex ([`crate::simplex`]) normally settles them; clarabel runs when
/// it fails (iteration cap, numerically singular basis) or leaves them open. Either bound
/// may be out of reach only within clarabel's default accuracy (1e-8) of t*, where its last,
/// tight solve leaves them.
pub(crate) fn scale_bounds(
    g: &DMatrix<f64>,
    d: &DVector<f64>,
    limit: Option<f64>,
) -> Result<(ScaleBounds, Solver)> {
    if d.iter().all(|v| *v == 0.0) {
        return Ok((ScaleBounds::exact(0.0), Solver::Simplex));
    }
    let Some((g, d)) = range_coordinates(g, d) else {
        return Ok((ScaleBounds::exact(f64::INFINITY), Solver::Simplex));
    };
    // t* does not change when G and d are scaled together: bring the entries to O(1) (in
    // place of clarabel's equilibration; the simplex's tolerances are relative anyway).
    let scale = g.amax();
    let (g, d) = (g / scale, d / scale);
    let start = simplex_bounds(&g, &d, limit).unwrap_or(ScaleBounds::UNKNOWN);
    if start.done(limit) {
        return Ok((start, Solver::Simplex));
    }
    Ok((clarabel_bounds(&g, &d, limit, start)?, Solver::Clarabel))
}

/// The simplex's bounds for G with full row rank and d != 0: certified from its optimal basis,
/// or only the dual bound when it stopped at a basis that shows t* > `limit`; `None` when it
/// failed.
fn simplex_bounds(g: &DMatrix<f64>, d: &DVector<f64>, limit: Option<f64>) -> Option<ScaleBounds> {
    let vertex = ray_shoot(g, d, limit)?;
    Some(match &vertex.beta {
        Some(beta) => certify(g, d, &vertex.y, Some(beta)),
        None => ScaleBounds {
            lower: dual_bound(g, d, &vertex.y),
            upper: f64::INFINITY,
        },
    })
}

/// `bounds` tightened by the clarabel stages, cheapest first, until they are done (see
/// [`scale_bounds`]); G with full row rank, d != 0.
fn clarabel_bounds(
    g: &DMatrix<f64>,
    d: &DVector<f64>,
    limit: Option<f64>,
    mut bounds: ScaleBounds,
) -> Result<ScaleBounds> {
    for stage in [Stage::Early, Stage::Loose, Stage::Tight] {
        #[cfg(test)]
        tests::STAGES.with(|s| s.borrow_mut()[stage as usize] += 1);
        bounds.tighten(solve_certified(g, d, stage)?);
        if bounds.done(limit) {
            break;
        }
    }
    Ok(bounds)
}

/// Which solver settled [`scale_bounds`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Solver {
    /// The dual simplex of [`crate::simplex`] (or no solver: d = 0, or d not in the range of
    /// G).
    Simplex,
    /// clarabel, after the simplex failed or left the bounds open.
    Clarabel,
}

impl ScaleBounds {
    /// True when the bounds agree to 1e-9 relative.
    fn converged(&self) -> bool {
        self.upper - self.lower <= 1e-9 * (1.0 + self.lower)
    }

    /// True when no more work is needed: converged, or deciding t* <= `limit`.
    fn done(&self, limit: Option<f64>) -> bool {
        self.converged() || limit.is_some_and(|l| self.decides(l))
    }
}

/// Relative tolerance (to max(||G||_F, ||d||)) for "d lies in the range of G" and for a
/// direction of G to count.
const RANGE_TOLERANCE: f64 = 1e-9;

/// Rewrites G beta = d in coordinates of an orthonormal basis U of range(G): U^T G beta =
/// U^T d, which has full row rank (redundant equality rows stall the interior-point
/// method). `None` when d is not in the range of G (then no beta exists).
pub(crate) fn range_coordinates(
    g: &DMatrix<f64>,
    d: &DVector<f64>,
) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let scale = g.norm().max(d.norm());
    if g.ncols() == 0 || g.norm() == 0.0 {
        return None;
    }
    // Orthonormal basis of range(G) by Gram-Schmidt (twice, for accuracy) over the
    // generators, longest first; a remainder shorter than 1e-9 of the scale adds no direction.
    let n = g.nrows();
    let mut keyed: Vec<(f64, usize)> = g
        .column_iter()
        .enumerate()
        .map(|(j, c)| (c.norm_squared(), j))
        .collect();
    keyed.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let order = keyed.into_iter().map(|(_, j)| j);
    let mut basis_cols: Vec<DVector<f64>> = Vec::with_capacity(n);
    for j in order {
        if basis_cols.len() == n {
            break;
        }
        let mut v = g.column(j).clone_owned();
        for _ in 0..2 {
            for q in &basis_cols {
                v -= q * q.dot(&v);
            }
        }
        let norm = v.norm();
        if norm > RANGE_TOLERANCE * scale {
            basis_cols.push(v / norm);
        }
    }
    if basis_cols.is_empty() {
        // Every generator is below the tolerance of d: d is out of reach.
        return None;
    }
    let basis = DMatrix::from_columns(&basis_cols);
    let d_r = basis.transpose() * d;
    let residual = (d - &basis * &d_r).norm();
    if residual > RANGE_TOLERANCE * scale {
        return None;
    }
    Some((basis.transpose() * g, d_r))
}

/// The clarabel runs, cheapest first; each later one only when the earlier ones left the
/// bounds open.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// 3 interior-point iterations (cached solver): the dual iterate is already close
    /// enough for the polish to find the optimal vertex in most problems.
    Early,
    /// Gap tolerance 1e-3 (cached solver), about 6 iterations.
    Loose,
    /// clarabel's defaults (tolerances 1e-8, iterative refinement, equilibration) on a fresh
    /// solver.
    Tight,
}

impl Stage {
    /// Settings of the cached stages: no equilibration (the data is scaled to O(1) and in
    /// orthonormal range coordinates), no iterative refinement, loose tolerances (the
    /// certificates and the polish make up the accuracy), presolve off (data updates need
    /// the original structure). The tight stage: clarabel's defaults, presolve off.
    fn settings(self) -> DefaultSettings<f64> {
        let mut builder = DefaultSettingsBuilder::default();
        builder.verbose(false).presolve_enable(false);
        if self != Stage::Tight {
            builder
                .equilibrate_enable(false)
                .iterative_refinement_enable(false)
                .tol_gap_abs(1e-3)
                .tol_gap_rel(1e-3)
                .tol_feas(1e-6)
                .tol_ktratio(1e-4)
                .max_iter(if self == Stage::Early { 3 } else { 50 });
        }
        builder
            .build()
            .expect("constant clarabel settings are valid")
    }
}

/// Solvers set up for the cached stages, by stage and shape (n, e); a handful per thread.
struct SolverCache {
    entries: Vec<((Stage, usize, usize), DefaultSolver<f64>)>,
}

/// How many (stage, shape) pairs a thread keeps a solver for.
const CACHED_SHAPES: usize = 16;

thread_local! {
    static SOLVERS: RefCell<SolverCache> = const { RefCell::new(SolverCache { entries: Vec::new() }) };
}

/// The scaled LP in clarabel's form. With beta = t gamma, t* = 1 / s* where
/// s* = max { s : G gamma = s d, |gamma_j| <= 1 }; that LP has no variable coupling all the
/// box rows (unlike t in the direct form), so its KKT system stays sparse. Variables
/// x = [gamma (e), s]; A x + slack = b: rows 0..n: [G -d] x + slack = 0, slack = 0
/// (equality); rows n..n+e: [I 0] x + slack = 1, slack >= 0 (gamma <= 1); rows n+e..n+2e:
/// [-I 0] x + slack = 1, slack >= 0 (-gamma <= 1). Every entry of G and d is stored, zero
/// or not, so that one sparsity pattern serves every problem of a shape.
struct ScaledLp {
    a: CscMatrix<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    cones: [SupportedConeT<f64>; 2],
}

impl ScaledLp {
    fn new(g: &DMatrix<f64>, d: &DVector<f64>) -> Self {
        let (n, e) = (g.nrows(), g.ncols());
        let m = n + 2 * e;
        let mut colptr = Vec::with_capacity(e + 2);
        let mut rowval = Vec::with_capacity(e * (n + 2) + n);
        let mut nzval = Vec::with_capacity(e * (n + 2) + n);
        colptr.push(0);
        for j in 0..e {
            for i in 0..n {
                rowval.push(i);
                nzval.push(g[(i, j)]);
            }
            rowval.push(n + j);
            nzval.push(1.0);
            rowval.push(n + e + j);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
        for (i, &v) in d.iter().enumerate() {
            rowval.push(i);
            nzval.push(-v);
        }
        colptr.push(rowval.len());
        let mut q = vec![0.0; e + 1];
        q[e] = -1.0;
        let mut b = vec![1.0; m];
        b[..n].fill(0.0);
        Self {
            a: CscMatrix::new(m, e + 1, colptr, rowval, nzval),
            q,
            b,
            cones: [
                SupportedConeT::ZeroConeT(n),
                SupportedConeT::NonnegativeConeT(2 * e),
            ],
        }
    }

    fn solver(&self, settings: DefaultSettings<f64>) -> Result<DefaultSolver<f64>> {
        let e = self.q.len();
        let p = CscMatrix::<f64>::zeros((e, e));
        DefaultSolver::new(&p, &self.q, &self.a, &self.b, &self.cones, settings).map_err(|err| {
            EstimatorError::Solver {
                status: format!("setup: {err}"),
            }
        })
    }
}

/// Runs clarabel on the scaled LP for G with full row rank and d != 0, and turns its answer
/// into certified bounds (see the module documentation).
fn solve_certified(g: &DMatrix<f64>, d: &DVector<f64>, stage: Stage) -> Result<ScaleBounds> {
    let (n, e) = (g.nrows(), g.ncols());
    let lp = ScaledLp::new(g, d);
    let finish = |solver: &DefaultSolver<f64>| -> Result<ScaleBounds> {
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved
            | SolverStatus::AlmostSolved
            | SolverStatus::MaxIterations
            | SolverStatus::MaxTime
            | SolverStatus::InsufficientProgress => {}
            // Unbounded s: d is reached at every scale (numerically, d ~ 0 against G).
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {}
            other => {
                return Err(EstimatorError::Solver {
                    status: format!("{other:?}"),
                })
            }
        }
        // clarabel's duals z of A x + slack = b satisfy A^T z + q = 0: on the s column
        // -d^T z_eq = 1, so y = -z_eq is a dual direction with d^T y = 1 (up to rounding;
        // the bound below does not rely on it).
        let y = DVector::from_iterator(n, sol.z[..n].iter().map(|v| -v));
        let s = sol.x[e];
        let beta = (s > 0.0).then(|| DVector::from_iterator(e, sol.x[..e].iter().map(|v| v / s)));
        Ok(certify(g, d, &y, beta.as_ref()))
    };
    if stage == Stage::Tight {
        let mut solver = lp.solver(stage.settings())?;
        solver.solve();
        return finish(&solver);
    }
    SOLVERS.with(|cache| {
        let mut cache = cache.borrow_mut();
        let key = (stage, n, e);
        let index = match cache.entries.iter().position(|(k, _)| *k == key) {
            Some(i) => {
                let solver = &mut cache.entries[i].1;
                solver
                    .update_A(&lp.a.nzval)
                    .map_err(|err| EstimatorError::Solver {
                        status: format!("update: {err}"),
                    })?;
                i
            }
            None => {
                if cache.entries.len() == CACHED_SHAPES {
                    cache.entries.remove(0);
                }
                cache.entries.push((key, lp.solver(stage.settings())?));
                cache.entries.len() - 1
            }
        };
        let solver = &mut cache.entries[index].1;
        solver.solve();
        finish(solver)
    })
}

/// Bounds on t* from a dual direction `y` and a primal `beta` (either may be poor), each
/// sharpened by the facet polish around y.
fn certify(
    g: &DMatrix<f64>,
    d: &DVector<f64>,
    y: &DVector<f64>,
    beta: Option<&DVector<f64>>,
) -> ScaleBounds {
    let mut bounds = ScaleBounds {
        lower: dual_bound(g, d, y),
        upper: f64::INFINITY,
    };
    if let Some(beta) = beta {
        bounds.upper = primal_bound(g, d, beta);
    }
    // A few rounds, each around the best normal of the last: a walk over nearby vertices of
    // the dual polytope when clarabel's y was too rough to point at the optimal one (none
    // when the bounds already agree, as they do for an optimal simplex basis).
    let mut around = y.clone();
    let rounds = if bounds.converged() { 0 } else { POLISH_ROUNDS };
    for _ in 0..rounds {
        let Some((polished, nu)) = polish(g, d, &around) else {
            break;
        };
        bounds.tighten(polished);
        if bounds.converged() || nu == around {
            break;
        }
        around = nu;
    }
    // Rounding in the two bounds can cross them by a few ulps when they meet.
    if bounds.lower > bounds.upper {
        let t = bounds.upper;
        bounds = ScaleBounds::exact(t);
    }
    bounds
}

/// Rounds of [`polish`] per certificate.
const POLISH_ROUNDS: usize = 3;

/// Weak duality: for any y, |d^T y| / sum_j |g_j^T y| <= t* (0 when y is useless).
fn dual_bound(g: &DMatrix<f64>, d: &DVector<f64>, y: &DVector<f64>) -> f64 {
    let den: f64 = g.column_iter().map(|c| c.dot(y).abs()).sum();
    let num = d.dot(y).abs();
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// ||beta'||_inf >= t* for beta' = beta + G^T (G G^T)^-1 (d - G beta), which satisfies
/// G beta' = d (to rounding); infinity when G G^T is not positive definite.
fn primal_bound(g: &DMatrix<f64>, d: &DVector<f64>, beta: &DVector<f64>) -> f64 {
    let Some(chol) = (g * g.transpose()).cholesky() else {
        return f64::INFINITY;
    };
    let residual = d - g * beta;
    let repaired = beta + g.transpose() * chol.solve(&residual);
    repaired.amax()
}

/// The facet polish: among the generators y is most nearly orthogonal to (relative
/// |g_j^T y| / ||g_j||), every n - 1 of the closest few spans a candidate facet normal nu;
/// the best nu gives the lower bound ratio(nu), and the primal that sets beta_k =
/// t sign(nu^T d) sign(nu^T g_k) for the generators not orthogonal to nu (and solves for
/// the others) gives the upper bound. Returns them with the best nu; `None` when y is zero
/// or no candidate normal exists.
fn polish(
    g: &DMatrix<f64>,
    d: &DVector<f64>,
    y: &DVector<f64>,
) -> Option<(ScaleBounds, DVector<f64>)> {
    let (n, e) = (g.nrows(), g.ncols());
    let y_norm = y.norm();
    if y_norm == 0.0 || !y_norm.is_finite() || e < n {
        return None;
    }
    let mut closeness: Vec<(f64, usize)> = g
        .column_iter()
        .enumerate()
        .map(|(j, c)| {
            (
                c.dot(y).abs() / (c.norm() * y_norm).max(f64::MIN_POSITIVE),
                j,
            )
        })
        .collect();
    // The closest n + 3 in 2-D and 3-D (at most 15 normals); n + 1 above, where each normal
    // costs n determinants.
    let k = if n <= 3 { n + 3 } else { n + 1 }.min(e);
    if k < e {
        closeness.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
    }
    let mut near: Vec<usize> = closeness[..k].iter().map(|c| c.1).collect();
    near.sort_unstable();
    let mut best: Option<(f64, DVector<f64>)> = None;
    let mut subset: Vec<usize> = (0..n - 1).collect();
    loop {
        let cols: Vec<usize> = subset.iter().map(|&i| near[i]).collect();
        if let Some(nu) = normal_to(g, &cols) {
            let num = nu.dot(d).abs();
            let den: f64 = g.column_iter().map(|c| c.dot(&nu).abs()).sum();
            let t = ratio(num, den);
            if t.is_finite() && best.as_ref().is_none_or(|(b, _)| t > *b) {
                best = Some((t, nu));
            }
        }
        if !crate::geometry::next_combination(&mut subset, k) {
            break;
        }
    }
    let (t, nu) = best?;
    // The primal of that vertex: saturate every generator nu is not orthogonal to.
    let sign_d = nu.dot(d).signum();
    let nu_norm = nu.norm();
    let mut beta = DVector::zeros(e);
    let mut free = Vec::new();
    let mut rest = d.clone();
    for (j, c) in g.column_iter().enumerate() {
        let p = nu.dot(&c);
        if p.abs() <= 1e-12 * nu_norm * c.norm() {
            free.push(j);
        } else {
            beta[j] = t * sign_d * p.signum();
            rest -= c * beta[j];
        }
    }
    // Least-norm beta_free with G_free beta_free = rest (the repair in primal_bound fixes
    // what is left).
    if !free.is_empty() {
        let gf = g.select_columns(free.iter());
        if let Some(chol) = (&gf * gf.transpose()).cholesky() {
            let bf = gf.transpose() * chol.solve(&rest);
            for (k, &j) in free.iter().enumerate() {
                beta[j] = bf[k];
            }
        } else if let Ok(svd_pinv) = gf.clone().pseudo_inverse(1e-12) {
            let bf = svd_pinv * rest;
            for (k, &j) in free.iter().enumerate() {
                beta[j] = bf[k];
            }
        }
    }
    let bounds = ScaleBounds {
        lower: t,
        upper: primal_bound(g, d, &beta),
    };
    Some((bounds, nu))
}

/// A unit vector orthogonal to the n - 1 columns `cols` of `g` (n x e): the generalised cross
/// product (cofactors); `None` when those columns are (nearly) dependent.
fn normal_to(g: &DMatrix<f64>, cols: &[usize]) -> Option<DVector<f64>> {
    let n = g.nrows();
    let nu = match n {
        1 => DVector::from_element(1, 1.0),
        2 => {
            let c = g.column(cols[0]);
            DVector::from_vec(vec![-c[1], c[0]])
        }
        3 => {
            let (a, b) = (g.column(cols[0]), g.column(cols[1]));
            DVector::from_vec(vec![
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ])
        }
        _ => {
            let m = g.select_columns(cols.iter());
            DVector::from_iterator(
                n,
                (0..n).map(|i| {
                    let minor = m.clone().remove_row(i);
                    let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                    sign * minor.determinant()
                }),
            )
        }
    };
    let scale: f64 = cols.iter().map(|&j| g.column(j).norm()).product();
    let norm = nu.norm();
    (norm > 1e-12 * scale && norm.is_finite()).then(|| nu / norm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn min_scale_of_box_is_infinity_norm_ratio() {
        // G = diag(2, 1): reaching (3, -0.5) needs beta = (1.5, -0.5), t* = 1.5.
        let t = min_scale(&dmatrix![2.0, 0.0; 0.0, 1.0], &dvector![3.0, -0.5]).unwrap();
        assert!((t - 1.5).abs() < 1e-7, "t = {t}");
    }

    #[test]
    fn min_scale_spreads_over_redundant_generators() {
        // G = [1 1] in 1-D: beta = (1, 1) reaches 2, t* = 1.
        let t = min_scale(&dmatrix![1.0, 1.0], &dvector![2.0]).unwrap();
        assert!((t - 1.0).abs() < 1e-7, "t = {t}");
    }

    #[test]
    fn unreachable_point_is_infinite() {
        let t = min_scale(&dmatrix![1.0; 0.0], &dvector![0.0, 1.0]).unwrap();
        assert!(t.is_infinite());
        assert_eq!(
            min_scale(&DMatrix::zeros(2, 0), &dvector![0.0, 0.0]).unwrap(),
            0.0
        );
        assert!(min_scale(&DMatrix::zeros(2, 0), &dvector![0.0, 1.0])
            .unwrap()
            .is_infinite());
    }

    thread_local! {
        /// How often each stage ran on this thread (test instrumentation).
        pub(super) static STAGES: RefCell<[usize; 3]> = const { RefCell::new([0; 3]) };
    }

    use rand::rngs::StdRng;
    use rand::{RngExt, SeedableRng};

    fn random_problem(rng: &mut StdRng, n: usize, e: usize) -> (DMatrix<f64>, DVector<f64>) {
        let g = DMatrix::from_fn(n, e, |_, _| rng.random_range(-1.0..1.0));
        let d = DVector::from_fn(n, |_, _| rng.random_range(-3.0..3.0));
        (g, d)
    }

    /// Exact t* by enumerating every facet normal (orthogonal to n - 1 generators), any n.
    fn brute_force_margin(g: &DMatrix<f64>, d: &DVector<f64>) -> f64 {
        let (n, e) = (g.nrows(), g.ncols());
        let mut idx: Vec<usize> = (0..n - 1).collect();
        let mut best: f64 = 0.0;
        loop {
            if let Some(nu) = normal_to(g, &idx) {
                let den: f64 = g.column_iter().map(|c| c.dot(&nu).abs()).sum();
                best = best.max(ratio(nu.dot(d).abs(), den));
            }
            if !crate::geometry::next_combination(&mut idx, e) {
                return best;
            }
        }
    }

    /// Asserts lower <= exact <= upper (to 1e-9 relative) and convergence.
    fn assert_brackets(b: &ScaleBounds, exact: f64, what: &str) {
        let tol = 1e-9 * (1.0 + exact);
        assert!(b.lower <= exact + tol, "{what}: {b:?} vs {exact}");
        assert!(b.upper >= exact - tol, "{what}: {b:?} vs {exact}");
        assert!(b.converged(), "{what}: {b:?} vs {exact}");
    }

    #[test]
    fn simplex_and_clarabel_bracket_the_exact_margin() {
        let mut rng = StdRng::seed_from_u64(11);
        STAGES.with(|s| *s.borrow_mut() = [0; 3]);
        let mut cases = 0;
        for (n, e_min, e_max) in [
            (2, 2, 30),
            (3, 3, 40),
            (3, 60, 120),
            (4, 4, 14),
            (5, 5, 10),
            (6, 6, 11),
        ] {
            let rounds = if e_min > 40 { 10 } else { 100 };
            for _ in 0..rounds {
                let e = rng.random_range(e_min..=e_max);
                let (g, d) = random_problem(&mut rng, n, e);
                // Brute force is O(e^n); for many generators the clarabel answer stands in.
                let clarabel = clarabel_bounds(&g, &d, None, ScaleBounds::UNKNOWN).unwrap();
                let exact = if e <= 40 {
                    brute_force_margin(&g, &d)
                } else {
                    clarabel.value()
                };
                let what = format!("n {n} e {e}");
                assert_brackets(&clarabel, exact, &format!("{what}, clarabel"));
                let (b, solver) = scale_bounds(&g, &d, None).unwrap();
                assert_brackets(&b, exact, &format!("{what}, scale_bounds"));
                assert_eq!(solver, Solver::Simplex, "{what}");
                cases += 1;
            }
        }
        let stages = STAGES.with(|s| *s.borrow());
        println!(
            "{cases} problems; clarabel stages run: early {}, loose {}, tight {}",
            stages[0], stages[1], stages[2]
        );
        // clarabel's cheap stage settles most problems; the tight one is rare.
        assert_eq!(stages[0], cases);
        assert!(stages[1] * 5 < cases, "{stages:?}");
        assert!(stages[2] * 20 < cases, "{stages:?}");
    }

    #[test]
    fn the_simplex_handles_degenerate_problems() {
        let mut rng = StdRng::seed_from_u64(14);
        for n in 2..=6 {
            for _ in 0..20 {
                let (g0, _) = random_problem(&mut rng, n, n + 2);
                // Repeated, opposite and parallel generators: t* is that of the merged
                // generators (|g| + |g| + |2 g| along one direction).
                let mut cols: Vec<DVector<f64>> = g0.column_iter().map(|c| c.into()).collect();
                let first = cols[0].clone();
                cols.extend([first.clone(), -&first, &first * 2.0]);
                let g = DMatrix::from_columns(&cols);
                let mut merged = g0.clone();
                merged.column_mut(0).scale_mut(5.0);
                // d on a face: G sign(G^T nu) is a vertex of <0, G> (t* = 1, with ties in
                // the ratio test); then scaled in and out, and by tiny and huge factors.
                let nu = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
                let vertex = &merged * (merged.transpose() * &nu).map(f64::signum);
                for (scale_g, scale_d) in [(1.0, 1.0), (1.0, 0.5), (1.0, 3.0), (1e-9, 1e-9)]
                    .into_iter()
                    .chain([(1e9, 1e9), (1.0, 1e-12), (1.0, 1e6)])
                {
                    let (gs, ds) = (&g * scale_g, &vertex * scale_d);
                    let exact = scale_d / scale_g;
                    let what = format!("n {n}, scales {scale_g:e} {scale_d:e}");
                    let (b, solver) = scale_bounds(&gs, &ds, None).unwrap();
                    assert_brackets(&b, exact, &what);
                    assert_eq!(solver, Solver::Simplex, "{what}");
                    let limit = 1.0 + MARGIN_TOLERANCE;
                    let (b, _) = scale_bounds(&gs, &ds, Some(limit)).unwrap();
                    assert_eq!(b.lower <= limit, exact <= limit, "{what}: {b:?}");
                }
            }
            // d so far out that G is below the range tolerance: out of reach, no panic.
            let (g, d) = random_problem(&mut rng, n, n + 3);
            assert!(min_scale(&g, &(d * 1e12)).unwrap().is_infinite());
            // d = 0, and d outside the range of a flat G (rank n - 1).
            let (g, d) = random_problem(&mut rng, n, n + 3);
            assert_eq!(min_scale(&g, &DVector::zeros(n)).unwrap(), 0.0);
            let mut flat = g.clone();
            flat.row_mut(n - 1).fill(0.0);
            let mut off = d.clone();
            off[n - 1] = 1.0;
            assert!(min_scale(&flat, &off).unwrap().is_infinite());
            // A flat G with d in its range: the margin of the first n - 1 rows.
            let mut inside = d.clone();
            inside[n - 1] = 0.0;
            let t = min_scale(&flat, &inside).unwrap();
            let exact = brute_force_margin(&g.rows(0, n - 1).into(), &d.rows(0, n - 1).into());
            assert!(
                (t - exact).abs() <= 1e-9 * (1.0 + exact),
                "n {n}: {t} vs {exact}"
            );
        }
    }

    #[test]
    fn decisions_near_the_limit_are_exact_or_say_intersect() {
        // Scaling d scales t*: d (1 + delta) / t0 has t* = 1 + delta exactly (to rounding).
        let mut rng = StdRng::seed_from_u64(12);
        let limit = 1.0 + MARGIN_TOLERANCE;
        let mut checked = 0;
        for (n, e_max) in [(3, 40), (4, 14), (6, 12)] {
            for _ in 0..40 {
                let e = rng.random_range(n + 1..=e_max);
                let (g, d0) = random_problem(&mut rng, n, e);
                let t0 = brute_force_margin(&g, &d0);
                for delta in [-1e-3, -1e-9, 0.0, 1e-9, 0.5e-6, 2e-6, 1e-5, 1e-3] {
                    let t = limit + delta;
                    let d = &d0 * (t / t0);
                    let (b, _) = scale_bounds(&g, &d, Some(limit)).unwrap();
                    let says_intersect = b.lower <= limit;
                    // Never "disjoint" when t* <= limit (to rounding of the rescaling).
                    if delta <= -1e-12 {
                        assert!(says_intersect, "n {n} e {e} t* {t}: {b:?}");
                    }
                    // "Disjoint" whenever t* is clearly above the limit.
                    if delta >= 1e-9 {
                        assert!(!says_intersect, "n {n} e {e} t* {t}: {b:?}");
                    }
                    assert!(b.lower <= t * (1.0 + 1e-12) && b.upper >= t * (1.0 - 1e-12));
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 3 * 40 * 8);
    }

    #[test]
    fn a_reused_solver_gives_the_same_answers_as_a_fresh_one() {
        // The cached solvers carry state between calls; answers must not depend on it.
        let mut rng = StdRng::seed_from_u64(13);
        let problems: Vec<_> = (0..20).map(|_| random_problem(&mut rng, 4, 10)).collect();
        let solve = |g: &DMatrix<f64>, d: &DVector<f64>| {
            clarabel_bounds(g, d, None, ScaleBounds::UNKNOWN)
                .unwrap()
                .value()
        };
        let first: Vec<f64> = problems.iter().map(|(g, d)| solve(g, d)).collect();
        for ((g, d), t) in problems.iter().zip(&first).rev() {
            let again = solve(g, d);
            assert!((again - t).abs() <= 1e-9 * (1.0 + t), "{again} vs {t}");
            assert!((brute_force_margin(g, d) - t).abs() <= 1e-9 * (1.0 + t));
        }
    }
}
