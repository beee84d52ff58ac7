//! Signed packets end to end, on the real recording of nine signed CAMs
//! (`../shared/real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng`) and a copy of
//! it with one CAM changed: `v2xgw decode` gives each packet its verdict, and a replay counts
//! the verdicts and, under `[security] policy = "enforce"` only, drops the changed CAM.

mod common;

use std::path::PathBuf;

use common::{repo, v2xgw};
use serde_json::{json, Value};
use v2xgw_codec::link::capture::{read_capture, write_pcap};

const RECORDING: &str = "../shared/real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng";
/// The frame (1-based) whose CAM is changed: one signed with the certificate's digest only.
const CHANGED: usize = 5;

/// A scratch directory of this test's own.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("v2xgw-signatures-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// The recording with one bit of frame [`CHANGED`]'s CAM flipped, written to `dir`; `None`
/// (said) without `../shared`.
fn changed_recording(dir: &std::path::Path) -> Option<PathBuf> {
    let Ok(bytes) = std::fs::read(repo(RECORDING)) else {
        println!("skipped: {RECORDING} is absent");
        return None;
    };
    let frames = read_capture(&bytes).expect("capture");
    let mut records: Vec<(u128, Vec<u8>)> = frames
        .iter()
        .map(|f| (f.time_unix_ns, f.data.clone()))
        .collect();
    // Ethernet (14), GN basic header (4), then the envelope, whose payload starts 8 bytes in
    // for these packets: 30 bytes on is the CAM's basic container.
    records[CHANGED - 1].1[14 + 4 + 8 + 30] ^= 0x04;
    let path = dir.join("changed.pcap");
    let file = std::fs::File::create(&path).expect("pcap");
    write_pcap(file, frames[0].link_type, &records).expect("written");
    Some(path)
}

/// The example configuration with `[security] policy = policy`, written to `dir`.
fn config_with(dir: &std::path::Path, policy: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("config/v2xgw.toml")).expect("config");
    let path = dir.join(format!("{policy}.toml"));
    std::fs::write(
        &path,
        format!("{text}\n[security]\npolicy = \"{policy}\"\n"),
    )
    .expect("config");
    path
}

fn replay_summary(capture: &std::path::Path, config: &std::path::Path) -> Value {
    let out = v2xgw(&[
        "replay",
        capture.to_str().expect("path"),
        "--config",
        config.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{}", out.stderr);
    out.summary()
}

#[test]
fn decode_gives_each_real_signed_cam_its_verdict() {
    let dir = scratch("decode");
    let Some(changed) = changed_recording(&dir) else {
        return;
    };
    let out = v2xgw(&["decode", RECORDING, changed.to_str().expect("path")]);
    let verdicts: Vec<Value> = out
        .stdout
        .lines()
        .map(|line| {
            let record: Value = serde_json::from_str(line).expect("JSON");
            record["layers"]["geonet"]["secured"]["signature"].clone()
        })
        .collect();
    let mut expected = vec![json!("verified"); 18];
    expected[9 + CHANGED - 1] = json!("bad_signature");
    assert_eq!(verdicts, expected);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_replay_counts_verdicts_and_drops_the_changed_cam_only_when_enforcing() {
    let dir = scratch("replay");
    let Some(changed) = changed_recording(&dir) else {
        return;
    };
    let verdicts = json!({"verified": 8, "bad_signature": 1});
    let logged = replay_summary(&changed, &config_with(&dir, "log"));
    assert_eq!(logged["accounting"]["signatures"], verdicts);
    assert!(logged["accounting"]["dropped"]
        .get("signature/bad_signature")
        .is_none());
    let enforced = replay_summary(&changed, &config_with(&dir, "enforce"));
    assert_eq!(enforced["accounting"]["signatures"], verdicts);
    assert_eq!(
        enforced["accounting"]["dropped"]["signature/bad_signature"],
        1
    );
    assert_eq!(enforced["balanced"], true);
    let off = replay_summary(&changed, &config_with(&dir, "off"));
    assert!(off["accounting"].get("signatures").is_none());
    std::fs::remove_dir_all(dir).ok();
}
