//! Exact measures of zonotopes: area (2-D), volume (n-D) and the ordered vertices of a 2-D
//! zonotope.

use nalgebra::DMatrix;

use crate::error::{EstimatorError, Result};
use crate::zonotope::Zonotope;

/// Largest number of n-subsets of generators `volume` will enumerate.
const MAX_VOLUME_SUBSETS: u64 = 10_000_000;

impl Zonotope {
    /// Exact area of a 2-D zonotope in (unit of the coordinates)^2:
    /// A = 4 sum_{i<j} |det(g_i, g_j)| (the zonotope is a sum of parallelograms, e.g.
    /// Gover & Krikorian, "Determinants and the volumes of parallelotopes and zonotopes", 2010).
    ///
    /// Computed in O(e log e): with the generators turned into the upper half-plane and sorted
    /// by angle, det(g_i, g_j) >= 0 for i < j, so the sum is sum_j det(g_1 + ... + g_{j-1}, g_j).
    pub fn area(&self) -> Result<f64> {
        if self.dim() != 2 {
            return Err(EstimatorError::DimensionMismatch {
                what: "area (needs a 2-D zonotope)",
                expected: 2,
                found: self.dim(),
            });
        }
        Ok(area_of_rows(self.generators(), 0, 1))
    }

    /// Exact n-D volume: V = 2^n sum over n-subsets S of generators of |det G_S| (same source
    /// as [`Zonotope::area`]). Fails when more than 10^7 subsets would have to be enumerated.
    pub fn volume(&self) -> Result<f64> {
        let n = self.dim();
        let e = self.num_generators();
        if e < n {
            return Ok(0.0);
        }
        if binomial(e as u64, n as u64) > MAX_VOLUME_SUBSETS {
            return Err(EstimatorError::InvalidParameter {
                name: "zonotope",
                reason: "too many generator subsets for an exact volume",
            });
        }
        let g = self.generators();
        let mut idx: Vec<usize> = (0..n).collect();
        let mut sum = 0.0;
        let mut m = DMatrix::zeros(n, n);
        loop {
            for (k, &j) in idx.iter().enumerate() {
                m.column_mut(k).copy_from(&g.column(j));
            }
            sum += m.determinant().abs();
            if !next_combination(&mut idx, e) {
                break;
            }
        }
        Ok(2f64.powi(n as i32) * sum)
    }

    /// Vertices of a 2-D zonotope, counter-clockwise, starting at the lowest one. Parallel
    /// generators are merged, so consecutive vertices are never collinear; a point gives one
    /// vertex and a segment two.
    pub fn vertices_2d(&self) -> Result<Vec<[f64; 2]>> {
        if self.dim() != 2 {
            return Err(EstimatorError::DimensionMismatch {
                what: "vertices_2d (needs a 2-D zonotope)",
                expected: 2,
                found: self.dim(),
            });
        }
        let e = self.num_generators();
        let (mut order, mut gens) = (vec![0; e], vec![[0.0; 2]; e]);
        let k = angle_order(self.generators(), 0, 1, &mut order, &mut gens);
        let gens = order[..k].iter().map(|&i| gens[i as usize]);
        // Merge parallel neighbours (same angle up to rounding).
        let mut merged: Vec<[f64; 2]> = Vec::with_capacity(gens.len());
        for g in gens {
            if let Some(last) = merged.last_mut() {
                // |cross| <= 1e-12 |last| |g|, squared (no square roots).
                let cross = last[0] * g[1] - last[1] * g[0];
                let norms_squared =
                    (last[0] * last[0] + last[1] * last[1]) * (g[0] * g[0] + g[1] * g[1]);
                if cross * cross <= 1e-24 * norms_squared {
                    last[0] += g[0];
                    last[1] += g[1];
                    continue;
                }
            }
            merged.push(g);
        }
        let c = self.center();
        let (sx, sy) = merged
            .iter()
            .fold((0.0, 0.0), |(x, y), g| (x + g[0], y + g[1]));
        let mut v = [c[0] - sx, c[1] - sy];
        let mut out = Vec::with_capacity(2 * merged.len().max(1));
        out.push(v);
        // Walk the lower chain by +2 g in increasing angle, then the upper chain by -2 g.
        for sign in [2.0, -2.0] {
            for g in &merged {
                v = [v[0] + sign * g[0], v[1] + sign * g[1]];
                out.push(v);
            }
        }
        // The walk ends where it started.
        out.pop();
        if out.is_empty() {
            out.push([c[0], c[1]]);
        }
        Ok(out)
    }
}

/// Area of the projection of <c, G> onto coordinates `r0`, `r1` (see [`Zonotope::area`]),
/// without building the projection. Up to [`STACK_GENERATORS`] generators it works in stack
/// buffers (the fusion computes this for every input and result).
pub(crate) fn area_of_rows(g: &DMatrix<f64>, r0: usize, r1: usize) -> f64 {
    let e = g.ncols();
    if e <= STACK_GENERATORS {
        let mut order = [0; STACK_GENERATORS];
        let mut gens = [[0.0; 2]; STACK_GENERATORS];
        area_in(g, r0, r1, &mut order[..e], &mut gens[..e])
    } else {
        area_in(g, r0, r1, &mut vec![0; e], &mut vec![[0.0; 2]; e])
    }
}

/// Generator counts [`area_of_rows`] handles without allocating.
const STACK_GENERATORS: usize = 64;

/// [`area_of_rows`] in the caller's buffers (one slot per generator):
/// 4 sum_j det(g_1 + ... + g_{j-1}, g_j) over the generators sorted by angle.
fn area_in(
    g: &DMatrix<f64>,
    r0: usize,
    r1: usize,
    order: &mut [u64],
    gens: &mut [[f64; 2]],
) -> f64 {
    let k = angle_order(g, r0, r1, order, gens);
    let (mut px, mut py, mut sum) = (0.0, 0.0, 0.0);
    for &i in &order[..k] {
        let v = gens[i as usize];
        // det(prefix, v) >= 0 up to rounding for parallel generators.
        sum += (px * v[1] - py * v[0]).max(0.0);
        px += v[0];
        py += v[1];
    }
    4.0 * sum
}

/// Writes every generator (rows `r0`, `r1`) turned into the upper half-plane (g and -g
/// describe the same zonotope) to `gens`, and the indices of the non-zero ones, sorted by
/// angle, to the front of `order`; returns how many are non-zero. Both buffers have one slot
/// per generator.
///
/// The sort runs on integer keys alone: the angle key (see [`angle_key`]) with its low bits
/// (as many as the generator count needs, 6 for 60) replaced by the generator's index. Only
/// generators whose keys agree in all other bits can swap places: parallel to 2^-46 for 60
/// generators, to 2^-41 for 2,000. That changes the area at rounding level, and the vertices
/// not at all up to ~2,000 generators (parallel neighbours within 1e-12 are merged).
fn angle_order(
    g: &DMatrix<f64>,
    r0: usize,
    r1: usize,
    order: &mut [u64],
    gens: &mut [[f64; 2]],
) -> usize {
    let index_bits = usize::BITS - order.len().leading_zeros();
    let index_mask = (1u64 << index_bits) - 1;
    let mut k = 0;
    // Branch-free: every key is written at `k` (<= i), which advances past the non-zero
    // generators.
    for (i, (c, v)) in g
        .as_slice()
        .chunks_exact(g.nrows())
        .zip(gens.iter_mut())
        .enumerate()
    {
        let (x, y) = (c[r0], c[r1]);
        let s = if y < 0.0 || (y == 0.0 && x < 0.0) {
            -1.0
        } else {
            1.0
        };
        *v = [s * x, s * y];
        order[k] = (angle_key(*v) & !index_mask) | i as u64;
        k += usize::from(x != 0.0 || y != 0.0);
    }
    let order = &mut order[..k];
    order.sort_unstable();
    for key in order.iter_mut() {
        *key &= index_mask;
    }
    k
}

/// A key that sorts upper-half-plane vectors by angle: the pseudo-angle -x / (|x| + y), which
/// grows monotonically from -1 (angle 0) to 1 (angle pi) and needs no trigonometry, as bits
/// whose unsigned order is the float's order (integer keys sort faster than float ones).
fn angle_key(v: [f64; 2]) -> u64 {
    let bits = (-v[0] / (v[0].abs() + v[1])).to_bits();
    // Negative floats: all bits flipped; positive: the sign bit set.
    bits ^ (((bits as i64) >> 63) as u64 | 1 << 63)
}

/// n choose k, saturating.
fn binomial(n: u64, k: u64) -> u64 {
    let k = k.min(n - k.min(n));
    let mut r: u64 = 1;
    for i in 0..k {
        r = r.saturating_mul(n - i) / (i + 1);
    }
    r
}

/// Advances `idx` (strictly increasing indices below `e`) to the next combination in
/// lexicographic order; false when `idx` was the last one.
pub(crate) fn next_combination(idx: &mut [usize], e: usize) -> bool {
    let k = idx.len();
    for i in (0..k).rev() {
        if idx[i] < e - k + i {
            idx[i] += 1;
            for j in (i + 1)..k {
                idx[j] = idx[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    fn shoelace(v: &[[f64; 2]]) -> f64 {
        let n = v.len();
        (0..n)
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn area_of_issue_example_is_eighty() {
        // CORA unitTests/contSet/zonotope/test_zonotope_volume.m (TUMcps/CORA, M. Althoff,
        // M. Wetzlinger): volume(zonotope([-4, -3, -2, -1; 1, 2, 3, 4])) is true_vol = 80,
        // below the volume of its interval hull (12 x 18 = 216).
        let z = Zonotope::new(
            dvector![-4.0, 1.0],
            dmatrix![-3.0, -2.0, -1.0; 2.0, 3.0, 4.0],
        )
        .unwrap();
        assert_eq!(z.area().unwrap(), 80.0);
        assert_eq!(z.volume().unwrap(), 80.0);
        assert_eq!(z.reduce_girard(1).unwrap().area().unwrap(), 216.0);
        let v = z.vertices_2d().unwrap();
        assert_eq!(v.len(), 6);
        assert!(
            (shoelace(&v) - 80.0).abs() < 1e-9,
            "shoelace {}",
            shoelace(&v)
        );
    }

    #[test]
    fn area_of_box_is_product_of_widths() {
        let z = Zonotope::from_box(dvector![1.0, 1.0], &dvector![2.0, 0.5]).unwrap();
        assert_eq!(z.area().unwrap(), 4.0);
        let v = z.vertices_2d().unwrap();
        assert_eq!(v, vec![[-1.0, 0.5], [3.0, 0.5], [3.0, 1.5], [-1.0, 1.5]]);
    }

    #[test]
    fn volume_of_unit_cube_and_of_a_3d_zonotope() {
        let cube = Zonotope::from_box(dvector![0.0, 0.0, 0.0], &dvector![0.5, 0.5, 0.5]).unwrap();
        assert!((cube.volume().unwrap() - 1.0).abs() < 1e-12);
        // Box [-1,1]^3 plus generator (1,1,1): 8 + 2^3 * 3 * |det(e_i, e_j, 1)| = 8 + 24 = 32.
        let z = Zonotope::from_columns(
            &[0.0; 3],
            &[
                &[1.0, 0.0, 0.0],
                &[0.0, 1.0, 0.0],
                &[0.0, 0.0, 1.0],
                &[1.0, 1.0, 1.0],
            ],
        )
        .unwrap();
        assert!((z.volume().unwrap() - 32.0).abs() < 1e-9);
        // Flat set: fewer generators than dimensions.
        let flat = Zonotope::from_columns(&[0.0; 3], &[&[1.0, 0.0, 0.0]]).unwrap();
        assert_eq!(flat.volume().unwrap(), 0.0);
    }

    #[test]
    fn vertices_of_parallel_generators_and_points() {
        let seg = Zonotope::from_columns(&[0.0, 0.0], &[&[1.0, 1.0], &[-2.0, -2.0]]).unwrap();
        assert_eq!(seg.vertices_2d().unwrap(), vec![[-3.0, -3.0], [3.0, 3.0]]);
        assert_eq!(seg.area().unwrap(), 0.0);
        let p = Zonotope::point(dvector![1.0, 2.0]).unwrap();
        assert_eq!(p.vertices_2d().unwrap(), vec![[1.0, 2.0]]);
    }

    /// 4 sum_{i<j} |det(g_i, g_j)|, the definition the fast area must agree with.
    fn pairwise_area(g: &DMatrix<f64>) -> f64 {
        let mut sum = 0.0;
        for i in 0..g.ncols() {
            for j in (i + 1)..g.ncols() {
                sum += (g[(0, i)] * g[(1, j)] - g[(1, i)] * g[(0, j)]).abs();
            }
        }
        4.0 * sum
    }

    #[test]
    fn fast_area_matches_the_pairwise_sum() {
        let z = Zonotope::from_columns(
            &[0.0, 0.0],
            &[
                &[1.0, 0.2],
                &[-0.3, 2.0],
                &[0.5, -0.5],
                &[2.0, 0.4],
                &[1.0, 0.2],
                &[0.0, -1.0],
            ],
        )
        .unwrap();
        assert!((z.area().unwrap() - pairwise_area(z.generators())).abs() < 1e-12);
    }

    #[test]
    fn fast_area_matches_the_pairwise_sum_on_and_off_the_stack_buffers() {
        // Counts below, at and above the stack buffers, with zero, repeated, negated and
        // axis-parallel generators mixed in.
        use rand::{rngs::StdRng, RngExt, SeedableRng};
        let mut rng = StdRng::seed_from_u64(7);
        for e in [1, 2, 63, STACK_GENERATORS, STACK_GENERATORS + 1, 300] {
            let mut g = DMatrix::from_fn(2, e, |_, _| rng.random_range(-1.0..1.0));
            for j in (0..e).step_by(7) {
                g[(0, j)] = 0.0;
                g[(1, j)] = if j % 2 == 0 { 0.0 } else { -1.5 };
            }
            for j in (3..e).step_by(11) {
                g[(0, j)] = -g[(0, j - 3)];
                g[(1, j)] = -g[(1, j - 3)];
            }
            let z = Zonotope::new(dvector![1.0, -2.0], g.clone()).unwrap();
            let (fast, exact) = (z.area().unwrap(), pairwise_area(&g));
            assert!(
                (fast - exact).abs() <= 1e-12 * exact.max(1.0),
                "{e} generators: {fast} vs {exact}"
            );
        }
    }

    #[test]
    fn area_needs_two_dimensions() {
        let z = Zonotope::point(dvector![1.0, 2.0, 3.0]).unwrap();
        assert!(z.area().is_err());
        assert!(z.vertices_2d().is_err());
    }

    #[test]
    fn combinations_are_enumerated_in_order() {
        let mut idx = vec![0, 1];
        let mut seen = vec![idx.clone()];
        while next_combination(&mut idx, 4) {
            seen.push(idx.clone());
        }
        assert_eq!(seen.len(), 6);
        assert_eq!(seen.last().unwrap(), &vec![2, 3]);
        assert_eq!(binomial(20, 3), 1140);
    }
}
