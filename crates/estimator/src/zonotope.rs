//! The zonotope <c, G> = { c + G b : b in [-1, 1]^e } and its closed-form operations:
//! Minkowski sum, linear map, translation, projection, interval hull, support function and
//! F-radius. Geometry (area, volume, vertices), containment and order reduction live in their
//! own modules as further `impl Zonotope` blocks.

use std::sync::OnceLock;

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use crate::error::{check_dim, check_finite, EstimatorError, Result};

/// A zonotope <c, G>: centre `c` (n) and generator matrix `G` (n x e), one generator per column.
/// Units are those of the state it bounds (for the road-user state: m, m, m/s).
///
/// The fields are private so that every zonotope is finite and has matching dimensions, and
/// immutable, so that the cached Gram matrix G G^T stays that of `G`.
#[derive(Clone)]
pub struct Zonotope {
    c: DVector<f64>,
    g: DMatrix<f64>,
    /// G G^T (n x n), computed on first use by the intersection pre-check.
    gram: OnceLock<DMatrix<f64>>,
}

/// Equality of the sets' descriptions (c and G); the cache does not count.
impl PartialEq for Zonotope {
    fn eq(&self, other: &Self) -> bool {
        self.c == other.c && self.g == other.g
    }
}

/// c and G, as the derived implementation printed them before the cache.
impl std::fmt::Debug for Zonotope {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Zonotope")
            .field("c", &self.c)
            .field("g", &self.g)
            .finish()
    }
}

/// The interval hull of a set: the smallest axis-aligned box [lo, hi] containing it.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalHull {
    /// Lower corner, per coordinate.
    pub lo: DVector<f64>,
    /// Upper corner, per coordinate.
    pub hi: DVector<f64>,
}

impl IntervalHull {
    /// True when the two boxes have no point in common (some coordinate's intervals are apart).
    pub fn is_disjoint(&self, other: &IntervalHull) -> bool {
        self.lo
            .iter()
            .zip(self.hi.iter())
            .zip(other.lo.iter().zip(other.hi.iter()))
            .any(|((alo, ahi), (blo, bhi))| ahi < blo || bhi < alo)
    }

    /// Euclidean distance between the two boxes over the coordinates `coords` (0 where they
    /// overlap there).
    pub fn distance_over(&self, other: &IntervalHull, coords: &[usize]) -> f64 {
        coords
            .iter()
            .map(|&i| {
                let gap = (other.lo[i] - self.hi[i])
                    .max(self.lo[i] - other.hi[i])
                    .max(0.0);
                gap * gap
            })
            .sum::<f64>()
            .sqrt()
    }
}

impl Zonotope {
    /// Builds <c, G>. Fails when `G` does not have as many rows as `c` or when any entry is
    /// not finite.
    pub fn new(c: DVector<f64>, g: DMatrix<f64>) -> Result<Self> {
        check_dim("Zonotope::new (rows of G)", c.len(), g.nrows())?;
        if c.is_empty() {
            return Err(EstimatorError::InvalidParameter {
                name: "c",
                reason: "a zonotope needs dimension >= 1",
            });
        }
        check_finite(c.iter(), "zonotope centre")?;
        check_finite(g.iter(), "zonotope generators")?;
        Ok(Self::from_parts(c, g))
    }

    /// Builds a zonotope from a centre and generators given column by column (each of length n).
    pub fn from_columns(c: &[f64], generators: &[&[f64]]) -> Result<Self> {
        let n = c.len();
        let mut g = DMatrix::zeros(n, generators.len());
        for (j, col) in generators.iter().enumerate() {
            check_dim("Zonotope::from_columns (generator length)", n, col.len())?;
            g.column_mut(j).copy_from_slice(col);
        }
        Self::new(DVector::from_column_slice(c), g)
    }

    /// The axis-aligned box with centre `c` and half-widths `radius` (>= 0), as a zonotope
    /// with one generator per non-zero half-width.
    pub fn from_box(c: DVector<f64>, radius: &DVector<f64>) -> Result<Self> {
        check_dim("Zonotope::from_box (radius)", c.len(), radius.len())?;
        check_finite(radius.iter(), "box radius")?;
        if radius.iter().any(|r| *r < 0.0) {
            return Err(EstimatorError::InvalidParameter {
                name: "radius",
                reason: "half-widths must be >= 0",
            });
        }
        let n = c.len();
        let nz: Vec<usize> = (0..n).filter(|&i| radius[i] > 0.0).collect();
        let mut g = DMatrix::zeros(n, nz.len());
        for (j, &i) in nz.iter().enumerate() {
            g[(i, j)] = radius[i];
        }
        Self::new(c, g)
    }

    /// The single point `p`, a zonotope without generators.
    pub fn point(p: DVector<f64>) -> Result<Self> {
        let n = p.len();
        Self::new(p, DMatrix::zeros(n, 0))
    }

    /// Builds without checks; callers guarantee matching dimensions. Results of arithmetic on
    /// finite zonotopes are finite except on overflow, which `checked` catches at the API edge.
    pub(crate) fn from_parts(c: DVector<f64>, g: DMatrix<f64>) -> Self {
        debug_assert_eq!(c.len(), g.nrows());
        Self {
            c,
            g,
            gram: OnceLock::new(),
        }
    }

    /// The Gram matrix G G^T = sum_j g_j g_j^T (n x n), computed once per zonotope (in 2-D
    /// and 3-D by a fixed-size loop over the contiguous generator columns, several times
    /// faster there than the general matrix product).
    pub(crate) fn gram(&self) -> &DMatrix<f64> {
        self.gram.get_or_init(|| match self.dim() {
            2 => gram_fixed::<2>(&self.g),
            3 => gram_fixed::<3>(&self.g),
            _ => &self.g * self.g.transpose(),
        })
    }

    /// Fails with `NonFinite` when an operation overflowed.
    pub(crate) fn checked(self, what: &'static str) -> Result<Self> {
        check_finite(self.c.as_slice().iter().chain(self.g.as_slice()), what)?;
        Ok(self)
    }

    /// The centre c.
    pub fn center(&self) -> &DVector<f64> {
        &self.c
    }

    /// The generator matrix G (n x e).
    pub fn generators(&self) -> &DMatrix<f64> {
        &self.g
    }

    /// The dimension n of the space.
    pub fn dim(&self) -> usize {
        self.c.len()
    }

    /// The number e of generators.
    pub fn num_generators(&self) -> usize {
        self.g.ncols()
    }

    /// The order e / n.
    pub fn order(&self) -> f64 {
        self.num_generators() as f64 / self.dim() as f64
    }

    /// Minkowski sum <c1, G1> (+) <c2, G2> = <c1 + c2, [G1 G2]> (paper, "Zonotopes").
    pub fn minkowski_sum(&self, other: &Zonotope) -> Result<Zonotope> {
        check_dim("minkowski_sum", self.dim(), other.dim())?;
        let c = &self.c + &other.c;
        let g = hcat(&self.g, &other.g);
        Zonotope::from_parts(c, g).checked("minkowski_sum")
    }

    /// Linear map L <c, G> = <L c, L G> (paper, "Zonotopes"). `l` is m x n.
    pub fn linear_map(&self, l: &DMatrix<f64>) -> Result<Zonotope> {
        check_dim("linear_map (columns of L)", self.dim(), l.ncols())?;
        check_finite(l.iter(), "linear_map matrix")?;
        if l.nrows() == 0 {
            return Err(EstimatorError::InvalidParameter {
                name: "l",
                reason: "the image must have dimension >= 1",
            });
        }
        Zonotope::from_parts(l * &self.c, l * &self.g).checked("linear_map")
    }

    /// Translation <c + v, G>.
    pub fn translate(&self, v: &DVector<f64>) -> Result<Zonotope> {
        check_dim("translate", self.dim(), v.len())?;
        check_finite(v.iter(), "translation")?;
        Zonotope::from_parts(&self.c + v, self.g.clone()).checked("translate")
    }

    /// Projection onto the listed coordinates (in that order): the rows `coords` of c and G.
    pub fn project(&self, coords: &[usize]) -> Result<Zonotope> {
        if coords.is_empty() {
            return Err(EstimatorError::Empty { what: "project" });
        }
        if let Some(&bad) = coords.iter().find(|&&i| i >= self.dim()) {
            return Err(EstimatorError::DimensionMismatch {
                what: "project (coordinate index)",
                expected: self.dim(),
                found: bad,
            });
        }
        let c = DVector::from_iterator(coords.len(), coords.iter().map(|&i| self.c[i]));
        let g = self.g.select_rows(coords);
        Ok(Zonotope::from_parts(c, g))
    }

    /// The interval hull: c -/+ sum_j |g_j| coordinate-wise.
    pub fn interval_hull(&self) -> IntervalHull {
        let r = self.radius_box();
        IntervalHull {
            lo: &self.c - &r,
            hi: &self.c + &r,
        }
    }

    /// Half-widths of the interval hull: sum_j |g_j| per coordinate.
    pub(crate) fn radius_box(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.dim(),
            self.g
                .row_iter()
                .map(|row| row.iter().map(|v| v.abs()).sum()),
        )
    }

    /// Support function rho(d) = max_{x in Z} d^T x = d^T c + sum_j |d^T g_j|.
    pub fn support(&self, d: &DVector<f64>) -> Result<f64> {
        check_dim("support (direction)", self.dim(), d.len())?;
        check_finite(d.iter(), "support direction")?;
        Ok(d.dot(&self.c) + self.half_width_along(d.as_slice()))
    }

    /// sum_j |d^T g_j|: the half-width of the zonotope along `d` (d not normalised).
    pub(crate) fn half_width_along(&self, d: &[f64]) -> f64 {
        // Column-major storage: each chunk of n values is one generator.
        self.g
            .as_slice()
            .chunks_exact(self.dim())
            .map(|g| g.iter().zip(d).map(|(a, b)| a * b).sum::<f64>().abs())
            .sum()
    }

    /// F-radius: the Frobenius norm ||G||_F, the size measure the strip gain minimises.
    pub fn f_radius(&self) -> f64 {
        self.g.norm()
    }
}

/// G G^T for a G with `N` rows.
fn gram_fixed<const N: usize>(g: &DMatrix<f64>) -> DMatrix<f64> {
    let gram = g
        .as_slice()
        .chunks_exact(N)
        .map(SVector::<f64, N>::from_column_slice)
        .fold(SMatrix::<f64, N, N>::zeros(), |m, c| m + c * c.transpose());
    DMatrix::from_column_slice(N, N, gram.as_slice())
}

/// Horizontal concatenation [a b] of two matrices with the same number of rows.
pub(crate) fn hcat(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut g = DMatrix::zeros(a.nrows(), a.ncols() + b.ncols());
    g.columns_mut(0, a.ncols()).copy_from(a);
    g.columns_mut(a.ncols(), b.ncols()).copy_from(b);
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;
    use nalgebra::dvector;

    #[test]
    fn the_gram_cache_is_g_g_transpose_and_invisible_to_eq_and_debug() {
        let z = Zonotope::from_columns(&[1.0, 2.0], &[&[1.0, 2.0], &[3.0, -1.0]]).unwrap();
        let fresh = z.clone();
        assert_eq!(z.gram(), &dmatrix![10.0, -1.0; -1.0, 5.0]);
        // One has its Gram matrix cached, the other not: still equal, printed alike.
        assert_eq!(z, fresh);
        assert_eq!(format!("{z:?}"), format!("{fresh:?}"));
        assert_eq!(z.clone().gram(), z.gram());
        // The fixed-size (2-D, 3-D) and general paths agree with the matrix product.
        for n in 1..=4 {
            let g = DMatrix::from_fn(n, 7, |i, j| (i as f64 + 1.0) * (j as f64 - 3.0));
            let z = Zonotope::new(DVector::zeros(n), g.clone()).unwrap();
            assert!((z.gram() - &g * g.transpose()).amax() < 1e-12, "{n}-D");
        }
    }

    /// The 2-D zonotope of CORA's unit tests `test_zonotope_interval.m`,
    /// `test_zonotope_volume.m` and `test_zonotope_mtimes.m` (TUMcps/CORA, directory
    /// `unitTests/contSet/zonotope/`, by M. Althoff and M. Wetzlinger): c = (-4, 1),
    /// G = [[-3, -2, -1], [2, 3, 4]] (CORA writes it `zonotope([-4, -3, -2, -1; 1, 2, 3, 4])`).
    fn issue_example() -> Zonotope {
        Zonotope::new(
            dvector![-4.0, 1.0],
            dmatrix![-3.0, -2.0, -1.0; 2.0, 3.0, 4.0],
        )
        .unwrap()
    }

    #[test]
    fn the_distance_between_boxes_counts_only_their_gaps() {
        let a = IntervalHull {
            lo: DVector::from_vec(vec![0.0, 0.0, 0.0]),
            hi: DVector::from_vec(vec![1.0, 1.0, 1.0]),
        };
        let b = IntervalHull {
            lo: DVector::from_vec(vec![4.0, 5.0, -9.0]),
            hi: DVector::from_vec(vec![6.0, 6.0, 9.0]),
        };
        assert_eq!(a.distance_over(&b, &[0, 1]), 5.0);
        assert_eq!(b.distance_over(&a, &[0, 1]), 5.0);
        assert_eq!(a.distance_over(&b, &[2]), 0.0);
    }

    #[test]
    fn interval_hull_of_issue_example_is_published_box() {
        // CORA test_zonotope_interval.m: true_lb = [-10; -8], true_ub = [2; 10].
        let h = issue_example().interval_hull();
        assert_eq!(h.lo, dvector![-10.0, -8.0]);
        assert_eq!(h.hi, dvector![2.0, 10.0]);
        assert_eq!(issue_example().order(), 1.5);
        assert_eq!(issue_example().num_generators(), 3);
    }

    #[test]
    fn linear_map_of_issue_example_is_published_zonotope() {
        // CORA test_zonotope_mtimes.m: M = [-1 2; 3 -4] gives
        // zonotope([6; -16], [7, 8, 9; -17, -18, -19]); scaling by 2 gives
        // zonotope([-8; 2], [-6 -4 -2; 4 6 8]).
        let m = issue_example()
            .linear_map(&dmatrix![-1.0, 2.0; 3.0, -4.0])
            .unwrap();
        assert_eq!(m.center(), &dvector![6.0, -16.0]);
        assert_eq!(
            m.generators(),
            &dmatrix![7.0, 8.0, 9.0; -17.0, -18.0, -19.0]
        );
        let twice = issue_example()
            .linear_map(&dmatrix![2.0, 0.0; 0.0, 2.0])
            .unwrap();
        assert_eq!(twice.center(), &dvector![-8.0, 2.0]);
        assert_eq!(
            twice.generators(),
            &dmatrix![-6.0, -4.0, -2.0; 4.0, 6.0, 8.0]
        );
    }

    #[test]
    fn support_of_published_example_matches_cora() {
        // CORA unitTests/contSet/zonotope/test_zonotope_supportFunc.m (M. Wetzlinger,
        // V. Gassmann, 2021): c = [2; 1], G = [4 2 -2; 1 3 7]; supportFunc along [1;0] is
        // 10, along [-1;0] 6, along [0;1] 12, along [0;-1] 10.
        let z = Zonotope::new(dvector![2.0, 1.0], dmatrix![4.0, 2.0, -2.0; 1.0, 3.0, 7.0]).unwrap();
        assert_eq!(z.support(&dvector![1.0, 0.0]).unwrap(), 10.0);
        assert_eq!(z.support(&dvector![-1.0, 0.0]).unwrap(), 6.0);
        assert_eq!(z.support(&dvector![0.0, 1.0]).unwrap(), 12.0);
        assert_eq!(z.support(&dvector![0.0, -1.0]).unwrap(), 10.0);
        // The same test's support vectors along [1;1], [-1;1], [-1;-1] are (6, 12),
        // (-2, 10) and (-2, -10): the support values are their projections.
        assert_eq!(z.support(&dvector![1.0, 1.0]).unwrap(), 6.0 + 12.0);
        assert_eq!(z.support(&dvector![-1.0, 1.0]).unwrap(), 2.0 + 10.0);
        assert_eq!(z.support(&dvector![-1.0, -1.0]).unwrap(), 2.0 + 10.0);
    }

    #[test]
    fn minkowski_sum_adds_centres_and_stacks_generators() {
        let a = Zonotope::from_columns(&[1.0, 2.0], &[&[1.0, 0.0]]).unwrap();
        let b = Zonotope::from_columns(&[-1.0, 1.0], &[&[0.0, 2.0], &[1.0, 1.0]]).unwrap();
        let s = a.minkowski_sum(&b).unwrap();
        assert_eq!(s.center(), &dvector![0.0, 3.0]);
        assert_eq!(s.generators(), &dmatrix![1.0, 0.0, 1.0; 0.0, 2.0, 1.0]);
    }

    #[test]
    fn linear_map_maps_centre_and_generators() {
        let z = issue_example();
        let l = dmatrix![0.0, 1.0; 2.0, 0.0; 1.0, 1.0];
        let m = z.linear_map(&l).unwrap();
        assert_eq!(m.center(), &dvector![1.0, -8.0, -3.0]);
        assert_eq!(
            m.generators().column(0),
            dvector![2.0, -6.0, -1.0].column(0)
        );
    }

    #[test]
    fn translate_and_project_pick_the_right_rows() {
        let z = Zonotope::from_columns(&[1.0, 2.0, 3.0], &[&[1.0, 2.0, 3.0]]).unwrap();
        let t = z.translate(&dvector![1.0, 1.0, 1.0]).unwrap();
        assert_eq!(t.center(), &dvector![2.0, 3.0, 4.0]);
        let p = t.project(&[2, 0]).unwrap();
        assert_eq!(p.center(), &dvector![4.0, 2.0]);
        assert_eq!(p.generators(), &dmatrix![3.0; 1.0]);
        assert!(z.project(&[3]).is_err());
        assert!(z.project(&[]).is_err());
    }

    #[test]
    fn f_radius_is_frobenius_norm() {
        let z = Zonotope::from_columns(&[0.0, 0.0], &[&[3.0, 0.0], &[0.0, 4.0]]).unwrap();
        assert_eq!(z.f_radius(), 5.0);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(Zonotope::new(dvector![f64::NAN], DMatrix::zeros(1, 0)).is_err());
        assert!(Zonotope::new(dvector![0.0], dmatrix![f64::INFINITY]).is_err());
        assert!(Zonotope::new(dvector![0.0, 0.0], DMatrix::zeros(3, 1)).is_err());
        assert!(Zonotope::new(DVector::zeros(0), DMatrix::zeros(0, 0)).is_err());
        assert!(Zonotope::from_box(dvector![0.0], &dvector![-1.0]).is_err());
        let z = issue_example();
        assert!(z.support(&dvector![f64::NAN, 0.0]).is_err());
        assert!(z.linear_map(&DMatrix::identity(3, 3)).is_err());
        assert!(z
            .minkowski_sum(&Zonotope::point(dvector![0.0]).unwrap())
            .is_err());
        // Overflow of a finite input is caught too.
        assert!(z.linear_map(&dmatrix![1e308, 1e308; 0.0, 1.0]).is_err());
    }

    #[test]
    fn disjoint_hulls_are_detected() {
        let a = Zonotope::from_box(dvector![0.0, 0.0], &dvector![1.0, 1.0]).unwrap();
        let b = Zonotope::from_box(dvector![3.0, 0.0], &dvector![1.0, 1.0]).unwrap();
        let c = Zonotope::from_box(dvector![1.5, 0.0], &dvector![1.0, 1.0]).unwrap();
        assert!(a.interval_hull().is_disjoint(&b.interval_hull()));
        assert!(!a.interval_hull().is_disjoint(&c.interval_hull()));
    }
}
