//! Baseline for the benches, measured in the same run: the certified clarabel LP (`src/lp.rs`) as it was before the
//! bounded-variable simplex (branch est-lp), copied unchanged except for paths, visibility
//! and the return type (no `Decision`).

#![allow(dead_code)]

use std::cell::RefCell;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

use super::facets::ratio;
use v2xgw_estimator::{EstimatorError, Result};

/// Absolute slack on t* when deciding t* <= 1: an intersection is reported when the certified
/// lower bound on t* is at most 1 + this.
pub const MARGIN_TOLERANCE: f64 = 1e-6;

/// Certified bounds lower <= t* <= upper on the LP's optimum (dimensionless; both infinite
/// when d is not in the range of G).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleBounds {
    /// A lower bound on t*, from a dual certificate.
    pub lower: f64,
    /// An upper bound on t*, from a primal certificate.
    pub upper: f64,
}

impl ScaleBounds {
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
pub fn min_scale(g: &DMatrix<f64>, d: &DVector<f64>) -> Result<f64> {
    Ok(scale_bounds(g, d, None)?.value())
}

/// Certified bounds on t* = min { ||beta||_inf : G beta = d }. With `Some(limit)` the work
/// stops as soon as the bounds decide t* <= limit; with `None` when they agree to 1e-9
/// relative. Either may be out of reach only within clarabel's default accuracy (1e-8) of
/// t*, where the last, tight solve leaves the bounds.
pub fn scale_bounds(g: &DMatrix<f64>, d: &DVector<f64>, limit: Option<f64>) -> Result<ScaleBounds> {
    if d.iter().all(|v| *v == 0.0) {
        return Ok(ScaleBounds::exact(0.0));
    }
    let Some((g, d)) = range_coordinates(g, d) else {
        return Ok(ScaleBounds::exact(f64::INFINITY));
    };
    // t* does not change when G and d are scaled together: bring the entries to O(1) in
    // place of clarabel's equilibration.
    let scale = g.amax();
    let (g, d) = (g / scale, d / scale);
    let done = |b: &ScaleBounds| b.converged() || limit.is_some_and(|l| b.decides(l));
    let mut bounds = ScaleBounds {
        lower: 0.0,
        upper: f64::INFINITY,
    };
    for stage in [Stage::Early, Stage::Loose, Stage::Tight] {
        bounds.tighten(solve_certified(&g, &d, stage)?);
        if done(&bounds) {
            break;
        }
    }
    Ok(bounds)
}

impl ScaleBounds {
    /// True when the bounds agree to 1e-9 relative.
    fn converged(&self) -> bool {
        self.upper - self.lower <= 1e-9 * (1.0 + self.lower)
    }
}

/// Relative tolerance (to max(||G||_F, ||d||)) for "d lies in the range of G" and for a
/// direction of G to count.
const RANGE_TOLERANCE: f64 = 1e-9;

/// Rewrites G beta = d in coordinates of an orthonormal basis U of range(G): U^T G beta =
/// U^T d, which has full row rank (redundant equality rows stall the interior-point
/// method). `None` when d is not in the range of G (then no beta exists).
pub fn range_coordinates(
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
    // the dual polytope when clarabel's y was too rough to point at the optimal one.
    let mut around = y.clone();
    for _ in 0..POLISH_ROUNDS {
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
        if !super::facets::next_combination(&mut subset, k) {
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
