//! `v2xgw loadgen` against the real daemon on loopback: a small simulated load (10 stations,
//! CAMs and CPMs of 3 objects, 100 datagrams a second for 3 s) arrives whole, every
//! datagram accounted for, and the summary reports the daemon's figures. This checks the
//! generator and its accounting, not speed (tests run unoptimised): the figures in
//! docs/reliability.md come from the release binary.

mod common;

use serde_json::Value;

use common::daemon::{free_udp_port, Daemon};
use common::v2xgw;

#[test]
fn a_small_load_arrives_whole_and_is_reported() {
    let planner = format!("127.0.0.1:{}", free_udp_port());
    let port = free_udp_port();
    let daemon = Daemon::start(
        "load",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner.parse().expect("planner"),
    );
    let pid = daemon.pid().to_string();
    let to = format!("127.0.0.1:{port}");
    let out = v2xgw(&[
        "loadgen",
        "--to",
        &to,
        "--planner",
        &planner,
        "--metrics",
        daemon.metrics(),
        "--pid",
        &pid,
        "--stations",
        "10",
        "--objects",
        "3",
        "--rate",
        "100",
        "--duration-s",
        "3",
    ]);
    daemon.stop();
    assert!(out.status.success(), "{}", out.stderr);
    let summary: Value = serde_json::from_str(out.stdout.trim()).expect("one JSON summary");
    let daemon = &summary["daemon"];
    // 10 CAMs and 10 CPMs every 200 ms for 3 s, and the ego's NAV record with each step.
    assert_eq!(summary["datagrams"], 15 * 21, "{summary}");
    assert_eq!(daemon["received"], summary["datagrams"], "{summary}");
    assert_eq!(daemon["lost"], 0, "{summary}");
    assert_eq!(daemon["balanced"], true, "{summary}");
    assert_eq!(daemon["rejected"], 0, "{summary}");
    // The CAMs and CPMs decoded; the NAV records are the ego's pose, dropped as such when
    // the configuration takes the pose from elsewhere.
    assert_eq!(daemon["decoded"], 15 * 20, "{summary}");
    let published = daemon["objects_published"].as_u64().expect("published");
    assert!(published > 0, "{summary}");
    // Published after the last status too (until the tracks time out): at least as many.
    assert!(
        summary["planner_objects"].as_u64() >= Some(published),
        "{summary}"
    );
    assert!(
        summary["latency_ms"]["samples"].as_u64() > Some(0),
        "{summary}"
    );
    let process = &summary["process"];
    assert!(
        process["cpu_us_per_datagram"].as_f64() > Some(0.0),
        "{summary}"
    );
    assert!(process["rss_mib"]["max"].as_f64() > Some(1.0), "{summary}");
    assert!(process["open_fds"]["end"].as_f64() > Some(3.0), "{summary}");
    println!("{summary}");
}
