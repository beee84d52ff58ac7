//! Exact scaling t* = min { ||beta||_inf : G beta = d } in 2-D and 3-D by enumerating facet
//! normals, the dual of the LP in [`crate::lp`]:
//!   t* = max_nu |nu^T d| / sum_j |nu^T g_j|,
//! attained at a vertex of the dual polytope, i.e. at a normal of a facet of <0, G>. Those
//! normals are orthogonal to n - 1 generators: nu = g_i^perp in 2-D, nu = g_i x g_j in 3-D.
//! O(e^2) in 2-D and O(e^3) in 3-D, without an LP solver: faster than the dual simplex of
//! [`crate::simplex`] for the few generators it is limited to.

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};

use crate::lp::range_coordinates;

/// Largest number of generators the 3-D enumeration takes on (C(24, 2) = 276 normals): above
/// it the dual simplex of [`crate::simplex`] is faster (measured 4.6 us each at 24 random
/// generators, 14 us against 6 us at 32).
const MAX_GENERATORS_3D: usize = 24;

/// Largest number of generators the 2-D enumeration takes on (the simplex is faster from
/// about 100 to 130; measured 19 us against 13 us at 128).
const MAX_GENERATORS_2D: usize = 100;

/// t* for `g` (n x e, n = 2 or 3, full rank) and `d`. Returns early, with a lower bound on
/// t* that exceeds `stop_above`, as soon as one normal shows t* exceeds it.
/// `None` when n is not 2 or 3, G is (nearly) rank deficient or has too many generators,
/// in which case the caller uses the LP.
pub(crate) fn facet_scale(g: &DMatrix<f64>, d: &DVector<f64>, stop_above: f64) -> Option<f64> {
    match g.nrows() {
        2 if g.ncols() <= MAX_GENERATORS_2D => scale_2d(g, d, stop_above, true),
        3 if g.ncols() <= MAX_GENERATORS_3D => scale_3d(g, d, stop_above, true),
        _ => None,
    }
}

/// t* for any G with n <= 3 rows (flat sets included): [`facet_scale`] when G has full rank,
/// otherwise the same enumeration in coordinates of range(G) ([`range_coordinates`], which
/// also decides "d is not in the range": t* infinite). `None` for n > 3 or more generators
/// than the enumeration takes on in dimension n (flat or not: the LP handles flat sets as
/// well, and range coordinates are not worth computing twice).
pub(crate) fn exact_scale(g: &DMatrix<f64>, d: &DVector<f64>, stop_above: f64) -> Option<f64> {
    let most = match g.nrows() {
        1 => usize::MAX,
        2 => MAX_GENERATORS_2D,
        3 => MAX_GENERATORS_3D,
        _ => return None,
    };
    if g.ncols() > most {
        return None;
    }
    if d.iter().all(|v| *v == 0.0) {
        return Some(0.0);
    }
    if let Some(t) = facet_scale(g, d, stop_above) {
        return Some(t);
    }
    let Some((gr, dr)) = range_coordinates(g, d) else {
        return Some(f64::INFINITY);
    };
    // The basis has full rank by construction, so no rank guard is needed.
    match gr.nrows() {
        1 => Some(ratio(dr[0].abs(), gr.iter().map(|v| v.abs()).sum())),
        2 if gr.ncols() <= MAX_GENERATORS_2D => scale_2d(&gr, &dr, stop_above, false),
        3 if gr.ncols() <= MAX_GENERATORS_3D => scale_3d(&gr, &dr, stop_above, false),
        _ => None,
    }
}

fn scale_2d(g: &DMatrix<f64>, d: &DVector<f64>, stop_above: f64, guard: bool) -> Option<f64> {
    let cols: Vec<Vector2<f64>> = g.column_iter().map(|c| Vector2::new(c[0], c[1])).collect();
    let p = cols
        .iter()
        .fold(Matrix2::zeros(), |acc, c| acc + c * c.transpose());
    let t = p.trace() / 2.0;
    // Entries are finite, so the determinant is a number.
    if guard && p.determinant() <= 1e-12 * t * t {
        return None;
    }
    let d = Vector2::new(d[0], d[1]);
    let mut best: f64 = 0.0;
    for gi in &cols {
        let nu = Vector2::new(-gi[1], gi[0]);
        if nu.x == 0.0 && nu.y == 0.0 {
            continue;
        }
        let den: f64 = cols.iter().map(|c| nu.dot(c).abs()).sum();
        best = best.max(ratio(nu.dot(&d).abs(), den));
        if best > stop_above {
            break;
        }
    }
    Some(best)
}

fn scale_3d(g: &DMatrix<f64>, d: &DVector<f64>, stop_above: f64, guard: bool) -> Option<f64> {
    let cols: Vec<Vector3<f64>> = g
        .as_slice()
        .chunks_exact(3)
        .map(|c| Vector3::new(c[0], c[1], c[2]))
        .collect();
    let p = cols
        .iter()
        .fold(Matrix3::zeros(), |acc, c| acc + c * c.transpose());
    let t = p.trace() / 3.0;
    // Entries are finite, so the determinant is a number.
    if guard && p.determinant() <= 1e-12 * t * t * t {
        return None;
    }
    // The generators by coordinate (structure of arrays), padded with zero generators to a
    // multiple of the lane count, so that sum_k |nu^T g_k| runs in independent lanes
    // (the compiler vectorises it; a single running sum could not be reordered).
    let e = cols.len();
    let padded = e.div_ceil(LANES) * LANES;
    let mut soa = vec![0.0; 3 * padded];
    for (k, c) in cols.iter().enumerate() {
        soa[k] = c.x;
        soa[padded + k] = c.y;
        soa[2 * padded + k] = c.z;
    }
    let (xs, rest) = soa.split_at(padded);
    let (ys, zs) = rest.split_at(padded);
    let d = Vector3::new(d[0], d[1], d[2]);
    // The best ratio kept as a fraction num / den: comparisons by cross-multiplication keep
    // the division (and its latency) out of the loop.
    let (mut best_num, mut best_den) = (0.0f64, 1.0f64);
    for i in 0..e {
        for j in (i + 1)..e {
            let nu = cols[i].cross(&cols[j]);
            if nu.x == 0.0 && nu.y == 0.0 && nu.z == 0.0 {
                continue;
            }
            let den = abs_dot_sum(nu, xs, ys, zs);
            let num = nu.dot(&d).abs();
            if num * best_den > best_num * den {
                (best_num, best_den) = (num, den);
                if num > stop_above * den {
                    return Some(ratio(num, den));
                }
            }
        }
    }
    Some(ratio(best_num, best_den))
}

/// Lanes of the vectorised sums.
const LANES: usize = 4;

/// sum_k |nu_x x_k + nu_y y_k + nu_z z_k| over slices whose length is a multiple of
/// [`LANES`], in `LANES` independent partial sums.
#[inline]
fn abs_dot_sum(nu: Vector3<f64>, xs: &[f64], ys: &[f64], zs: &[f64]) -> f64 {
    let mut acc = [0.0f64; LANES];
    for ((x, y), z) in xs
        .chunks_exact(LANES)
        .zip(ys.chunks_exact(LANES))
        .zip(zs.chunks_exact(LANES))
    {
        for l in 0..LANES {
            acc[l] += (nu.x * x[l] + nu.y * y[l] + nu.z * z[l]).abs();
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// num / den with 0 / 0 = 0 and x / 0 = infinity.
pub(crate) fn ratio(num: f64, den: f64) -> f64 {
    if num == 0.0 {
        0.0
    } else if den > 0.0 {
        num / den
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn box_scale_is_the_infinity_norm_ratio() {
        let g = dmatrix![2.0, 0.0, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 4.0];
        let t = facet_scale(&g, &dvector![3.0, -0.5, 2.0], f64::INFINITY).unwrap();
        assert!((t - 1.5).abs() < 1e-12);
        let g2 = dmatrix![2.0, 0.0; 0.0, 1.0];
        let t = facet_scale(&g2, &dvector![1.0, -0.75], f64::INFINITY).unwrap();
        assert!((t - 0.75).abs() < 1e-12);
    }

    #[test]
    fn early_stop_gives_a_lower_bound_above_the_threshold() {
        let g = dmatrix![1.0, 0.0, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 1.0];
        let t = facet_scale(&g, &dvector![5.0, 0.0, 9.0], 1.0).unwrap();
        assert!(t > 1.0 && t <= 9.0);
    }

    #[test]
    fn flat_sets_are_solved_in_range_coordinates() {
        let flat = dmatrix![1.0, 1.0; 0.0, 1.0; 0.0, 0.0];
        assert!(facet_scale(&flat, &dvector![0.5, 0.0, 0.0], 1.0).is_none());
        // (1.5, 0.5, 0) = 1 * g1 + 0.5 * g2, but the infinity norm is smaller with
        // beta = (1, 0.5): that is the only solution (full column rank), t* = 1.
        let t = exact_scale(&flat, &dvector![1.5, 0.5, 0.0], f64::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-12, "t* = {t}");
        assert!(exact_scale(&flat, &dvector![0.0, 0.0, 0.1], 1.0)
            .unwrap()
            .is_infinite());
        let segment = dmatrix![1.0; 1.0; 0.0];
        let t = exact_scale(&segment, &dvector![0.5, 0.5, 0.0], 1.0).unwrap();
        assert!((t - 0.5).abs() < 1e-12);
        let four = DMatrix::<f64>::identity(4, 4);
        assert!(exact_scale(&four, &DVector::from_element(4, 1.0), 1.0).is_none());
    }
}
