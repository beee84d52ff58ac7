//! Faults of the stream the OBU delivers, replayed: every datagram twice (a radio hearing a
//! packet twice, an OBU forwarding it twice), datagrams out of order, a sender changing its
//! pseudonym, an OBU outage, a sender's clock jumping. The copies are counted and change
//! nothing; reordered datagrams still give sets that hold the truth; the old pseudonym's
//! tracks end with the track timeout, as every track does in an outage; messages of a clock
//! that jumped are dropped as from the future or stale, and counted.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::truth_check::check_replay;
use common::{capture_datagrams, fused_objects, pdu_offset, replay, v2xgw};
use serde_json::Value;
use v2xgw_codec::link::capture::{udp_frame, write_pcap, LINKTYPE_ETHERNET};

const CAPTURE: &str = "fixtures/scenario/occluded_crossing.pcap";
const TRUTH: &str = "fixtures/scenario/occluded_crossing.truth.ndjson";
const CONFIG: &str = "config/v2xgw.toml";

/// A scratch directory of this test's own.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("v2xgw-faults-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Writes `datagrams` (capture time, OBU datagram) as a capture in `dir`.
fn capture_of(dir: &Path, datagrams: &[(u128, Vec<u8>)]) -> String {
    let frames: Vec<(u128, Vec<u8>)> = datagrams
        .iter()
        .map(|(time, d)| (*time, udp_frame(d, 7943)))
        .collect();
    let path = dir.join("faulty.pcap");
    std::fs::write(
        &path,
        write_pcap(Vec::new(), LINKTYPE_ETHERNET, &frames).expect("pcap"),
    )
    .expect("write");
    path.to_str().expect("utf-8").to_owned()
}

#[test]
fn every_datagram_twice_counts_the_copies_and_changes_nothing() {
    let dir = scratch("twice");
    let good = capture_datagrams(CAPTURE);
    let twice: Vec<(u128, Vec<u8>)> = good
        .iter()
        .flat_map(|datagram| [datagram.clone(), datagram.clone()])
        .collect();
    let capture = capture_of(&dir, &twice);
    let clean = replay(CAPTURE, CONFIG);
    let doubled = v2xgw(&["replay", &capture, "--config", CONFIG, "--ndjson", "-"]);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(
        clean.stdout, doubled.stdout,
        "the copies changed the output"
    );
    let (c, d) = (clean.summary(), doubled.summary());
    assert_eq!(d["balanced"], true, "{d}");
    assert_eq!(d["accounting"]["decoded"], c["accounting"]["decoded"]);
    // Every copy of a datagram that decoded is a duplicate; the others (NAV records, GN
    // beacons) end as their originals do.
    let decoded: u64 = c["accounting"]["decoded"]
        .as_object()
        .expect("by type")
        .iter()
        .filter(|(kind, _)| kind.as_str() != "nav")
        .map(|(_, n)| n.as_u64().expect("count"))
        .sum();
    assert_eq!(d["accounting"]["dropped"]["duplicate"], decoded, "{d}");
}

#[test]
fn datagrams_out_of_order_still_give_sets_that_hold_the_truth() {
    let dir = scratch("reordered");
    let mut datagrams = capture_datagrams(CAPTURE);
    // Each run of 16 datagrams (about two publication steps) in reverse order: a station's
    // later message often comes first. The capture's time stamps still run forward; each C2P
    // datagram's own receive time travels with it, so the OBU's clock steps back too.
    for run in datagrams.chunks_mut(16) {
        let times: Vec<u128> = run.iter().map(|(time, _)| *time).collect();
        run.reverse();
        for (datagram, time) in run.iter_mut().zip(times) {
            datagram.0 = time;
        }
    }
    let capture = capture_of(&dir, &datagrams);
    let checked = check_replay(&capture, TRUTH, CONFIG);
    std::fs::remove_dir_all(&dir).ok();
    assert!(checked.checked > 0);
    assert!(
        checked.misses.is_empty(),
        "{} of {} objects miss their road user: {:?}",
        checked.misses.len(),
        checked.checked,
        &checked.misses[..checked.misses.len().min(5)]
    );
    let dropped = &checked.summary["accounting"]["objects_dropped"];
    assert!(
        dropped["track/out_of_order"].as_u64() > Some(0),
        "some measurements came after later ones: {dropped}"
    );
    println!(
        "{} objects checked after reordering; objects not used {dropped}",
        checked.checked
    );
}

/// Station 1003 (a car sending CAMs and CPMs) changes pseudonym to 9003 at 4 s, as an
/// anonymity scheme would: its messages carry the new station id from then on.
#[test]
fn a_pseudonym_change_leaves_no_ghost_beyond_the_track_timeout() {
    const CHANGE_S: f64 = 4.0;
    const TIMEOUT_S: f64 = 2.0; // config/v2xgw.toml [tracking] timeout_s
    let dir = scratch("pseudonym");
    let mut datagrams = capture_datagrams(CAPTURE);
    let start = datagrams[0].0;
    for (time, datagram) in &mut datagrams {
        let Some(at) = pdu_offset(datagram) else {
            continue;
        };
        // The ItsPduHeader's stationId: bytes 2..6 of the PDU (UPER, byte-aligned).
        let station = &mut datagram[at + 2..at + 6];
        let after_change = (*time - start) as f64 / 1e9 >= CHANGE_S;
        if after_change && station == 1003u32.to_be_bytes() {
            station.copy_from_slice(&9003u32.to_be_bytes());
        }
    }
    let capture = capture_of(&dir, &datagrams);
    let changed = v2xgw(&["replay", &capture, "--config", CONFIG, "--ndjson", "-"]);
    let clean = replay(CAPTURE, CONFIG);
    std::fs::remove_dir_all(&dir).ok();
    assert!(changed.status.success(), "{}", changed.stderr);
    let (clean, changed) = (by_step(&clean.stdout), by_step(&changed.stdout));
    let first = *clean.keys().next().expect("a step");
    let settled = first + ((CHANGE_S + TIMEOUT_S) * 1000.0) as u64 + 100;
    let mut checked = 0;
    for (time, objects) in changed.range(settled..) {
        let stations: Vec<u64> = objects
            .iter()
            .flat_map(|o| o["sources"].as_array().expect("sources").clone())
            .map(|s| s["station_id"].as_u64().expect("station id"))
            .collect();
        assert!(
            !stations.contains(&1003),
            "a ghost of 1003 at {time}: {stations:?}"
        );
        assert!(stations.contains(&9003), "9003 at {time}: {stations:?}");
        assert_eq!(
            objects.len(),
            clean.get(time).map_or(0, Vec::len),
            "road users at {time}"
        );
        checked += 1;
    }
    assert!(checked > 10, "{checked} steps after the timeout");
}

/// The published objects of a replay's NDJSON, by step time (TimestampIts ms).
fn by_step(ndjson: &str) -> BTreeMap<u64, Vec<Value>> {
    let mut steps: BTreeMap<u64, Vec<Value>> = BTreeMap::new();
    for object in fused_objects(ndjson) {
        let time = object["time_its_ms"].as_f64().expect("time") as u64;
        steps.entry(time).or_default().push(object);
    }
    steps
}

/// The OBU delivers nothing from 3 s to 7 s (it restarted): the tracks age out in the
/// gap (no source of a published object is older than the track timeout), and after it the
/// same road users as in the clean replay are published again.
#[test]
fn an_obu_outage_ages_the_tracks_out_and_the_road_users_come_back() {
    let dir = scratch("outage");
    let datagrams = capture_datagrams(CAPTURE);
    let start = datagrams[0].0;
    let at_s = |time: u128| (time - start) as f64 / 1e9;
    let kept: Vec<(u128, Vec<u8>)> = datagrams
        .iter()
        .filter(|(time, _)| !(3.0..7.0).contains(&at_s(*time)))
        .cloned()
        .collect();
    let capture = capture_of(&dir, &kept);
    let outage = v2xgw(&["replay", &capture, "--config", CONFIG, "--ndjson", "-"]);
    let clean = replay(CAPTURE, CONFIG);
    std::fs::remove_dir_all(&dir).ok();
    assert!(outage.status.success(), "{}", outage.stderr);
    let (clean, outage) = (by_step(&clean.stdout), by_step(&outage.stdout));
    for (time, objects) in &outage {
        for source in objects
            .iter()
            .flat_map(|o| o["sources"].as_array().expect("sources"))
        {
            let age_ms = source["age_ms"].as_f64().expect("age");
            assert!(
                age_ms <= 2_000.0 + 100.0,
                "at {time}: a source {age_ms} ms old: {source}"
            );
        }
    }
    let first = *clean.keys().next().expect("a step");
    let back = first + 8_000;
    let mut compared = 0;
    for (time, objects) in outage.range(back..) {
        assert_eq!(
            objects.len(),
            clean.get(time).map_or(0, Vec::len),
            "road users at {time}, a second after the OBU came back"
        );
        compared += 1;
    }
    assert!(compared > 5, "{compared} steps after the outage");
    let gap: usize = outage
        .range(first + 5_200..first + 7_000)
        .map(|(_, objects)| objects.len())
        .sum();
    println!("{gap} objects published in the gap after the tracks timed out");
}

/// Station 1002's clock jumps 2 s ahead from 3 s to 5 s, and 1 s behind from 6 s to 7 s (its
/// CAMs' generationDeltaTime moved by as much): those CAMs are dropped and counted, and no
/// other datagram is. Both jumps end as `stale`: a CAM's time is the generation time modulo
/// 65.536 s, read as the latest such time not beyond the future tolerance, so 2 s ahead is
/// 63.5 s old (only a message with an absolute time, a CPM v2's or a DENM's, can be dropped
/// as `future`).
#[test]
fn a_sender_s_clock_jumps_are_dropped_as_future_and_stale() {
    let dir = scratch("clock");
    let mut datagrams = capture_datagrams(CAPTURE);
    let start = datagrams[0].0;
    let (mut ahead, mut behind) = (0u64, 0u64);
    for (time, datagram) in &mut datagrams {
        let Some(at) = pdu_offset(datagram) else {
            continue;
        };
        // A CAM (messageID 2) of station 1002; its generationDeltaTime is the 16 bits after
        // the 6-byte ItsPduHeader.
        let pdu = &mut datagram[at..];
        if pdu[1] != 2 || pdu[2..6] != 1002u32.to_be_bytes() {
            continue;
        }
        let jump_ms: i32 = match (*time - start) as f64 / 1e9 {
            t if (3.0..5.0).contains(&t) => 2_000,
            t if (6.0..7.0).contains(&t) => -1_000,
            _ => continue,
        };
        if jump_ms > 0 {
            ahead += 1;
        } else {
            behind += 1;
        }
        let delta = i32::from(u16::from_be_bytes([pdu[6], pdu[7]]));
        let moved = (delta + jump_ms).rem_euclid(65_536) as u16;
        pdu[6..8].copy_from_slice(&moved.to_be_bytes());
    }
    let capture = capture_of(&dir, &datagrams);
    let jumped = v2xgw(&["replay", &capture, "--config", CONFIG]).summary();
    let clean = replay(CAPTURE, CONFIG).summary();
    std::fs::remove_dir_all(&dir).ok();
    let dropped = &jumped["accounting"]["dropped"];
    assert_eq!(jumped["balanced"], true);
    assert!(ahead > 0 && behind > 0);
    assert_eq!(dropped["stale"].as_u64(), Some(ahead + behind), "{dropped}");
    assert_eq!(dropped.get("future"), None, "{dropped}");
    let cams = |s: &Value| s["accounting"]["decoded"]["cam"].as_u64().expect("CAMs");
    assert_eq!(cams(&jumped) + ahead + behind, cams(&clean));
}
