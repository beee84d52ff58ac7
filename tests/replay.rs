//! `v2xgw replay` as a user relies on it: the same capture and config give byte-identical
//! output that follows docs/fused-object.schema.json; malformed and random datagrams mixed
//! into good traffic are each rejected or dropped with a reason and leave the good traffic's
//! output unchanged; every datagram is accounted for.

mod common;

use serde_json::Value;
use v2xgw_codec::link::capture::{udp_frame, write_pcap, LINKTYPE_ETHERNET};

use common::{bad_datagrams, capture_datagrams, interleave, replay, repo, v2xgw, Slot};

const CAPTURE: &str = "fixtures/scenario/occluded_crossing.pcap";
const CONFIG: &str = "config/v2xgw.toml";

#[test]
fn the_same_capture_gives_byte_identical_output_that_follows_the_schema() {
    let first = replay(CAPTURE, CONFIG);
    let second = replay(CAPTURE, CONFIG);
    assert!(first.status.success(), "{}", first.stderr);
    assert_eq!(first.stdout, second.stdout, "two replays differ");
    assert_eq!(first.summary(), second.summary());
    let schema: Value = serde_json::from_str(
        &std::fs::read_to_string(repo("docs/fused-object.schema.json")).expect("schema"),
    )
    .expect("schema JSON");
    let validator = jsonschema::validator_for(&schema).expect("a valid JSON Schema");
    let mut lines = 0;
    for line in first.stdout.lines() {
        let object: Value = serde_json::from_str(line).expect("JSON line");
        if let Err(e) = validator.validate(&object) {
            panic!("output line does not follow the schema: {e}\n{line}");
        }
        lines += 1;
    }
    assert!(lines >= 290, "{lines} lines");
}

#[test]
fn malformed_and_random_datagrams_leave_the_good_output_unchanged() {
    let good = capture_datagrams(CAPTURE);
    let good_bytes: Vec<Vec<u8>> = good.iter().map(|(_, d)| d.clone()).collect();
    let bad = bad_datagrams(&good_bytes);
    // After each good frame, a few bad ones with the same time stamp.
    let frames: Vec<(u128, Vec<u8>)> = interleave(good.len(), bad.len())
        .into_iter()
        .map(|slot| match slot {
            Slot::Good(i) => (good[i].0, udp_frame(&good[i].1, 7943)),
            Slot::Bad(i, after) => (good[after].0, udp_frame(&bad[i], 7943)),
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("v2xgw-replay-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mixed = dir.join("mixed.pcap");
    let pcap = write_pcap(Vec::new(), LINKTYPE_ETHERNET, &frames).expect("pcap");
    std::fs::write(&mixed, pcap).expect("write");

    let clean = replay(CAPTURE, CONFIG);
    let dirty = v2xgw(&[
        "replay",
        mixed.to_str().expect("utf-8"),
        "--config",
        CONFIG,
        "--ndjson",
        "-",
    ]);
    std::fs::remove_dir_all(&dir).expect("clean up");
    assert_eq!(dirty.status.code(), Some(1), "rejections give exit code 1");
    assert_eq!(
        clean.stdout, dirty.stdout,
        "bad input changed the good output"
    );
    let (c, d) = (clean.summary(), dirty.summary());
    let total = |v: &Value| -> u64 {
        v.as_object()
            .map_or(0, |m| m.values().map(|x| x.as_u64().expect("count")).sum())
    };
    let accounting = &d["accounting"];
    assert_eq!(d["balanced"], true, "{d}");
    assert_eq!(
        accounting["datagrams_in"].as_u64(),
        Some((good.len() + bad.len()) as u64)
    );
    assert_eq!(accounting["decoded"], c["accounting"]["decoded"], "{d}");
    let not_used = total(&accounting["rejected"]) + total(&accounting["dropped"])
        - total(&c["accounting"]["dropped"]);
    assert_eq!(not_used, bad.len() as u64, "{d}");
    // The log names the malformed datagrams, at most one WARN line per kind every 10 s of
    // the capture's clock (the capture lasts 10 s: one or two per kind).
    let kinds = accounting["rejected"].as_object().expect("by reason").len();
    let warned = dirty
        .stderr
        .lines()
        .filter(|l| l.contains("WARN") && l.contains("malformed datagram rejected"))
        .count();
    assert!(
        kinds <= warned && warned <= 2 * kinds,
        "{warned} WARN lines for {kinds} kinds of rejection among {} bad datagrams",
        total(&accounting["rejected"])
    );
    println!(
        "{} bad datagrams among {} good: rejected by reason {}, dropped {}",
        bad.len(),
        good.len(),
        accounting["rejected"],
        accounting["dropped"]
    );
}

#[test]
fn a_file_named_on_the_command_line_holds_one_replay_s_output() {
    let path =
        std::env::temp_dir().join(format!("v2xgw-replay-twice-{}.ndjson", std::process::id()));
    let file = path.to_str().expect("utf-8");
    let once = replay(CAPTURE, CONFIG);
    for _ in 0..2 {
        let out = v2xgw(&["replay", CAPTURE, "--config", CONFIG, "--ndjson", file]);
        assert!(out.status.success(), "{}", out.stderr);
    }
    let written = std::fs::read_to_string(&path).expect("output file");
    std::fs::remove_file(&path).ok();
    assert_eq!(
        written, once.stdout,
        "the second replay appended to the first"
    );
}

#[test]
fn log_format_json_writes_one_json_object_per_log_line() {
    let dir = std::env::temp_dir().join(format!("v2xgw-replay-json-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let config = dir.join("json-log.toml");
    let text = std::fs::read_to_string(repo(CONFIG)).expect("config");
    let text = text.replacen("format = \"text\"", "format = \"json\"", 1);
    assert!(
        text.contains("format = \"json\""),
        "no [log] format line in {CONFIG}"
    );
    std::fs::write(&config, text).expect("write config");
    let output = replay(CAPTURE, config.to_str().expect("utf-8"));
    assert!(output.status.success(), "{}", output.stderr);
    // Every stderr line is JSON: the log lines, then the summary.
    let lines: Vec<Value> = output
        .stderr
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect();
    let decided = lines
        .iter()
        .find(|l| {
            l["fields"]["message"]
                .as_str()
                .is_some_and(|m| m.starts_with("CPM convention decided"))
        })
        .expect("a decision logged");
    assert_eq!(decided["level"], "INFO");
    assert_eq!(decided["fields"]["station_id"], 1001, "{decided}");
    assert!(decided["timestamp"].is_string() && decided["target"].is_string());
    assert!(
        lines.last().is_some_and(|l| l["accounting"].is_object()),
        "the summary last"
    );
    std::fs::remove_dir_all(&dir).ok();
}
