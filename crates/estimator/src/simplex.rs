//! The margin LP by a bounded-variable dual simplex, in our own arithmetic.
//!
//! With beta = t gamma, t* = min { ||beta||_inf : G beta = d } = 1 / s* where
//!   s* = max { s : G gamma - s d = 0, -1 <= gamma_j <= 1, s >= 0 }
//! (ray shooting from the origin into <0, G>). That LP has n equality rows (the state
//! dimension) and e + 1 columns, all but s boxed. A basis is s and n - 1 generators; its dual
//! y solves B^T y = c_B with c = -e_s (we minimise -s), so y is orthogonal to the n - 1 basic
//! generators and d^T y = 1: a candidate facet normal of <0, G>. Every boxed nonbasic
//! gamma_j is put at the bound that makes its reduced cost r_j = -g_j^T y dual feasible
//! (gamma_j = sign(g_j^T y)), so every basis is dual feasible, s = sum_j |g_j^T y| and
//! 1 / s <= t* is the weak-duality bound of y. The dual simplex moves to a neighbouring basis
//! while some basic gamma is outside [-1, 1]; each step lowers s (raises the bound), and the
//! first primal-feasible basis is optimal: 1 / s = t*. So the method walks facet normals of
//! <0, G> towards the one of the exact test in [`crate::facets`], usually in a few pivots.
//!
//! Each pivot costs O(n e + n^3): the n x n basis is inverted afresh (Gauss-Jordan, partial
//! pivoting), the reduced costs and the basic values take one pass over the generators, the
//! pivot row another. The ratio test flips bounds (a boxed nonbasic whose reduced cost
//! changes sign is moved to its other bound while that still lowers the infeasibility of the
//! leaving variable, the "long step" of Maros / Koberstein), which saves most pivots on this
//! LP. Anti-cycling: after [`STALL_LIMIT`] pivots without progress, Bland's rule (smallest
//! index leaves, smallest index among the tied ratios enters, no long step) until one makes
//! progress; and an iteration cap.
//!
//! The answer is not trusted as such: the caller certifies y and gamma / s
//! ([`crate::lp`]'s dual and primal bounds).

use nalgebra::{DMatrix, DVector};

/// The last basis of a run: its dual direction and, when it was optimal, its primal.
#[derive(Debug, Clone)]
pub(crate) struct Vertex {
    /// Dual direction of the basis (d^T y = 1, up to rounding).
    pub y: DVector<f64>,
    /// beta = gamma / s with G beta = d (to rounding): the primal of an optimal basis;
    /// `None` when the run stopped early (see [`ray_shoot`]).
    pub beta: Option<DVector<f64>>,
}

/// Runs the dual simplex on G (n x e, full row rank, finite) and d != 0. With
/// `Some(stop_above)` the run stops, without a primal, as soon as the dual bound 1 / s of a
/// basis exceeds `stop_above`. `None` when no start basis is found, a basis is numerically
/// singular, or the iteration cap is hit (the caller then uses another solver).
pub(crate) fn ray_shoot(
    g: &DMatrix<f64>,
    d: &DVector<f64>,
    stop_above: Option<f64>,
) -> Option<Vertex> {
    let mut lp = DualSimplex::new(g, d)?;
    let cap = ITERATION_CAP_BASE + ITERATION_CAP_PER_COLUMN * g.ncols();
    let (mut best_s, mut stalled) = (f64::INFINITY, 0);
    for _ in 0..cap {
        lp.invert()?;
        let s = lp.price();
        if let Some(stop) = stop_above {
            // 1 / s > stop, with a margin for the rounding of the caller's recomputation.
            if s * stop * (1.0 + 1e-12) < 1.0 {
                return Some(lp.vertex(false));
            }
        }
        if s < best_s * (1.0 - 1e-15) {
            (best_s, stalled) = (s, 0);
        } else {
            stalled += 1;
        }
        let bland = stalled > STALL_LIMIT;
        let Some(p) = lp.leaving(bland) else {
            return Some(lp.vertex(true));
        };
        let (q, passed) = lp.entering(p, bland)?;
        lp.pivot(p, q, passed);
    }
    None
}

/// Pivots without a lower s before Bland's rule takes over.
const STALL_LIMIT: usize = 8;

/// The iteration cap: this plus [`ITERATION_CAP_PER_COLUMN`] per generator.
const ITERATION_CAP_BASE: usize = 50;

/// See [`ITERATION_CAP_BASE`].
const ITERATION_CAP_PER_COLUMN: usize = 2;

/// A basic gamma counts as within its bounds up to this (gamma is dimensionless, |gamma| <= 1).
const FEASIBILITY_TOLERANCE: f64 = 1e-12;

/// A pivot-row entry |alpha_j| counts only above this times ||rho|| ||g_j||; a basis pivot
/// only above this times the column's norm.
const PIVOT_TOLERANCE: f64 = 1e-11;

/// A reduced cost |r_j| below this times ||y|| ||g_j|| counts as zero: the generator keeps
/// its bound (rounding must not pick it: generators parallel to a basic one have r_j = 0).
const DUAL_TOLERANCE: f64 = 1e-13;

/// Where a column sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BoundStatus {
    /// In the basis.
    Basic,
    /// Nonbasic at gamma_j = -1.
    Lower,
    /// Nonbasic at gamma_j = +1.
    Upper,
}

impl BoundStatus {
    /// The value of a nonbasic gamma.
    fn value(self) -> f64 {
        match self {
            BoundStatus::Lower => -1.0,
            BoundStatus::Upper => 1.0,
            BoundStatus::Basic => 0.0,
        }
    }
}

/// The state of a run. Columns 0..e are the generators; s is basic for good (s = sum_j
/// |g_j^T y| >= 0 at every dual-feasible basis, so it never leaves) and kept out of the
/// indexing: basis position 0 holds s, positions 1..n hold generators.
struct DualSimplex<'a> {
    n: usize,
    /// The generators, column-major n x e.
    g: &'a [f64],
    d: &'a [f64],
    /// ||d||.
    d_norm: f64,
    /// ||g_j||.
    norms: Vec<f64>,
    status: Vec<BoundStatus>,
    /// basis[i] for i in 1..n: the generator at basis position i (basis[0] is unused: s).
    basis: Vec<usize>,
    /// B^-1, column-major n x n (B's column 0 is -d).
    inv: Vec<f64>,
    /// Scratch for the inversion.
    work: Vec<f64>,
    /// The dual y of the basis.
    y: Vec<f64>,
    /// Reduced costs r_j = -g_j^T y of the generators (0 for basic ones).
    reduced: Vec<f64>,
    /// Basic values: x_b[0] = s, x_b[i] = gamma_basis[i].
    x_b: Vec<f64>,
    /// -N x_N, the right-hand side of the basic values.
    rhs: Vec<f64>,
    /// Breakpoints of the ratio test (ratio, |alpha|, j).
    breakpoints: Vec<(f64, f64, usize)>,
}

impl<'a> DualSimplex<'a> {
    /// The start basis: s and the n - 1 generators chosen greedily by the largest remainder
    /// after projecting out d and the ones already chosen (long generators orthogonal to d:
    /// the normal of the start basis is then close to d, the centre-direction bound).
    fn new(g: &'a DMatrix<f64>, d: &'a DVector<f64>) -> Option<Self> {
        let (n, e) = (g.nrows(), g.ncols());
        if e + 1 < n || d.len() != n {
            return None;
        }
        let g_slice = g.as_slice();
        let norms: Vec<f64> = g_slice
            .chunks_exact(n)
            .map(|c| c.iter().map(|v| v * v).sum::<f64>().sqrt())
            .collect();
        // Orthonormal q_0 = d / |d|, then the chosen remainders.
        let mut q: Vec<Vec<f64>> = Vec::with_capacity(n);
        let d_norm = d.norm();
        if !(d_norm > 0.0 && d_norm.is_finite()) {
            return None;
        }
        q.push(d.iter().map(|v| v / d_norm).collect());
        // Squared norm of each generator's projection onto span(q).
        let mut projected = vec![0.0; e];
        let mut basis = vec![usize::MAX; n];
        let mut status = vec![BoundStatus::Upper; e];
        for slot in basis.iter_mut().skip(1) {
            let last = q.last().expect("q starts with d");
            for (p, c) in projected.iter_mut().zip(g_slice.chunks_exact(n)) {
                let dot: f64 = c.iter().zip(last).map(|(a, b)| a * b).sum();
                *p += dot * dot;
            }
            let (j, remainder) = (0..e)
                .filter(|&j| status[j] != BoundStatus::Basic)
                .map(|j| (j, norms[j] * norms[j] - projected[j]))
                .max_by(|a, b| a.1.total_cmp(&b.1))?;
            if remainder <= (PIVOT_TOLERANCE * norms[j]).powi(2) || norms[j] == 0.0 {
                return None;
            }
            // Gram-Schmidt twice for the new direction.
            let mut v: Vec<f64> = g_slice[j * n..(j + 1) * n].to_vec();
            for _ in 0..2 {
                for qk in &q {
                    let dot: f64 = v.iter().zip(qk).map(|(a, b)| a * b).sum();
                    v.iter_mut().zip(qk).for_each(|(a, b)| *a -= dot * b);
                }
            }
            let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            v.iter_mut().for_each(|a| *a /= norm);
            q.push(v);
            *slot = j;
            status[j] = BoundStatus::Basic;
        }
        Some(Self {
            n,
            g: g_slice,
            d: d.as_slice(),
            d_norm,
            norms,
            status,
            basis,
            inv: vec![0.0; n * n],
            work: vec![0.0; n * n],
            y: vec![0.0; n],
            reduced: vec![0.0; e],
            x_b: vec![0.0; n],
            rhs: vec![0.0; n],
            breakpoints: Vec::with_capacity(e),
        })
    }

    /// B^-1 by Gauss-Jordan with partial pivoting; `None` when a pivot is below
    /// [`PIVOT_TOLERANCE`] of its column's norm.
    fn invert(&mut self) -> Option<()> {
        let n = self.n;
        for (i, &j) in self.basis.iter().enumerate().skip(1) {
            self.work[i * n..(i + 1) * n].copy_from_slice(&self.g[j * n..(j + 1) * n]);
        }
        for (w, v) in self.work[..n].iter_mut().zip(self.d) {
            *w = -v;
        }
        // Row-reduce [B | I] to [I | B^-1]; work is column-major, so entry (r, c) is at
        // c * n + r.
        self.inv.fill(0.0);
        for i in 0..n {
            self.inv[i * n + i] = 1.0;
        }
        for col in 0..n {
            let (pivot_row, pivot) = (col..n)
                .map(|r| (r, self.work[col * n + r]))
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
            let norm = if col == 0 {
                self.d_norm
            } else {
                self.norms[self.basis[col]]
            };
            if pivot.is_nan() || pivot.abs() <= PIVOT_TOLERANCE * norm {
                return None;
            }
            for m in [&mut self.work, &mut self.inv] {
                for c in 0..n {
                    m.swap(c * n + col, c * n + pivot_row);
                    m[c * n + col] /= pivot;
                }
            }
            for r in (0..n).filter(|&r| r != col) {
                let f = self.work[col * n + r];
                if f != 0.0 {
                    for m in [&mut self.work, &mut self.inv] {
                        for c in 0..n {
                            m[c * n + r] -= f * m[c * n + col];
                        }
                    }
                }
            }
        }
        Some(())
    }

    /// The dual y (row 0 of B^-1, negated), the reduced costs, the bounds of the nonbasic
    /// generators that make them dual feasible, and the basic values x_B = B^-1 (-N x_N).
    /// Returns s.
    fn price(&mut self) -> f64 {
        let n = self.n;
        for (i, y) in self.y.iter_mut().enumerate() {
            *y = -self.inv[i * n];
        }
        let y_norm = self.y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let rhs = &mut self.rhs;
        rhs.fill(0.0);
        for (j, c) in self.g.chunks_exact(n).enumerate() {
            if self.status[j] == BoundStatus::Basic {
                self.reduced[j] = 0.0;
                continue;
            }
            let r = -c.iter().zip(&self.y).map(|(a, b)| a * b).sum::<f64>();
            self.reduced[j] = r;
            // Minimising -s: a positive reduced cost wants gamma_j at its lower bound.
            let zero = DUAL_TOLERANCE * y_norm * self.norms[j];
            if r > zero {
                self.status[j] = BoundStatus::Lower;
            } else if r < -zero {
                self.status[j] = BoundStatus::Upper;
            }
            let v = self.status[j].value();
            rhs.iter_mut().zip(c).for_each(|(a, b)| *a -= v * b);
        }
        for (i, x) in self.x_b.iter_mut().enumerate() {
            *x = (0..n).map(|k| self.inv[k * n + i] * rhs[k]).sum();
        }
        self.x_b[0]
    }

    /// The basis position whose gamma leaves: the largest bound violation (Bland: the
    /// smallest generator index with a violation); `None` when the basis is primal feasible.
    fn leaving(&self, bland: bool) -> Option<usize> {
        let violated = (1..self.n).filter(|&i| self.x_b[i].abs() > 1.0 + FEASIBILITY_TOLERANCE);
        if bland {
            violated.min_by_key(|&i| self.basis[i])
        } else {
            violated.max_by(|&a, &b| self.x_b[a].abs().total_cmp(&self.x_b[b].abs()))
        }
    }

    /// The ratio test for the leaving position `p`: the generator that enters, and how many
    /// breakpoints (the first ones of `self.breakpoints`) were passed on the way: their
    /// generators flip bounds. They are passed while the infeasibility of the leaving
    /// variable stays positive; Bland's rule takes the first breakpoint, smallest index
    /// among ties. `None` when no generator can enter (numerically: the LP is feasible).
    fn entering(&mut self, p: usize, bland: bool) -> Option<(usize, usize)> {
        let n = self.n;
        let rho: Vec<f64> = (0..n).map(|k| self.inv[k * n + p]).collect();
        let rho_norm = rho.iter().map(|v| v * v).sum::<f64>().sqrt();
        let sigma = self.x_b[p].signum();
        self.breakpoints.clear();
        for (j, c) in self.g.chunks_exact(n).enumerate() {
            let status = self.status[j];
            if status == BoundStatus::Basic {
                continue;
            }
            let alpha: f64 = c.iter().zip(&rho).map(|(a, b)| a * b).sum();
            if alpha.abs() <= PIVOT_TOLERANCE * rho_norm * self.norms[j] {
                continue;
            }
            // The step lowers r_j by sigma t alpha_j; it blocks when that drives r_j through
            // zero, i.e. when sigma alpha_j gamma_j < 0.
            if sigma * alpha * status.value() < 0.0 {
                self.breakpoints
                    .push((self.reduced[j].abs() / alpha.abs(), alpha.abs(), j));
            }
        }
        let by_ratio =
            |a: &(f64, f64, usize), b: &(f64, f64, usize)| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2));
        if bland {
            let first = self.breakpoints.iter().min_by(|a, b| by_ratio(a, b))?;
            return Some((first.2, 0));
        }
        self.breakpoints.sort_unstable_by(by_ratio);
        let mut slope = self.x_b[p].abs() - 1.0;
        for (k, &(_, alpha, j)) in self.breakpoints.iter().enumerate() {
            slope -= 2.0 * alpha;
            if slope <= 0.0 {
                return Some((j, k));
            }
        }
        let last = self.breakpoints.len().checked_sub(1)?;
        Some((self.breakpoints[last].2, last))
    }

    /// Generator `q` enters at basis position `p`, the leaving one goes to the bound it
    /// violated, the first `passed` breakpoints flip bounds.
    fn pivot(&mut self, p: usize, q: usize, passed: usize) {
        for &(_, _, j) in &self.breakpoints[..passed] {
            self.status[j] = match self.status[j] {
                BoundStatus::Lower => BoundStatus::Upper,
                BoundStatus::Upper => BoundStatus::Lower,
                BoundStatus::Basic => BoundStatus::Basic,
            };
        }
        let leaving = self.basis[p];
        self.status[leaving] = if self.x_b[p] > 0.0 {
            BoundStatus::Upper
        } else {
            BoundStatus::Lower
        };
        self.status[q] = BoundStatus::Basic;
        self.basis[p] = q;
    }

    /// The dual and, if `primal`, beta = gamma / s of the current basis.
    fn vertex(&self, primal: bool) -> Vertex {
        let y = DVector::from_column_slice(&self.y);
        let s = self.x_b[0];
        let beta = (primal && s > 0.0).then(|| {
            let mut gamma: Vec<f64> = self.status.iter().map(|st| st.value()).collect();
            for i in 1..self.n {
                gamma[self.basis[i]] = self.x_b[i];
            }
            DVector::from_iterator(gamma.len(), gamma.into_iter().map(|v| v / s))
        });
        Vertex { y, beta }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn a_box_is_solved_with_its_exact_primal_and_dual() {
        // G = diag(2, 1): reaching (3, -0.5) needs beta = (1.5, -0.5), t* = 1.5, and the
        // normal (1/3, 0) certifies it.
        let v = ray_shoot(&dmatrix![2.0, 0.0; 0.0, 1.0], &dvector![3.0, -0.5], None).unwrap();
        let beta = v.beta.unwrap();
        assert!((&beta - dvector![1.5, -0.5]).amax() < 1e-15, "{beta}");
        assert!((v.y - dvector![1.0 / 3.0, 0.0]).amax() < 1e-15);
    }
}
