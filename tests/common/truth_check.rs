//! A replay's published objects against the simulator's ground truth: every set must contain
//! the truth (the state set the true [east, north, speed], the occupancy set the true
//! footprint's corners, both again in the ego frame) and each fused object must group tracks of
//! one road user only. Misses are collected, not asserted, so that a test can also show that a
//! wrong reading does miss.

use std::collections::BTreeMap;

use nalgebra::DVector;
use serde_json::Value;
use v2xgw_codec::MessageType;
use v2xgw_sim::truth::TruthRoadUser;

use super::{fused_objects, replay, source_road_user, truth_steps, zonotope, TruthGeometry};

/// What the check found.
pub struct Checked {
    /// The published objects.
    pub objects: Vec<Value>,
    /// The replay's summary line.
    pub summary: Value,
    /// Its log (standard error).
    pub log: String,
    /// How many were checked (those published at a truth step).
    pub checked: usize,
    /// Every miss, in words.
    pub misses: Vec<String>,
    /// Per miss, the index of its object in `objects`.
    pub missed_objects: Vec<usize>,
    /// Every (step, road user) published under more than one fused id, in words.
    pub duplicates: Vec<String>,
    /// Per road user, the fused id it was published under at each step.
    pub ids: BTreeMap<String, Vec<u64>>,
    /// Per road user, counts for the table.
    pub stats: BTreeMap<String, Stats>,
}

/// Per road user: counts for the table.
#[derive(Default)]
pub struct Stats {
    n: usize,
    squared: f64,
    area: f64,
    footprint: f64,
    sources: usize,
}

impl Stats {
    /// Objects of the road user checked.
    pub fn objects(&self) -> usize {
        self.n
    }

    /// Root mean square distance of the state sets' centres from the true centre, m.
    pub fn centre_rmse_m(&self) -> f64 {
        (self.squared / self.n as f64).sqrt()
    }

    /// Mean published occupancy area (the output's `area_m2`), m^2.
    pub fn mean_area_m2(&self) -> f64 {
        self.area / self.n as f64
    }

    fn add(&mut self, de: f64, dn: f64, area: f64, footprint: f64, sources: usize) {
        self.n += 1;
        self.squared += de * de + dn * dn;
        self.area += area;
        self.footprint = footprint;
        self.sources += sources;
    }
}

/// Replays `capture` with `config` (which must run clean: balanced accounting, nothing
/// rejected, no failed step) and checks every published object against `truth`.
pub fn check_replay(capture: &str, truth: &str, config: &str) -> Checked {
    let output = replay(capture, config);
    assert!(output.status.success(), "replay failed: {}", output.stderr);
    let summary = output.summary();
    assert_eq!(summary["balanced"], true, "{summary}");
    assert_eq!(summary["accounting"]["rejected"], serde_json::json!({}));
    assert_eq!(summary["failed_steps"], 0);

    let truth = truth_steps(truth);
    let objects = fused_objects(&output.stdout);
    let mut c = Checked {
        objects: Vec::new(),
        summary: summary.clone(),
        log: output.stderr.clone(),
        checked: 0,
        misses: Vec::new(),
        missed_objects: Vec::new(),
        duplicates: Vec::new(),
        ids: BTreeMap::new(),
        stats: BTreeMap::new(),
    };
    for (index, object) in objects.iter().enumerate() {
        let time = object["time_its_ms"].as_f64().expect("time");
        let Some(step) = truth.iter().find(|s| s.timestamp_its_ms as f64 == time) else {
            continue; // the final flush, between truth steps
        };
        let users: Vec<&TruthRoadUser> = object["sources"]
            .as_array()
            .expect("sources")
            .iter()
            .map(|s| source_road_user(step, s).expect("every source names a road user"))
            .collect();
        let user = users[0];
        if !users.iter().all(|u| u.name == user.name) {
            c.misses.push(format!(
                "a fused object mixes road users at {time}: {:?}",
                users.iter().map(|u| &u.name).collect::<Vec<_>>()
            ));
            c.missed_objects.push(index);
        }
        let ego = step.road_user("ev").expect("the truth has the ev");
        let mut miss = |what: &str| {
            c.misses.push(format!("{} at {time}: {what}", user.name));
            c.missed_objects.push(index);
        };
        // The ego's own track is never published; other stations' view of it is, flagged.
        if (object["flags"]["may_be_ego"] == true) != (user.name == "ev") {
            miss(&format!("may_be_ego is {}", object["flags"]["may_be_ego"]));
        }
        let state = zonotope(&object["state_enu"]);
        if !state.contains(&user.state()).expect("3-D") {
            miss("truth outside the fused state set");
        }
        if !zonotope(&object["state_ego"])
            .contains(&ego.to_ego(&user.state()))
            .expect("3-D")
        {
            miss("truth outside the ego-frame state set");
        }
        let occupancy = zonotope(&object["occupancy_enu"]);
        let occupancy_ego = zonotope(&object["occupancy_ego"]);
        for corner in user.corners().map(|p| DVector::from_row_slice(&p)) {
            if !occupancy.contains(&corner).expect("2-D") {
                miss("a footprint corner outside the occupancy set");
            }
            if !occupancy_ego.contains(&ego.to_ego(&corner)).expect("2-D") {
                miss("a footprint corner outside the ego-frame occupancy set");
            }
        }
        let centre = state.center();
        c.stats.entry(user.name.clone()).or_default().add(
            centre[0] - user.east_m,
            centre[1] - user.north_m,
            object["occupancy_enu"]["area_m2"].as_f64().expect("area"),
            user.length_m * user.width_m,
            users.len(),
        );
        c.ids
            .entry(user.name.clone())
            .or_default()
            .push(object["fused_id"].as_u64().expect("id"));
        c.checked += 1;
    }
    let mut published: BTreeMap<(u64, String), usize> = BTreeMap::new();
    for object in &objects {
        let time = object["time_its_ms"].as_f64().expect("time") as u64;
        if let Some(step) = truth.iter().find(|s| s.timestamp_its_ms == time) {
            let first = &object["sources"][0];
            let user = source_road_user(step, first).expect("a road user");
            *published.entry((time, user.name.clone())).or_default() += 1;
        }
    }
    c.duplicates = published
        .into_iter()
        .filter(|(_, n)| *n > 1)
        .map(|((time, name), n)| format!("{name} at {time}: {n} fused ids"))
        .collect();
    c.objects = objects;
    c
}

impl Checked {
    /// Whether the object at `index` has a source sent by `station_id`.
    pub fn has_source(&self, index: usize, station_id: u32) -> bool {
        self.objects[index]["sources"]
            .as_array()
            .expect("sources")
            .iter()
            .any(|s| s["station_id"] == station_id)
    }

    /// The misses of objects none of whose sources `station_id` sent.
    pub fn misses_without(&self, station_id: u32) -> Vec<&str> {
        self.misses
            .iter()
            .zip(&self.missed_objects)
            .filter(|(_, &i)| !self.has_source(i, station_id))
            .map(|(m, _)| m.as_str())
            .collect()
    }

    /// The log lines containing `text`.
    pub fn log_lines(&self, text: &str) -> Vec<&str> {
        self.log.lines().filter(|l| l.contains(text)).collect()
    }

    /// Receive time (TimestampIts ms) `station_id` became suspect, if it did.
    pub fn suspect_since_ms(&self, station_id: u32) -> Option<f64> {
        self.summary["senders"][station_id.to_string()]["suspect_since_its_ms"].as_f64()
    }

    /// Misses and duplicates together: what a misread sender causes.
    pub fn failures(&self) -> usize {
        self.misses.len() + self.duplicates.len()
    }

    /// Asserts what a sound replay of the occluded crossing gives: no miss, no road user
    /// under two fused ids at once; the pedestrian,
    /// the parked car and the SV each published at (nearly) every step under one stable id;
    /// and prints our version of the paper's Table I.
    pub fn assert_sound(&self) {
        assert!(
            self.misses.is_empty(),
            "{} misses, the first: {:?}",
            self.misses.len(),
            &self.misses[..self.misses.len().min(5)]
        );
        assert!(
            self.duplicates.is_empty(),
            "{} duplicates, the first: {:?}",
            self.duplicates.len(),
            &self.duplicates[..self.duplicates.len().min(5)]
        );
        println!(
            "checked {} fused objects against the truth: 0 outside their sets",
            self.checked
        );
        println!("| road user | steps | sources (mean) | RMSE centre m | occupancy m^2 (mean) | footprint m^2 |");
        for (name, s) in &self.stats {
            println!(
                "| {name} | {} | {:.2} | {:.3} | {:.2} | {:.2} |",
                s.n,
                s.sources as f64 / s.n as f64,
                (s.squared / s.n as f64).sqrt(),
                s.area / s.n as f64,
                s.footprint
            );
        }
        for name in ["pedestrian", "pv", "sv"] {
            let seen = &self.ids[name];
            assert!(
                seen.len() >= 95,
                "{name} published at only {} steps",
                seen.len()
            );
            let changes = seen.windows(2).filter(|w| w[0] != w[1]).count();
            assert_eq!(changes, 0, "{name}'s fused id changed: {seen:?}");
        }
        assert!(self.checked >= 290, "only {} objects checked", self.checked);
    }
}

/// A scenario simulated into a scratch directory, removed when this is dropped.
pub struct Simulated {
    dir: std::path::PathBuf,
    /// The capture.
    pub pcap: String,
    /// The ground truth.
    pub truth: String,
}

impl Simulated {
    /// Runs `v2xgw simulate` on the scenario `text` (named `name` in the directory's name).
    pub fn new(name: &str, text: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("v2xgw-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = |file: &str| dir.join(file).to_str().expect("utf-8").to_owned();
        let simulated = Simulated {
            pcap: path("capture.pcap"),
            truth: path("truth.ndjson"),
            dir: dir.clone(),
        };
        let scenario = path("scenario.toml");
        std::fs::write(&scenario, text).expect("write scenario");
        let made = super::v2xgw(&[
            "simulate",
            &scenario,
            "--pcap",
            &simulated.pcap,
            "--truth",
            &simulated.truth,
        ]);
        assert!(made.status.success(), "{}", made.stderr);
        simulated
    }

    /// Writes the configuration `text` into the directory as `name`; returns its path.
    pub fn config(&self, name: &str, text: &str) -> String {
        let path = self.dir.join(name);
        std::fs::write(&path, text).expect("write config");
        path.to_str().expect("utf-8").to_owned()
    }

    /// Generation time (TimestampIts ms) of the first `message` `station_id` sent.
    pub fn first_message_ms(&self, station_id: u32, message: MessageType) -> f64 {
        truth_steps(&self.truth)
            .iter()
            .find(|step| {
                step.messages
                    .iter()
                    .any(|m| m.station_id == station_id && m.message == message)
            })
            .map(|step| step.timestamp_its_ms as f64)
            .expect("the station sends that message")
    }

    /// [`check_replay`] of this capture with the configuration at `config`.
    pub fn check(&self, config: &str) -> Checked {
        check_replay(&self.pcap, &self.truth, config)
    }
}

impl Drop for Simulated {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}
