//! Fusion of several estimates <c_i, G_i> of one road user (paper, Algorithm 2, with matrix
//! weights): an over-approximation of their intersection that is never larger than the
//! smallest input.
//!
//! Soundness for any weights W_i with sum_i W_i = I: a point x in every Z_i can be written
//! x = c_i + G_i b_i for each i, so x = sum_i W_i x = sum_i W_i c_i + sum_i W_i G_i b_i, which
//! is a point of <sum W_i c_i, [W_1 G_1, ..., W_n G_n]>. The choice of W_i only changes the
//! size of the result.

use std::borrow::Borrow;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::error::{check_dim, check_finite, EstimatorError, Result};
use crate::geometry::area_of_rows;
use crate::zonotope::Zonotope;

/// Coordinates of the position (east, north) in the state, whose projected area the fusion
/// never lets grow beyond the smallest input's.
pub const POSITION_COORDS: [usize; 2] = [0, 1];

/// How the fusion weights are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FusionWeights {
    /// W_i = (sum_j P_j^-1)^-1 P_i^-1 with P_i = G_i G_i^T + epsilon (tr(G_i G_i^T) / n) I.
    /// The relative regulariser `epsilon` > 0 keeps singular (flat) estimates invertible;
    /// it only affects the size of the result, never its soundness.
    Matrix {
        /// Relative regularisation of P_i (dimensionless, > 0). The default 1e-6 keeps the
        /// condition number of P_i below ~1e6, so the rounding error of x = sum W_i x stays
        /// near 1e-10 relative; much smaller values let flat inputs produce weights so large
        /// that rounding alone can push the true state out of the fused set.
        epsilon: f64,
    },
    /// The paper's scalar weights w_i proportional to 1 / ||G_i||_F^2, normalised to sum 1.
    Scalar,
}

impl Default for FusionWeights {
    fn default() -> Self {
        FusionWeights::Matrix { epsilon: 1e-6 }
    }
}

/// Options of [`fuse`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FusionOptions {
    /// Weighting scheme.
    pub weights: FusionWeights,
    /// Girard order the fused set is reduced to before it is compared with the inputs
    /// (`None`: no reduction; the fused set has the sum of the inputs' generators).
    pub max_order: Option<usize>,
}

/// Where the published set came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FusedFrom {
    /// The weighted combination of all inputs.
    Combined,
    /// Input `i` unchanged: the combination would have been larger, or the input is a point.
    Input(usize),
}

/// Result of [`fuse`].
#[derive(Debug, Clone, PartialEq)]
pub struct Fusion {
    /// The fused set; contains the intersection of the inputs.
    pub set: Zonotope,
    /// Where it came from.
    pub from: FusedFrom,
    /// Area (m^2) of the position projection of `set`.
    pub position_area: f64,
    /// F-radius ||G||_F of the weighted combination before reduction and before the
    /// fall-back to an input (the quantity the matrix weights minimise; for a single or point
    /// input, that input's F-radius).
    pub combined_f_radius: f64,
}

/// Fuses estimates of one road user, all at the same time and of the same dimension (>= 2,
/// coordinates 0 and 1 being the position).
///
/// The result contains the intersection of the inputs, and the area of its position
/// projection is never larger than the smallest input's: when the combination would be
/// larger, the smallest input is returned instead.
pub fn fuse<Z: Borrow<Zonotope>>(estimates: &[Z], options: &FusionOptions) -> Result<Fusion> {
    let estimates: Vec<&Zonotope> = estimates.iter().map(Borrow::borrow).collect();
    let estimates = estimates.as_slice();
    let first = estimates
        .first()
        .ok_or(EstimatorError::Empty { what: "fuse" })?;
    let n = first.dim();
    if n < 2 {
        return Err(EstimatorError::DimensionMismatch {
            what: "fuse (needs a position in coordinates 0, 1)",
            expected: 2,
            found: n,
        });
    }
    for z in estimates {
        check_dim("fuse (estimate dimension)", n, z.dim())?;
    }
    let areas = estimates
        .iter()
        .map(|z| position_area(z))
        .collect::<Result<Vec<f64>>>()?;
    let (best, best_area) = areas
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, f64::INFINITY));
    let pick = |i: usize, combined_f_radius: f64| Fusion {
        set: (*estimates[i]).clone(),
        from: FusedFrom::Input(i),
        position_area: areas[i],
        combined_f_radius,
    };
    // A point estimate is the whole intersection already (or the intersection is empty).
    if let Some(i) = estimates
        .iter()
        .position(|z| z.generators().iter().all(|v| *v == 0.0))
    {
        return Ok(pick(i, 0.0));
    }
    if estimates.len() == 1 {
        return Ok(pick(0, estimates[0].f_radius()));
    }
    let combined = match options.weights {
        FusionWeights::Matrix { epsilon } => matrix_weighted(estimates, epsilon)?,
        FusionWeights::Scalar => scalar_weighted(estimates)?,
    };
    let combined_f_radius = combined.f_radius();
    let combined = match options.max_order {
        Some(order) => combined.reduce_girard(order)?,
        None => combined,
    };
    let area = position_area(&combined)?;
    if area > best_area {
        return Ok(pick(best, combined_f_radius));
    }
    Ok(Fusion {
        set: combined,
        from: FusedFrom::Combined,
        position_area: area,
        combined_f_radius,
    })
}

/// Area (m^2) of the projection onto [`POSITION_COORDS`]; fails for dimension < 2.
pub fn position_area(z: &Zonotope) -> Result<f64> {
    if z.dim() < 2 {
        return Err(EstimatorError::DimensionMismatch {
            what: "position_area (needs coordinates 0, 1)",
            expected: 2,
            found: z.dim(),
        });
    }
    Ok(area_of_rows(
        z.generators(),
        POSITION_COORDS[0],
        POSITION_COORDS[1],
    ))
}

/// <sum W_i c_i, [W_1 G_1, ..., W_n G_n]> with W_i = (sum_j P_j^-1)^-1 P_i^-1.
fn matrix_weighted(estimates: &[&Zonotope], epsilon: f64) -> Result<Zonotope> {
    check_finite([epsilon].iter(), "fusion epsilon")?;
    if epsilon <= 0.0 {
        return Err(EstimatorError::InvalidParameter {
            name: "epsilon",
            reason: "the regulariser must be > 0",
        });
    }
    let n = estimates[0].dim();
    if n == 3 {
        return matrix_weighted_3d(estimates, epsilon);
    }
    let mut weights = weights_general(estimates, epsilon)?;
    // Make sum W_i = I hold to rounding: the last weight takes up the residual.
    let last = weights.len() - 1;
    let mut residual = DMatrix::identity(n, n);
    for w in &weights[..last] {
        residual -= w;
    }
    weights[last] = residual;
    combine(estimates, |i, src, dst| {
        // dst = W_i src, W_i column-major.
        dst.fill(0.0);
        for (w_col, s) in weights[i].as_slice().chunks_exact(n).zip(src) {
            for (out, w) in dst.iter_mut().zip(w_col) {
                *out += w * s;
            }
        }
    })
}

/// P_i = G_i G_i^T + epsilon tr(G_i G_i^T) / n I: the regularised "covariance" of estimate i.
fn regularised_p(g: &DMatrix<f64>, epsilon: f64) -> DMatrix<f64> {
    let n = g.nrows();
    let mut p = g * g.transpose();
    let reg = epsilon * p.trace() / n as f64;
    for i in 0..n {
        p[(i, i)] += reg;
    }
    p
}

/// The weights W_i = (sum_j P_j^-1)^-1 P_i^-1 in any dimension.
fn weights_general(estimates: &[&Zonotope], epsilon: f64) -> Result<Vec<DMatrix<f64>>> {
    let n = estimates[0].dim();
    let mut infos = Vec::with_capacity(estimates.len());
    let mut sum = DMatrix::zeros(n, n);
    for z in estimates {
        let info = regularised_p(z.generators(), epsilon)
            .cholesky()
            .ok_or(EstimatorError::Singular { what: "fusion P_i" })?
            .inverse();
        sum += &info;
        infos.push(info);
    }
    let sum_inv = sum
        .cholesky()
        .ok_or(EstimatorError::Singular {
            what: "fusion sum of P_i^-1",
        })?
        .inverse();
    Ok(infos.iter().map(|info| &sum_inv * info).collect())
}

/// [`matrix_weighted`] for the 3-D state on fixed-size matrices (the hot path): the weights
/// stay 3 x 3 and each generator is mapped as one 3-vector.
fn matrix_weighted_3d(estimates: &[&Zonotope], epsilon: f64) -> Result<Zonotope> {
    let mut weights = weights_3d(estimates, epsilon)?;
    // Make sum W_i = I hold to rounding: the last weight takes up the residual.
    let last = weights.len() - 1;
    weights[last] = weights[..last]
        .iter()
        .fold(Matrix3::identity(), |acc, w| acc - w);
    let e: usize = estimates.iter().map(|z| z.num_generators()).sum();
    let mut c = Vector3::zeros();
    let mut g = DMatrix::zeros(3, e);
    let mut dst = g.as_mut_slice().chunks_exact_mut(3);
    for (w, z) in weights.iter().zip(estimates) {
        let zc = z.center();
        c += w * Vector3::new(zc[0], zc[1], zc[2]);
        for (src, out) in z.generators().as_slice().chunks_exact(3).zip(&mut dst) {
            let v = w * Vector3::new(src[0], src[1], src[2]);
            out.copy_from_slice(v.as_slice());
        }
    }
    Zonotope::from_parts(DVector::from_column_slice(c.as_slice()), g).checked("fusion")
}

/// The weights W_i = (sum_j P_j^-1)^-1 P_i^-1 for the 3-D state on fixed-size matrices.
fn weights_3d(estimates: &[&Zonotope], epsilon: f64) -> Result<Vec<Matrix3<f64>>> {
    let mut infos = Vec::with_capacity(estimates.len());
    let mut sum = Matrix3::zeros();
    for z in estimates {
        let g = z.generators();
        let mut p = Matrix3::zeros();
        for col in g.as_slice().chunks_exact(3) {
            let v = Vector3::new(col[0], col[1], col[2]);
            p += v * v.transpose();
        }
        let reg = epsilon * p.trace() / 3.0;
        p += Matrix3::identity() * reg;
        let info = p
            .cholesky()
            .ok_or(EstimatorError::Singular { what: "fusion P_i" })?
            .inverse();
        sum += info;
        infos.push(info);
    }
    let sum_inv = sum
        .cholesky()
        .ok_or(EstimatorError::Singular {
            what: "fusion sum of P_i^-1",
        })?
        .inverse();
    Ok(infos.iter().map(|info| sum_inv * info).collect())
}

/// <sum w_i c_i, [w_1 G_1, ..., w_n G_n]> with w_i = (1 / ||G_i||_F^2) / sum_j (1 / ||G_j||_F^2).
fn scalar_weighted(estimates: &[&Zonotope]) -> Result<Zonotope> {
    let raw: Vec<f64> = estimates
        .iter()
        .map(|z| 1.0 / z.f_radius().powi(2))
        .collect();
    let total: f64 = raw.iter().sum();
    let w: Vec<f64> = raw.iter().map(|v| v / total).collect();
    combine(estimates, |i, src, dst| {
        for (out, v) in dst.iter_mut().zip(src) {
            *out = w[i] * v;
        }
    })
}

/// <sum_i M_i c_i, [M_1 G_1, ..., M_n G_n]> for the linear maps `apply(i, x, out)`: out = M_i x.
fn combine(estimates: &[&Zonotope], apply: impl Fn(usize, &[f64], &mut [f64])) -> Result<Zonotope> {
    let n = estimates[0].dim();
    let e: usize = estimates.iter().map(|z| z.num_generators()).sum();
    let mut c = DVector::zeros(n);
    let mut g = DMatrix::zeros(n, e);
    let mut mapped = vec![0.0; n];
    let mut offset = 0;
    for (i, z) in estimates.iter().enumerate() {
        apply(i, z.center().as_slice(), &mut mapped);
        for (ci, mi) in c.iter_mut().zip(&mapped) {
            *ci += mi;
        }
        let src = z.generators().as_slice();
        let dst = &mut g.as_mut_slice()[offset * n..(offset + z.num_generators()) * n];
        for (s, d) in src.chunks_exact(n).zip(dst.chunks_exact_mut(n)) {
            apply(i, s, d);
        }
        offset += z.num_generators();
    }
    Zonotope::from_parts(c, g).checked("fusion")
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dvector;

    fn rect(cx: f64, cy: f64, rx: f64, ry: f64) -> Zonotope {
        Zonotope::from_box(dvector![cx, cy], &dvector![rx, ry]).unwrap()
    }

    #[test]
    fn complementary_boxes_fuse_to_the_small_overlap() {
        // A wide-and-flat and a tall-and-thin box: the matrix weights take x from the second
        // and y from the first, giving the 0.2 x 0.2 box at their common centre.
        let a = rect(0.0, 0.0, 10.0, 0.1);
        let b = rect(0.0, 0.0, 0.1, 10.0);
        let f = fuse(&[a.clone(), b.clone()], &FusionOptions::default()).unwrap();
        assert_eq!(f.from, FusedFrom::Combined);
        let hull = f.set.interval_hull();
        assert!(hull.hi[0] < 0.11 && hull.hi[1] < 0.11, "{hull:?}");
        assert!(f.position_area < 0.05);
        // The scalar weights cannot do that: equal norms, weights 1/2 each, and the
        // result falls back to an input.
        let options = FusionOptions {
            weights: FusionWeights::Scalar,
            max_order: None,
        };
        let s = fuse(&[a, b], &options).unwrap();
        assert_eq!(s.from, FusedFrom::Input(0));
        assert!(f.combined_f_radius < s.combined_f_radius);
    }

    #[test]
    fn fusion_never_exceeds_the_smallest_input() {
        let small = rect(0.0, 0.0, 0.1, 0.1);
        let big = rect(0.05, 0.0, 5.0, 5.0);
        for weights in [FusionWeights::default(), FusionWeights::Scalar] {
            let options = FusionOptions {
                weights,
                max_order: Some(2),
            };
            let f = fuse(&[big.clone(), small.clone()], &options).unwrap();
            assert!(f.position_area <= small.area().unwrap() + 1e-12);
        }
    }

    #[test]
    fn singular_estimates_are_regularised() {
        // 3-D estimates: `a` knows the speed exactly (flat, P_a singular), `b` knows east
        // well. The fusion takes east mostly from b (width 0.2 -> 0.218, not the exact 0.2:
        // the weights are covariance-like, not an exact intersection), north from a and
        // speed from a.
        let a = Zonotope::from_columns(&[0.0; 3], &[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0]]).unwrap();
        let b = Zonotope::from_columns(
            &[0.05, 0.0, 0.5],
            &[&[0.1, 0.0, 0.0], &[0.0, 10.0, 0.0], &[0.0, 0.0, 1.0]],
        )
        .unwrap();
        let f = fuse(&[a, b], &FusionOptions::default()).unwrap();
        assert_eq!(f.from, FusedFrom::Combined);
        let hull = f.set.interval_hull();
        assert!(hull.hi[0] - hull.lo[0] < 0.22, "{hull:?}");
        assert!(hull.hi[1] - hull.lo[1] < 2.2, "{hull:?}");
        assert!(hull.hi[2] - hull.lo[2] < 1e-5, "{hull:?}");
        // The intersection's points (e.g. (0, 0.5, 0) and (-0.05, -1, 0)) are inside.
        assert!(f.set.contains(&dvector![0.0, 0.5, 0.0]).unwrap());
        assert!(f.set.contains(&dvector![-0.05, -1.0, 0.0]).unwrap());
    }

    #[test]
    fn fixed_size_weights_match_the_general_ones() {
        let a = Zonotope::from_columns(
            &[0.0; 3],
            &[&[1.0, 0.2, 0.0], &[0.0, 1.0, 0.3], &[0.1, 0.0, 2.0]],
        )
        .unwrap();
        let b = Zonotope::from_columns(
            &[0.1; 3],
            &[&[0.5, 0.0, 0.0], &[0.3, 2.0, 0.0], &[0.0, 0.0, 0.4]],
        )
        .unwrap();
        let fast = weights_3d(&[&a, &b], 1e-9).unwrap();
        let general = weights_general(&[&a, &b], 1e-9).unwrap();
        for (f, g) in fast.iter().zip(&general) {
            assert!((DMatrix::from_column_slice(3, 3, f.as_slice()) - g).amax() < 1e-12);
        }
        assert!((fast[0] + fast[1] - Matrix3::identity()).amax() < 1e-12);
    }

    #[test]
    fn fixed_size_fusion_matches_the_general_combination() {
        let sets: Vec<Zonotope> = (0..3)
            .map(|i| {
                let s = i as f64;
                Zonotope::from_columns(
                    &[0.1 * s, -0.2 * s, 10.0 + s],
                    &[
                        &[1.0 + s, 0.2, 0.0],
                        &[0.0, 1.0, 0.3 * s],
                        &[0.1, -0.4, 2.0],
                        &[0.3, 0.3, -0.1 * s],
                    ],
                )
                .unwrap()
            })
            .collect();
        let sets: Vec<&Zonotope> = sets.iter().collect();
        let fast = matrix_weighted_3d(&sets, 1e-6).unwrap();
        let mut weights = weights_general(&sets, 1e-6).unwrap();
        weights[2] = DMatrix::identity(3, 3) - &weights[0] - &weights[1];
        let general = combine(&sets, |i, src, dst| {
            let v = &weights[i] * DVector::from_column_slice(src);
            dst.copy_from_slice(v.as_slice());
        })
        .unwrap();
        assert!((fast.center() - general.center()).amax() < 1e-12);
        assert!((fast.generators() - general.generators()).amax() < 1e-12);
    }

    #[test]
    fn point_input_is_returned_as_is() {
        let p = Zonotope::point(dvector![1.0, 2.0]).unwrap();
        let f = fuse(
            &[rect(1.0, 2.0, 1.0, 1.0), p.clone()],
            &FusionOptions::default(),
        )
        .unwrap();
        assert_eq!(f.from, FusedFrom::Input(1));
        assert_eq!(f.set, p);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(fuse::<Zonotope>(&[], &FusionOptions::default()).is_err());
        let one = Zonotope::from_box(dvector![0.0], &dvector![1.0]).unwrap();
        assert!(fuse(&[one.clone(), one], &FusionOptions::default()).is_err());
        let a = rect(0.0, 0.0, 1.0, 1.0);
        let bad = FusionOptions {
            weights: FusionWeights::Matrix { epsilon: 0.0 },
            max_order: None,
        };
        assert!(fuse(&[a.clone(), a.clone()], &bad).is_err());
        let a3 = Zonotope::from_box(dvector![0.0, 0.0, 0.0], &dvector![1.0, 1.0, 1.0]).unwrap();
        assert!(fuse(&[a, a3], &FusionOptions::default()).is_err());
    }
}
