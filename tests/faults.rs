//! Faults of the stream the OBU delivers, replayed: every datagram twice (a radio hearing a
//! packet twice, an OBU forwarding it twice), and datagrams out of order. The copies are
//! counted and change nothing; reordered datagrams still give sets that hold the truth.

mod common;

use std::path::{Path, PathBuf};

use common::truth_check::check_replay;
use common::{capture_datagrams, replay, v2xgw};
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
