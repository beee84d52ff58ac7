//! End to end on the paper's scenario: `v2xgw replay` of the bundled occluded-crossing capture
//! (fixtures/scenario, made by `v2xgw simulate`) against its ground truth. Every published
//! set must contain the truth: the state set the true [east, north, speed], the occupancy set
//! the true footprint's corners, and both again in the ego frame; each fused object must group
//! tracks of one road user only. Prints our version of the paper's Table I.

mod common;

use common::replay;
use common::truth_check::{check_replay, Simulated};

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
/// against the truth and returns the published objects.
fn simulated_variant(name: &str, edit: impl Fn(&str) -> String) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(common::repo("config/scenarios/occluded_crossing.toml"))
        .expect("scenario");
    let simulated = Simulated::new(&format!("scenario-{name}"), &edit(&text));
    let checked = simulated.check("config/v2xgw.toml");
    checked.assert_sound();
    checked.objects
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
    let checked = check_replay(capture, truth, config);
    checked.assert_sound();
    checked.objects
}
