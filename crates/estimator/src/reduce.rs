//! Girard's order reduction (A. Girard, "Reachability of uncertain linear systems using
//! zonotopes", HSCC 2005): keep the generators with the largest ||g||_1 - ||g||_inf and box
//! the rest.

use nalgebra::DMatrix;

use crate::error::{EstimatorError, Result};
use crate::zonotope::Zonotope;

impl Zonotope {
    /// Reduces to at most `order * n` generators, soundly (the result contains `self`).
    ///
    /// The `order * n - n` generators with the largest ||g||_1 - ||g||_inf (the ones a box
    /// would over-approximate worst) are kept; the others are replaced by their interval hull,
    /// the `n` axis-aligned generators diag(sum |g_j|). Zero generators are dropped first.
    /// `order` must be >= 1; order 1 gives the interval hull.
    pub fn reduce_girard(&self, order: usize) -> Result<Zonotope> {
        if order == 0 {
            return Err(EstimatorError::InvalidParameter {
                name: "order",
                reason: "must be >= 1",
            });
        }
        let n = self.dim();
        let g = self.generators();
        let columns = || g.as_slice().chunks_exact(n);
        // One key per non-zero generator, sorting the largest score ||g||_1 - ||g||_inf first
        // and equal scores by column index (a total order, so the kept set is deterministic):
        // the score's bits complemented (a non-negative float orders as its bits) above the
        // index.
        let mut keys: Vec<u128> = Vec::with_capacity(g.ncols());
        keys.extend(
            columns()
                .enumerate()
                .filter(|(_, c)| c.iter().any(|v| *v != 0.0))
                .map(|(j, c)| {
                    let l1: f64 = c.iter().map(|v| v.abs()).sum();
                    let inf = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    (u128::from(!(l1 - inf).to_bits()) << 64) | j as u128
                }),
        );
        let column_of = |key: u128| key as u64 as usize;
        let max_gens = order * n;
        if keys.len() <= max_gens {
            if keys.len() == g.ncols() {
                return Ok(self.clone());
            }
            let mut out = Vec::with_capacity(keys.len() * n);
            for &key in &keys {
                out.extend_from_slice(g.column(column_of(key)).as_slice());
            }
            let out = DMatrix::from_vec(n, keys.len(), out);
            return Ok(Zonotope::from_parts(self.center().clone(), out));
        }
        let keep_count = max_gens - n;
        if keep_count > 0 {
            keys.select_nth_unstable(keep_count - 1);
        }
        let mut kept = vec![false; g.ncols()];
        for &key in &keys[..keep_count] {
            kept[column_of(key)] = true;
        }
        // The kept generators in their order, then the box of the others (zero ones add
        // nothing to it) on the axes where it is not zero.
        let mut out = Vec::with_capacity(max_gens * n);
        let mut boxed = vec![0.0; n];
        for (c, &keep) in columns().zip(&kept) {
            if keep {
                out.extend_from_slice(c);
            } else {
                for (b, v) in boxed.iter_mut().zip(c) {
                    *b += v.abs();
                }
            }
        }
        for (i, &b) in boxed.iter().enumerate().filter(|(_, b)| **b > 0.0) {
            out.extend((0..n).map(|r| if r == i { b } else { 0.0 }));
        }
        let out = DMatrix::from_vec(n, out.len() / n, out);
        Ok(Zonotope::from_parts(self.center().clone(), out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn order_one_gives_interval_hull() {
        let z = Zonotope::new(
            dvector![-4.0, 1.0],
            dmatrix![-3.0, -2.0, -1.0; 2.0, 3.0, 4.0],
        )
        .unwrap();
        let r = z.reduce_girard(1).unwrap();
        assert_eq!(r.generators(), &dmatrix![6.0, 0.0; 0.0, 9.0]);
        assert_eq!(r.interval_hull(), z.interval_hull());
    }

    #[test]
    fn keeps_the_generators_a_box_would_hurt_most() {
        // Scores: (1,1) -> 1, (0.1,0) -> 0, (3,2) -> 2, (0,0.2) -> 0, (0.5,0.4) -> 0.4.
        let z = Zonotope::from_columns(
            &[0.0, 0.0],
            &[
                &[1.0, 1.0],
                &[0.1, 0.0],
                &[3.0, 2.0],
                &[0.0, 0.2],
                &[0.5, 0.4],
            ],
        )
        .unwrap();
        let r = z.reduce_girard(2).unwrap();
        // 4 generators: (1,1), (3,2) kept; box of the rest = diag(0.6, 0.6).
        let expected = dmatrix![1.0, 3.0, 0.6, 0.0; 1.0, 2.0, 0.0, 0.6];
        assert!((r.generators() - expected).amax() < 1e-15);
        assert!(r.area().unwrap() >= z.area().unwrap());
    }

    #[test]
    fn small_zonotopes_are_unchanged_but_zero_generators_dropped() {
        let z = Zonotope::from_columns(&[1.0, 2.0], &[&[1.0, 0.0], &[0.0, 0.0]]).unwrap();
        let r = z.reduce_girard(3).unwrap();
        assert_eq!(r.num_generators(), 1);
        assert_eq!(r.center(), z.center());
        assert!(z.reduce_girard(0).is_err());
    }
}
