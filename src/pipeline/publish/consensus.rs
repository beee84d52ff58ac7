//! Which members of a group are fused. The association groups tracks whose sets meet
//! pairwise, yet one wrong member (a misread or biased sender) can meet each of the others
//! while missing their common part, and fusing it would cut the truth off. So a group of three
//! or more whose sets share no point is fused without the one member whose absence lets the
//! others agree (a suspect sender's first); when several could be that member, or none, the
//! published set is the box around all of them: never an intersection on the strength of a
//! member that contradicts the others.

use nalgebra::DVector;
use v2xgw_estimator::{all_intersect, Zonotope};

/// What a group's members agree on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Consensus {
    /// Their sets share a point (or there are at most two): fuse them all.
    All,
    /// Member `i` (an index into the group) contradicts the others, who agree: fuse them.
    Without(usize),
    /// No single member's absence settles it: publish the box around them all.
    Hull,
}

/// The consensus of a group's `sets`; `suspect[i]` says whether member `i`'s sender is.
pub fn consensus(sets: &[&Zonotope], suspect: &[bool]) -> Result<Consensus, String> {
    if sets.len() <= 2 || all_intersect(sets).map_err(|e| e.to_string())? {
        return Ok(Consensus::All);
    }
    let mut candidates = Vec::new();
    for i in 0..sets.len() {
        if all_intersect(&without(sets, i)).map_err(|e| e.to_string())? {
            candidates.push(i);
        }
    }
    Ok(match candidates[..] {
        [i] => Consensus::Without(i),
        _ => match candidates.iter().find(|&&i| suspect[i]) {
            Some(&i) => Consensus::Without(i),
            None => Consensus::Hull,
        },
    })
}

/// Every one of `sets` but the `i`-th.
pub fn without<'a>(sets: &[&'a Zonotope], i: usize) -> Vec<&'a Zonotope> {
    let mut rest = sets.to_vec();
    rest.remove(i);
    rest
}

/// The smallest box containing every one of `sets`.
pub fn box_hull(sets: &[&Zonotope]) -> Result<Zonotope, String> {
    let hulls: Vec<_> = sets.iter().map(|z| z.interval_hull()).collect();
    let first = hulls.first().ok_or("box_hull of no set")?;
    let (mut lo, mut hi) = (first.lo.clone(), first.hi.clone());
    for h in &hulls[1..] {
        lo = lo.inf(&h.lo);
        hi = hi.sup(&h.hi);
    }
    let centre: DVector<f64> = (&lo + &hi) / 2.0;
    let radius: DVector<f64> = (&hi - &lo) / 2.0;
    Zonotope::from_box(centre, &radius).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    fn rect(cx: f64, cy: f64, hx: f64, hy: f64) -> Zonotope {
        Zonotope::from_box(dvector![cx, cy], &dvector![hx, hy]).unwrap()
    }

    /// A = [-1, 1]^2, B = [-0.5, 1.5] x [-1, 1], C = [-1, 1] x [-0.5, 1.5] share
    /// [-0.5, 1]^2; W, a thin segment along x + y = -1.2 from (0, -1.2) to (-1.2, 0), meets
    /// each of them but not that common part.
    fn three_and_a_wrong_one() -> Vec<Zonotope> {
        vec![
            rect(0.0, 0.0, 1.0, 1.0),
            rect(0.5, 0.0, 1.0, 1.0),
            rect(0.0, 0.5, 1.0, 1.0),
            Zonotope::new(dvector![-0.6, -0.6], dmatrix![0.6, 0.01; -0.6, 0.01]).unwrap(),
        ]
    }

    #[test]
    fn members_that_share_a_point_are_all_fused() {
        let owned = three_and_a_wrong_one();
        let sets: Vec<&Zonotope> = owned.iter().collect();
        assert_eq!(consensus(&sets[..3], &[false; 3]), Ok(Consensus::All));
        // Two that meet are a consensus whatever else: there is no majority to leave one out.
        assert_eq!(consensus(&sets[2..], &[false; 2]), Ok(Consensus::All));
    }

    #[test]
    fn a_member_that_misses_the_others_common_part_is_left_out_if_it_is_the_suspect() {
        let owned = three_and_a_wrong_one();
        let sets: Vec<&Zonotope> = owned.iter().collect();
        // Without W the others agree; but without B, A, C and W also meet (at (-0.9, -0.3)),
        // and without C so do A, B and W: geometry alone cannot say which one is wrong.
        assert_eq!(consensus(&sets, &[false; 4]), Ok(Consensus::Hull));
        assert_eq!(
            consensus(&sets, &[false, false, false, true]),
            Ok(Consensus::Without(3))
        );
        // A suspect whose absence does not settle it is not left out for its suspicion alone.
        assert_eq!(
            consensus(&sets, &[true, false, false, false]),
            Ok(Consensus::Hull)
        );
    }

    #[test]
    fn the_box_hull_contains_every_set() {
        let owned = three_and_a_wrong_one();
        let sets: Vec<&Zonotope> = owned.iter().collect();
        let hull = box_hull(&sets).unwrap().interval_hull();
        assert_eq!(hull.lo, dvector![-1.21, -1.21]);
        assert_eq!(hull.hi, dvector![1.5, 1.5]);
        assert!(box_hull(&[]).is_err());
    }
}
