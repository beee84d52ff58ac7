//! Point containment in a zonotope: exact facet enumeration in 2-D and 3-D with few
//! generators ([`crate::facets`]), the LP of [`crate::lp`] otherwise.

use nalgebra::DVector;

use crate::error::{check_dim, check_finite, Result};
use crate::facets::exact_scale;
use crate::lp::{scale_bounds, MARGIN_TOLERANCE};
use crate::zonotope::Zonotope;

/// Relative tolerance of the exact tests (points on the boundary count as inside).
const EXACT_TOLERANCE: f64 = 1e-9;

impl Zonotope {
    /// True when `p` lies in the zonotope, boundary included: p in <c, G> iff
    /// t* = min { ||beta||_inf : G beta = p - c } <= 1 (relative tolerance 1e-9 for the exact
    /// 1-D, 2-D and 3-D tests, absolute 1e-6 on the LP's t* otherwise, i.e. above 100
    /// generators in 2-D and 24 in 3-D, and in other dimensions).
    ///
    /// A full-dimensional 2-D or 3-D zonotope is the intersection of the slabs
    /// |nu^T (x - c)| <= sum_j |nu^T g_j| over the normals nu of its facets, which is exact and
    /// fast for few generators; flat ones are handled the same way in coordinates of their
    /// span. More generators and other dimensions use the LP.
    pub fn contains(&self, p: &DVector<f64>) -> Result<bool> {
        check_dim("contains (point)", self.dim(), p.len())?;
        check_finite(p.iter(), "contains point")?;
        let d = p - self.center();
        let g = self.generators();
        if g.nrows() == 1 {
            let r: f64 = g.iter().map(|v| v.abs()).sum();
            return Ok(d[0].abs() <= r * (1.0 + EXACT_TOLERANCE));
        }
        let limit = 1.0 + EXACT_TOLERANCE;
        if let Some(t) = exact_scale(g, &d, limit) {
            return Ok(t <= limit);
        }
        let limit = 1.0 + MARGIN_TOLERANCE;
        Ok(scale_bounds(g, &d, Some(limit))?.0.lower <= limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    fn issue_example() -> Zonotope {
        Zonotope::new(
            dvector![-4.0, 1.0],
            dmatrix![-3.0, -2.0, -1.0; 2.0, 3.0, 4.0],
        )
        .unwrap()
    }

    #[test]
    fn vertices_and_centre_are_inside_and_hull_corners_are_not() {
        let z = issue_example();
        for v in z.vertices_2d().unwrap() {
            assert!(z.contains(&dvector![v[0], v[1]]).unwrap(), "vertex {v:?}");
            // Pushed 1 % outward from the centre, a vertex leaves the set.
            let out = dvector![-4.0 + 1.01 * (v[0] + 4.0), 1.0 + 1.01 * (v[1] - 1.0)];
            assert!(!z.contains(&out).unwrap(), "pushed vertex {out}");
        }
        assert!(z.contains(&dvector![-4.0, 1.0]).unwrap());
        // Hull corner (2, -8) is a vertex (b = (-1, -1, -1)); corner (2, 10) is outside.
        assert!(z.contains(&dvector![2.0, -8.0]).unwrap());
        assert!(!z.contains(&dvector![2.0, 10.0]).unwrap());
    }

    #[test]
    fn flat_zonotopes_are_exact() {
        // A segment in 3-D: from (-1,-1,0) to (1,1,0).
        let z = Zonotope::from_columns(&[0.0; 3], &[&[1.0, 1.0, 0.0]]).unwrap();
        assert!(z.contains(&dvector![0.5, 0.5, 0.0]).unwrap());
        assert!(!z.contains(&dvector![0.5, 0.4, 0.0]).unwrap());
        assert!(!z.contains(&dvector![1.5, 1.5, 0.0]).unwrap());
        // Three generators in the plane z = 0: rank 2, solved in the coordinates of the plane.
        let plane = Zonotope::from_columns(
            &[0.0; 3],
            &[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[1.0, 1.0, 0.0]],
        )
        .unwrap();
        assert!(plane.contains(&dvector![2.0, 1.0, 0.0]).unwrap());
        assert!(!plane.contains(&dvector![2.0, -1.0, 0.0]).unwrap());
        assert!(!plane.contains(&dvector![0.0, 0.0, 0.1]).unwrap());
    }

    #[test]
    fn three_and_four_dimensional_boxes() {
        let b3 = Zonotope::from_box(dvector![0.0, 0.0, 0.0], &dvector![1.0, 2.0, 3.0]).unwrap();
        assert!(b3.contains(&dvector![1.0, -2.0, 3.0]).unwrap());
        assert!(!b3.contains(&dvector![1.0, -2.1, 3.0]).unwrap());
        let b4 = Zonotope::from_box(dvector![0.0, 0.0, 0.0, 1.0], &dvector![1.0, 1.0, 1.0, 1.0])
            .unwrap();
        assert!(b4.contains(&dvector![0.5, -0.5, 0.9, 1.9]).unwrap());
        assert!(!b4.contains(&dvector![0.5, -0.5, 0.9, 2.1]).unwrap());
        let b1 = Zonotope::from_box(dvector![1.0], &dvector![0.5]).unwrap();
        assert!(b1.contains(&dvector![1.5]).unwrap());
        assert!(!b1.contains(&dvector![1.6]).unwrap());
    }

    #[test]
    fn bad_points_are_errors() {
        let z = issue_example();
        assert!(z.contains(&dvector![f64::NAN, 0.0]).is_err());
        assert!(z.contains(&dvector![0.0]).is_err());
    }
}
