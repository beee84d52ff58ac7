//! Association over a rush-hour junction: road users queued on the lanes of two crossing roads,
//! each seen by three sources. The pairs whose intersection is tested must grow linearly with
//! the road users (the broad phase leaves out pairs whose position hulls are apart), and every
//! road user must still come out as one group of its three estimates.

use nalgebra::dvector;
use v2xgw_estimator::associate::{Associator, Estimate};
use v2xgw_estimator::track::TrackKey;
use v2xgw_estimator::zonotope::Zonotope;

/// Sources per road user.
const SOURCES: u64 = 3;

/// The road users' true positions: two roads crossing at the origin, four lanes each 3.5 m
/// apart, a road user every 8 m of every lane (the junction box itself left empty).
fn junction(road_users: usize) -> Vec<[f64; 2]> {
    let per_lane = road_users.div_ceil(8);
    let mut positions = Vec::new();
    for lane in 0..8 {
        let offset = 3.5 * (lane % 4) as f64 - 5.25;
        for slot in 0..per_lane {
            let along = 10.0 + 8.0 * (slot / 2) as f64;
            let along = if slot % 2 == 0 { along } else { -along };
            positions.push(if lane < 4 {
                [along, offset]
            } else {
                [offset, along]
            });
        }
    }
    positions.truncate(road_users);
    positions
}

/// Each source's estimate of each road user: a box of half-width 1.0 m (and 0.3 rad of
/// heading) around a centre up to 0.4 m off the truth: the three of one road user meet, and
/// no two road users' do (lanes are 3.5 m apart).
fn estimates(positions: &[[f64; 2]]) -> Vec<Estimate> {
    let mut estimates = Vec::new();
    for (user, p) in positions.iter().enumerate() {
        for source in 0..SOURCES {
            let phase = (user as f64) * 0.7 + source as f64 * 2.1;
            let centre = dvector![p[0] + 0.4 * phase.sin(), p[1] + 0.4 * phase.cos(), 0.0];
            estimates.push(Estimate {
                key: TrackKey {
                    source,
                    object: user as u64,
                },
                set: Zonotope::from_box(centre, &dvector![1.0, 1.0, 0.3]).expect("a box"),
            });
        }
    }
    estimates
}

#[test]
fn tested_pairs_grow_linearly_over_a_junction_and_every_road_user_is_one_group() {
    let mut per_road_user = Vec::new();
    for road_users in [100, 400, 1600] {
        let estimates = estimates(&junction(road_users));
        let association = Associator::new().associate(&estimates).expect("associates");
        assert_eq!(
            association.groups.len(),
            road_users,
            "{road_users} road users"
        );
        for group in &association.groups {
            let objects: Vec<u64> = group
                .members
                .iter()
                .map(|&i| estimates[i].key.object)
                .collect();
            assert_eq!(
                objects,
                vec![objects[0]; SOURCES as usize],
                "{road_users} road users: a group of one road user's three estimates"
            );
        }
        // Testing every pair of different sources would be 3 n^2 pairs.
        let pairs = association.pairs_tested as f64 / road_users as f64;
        assert!(
            (3.0..=6.0).contains(&pairs),
            "{road_users} road users: {pairs} pairs tested per road user"
        );
        per_road_user.push(pairs);
    }
    assert!(
        per_road_user[2] <= 1.1 * per_road_user[0],
        "pairs per road user for 100, 400, 1600: {per_road_user:?}"
    );
}
