//! A CPM v1 sender's readings tried on its report: the frames crate's tests on the report
//! itself, and the one only the pipeline can run, against the other sources' road users
//! (see [`v2xgw_frames::trial`]).

use nalgebra::DVector;
use v2xgw_estimator::{HeadingInterval, Track, Zonotope};
use v2xgw_frames::trial::self_test;
use v2xgw_frames::{Observation, ReadObject};
use v2xgw_its::{ClassKind, ObjectView};

use super::tracks::station_key;
use super::Pipeline;

/// How far back (s) another source's road user is taken from its latest set: beyond, its
/// set widened by its motion bounds tells too little.
const MOST_BEHIND_S: f64 = 1.0;

/// Another source's road user at a report's time: its state set and heading interval.
struct OtherView {
    set: Zonotope,
    heading: HeadingInterval,
}

impl OtherView {
    /// Whether `observation` may meet it: no strip is disjoint from the set, the headings
    /// meet. (A strip that cannot be compared counts as meeting: the test only rules out.)
    fn meets(&self, observation: &Observation) -> bool {
        observation
            .strips
            .iter()
            .all(|s| s.gap(&self.set).map_or(true, |gap| gap <= 0.0))
            && self.heading.intersect(&observation.heading).is_some()
    }
}

impl Pipeline {
    /// Tests station `station_id`'s readings on `object` (of class `class`), read as `read`
    /// and measured at `time_s`, and counts the results. A combination fails where the report
    /// itself contradicts it, or where its set meets none of the other sources' road users
    /// of the class that the cover meets (the station's own, for an object numbered with a
    /// station's id) while another combination's set meets one.
    pub(super) fn test_readings(
        &mut self,
        station_id: u32,
        class: &str,
        object: &ObjectView,
        read: &ReadObject,
        time_s: f64,
        now_ms: f64,
    ) {
        let vehicle = matches!(object.likeliest_class(), Some(ClassKind::Vehicle(_)));
        let mut results = self_test(&read.readings, vehicle);
        // An object numbered with a station's id, near that station's own track, is that
        // station (as senders that number objects so intend): its set must meet that track.
        // Otherwise it must meet one of the road users near it, whichever it is.
        let matched = object
            .object_id
            .and_then(|id| self.station_near(station_id, u32::from(id), &read.cover, time_s));
        let others = match matched {
            Some(station) => vec![station],
            None => self.others_near(station_id, class, &read.cover, time_s),
        };
        if !others.is_empty() {
            let meets: Vec<bool> = read
                .readings
                .iter()
                .map(|r| others.iter().any(|o| o.meets(&r.observation)))
                .collect();
            if meets.iter().any(|m| *m) {
                for ((_, failed), meets) in results.iter_mut().zip(meets) {
                    *failed |= !meets;
                }
            }
        }
        self.senders.record_tests(station_id, &results, now_ms);
    }

    /// Station `object_station`'s own track (from its CAMs) at `time_s`, if it is not
    /// `station_id` and `cover` may meet it.
    fn station_near(
        &self,
        station_id: u32,
        object_station: u32,
        cover: &Observation,
        time_s: f64,
    ) -> Option<OtherView> {
        if object_station == station_id {
            return None;
        }
        let entry = self.tracks.get(&station_key(object_station))?;
        view_at(&entry.track, time_s).filter(|view| view.meets(cover))
    }

    /// The road users of `class` that sources other than `station_id` track and `cover` may
    /// meet, at `time_s` (see [`view_at`]).
    fn others_near(
        &self,
        station_id: u32,
        class: &str,
        cover: &Observation,
        time_s: f64,
    ) -> Vec<OtherView> {
        self.tracks
            .iter()
            .filter(|(key, entry)| key.source != u64::from(station_id) && entry.class == class)
            .filter_map(|(_, entry)| view_at(&entry.track, time_s))
            .filter(|view| view.meets(cover))
            .collect()
    }
}

/// A track's road user at `time_s`: predicted there, or, when its latest set is later (by at
/// most [`MOST_BEHIND_S`]), that set's box widened by how far its motion bounds let it have
/// come.
fn view_at(track: &Track, time_s: f64) -> Option<OtherView> {
    let behind_s = track.time() - time_s;
    if behind_s <= 0.0 {
        let (set, heading) = track.predicted(time_s).ok()?;
        Some(OtherView { set, heading })
    } else if behind_s <= MOST_BEHIND_S {
        earlier(
            track.set(),
            track.heading(),
            &track.config().bounds,
            behind_s,
        )
    } else {
        None
    }
}

/// A road user's state `set` (east, north, speed) and `heading` as they may have been
/// `behind_s` earlier under `bounds`: the set's box, its position widened by the distance the
/// top speed allows and its speed by the change the acceleration allows; the heading by the
/// turn.
fn earlier(
    set: &Zonotope,
    heading: &HeadingInterval,
    bounds: &v2xgw_estimator::MotionBounds,
    behind_s: f64,
) -> Option<OtherView> {
    let hull = set.interval_hull();
    if hull.lo.len() != 3 {
        return None;
    }
    let speed_change = bounds.max_accel * behind_s;
    let top_speed = hull.hi[2].max(0.0) + speed_change;
    let travel = top_speed * behind_s;
    let centre = (&hull.lo + &hull.hi) * 0.5;
    let mut radius = (&hull.hi - &hull.lo) * 0.5;
    radius += DVector::from_column_slice(&[travel, travel, speed_change]);
    Some(OtherView {
        set: Zonotope::from_box(centre, &radius).ok()?,
        heading: heading.widen(bounds.max_turn_rate * behind_s).ok()?,
    })
}
