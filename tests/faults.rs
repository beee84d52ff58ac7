//! Faults of the stream the OBU delivers, replayed: every datagram twice (a radio hearing a
//! packet twice, an OBU forwarding it twice), datagrams out of order, a sender changing its
//! pseudonym. The copies are counted and change nothing; reordered datagrams still give sets
//! that hold the truth; the old pseudonym's tracks end with the track timeout.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::truth_check::check_replay;
use common::{capture_datagrams, fused_objects, replay, v2xgw};
use serde_json::Value;
use v2xgw_codec::link::capture::{udp_frame, write_pcap, LINKTYPE_ETHERNET};
use v2xgw_codec::link::{parse_datagram, Framing};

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
        let Ok(parsed) = parse_datagram(Framing::C2p, datagram) else {
            continue;
        };
        let Some(at) = parsed.pdu_offset else {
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
    let steps = |ndjson: &str| -> BTreeMap<u64, Vec<Value>> {
        let mut steps: BTreeMap<u64, Vec<Value>> = BTreeMap::new();
        for object in fused_objects(ndjson) {
            let time = object["time_its_ms"].as_f64().expect("time") as u64;
            steps.entry(time).or_default().push(object);
        }
        steps
    };
    let (clean, changed) = (steps(&clean.stdout), steps(&changed.stdout));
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
