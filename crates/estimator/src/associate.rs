//! Association: which estimates (one per (source, object) track, at a common time) belong to
//! the same road user.
//!
//! Two estimates of one road user both contain its true state, so their state sets intersect.
//! Estimates are grouped by state-set intersection (the LP of [`crate::intersect`]):
//! * two objects of the same source are never in one group (a sender does not report one road
//!   user twice);
//! * every pair in a group intersects;
//! * a connected set of mutually intersecting estimates from distinct sources is never split;
//! * chains (A meets B, B meets C, A misses C) are resolved deterministically: candidate
//!   pairs are merged in order of increasing margin t* (then by key), and a merge happens only
//!   when the two groups have no source in common and every cross pair intersects;
//! * a group keeps a stable fused id across time: the id most of its members had at the
//!   previous step, if still free.

use std::collections::{BTreeMap, HashSet};

use crate::candidates::{overlapping_pairs, PlaneBox};
use crate::error::{EstimatorError, Result};
use crate::intersect::intersects;
use crate::lp::MARGIN_TOLERANCE;
use crate::track::TrackKey;
use crate::zonotope::Zonotope;

/// One estimate to associate: its track key and its state set at the common time.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Which (source, object) track it comes from.
    pub key: TrackKey,
    /// The state set at the common time.
    pub set: Zonotope,
}

/// A group of estimates taken to be one road user.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Group {
    /// Fused id, stable across calls of [`Associator::associate`].
    pub id: u64,
    /// Indices into the estimates passed in, sorted by key.
    pub members: Vec<usize>,
}

/// Result of one association step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Association {
    /// The groups, ordered by their smallest member key.
    pub groups: Vec<Group>,
    /// Pairs tested (different sources, compatible, position hulls overlapping).
    pub pairs_tested: usize,
    /// Pairs decided by a pre-check (interval hull, centre direction, least norm), without
    /// the exact test.
    pub decided_by_precheck: usize,
    /// Per estimate (index), the estimates of other sources it is compatible with and whose
    /// state sets it meets, whether grouped with them or not.
    pub neighbours: Vec<Vec<usize>>,
}

/// Keeps the fused ids between steps.
#[derive(Debug, Clone, Default)]
pub struct Associator {
    next_id: u64,
    last: BTreeMap<TrackKey, u64>,
}

impl Associator {
    /// A new associator; fused ids start at 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Groups `estimates` (all at one common time, distinct keys) and assigns fused ids.
    pub fn associate(&mut self, estimates: &[Estimate]) -> Result<Association> {
        self.associate_with(estimates, |_, _| true)
    }

    /// As [`Associator::associate`], but estimates `a` and `b` (indices) are never grouped
    /// unless `compatible(a, b)`: the caller's other necessary conditions for one road user,
    /// e.g. intersecting size or heading bounds. Like the state sets, such bounds of one road
    /// user always meet, so a sound condition never splits a true group.
    pub fn associate_with(
        &mut self,
        estimates: &[Estimate],
        compatible: impl Fn(usize, usize) -> bool,
    ) -> Result<Association> {
        let Grouping {
            members,
            pairs_tested,
            decided_by_precheck,
            neighbours,
        } = group(estimates, &compatible)?;
        // Id assignment: larger groups first, then by smallest key, so the result does not
        // depend on the order of the input.
        let mut order: Vec<usize> = (0..members.len()).collect();
        order.sort_by(|&a, &b| {
            members[b].len().cmp(&members[a].len()).then(
                estimates[members[a][0]]
                    .key
                    .cmp(&estimates[members[b][0]].key),
            )
        });
        let mut ids = vec![0u64; members.len()];
        let mut taken = HashSet::new();
        for g in order {
            let mut votes: BTreeMap<u64, usize> = BTreeMap::new();
            for &i in &members[g] {
                if let Some(&id) = self.last.get(&estimates[i].key) {
                    *votes.entry(id).or_default() += 1;
                }
            }
            // Most votes, then smallest id, among ids not yet given out this step.
            let reuse = votes
                .iter()
                .filter(|(id, _)| !taken.contains(*id))
                .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
                .map(|(id, _)| *id);
            let id = match reuse {
                Some(id) => id,
                None => {
                    let id = self.next_id;
                    self.next_id += 1;
                    id
                }
            };
            taken.insert(id);
            ids[g] = id;
        }
        self.last.clear();
        for (g, m) in members.iter().enumerate() {
            for &i in m {
                self.last.insert(estimates[i].key, ids[g]);
            }
        }
        let groups = members
            .into_iter()
            .zip(ids)
            .map(|(members, id)| Group { id, members })
            .collect();
        Ok(Association {
            groups,
            pairs_tested,
            decided_by_precheck,
            neighbours,
        })
    }
}

/// What [`group`] found.
struct Grouping {
    /// The groups: member indices sorted by key, groups by smallest key.
    members: Vec<Vec<usize>>,
    pairs_tested: usize,
    decided_by_precheck: usize,
    neighbours: Vec<Vec<usize>>,
}

/// Groups estimates by state-set intersection (rules in the module docs), skipping pairs that
/// are not `compatible`.
fn group(estimates: &[Estimate], compatible: &dyn Fn(usize, usize) -> bool) -> Result<Grouping> {
    let n = estimates.len();
    let mut by_key: Vec<usize> = (0..n).collect();
    by_key.sort_by_key(|&i| estimates[i].key);
    if by_key
        .windows(2)
        .any(|w| estimates[w[0]].key == estimates[w[1]].key)
    {
        return Err(EstimatorError::InvalidParameter {
            name: "estimates",
            reason: "track keys must be distinct",
        });
    }
    // Rank of each estimate in key order: ties between margins break on ranks.
    let mut rank = vec![0usize; n];
    for (r, &i) in by_key.iter().enumerate() {
        rank[i] = r;
    }
    // Only pairs whose position hulls overlap can intersect (the broad phase); the hulls are
    // widened by the tolerance `intersects` accepts, so that no pair it would call
    // intersecting is left out.
    let boxes: Vec<PlaneBox> = estimates.iter().map(|e| position_box(&e.set)).collect();
    let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut edges: Vec<(f64, usize, usize)> = Vec::new();
    let (mut tested, mut prechecked) = (0, 0);
    for (a, b) in overlapping_pairs(&boxes) {
        if estimates[a].key.source == estimates[b].key.source || !compatible(a, b) {
            continue;
        }
        let r = intersects(&estimates[a].set, &estimates[b].set)?;
        tested += 1;
        if r.decided_by.is_precheck() {
            prechecked += 1;
        }
        if r.intersects {
            neighbours[a].push(b);
            neighbours[b].push(a);
            let (lo, hi) = if rank[a] < rank[b] { (a, b) } else { (b, a) };
            edges.push((r.margin, lo, hi));
        }
    }
    for list in &mut neighbours {
        list.sort_unstable();
    }
    let meets = |i: usize, j: usize| neighbours[i].binary_search(&j).is_ok();
    edges.sort_by(|x, y| {
        x.0.total_cmp(&y.0)
            .then(rank[x.1].cmp(&rank[y.1]))
            .then(rank[x.2].cmp(&rank[y.2]))
    });
    // Union of groups under the clique and distinct-source constraints.
    let mut group_of: Vec<usize> = (0..n).collect();
    let mut members: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    for (_, a, b) in edges {
        let (ga, gb) = (group_of[a], group_of[b]);
        if ga == gb {
            continue;
        }
        let sources_clash = members[ga].iter().any(|&i| {
            members[gb]
                .iter()
                .any(|&j| estimates[i].key.source == estimates[j].key.source)
        });
        let all_meet = members[ga]
            .iter()
            .all(|&i| members[gb].iter().all(|&j| meets(i, j)));
        if sources_clash || !all_meet {
            continue;
        }
        let moved = std::mem::take(&mut members[gb]);
        for &j in &moved {
            group_of[j] = ga;
        }
        members[ga].extend(moved);
    }
    let mut groups: Vec<Vec<usize>> = members.into_iter().filter(|m| !m.is_empty()).collect();
    for m in &mut groups {
        m.sort_by_key(|&i| rank[i]);
    }
    groups.sort_by_key(|m| rank[m[0]]);
    Ok(Grouping {
        members: groups,
        pairs_tested: tested,
        decided_by_precheck: prechecked,
        neighbours,
    })
}

/// The interval hull of `set` over its first two coordinates (unbounded where it has fewer),
/// each half-width widened by the tolerance [`intersects`] accepts and a relative 1e-9 more
/// for rounding.
fn position_box(set: &Zonotope) -> PlaneBox {
    let widen = (1.0 + MARGIN_TOLERANCE) * (1.0 + 1e-9);
    let (c, r) = (set.center(), set.radius_box());
    let (mut lo, mut hi) = ([f64::NEG_INFINITY; 2], [f64::INFINITY; 2]);
    for k in 0..c.len().min(2) {
        lo[k] = c[k] - r[k] * widen;
        hi[k] = c[k] + r[k] * widen;
    }
    PlaneBox { lo, hi }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dvector;

    fn est(source: u64, object: u64, x: f64, y: f64, r: f64) -> Estimate {
        Estimate {
            key: TrackKey { source, object },
            set: Zonotope::from_box(dvector![x, y, 1.0], &dvector![r, r, 0.5]).unwrap(),
        }
    }

    fn keys(a: &Association, estimates: &[Estimate]) -> Vec<Vec<(u64, u64)>> {
        a.groups
            .iter()
            .map(|g| {
                g.members
                    .iter()
                    .map(|&i| (estimates[i].key.source, estimates[i].key.object))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn incompatible_estimates_are_never_grouped_even_when_their_sets_meet() {
        let e = vec![
            est(1, 1, 0.0, 0.0, 1.0),
            est(2, 1, 0.5, 0.0, 1.0),
            est(3, 1, 0.2, 0.1, 1.0),
        ];
        let all = Associator::new().associate(&e).unwrap();
        assert_eq!(keys(&all, &e), vec![vec![(1, 1), (2, 1), (3, 1)]]);
        // Estimate 1 (source 2) is, say, a different size: it stays alone, the others meet.
        let a = Associator::new()
            .associate_with(&e, |i, j| i != 1 && j != 1)
            .unwrap();
        assert_eq!(keys(&a, &e), vec![vec![(1, 1), (3, 1)], vec![(2, 1)]]);
    }

    #[test]
    fn overlapping_estimates_of_different_sources_form_one_group() {
        let e = vec![
            est(1, 7, 0.0, 0.0, 1.0),
            est(2, 3, 0.5, 0.0, 1.0),
            est(3, 1, 0.2, 0.4, 1.0),
        ];
        let a = Associator::new().associate(&e).unwrap();
        assert_eq!(keys(&a, &e), vec![vec![(1, 7), (2, 3), (3, 1)]]);
        assert_eq!(a.pairs_tested, 3);
    }

    #[test]
    fn same_source_objects_are_never_merged() {
        // Two objects of source 1 overlap each other and a third estimate from source 2; the
        // closer one (smaller margin) gets it.
        let e = vec![
            est(1, 1, 0.0, 0.0, 1.0),
            est(1, 2, 1.0, 0.0, 1.0),
            est(2, 1, 0.9, 0.0, 1.0),
        ];
        let a = Associator::new().associate(&e).unwrap();
        assert_eq!(keys(&a, &e), vec![vec![(1, 1)], vec![(1, 2), (2, 1)]]);
        assert_eq!(a.pairs_tested, 2);
    }

    #[test]
    fn chains_are_split_deterministically_whatever_the_input_order() {
        // A meets B, B meets C, A misses C. B is closer to C.
        let a = est(1, 1, 0.0, 0.0, 1.0);
        let b = est(2, 1, 1.9, 0.0, 1.0);
        let c = est(3, 1, 3.0, 0.0, 1.0);
        let e1 = vec![a.clone(), b.clone(), c.clone()];
        let e2 = vec![c, a, b];
        let r1 = Associator::new().associate(&e1).unwrap();
        let r2 = Associator::new().associate(&e2).unwrap();
        let expected = vec![vec![(1, 1)], vec![(2, 1), (3, 1)]];
        assert_eq!(keys(&r1, &e1), expected);
        assert_eq!(keys(&r2, &e2), expected);
    }

    #[test]
    fn fused_ids_are_stable_across_steps() {
        let mut assoc = Associator::new();
        let step1 = vec![
            est(1, 1, 0.0, 0.0, 1.0),
            est(2, 1, 0.5, 0.0, 1.0),
            est(1, 2, 10.0, 0.0, 1.0),
        ];
        let r1 = assoc.associate(&step1).unwrap();
        let id_of = |r: &Association, e: &[Estimate], key: (u64, u64)| {
            r.groups
                .iter()
                .find(|g| {
                    g.members
                        .iter()
                        .any(|&i| (e[i].key.source, e[i].key.object) == key)
                })
                .map(|g| g.id)
                .unwrap()
        };
        let (pair, single) = (id_of(&r1, &step1, (1, 1)), id_of(&r1, &step1, (1, 2)));
        assert_ne!(pair, single);
        // Next step: a third source joins the pair, the single object moves, order changes.
        let step2 = vec![
            est(1, 2, 11.0, 0.0, 1.0),
            est(3, 9, 0.2, 0.0, 1.0),
            est(2, 1, 0.6, 0.0, 1.0),
            est(1, 1, 0.1, 0.0, 1.0),
        ];
        let r2 = assoc.associate(&step2).unwrap();
        assert_eq!(id_of(&r2, &step2, (3, 9)), pair);
        assert_eq!(id_of(&r2, &step2, (1, 2)), single);
        // A new road user gets a fresh id.
        let step3 = vec![est(4, 4, 50.0, 0.0, 1.0)];
        let r3 = assoc.associate(&step3).unwrap();
        assert!(r3.groups[0].id != pair && r3.groups[0].id != single);
    }

    #[test]
    fn duplicate_keys_are_errors() {
        let e = vec![est(1, 1, 0.0, 0.0, 1.0), est(1, 1, 5.0, 0.0, 1.0)];
        assert!(Associator::new().associate(&e).is_err());
    }
}
