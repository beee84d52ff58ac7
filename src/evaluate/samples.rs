//! Published estimates matched to the true actors they are of, and what each one's sets say of
//! its actor: the facts `evaluate` sums up and `render` plots.
//!
//! A published object is matched to the actor most of its fused sources report (the truth
//! names the road user of every CAM and CPM object; the first of equals): what its set was
//! made of. One whose sources report different actors is counted as mixed. Only objects
//! published at a truth step's instant are matched (a final flush between steps has no truth).

use std::collections::BTreeMap;

use nalgebra::DVector;
use v2xgw_estimator::Zonotope;
use v2xgw_sim::truth::{TruthRoadUser, TruthStep};

use super::published::{PublishedObject, PublishedSet, PublishedSource};

/// Whose estimates a row holds, in the order rows are reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Row {
    /// The published (fused) objects.
    Fused,
    /// The ego's own perception.
    Local,
    /// A sender's track, by station id.
    Station(u32),
}

impl Row {
    /// The row of a source's own estimates.
    pub fn of(source: &PublishedSource) -> Self {
        if source.local {
            Row::Local
        } else {
            Row::Station(source.station_id)
        }
    }
}

impl std::fmt::Display for Row {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Row::Fused => f.write_str("fused"),
            Row::Local => f.write_str("local"),
            Row::Station(id) => write!(f, "{id}"),
        }
    }
}

/// Who each (station, object id) of a CPM is, from the truth's messages up to a step: a
/// track outlives the message that last reported its object (lost messages, slower senders).
#[derive(Default)]
struct Reported(BTreeMap<(u32, u16), String>);

impl Reported {
    /// Takes in `step`'s messages.
    fn learn(&mut self, step: &TruthStep) {
        for message in &step.messages {
            for object in &message.objects {
                self.0.insert(
                    (message.station_id, object.object_id),
                    object.road_user.clone(),
                );
            }
        }
    }

    /// The road user of `source` at `step`.
    fn road_user<'a>(
        &self,
        step: &'a TruthStep,
        source: &PublishedSource,
    ) -> Option<&'a TruthRoadUser> {
        match source.object_id {
            None => step.reported_road_user(source.station_id, None),
            Some(id) => step.road_user(self.0.get(&(source.station_id, id))?),
        }
    }
}

/// One estimate of an actor at a truth step: a published object's fused sets, or one of its
/// sources' own (`[outputs] per_source_sets`).
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// The actor, as the truth has it at the step.
    pub actor: &'a TruthRoadUser,
    /// Whose estimate it is.
    pub row: Row,
    /// Index of the truth step.
    pub step: usize,
    /// Time since the first truth step, s.
    pub t_s: f64,
    /// The state set [east, north, speed].
    pub state: &'a PublishedSet,
    /// The occupancy set.
    pub occupancy: &'a PublishedSet,
    /// The published object's fused id.
    pub fused_id: u64,
    /// Whether the ego's own perception is among its sources (for a source's sample: whether
    /// it is the ego's own perception).
    pub local: bool,
}

/// What a sample's sets say of its actor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// The state set holds the true [east, north, speed].
    pub state_contained: bool,
    /// The occupancy set holds the true footprint's four corners.
    pub occupancy_contained: bool,
    /// The largest distance of the true centre outside the state set's position polygon or of
    /// a footprint corner outside the occupancy polygon, m (0 without a miss).
    pub miss_m: f64,
    /// How far the true speed lies outside the state set's speed range, m/s (0 inside).
    pub speed_miss_mps: f64,
    /// Distance of the state set's centre from the true centre, m.
    pub centre_error_m: f64,
    /// Area of the occupancy polygon, m^2.
    pub area_m2: f64,
}

impl Sample<'_> {
    /// Its sets against its actor's true state and footprint.
    pub fn verdict(&self) -> Verdict {
        let user = self.actor;
        let truth_state = DVector::from_vec(vec![user.east_m, user.north_m, user.speed_mps]);
        let state = self.state.zonotope();
        let state_contained = state
            .as_ref()
            .is_some_and(|z| z.contains(&truth_state).unwrap_or(false));
        let speed_miss_mps = state.map_or(0.0, |z| {
            let hull = z.interval_hull();
            match (hull.lo.get(2), hull.hi.get(2)) {
                (Some(lo), Some(hi)) => (lo - user.speed_mps).max(user.speed_mps - hi).max(0.0),
                _ => 0.0,
            }
        });
        let footprint = user.corners();
        let holds = |z: &Zonotope| {
            footprint
                .iter()
                .all(|p| z.contains(&DVector::from_row_slice(p)).unwrap_or(false))
        };
        let occupancy_contained = self.occupancy.zonotope().is_some_and(|z| holds(&z));
        let miss_m = footprint
            .iter()
            .map(|p| self.occupancy.distance_m(*p))
            .fold(self.state.distance_m([user.east_m, user.north_m]), f64::max);
        let centre = &self.state.centre;
        let centre_error_m = (centre.first().copied().unwrap_or(f64::NAN) - user.east_m)
            .hypot(centre.get(1).copied().unwrap_or(f64::NAN) - user.north_m);
        Verdict {
            state_contained,
            occupancy_contained,
            miss_m,
            speed_miss_mps,
            centre_error_m,
            area_m2: self.occupancy.area_m2(),
        }
    }
}

/// Published estimates matched to their actors.
#[derive(Debug, Clone)]
pub struct Matched<'a> {
    /// Every estimate of a known actor, in publication order: per published object its fused
    /// sample, then its sources' own.
    pub samples: Vec<Sample<'a>>,
    /// Published objects whose sources report different actors.
    pub mixed: usize,
    /// Published objects at truth instants none of whose fused sources the truth names.
    pub unmatched: usize,
}

/// Matches `published` to the actors of `truth`. Objects with a fused source sent by a
/// station of `excluded` (a sender known to be faulty, say) give no fused sample, and those
/// stations' own estimates no samples.
pub fn match_published<'a>(
    truth: &'a [TruthStep],
    published: &'a [PublishedObject],
    excluded: &[u32],
) -> Matched<'a> {
    let step_at: BTreeMap<u64, usize> = truth
        .iter()
        .enumerate()
        .map(|(i, s)| (s.timestamp_its_ms, i))
        .collect();
    let start_ms = truth.first().map_or(0.0, |s| s.timestamp_its_ms as f64);
    let mut matched = Matched {
        samples: Vec::new(),
        mixed: 0,
        unmatched: 0,
    };
    let mut reported = Reported::default();
    let mut learned = 0;
    let mut published: Vec<&PublishedObject> = published.iter().collect();
    published.sort_by(|a, b| a.time_its_ms.total_cmp(&b.time_its_ms));
    for object in published {
        let Some(&index) = step_at.get(&(object.time_its_ms as u64)) else {
            continue;
        };
        while learned <= index {
            reported.learn(&truth[learned]);
            learned += 1;
        }
        let step = &truth[index];
        let users: Vec<Option<&TruthRoadUser>> = object
            .sources
            .iter()
            .map(|s| reported.road_user(step, s))
            .collect();
        // The actor most of its fused sources report (the first of equals): what its set was
        // made of (a source left out, say of an ambiguous pairing, may be another actor).
        let named: Vec<&TruthRoadUser> = users
            .iter()
            .zip(&object.sources)
            .filter(|(_, s)| s.fused)
            .filter_map(|(u, _)| *u)
            .collect();
        let count = |u: &TruthRoadUser| named.iter().filter(|v| v.name == u.name).count();
        let Some(actor) = named
            .iter()
            .copied()
            .enumerate()
            .max_by_key(|(i, u)| (count(u), std::cmp::Reverse(*i)))
            .map(|(_, u)| u)
        else {
            matched.unmatched += 1;
            continue;
        };
        if users.iter().any(|u| u.is_none_or(|u| u.name != actor.name)) {
            matched.mixed += 1;
        }
        let t_s = (object.time_its_ms - start_ms) / 1000.0;
        let sample = |actor, row, state, occupancy, local| Sample {
            actor,
            row,
            step: index,
            t_s,
            state,
            occupancy,
            fused_id: object.fused_id,
            local,
        };
        let with_excluded = object
            .sources
            .iter()
            .any(|s| s.fused && excluded.contains(&s.station_id));
        if !with_excluded {
            matched.samples.push(sample(
                actor,
                Row::Fused,
                &object.state_enu,
                &object.occupancy_enu,
                object.sources.iter().any(|s| s.local),
            ));
        }
        for (source, user) in object.sources.iter().zip(&users) {
            let (Some(sets), Some(user)) = (&source.sets, user) else {
                continue;
            };
            if excluded.contains(&source.station_id) {
                continue;
            }
            matched.samples.push(sample(
                user,
                Row::of(source),
                &sets.state_enu,
                &sets.occupancy_enu,
                source.local,
            ));
        }
    }
    matched
}
