//! `v2xgw replay` of every bundled capture gives exactly the output recorded in
//! `tests/expected/`: the SHA-256 and length of the NDJSON and the summary line. A change
//! that moves one bit of any published set, or one datagram from one reason to another, fails
//! here. After a change that is meant to alter the output, rerun with `V2XGW_BLESS=1` and
//! say why in the commit.

mod common;

use sha2::{Digest, Sha256};

use common::{replay, repo};

const CONFIG: &str = "config/v2xgw.toml";

const CAPTURES: [&str; 7] = [
    "fixtures/scenario/occluded_crossing.pcap",
    "fixtures/scenario/bench_10_objects.pcap",
    "fixtures/link/c2p_udp7943.pcap",
    "fixtures/link/ethernet_gn.pcap",
    "fixtures/link/ieee80211_fcs.pcap",
    "fixtures/link/radiotap.pcap",
    "fixtures/link/secured_unsigned.pcap",
];

/// What a replay is held to: the NDJSON's digest and size, and the summary line.
fn record(capture: &str) -> String {
    let out = replay(capture, CONFIG);
    let digest = Sha256::digest(out.stdout.as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    let summary = out
        .stderr
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or_else(|| panic!("{capture}: no summary in stderr: {}", out.stderr));
    format!(
        "ndjson sha256 {hex} bytes {}\nsummary {summary}\n",
        out.stdout.len()
    )
}

fn expected_path(capture: &str) -> std::path::PathBuf {
    let stem = std::path::Path::new(capture)
        .file_stem()
        .and_then(|s| s.to_str())
        .expect("capture name");
    repo(&format!("tests/expected/{stem}.replay"))
}

#[test]
fn every_capture_replays_to_its_recorded_output() {
    let bless = std::env::var_os("V2XGW_BLESS").is_some();
    let mut differ = Vec::new();
    for capture in CAPTURES {
        let got = record(capture);
        let path = expected_path(capture);
        if bless {
            std::fs::write(&path, &got).expect("write expected output");
            continue;
        }
        let want = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (V2XGW_BLESS=1 records it)", path.display()));
        if got != want {
            differ.push(format!("{capture}:\n  want {want}\n  got  {got}"));
        }
    }
    assert!(
        differ.is_empty(),
        "replay output changed:\n{}",
        differ.join("\n")
    );
}
