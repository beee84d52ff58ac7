//! End to end on the paper's scenario: `v2xgw replay` of the bundled occluded-crossing capture
//! (fixtures/scenario, made by `v2xgw simulate`) against its ground truth. Every published
//! set must contain the truth: the state set the true [east, north, speed], the occupancy set
//! the true footprint's corners, and both again in the ego frame; each fused object must group
//! tracks of one road user only. Prints our version of the paper's Table I.

mod common;

use std::collections::BTreeMap;

use common::{fused_objects, replay, source_road_user, truth_steps, zonotope, TruthGeometry};
use v2xgw_sim::truth::TruthRoadUser;

#[test]
fn replay_of_the_scenario_contains_the_truth_and_groups_each_road_user() {
    let objects = check_scenario(
        "fixtures/scenario/occluded_crossing.pcap",
        "fixtures/scenario/occluded_crossing.truth.ndjson",
    );
    // Nobody perceives the EV here and its own track is not published, so no object is (or
    // is flagged as) the EV: the check above ties the flag to the truth.
    assert!(objects.iter().all(|o| o["flags"]["may_be_ego"] == false));
}

/// The RSU also perceives the EV: that object is published (the planner may need it) and
/// flagged `may_be_ego`, and no other road user is.
#[test]
fn other_stations_view_of_the_ego_is_flagged() {
    let objects = simulated_variant("rsu_sees_ev", |text| {
        let rsu = text.find("name = \"rsu\"").expect("the RSU station");
        let (head, tail) = text.split_at(rsu);
        format!(
            "{head}{}",
            tail.replacen(
                "perceives = [\"pedestrian\", \"pv\", \"sv\"]",
                "perceives = [\"pedestrian\", \"pv\", \"sv\", \"ev\"]",
                1
            )
        )
    });
    let flagged = objects
        .iter()
        .filter(|o| o["flags"]["may_be_ego"] == true)
        .count();
    assert!(flagged >= 50, "only {flagged} views of the EV flagged");
}

/// Simulates the occluded crossing with its scenario text changed by `edit`, checks the replay
/// against the truth ([`check_scenario`]) and returns the published objects.
fn simulated_variant(name: &str, edit: impl Fn(&str) -> String) -> Vec<serde_json::Value> {
    let dir = std::env::temp_dir().join(format!("v2xgw-scenario-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let text = std::fs::read_to_string(common::repo("config/scenarios/occluded_crossing.toml"))
        .expect("scenario");
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, edit(&text)).expect("write scenario");
    let (pcap, truth) = (dir.join("capture.pcap"), dir.join("truth.ndjson"));
    let path = |p: &std::path::Path| p.to_str().expect("utf-8").to_owned();
    let made = common::v2xgw(&[
        "simulate",
        &path(&scenario),
        "--pcap",
        &path(&pcap),
        "--truth",
        &path(&truth),
    ]);
    assert!(made.status.success(), "{}", made.stderr);
    let objects = check_scenario(&path(&pcap), &path(&truth));
    std::fs::remove_dir_all(&dir).expect("clean up");
    objects
}

/// The scenario with the passenger car (SV) sending CPM v2 instead of v1: CPM v2 names no
/// station type, so its objects get the bounds of the type the SV's CAMs give.
#[test]
fn a_vehicle_sending_cpm_v2_is_bounded_by_the_type_of_its_cams() {
    let objects = simulated_variant("sv_cpm_v2", |text| {
        let sv = text.find("station_id = 1003").expect("the SV station");
        let (head, tail) = text.split_at(sv);
        format!("{head}{}", tail.replacen("cpm = \"v1\"", "cpm = \"v2\"", 1))
    });
    let sv_sources: Vec<&serde_json::Value> = objects
        .iter()
        .flat_map(|o| o["sources"].as_array().expect("sources"))
        .filter(|s| s["station_id"] == 1003 && !s["object_id"].is_null())
        .collect();
    assert!(
        sv_sources.len() >= 190,
        "{} SV object sources",
        sv_sources.len()
    );
    assert!(
        sv_sources
            .iter()
            .all(|s| s["station_type"] == "passenger_car"),
        "the SV's CPM v2 objects are not bounded as a passenger car's"
    );
}

/// With the OBU's NAV records as the ego pose (`pose_source = "nav"`) the ego-frame sets still
/// contain the truth; the ego's own CAMs are then dropped with their reason.
#[test]
fn the_ego_pose_from_nav_records_keeps_the_ego_frame_sets_sound() {
    let dir = std::env::temp_dir().join(format!("v2xgw-scenario-nav-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let text = std::fs::read_to_string(common::repo("config/v2xgw.toml")).expect("config");
    assert!(text.contains("pose_source = \"cam\""));
    let config = dir.join("nav.toml");
    std::fs::write(
        &config,
        text.replace("pose_source = \"cam\"", "pose_source = \"nav\""),
    )
    .expect("write config");
    let config = config.to_str().expect("utf-8").to_owned();
    let output = replay("fixtures/scenario/occluded_crossing.pcap", &config);
    let summary = output.summary();
    assert_eq!(summary["accounting"]["decoded"]["nav"], 100, "{summary}");
    assert_eq!(
        summary["accounting"]["dropped"]["ego_cam_not_pose_source"], 100,
        "{summary}"
    );
    check_scenario_with(
        "fixtures/scenario/occluded_crossing.pcap",
        "fixtures/scenario/occluded_crossing.truth.ndjson",
        &config,
    );
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// Replays `capture` and checks every published object against `truth`; returns the objects.
fn check_scenario(capture: &str, truth: &str) -> Vec<serde_json::Value> {
    check_scenario_with(capture, truth, "config/v2xgw.toml")
}

/// [`check_scenario`] with another configuration file.
fn check_scenario_with(capture: &str, truth: &str, config: &str) -> Vec<serde_json::Value> {
    let output = replay(capture, config);
    assert!(output.status.success(), "replay failed: {}", output.stderr);
    let summary = output.summary();
    assert_eq!(summary["balanced"], true, "{summary}");
    assert_eq!(summary["accounting"]["rejected"], serde_json::json!({}));
    assert_eq!(summary["failed_steps"], 0);

    let truth = truth_steps(truth);
    let objects = fused_objects(&output.stdout);
    let mut checked = 0;
    let mut stats: BTreeMap<String, Stats> = BTreeMap::new();
    let mut ids: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for object in &objects {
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
        assert!(
            users.iter().all(|u| u.name == user.name),
            "a fused object mixes road users at {time}: {:?}",
            users.iter().map(|u| &u.name).collect::<Vec<_>>()
        );
        // The ego's own track is never published; other stations' view of it is, flagged.
        assert_eq!(
            object["flags"]["may_be_ego"] == true,
            user.name == "ev",
            "{} at {time}: may_be_ego is {}",
            user.name,
            object["flags"]["may_be_ego"]
        );
        let state = zonotope(&object["state_enu"]);
        assert!(
            state.contains(&user.state()).expect("3-D"),
            "{} at {time}: truth {:?} outside the fused state set",
            user.name,
            user.state()
        );
        let occupancy = zonotope(&object["occupancy_enu"]);
        for corner in user.corners() {
            assert!(
                occupancy.contains(&corner).expect("2-D"),
                "{} at {time}: footprint corner {corner:?} outside the occupancy set",
                user.name
            );
        }
        let ego = step.road_user("ev").expect("the truth has the ev");
        let state_ego = zonotope(&object["state_ego"]);
        assert!(
            state_ego.contains(&ego.to_ego(&user.state())).expect("3-D"),
            "{} at {time}: truth outside the ego-frame state set",
            user.name
        );
        let occupancy_ego = zonotope(&object["occupancy_ego"]);
        for corner in user.corners() {
            assert!(
                occupancy_ego.contains(&ego.to_ego(&corner)).expect("2-D"),
                "{} at {time}: corner outside the ego-frame occupancy set",
                user.name
            );
        }
        let centre = state.center();
        stats.entry(user.name.clone()).or_default().add(
            centre[0] - user.east_m,
            centre[1] - user.north_m,
            object["occupancy_enu"]["area_m2"].as_f64().expect("area"),
            user.length_m * user.width_m,
            users.len(),
        );
        ids.entry(user.name.clone())
            .or_default()
            .push(object["fused_id"].as_u64().expect("id"));
        checked += 1;
    }
    println!("checked {checked} fused objects against the truth: 0 outside their sets");
    println!("| road user | steps | sources (mean) | RMSE centre m | occupancy m^2 (mean) | footprint m^2 |");
    for (name, s) in &stats {
        println!(
            "| {name} | {} | {:.2} | {:.3} | {:.2} | {:.2} |",
            s.n,
            s.sources as f64 / s.n as f64,
            (s.squared / s.n as f64).sqrt(),
            s.area / s.n as f64,
            s.footprint
        );
    }
    // The pedestrian (seen only by the SV and the RSU), the parked car and the SV are each
    // published at (nearly) every step, each under one stable id once it is seen.
    for name in ["pedestrian", "pv", "sv"] {
        let seen = &ids[name];
        assert!(
            seen.len() >= 95,
            "{name} published at only {} steps",
            seen.len()
        );
        let changes = seen.windows(2).filter(|w| w[0] != w[1]).count();
        assert_eq!(changes, 0, "{name}'s fused id changed: {seen:?}");
    }
    assert!(checked >= 290, "only {checked} objects checked");
    objects
}

/// Per road user: counts for the table.
#[derive(Default)]
struct Stats {
    n: usize,
    squared: f64,
    area: f64,
    footprint: f64,
    sources: usize,
}

impl Stats {
    fn add(&mut self, de: f64, dn: f64, area: f64, footprint: f64, sources: usize) {
        self.n += 1;
        self.squared += de * de + dn * dn;
        self.area += area;
        self.footprint = footprint;
        self.sources += sources;
    }
}
