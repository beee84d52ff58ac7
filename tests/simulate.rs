//! End to end: `v2xgw simulate` and the bundled occluded-crossing fixture.
//!
//! - the simulator is deterministic, and the committed fixture is what the documented command
//!   makes (so any drift fails here);
//! - every frame of the fixture decodes, with the expected counts per station, message type
//!   and C2P record, at the times the truth file gives;
//! - the key one: every CAM and every CPM object, mapped through `v2xgw-frames` with the
//!   scenario's station bounds, gives strips that contain the true state `[east, north,
//!   speed]` of the road user it is about (and heading intervals and footprints that contain
//!   its heading and size): the noise stays inside the bounds the daemon derives.
//!
//! The mapping from the codec's SI view to the frames structs is written here, test-local.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::DVector;
use serde_json::Value;
use v2xgw_codec::link::c2p;
use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT};
use v2xgw_codec::link::geonet::extended;
use v2xgw_codec::link::Framing;
use v2xgw_codec::view::{self, GenerationTime, MessageView, ObjectFrame};
use v2xgw_codec::{decode_with_port, encode, MessageType};
use v2xgw_frames::{
    measure_object, station_observation, yaw_rad_from_heading_deg, CpmConventions, Geodetic,
    LocalTangentFrame, Observation, SenderFrame, StationBounds, StationPose, StationType,
    StripAxes,
};

const SCENARIO: &str = "config/scenarios/occluded_crossing.toml";
const FIXTURE_PCAP: &str = "fixtures/scenario/occluded_crossing.pcap";
const FIXTURE_TRUTH: &str = "fixtures/scenario/occluded_crossing.truth.ndjson";

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A fresh directory for one test's outputs.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("v2xgw-simulate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `v2xgw simulate SCENARIO --pcap DIR/out.pcap --truth DIR/out.ndjson EXTRA...`;
/// returns the pcap and truth bytes.
fn simulate(dir: &Path, extra: &[&str]) -> (Vec<u8>, Vec<u8>) {
    let pcap = dir.join("out.pcap");
    let truth = dir.join("out.ndjson");
    let output = Command::new(env!("CARGO_BIN_EXE_v2xgw"))
        .current_dir(repo(""))
        .arg("simulate")
        .arg(SCENARIO)
        .arg("--pcap")
        .arg(&pcap)
        .arg("--truth")
        .arg(&truth)
        .args(extra)
        .output()
        .expect("v2xgw runs");
    assert!(
        output.status.success(),
        "simulate failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: Value = serde_json::from_slice(&output.stdout).expect("a JSON summary");
    assert_eq!(summary["steps"], 100);
    assert_eq!(summary["frames"], 700);
    (std::fs::read(pcap).unwrap(), std::fs::read(truth).unwrap())
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_other_noise() {
    let dir = scratch("determinism");
    let (pcap_a, truth_a) = simulate(&dir, &["--seed", "7"]);
    let (pcap_b, truth_b) = simulate(&dir, &["--seed", "7"]);
    assert!(pcap_a == pcap_b, "same seed, different pcap");
    assert!(truth_a == truth_b, "same seed, different truth");
    let (pcap_c, truth_c) = simulate(&dir, &["--seed", "8"]);
    assert_eq!(pcap_a.len(), pcap_c.len(), "same frames, other values");
    assert!(pcap_a != pcap_c, "another seed must draw other noise");
    assert!(truth_a == truth_c, "the truth does not depend on the noise");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_committed_fixture_is_what_the_documented_command_makes() {
    let dir = scratch("fixture");
    // fixtures/scenario/README.md: the scenario's own seed, no --seed.
    let (pcap, truth) = simulate(&dir, &[]);
    let committed_pcap = std::fs::read(repo(FIXTURE_PCAP)).unwrap();
    let committed_truth = std::fs::read(repo(FIXTURE_TRUTH)).unwrap();
    assert!(
        pcap == committed_pcap,
        "{FIXTURE_PCAP} differs from what the simulator makes: regenerate it (README)"
    );
    assert!(
        truth == committed_truth,
        "{FIXTURE_TRUTH} differs from what the simulator makes: regenerate it (README)"
    );
    assert!(
        pcap.len() + truth.len() < 1_000_000,
        "the fixture stays small"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// A daemon configuration (as `v2xgw check-config` accepts it) whose `[station_types]` are the
/// scenario's, with every type's `confidence_scale` set to `scale`.
fn daemon_config(scale: f64) -> String {
    let scenario: toml::Table = std::fs::read_to_string(repo(SCENARIO))
        .unwrap()
        .parse()
        .unwrap();
    let mut types = scenario["station_types"].as_table().unwrap().clone();
    for (_, bounds) in types.iter_mut() {
        bounds.as_table_mut().unwrap()["confidence_scale"] = toml::Value::Float(scale);
    }
    let mut station_types = toml::Table::new();
    station_types.insert("station_types".into(), toml::Value::Table(types));
    format!(
        r#"[ego]
station_id = 1001
pose_source = "cam"
length_m = 12.0
width_m = 2.55

[origin]
latitude_deg = 59.17
longitude_deg = 17.63
altitude_m = 30.0

[[inputs]]
name = "obu"
bind = "0.0.0.0:7943"
framing = "c2p"

[object_classes.default]
max_acceleration_mps2 = 4.0
max_turn_rate_radps = 1.0

[tracking]
timeout_s = 2.0
max_objects = 100
reduction_order = 10
stale_after_ms = 1000
future_tolerance_ms = 100

[outputs]
ndjson = "stdout"

[metrics]
listen = "127.0.0.1:9100"

{}"#,
        toml::to_string(&station_types).unwrap()
    )
}

#[test]
fn config_takes_the_station_types_from_the_daemon_configuration() {
    let dir = scratch("config");
    let (pcap, truth) = simulate(&dir, &[]);
    let same = dir.join("same.toml");
    std::fs::write(&same, daemon_config(2.0)).unwrap();
    let (pcap_same, truth_same) = simulate(&dir, &["--config", same.to_str().unwrap()]);
    assert!(
        pcap == pcap_same && truth == truth_same,
        "the same bounds, the same run"
    );
    let wider = dir.join("wider.toml");
    std::fs::write(&wider, daemon_config(3.0)).unwrap();
    let (pcap_wider, truth_wider) = simulate(&dir, &["--config", wider.to_str().unwrap()]);
    assert!(pcap != pcap_wider, "a wider bound draws other errors");
    assert!(truth == truth_wider);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_fixture_bounds_are_the_daemon_configuration_s() {
    let config = repo("config/v2xgw.toml");
    if !config.is_file() {
        eprintln!("SKIP: {} is absent", config.display());
        return;
    }
    let dir = scratch("daemon-config");
    let (pcap, truth) = simulate(&dir, &["--config", config.to_str().unwrap()]);
    assert!(
        pcap == std::fs::read(repo(FIXTURE_PCAP)).unwrap()
            && truth == std::fs::read(repo(FIXTURE_TRUTH)).unwrap(),
        "the scenario's [station_types] differ from config/v2xgw.toml's: copy them over and \
         regenerate the fixture"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_scenario_with_an_unknown_key_or_a_dangling_name_is_refused() {
    let dir = scratch("refused");
    let text = std::fs::read_to_string(repo(SCENARIO)).unwrap();
    for (name, bad, complaint) in [
        (
            "unknown_key.toml",
            text.replacen("speed_mps = 8.0", "speed_mps = 8.0\ncolour = \"red\"", 1),
            "unknown field `colour`",
        ),
        (
            "dangling.toml",
            text.replacen(
                r#"perceives = ["pv", "sv"]"#,
                r#"perceives = ["pv", "tram"]"#,
                1,
            ),
            "perceives `tram`, which is not a road user",
        ),
    ] {
        assert_ne!(bad, text, "{name}: the edit applies");
        let path = dir.join(name);
        std::fs::write(&path, bad).unwrap();
        let output = Command::new(env!("CARGO_BIN_EXE_v2xgw"))
            .arg("simulate")
            .arg(&path)
            .arg("--pcap")
            .arg(dir.join("x.pcap"))
            .arg("--truth")
            .arg(dir.join("x.ndjson"))
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2), "{name}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(complaint), "{name}: {stderr}");
        assert!(!dir.join("x.pcap").exists(), "{name}: nothing written");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// The truth lines of the fixture.
fn truth() -> Vec<Value> {
    std::fs::read_to_string(repo(FIXTURE_TRUTH))
        .unwrap()
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect()
}

/// One record the truth file says the capture holds, in capture order.
#[derive(Debug, Clone)]
struct Expected {
    /// Index of the truth line (step).
    step: usize,
    /// Capture time, Unix ns.
    capture_unix_ns: u64,
    /// The truth file's message entry; `None` for a NAV record.
    message: Option<Value>,
}

fn expected_records(truth: &[Value]) -> Vec<Expected> {
    let mut records = Vec::new();
    for (step, line) in truth.iter().enumerate() {
        if let Some(ns) = line["nav_capture_unix_ns"].as_u64() {
            records.push(Expected {
                step,
                capture_unix_ns: ns,
                message: None,
            });
        }
        for message in line["messages"].as_array().unwrap() {
            records.push(Expected {
                step,
                capture_unix_ns: message["capture_unix_ns"].as_u64().unwrap(),
                message: Some(message.clone()),
            });
        }
    }
    records
}

/// A decoded fixture frame with what the truth says about it.
struct Frame {
    expected: Expected,
    record: c2p::Repr,
    view: Option<MessageView>,
    message: Option<MessageType>,
}

/// Reads the committed capture, checks each frame against the truth's list of records (order,
/// time, record type, GN timestamp, canonical encoding) and decodes it.
fn frames(truth: &[Value]) -> Vec<Frame> {
    let bytes = std::fs::read(repo(FIXTURE_PCAP)).unwrap();
    let captured = read_capture(&bytes).unwrap();
    let expected = expected_records(truth);
    assert_eq!(captured.len(), expected.len(), "one frame per truth record");
    let mut frames = Vec::new();
    for (frame, expected) in captured.iter().zip(expected) {
        let n = frame.number;
        assert_eq!(
            frame.time_unix_ns,
            u128::from(expected.capture_unix_ns),
            "frame {n}"
        );
        let datagram = frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::C2p)
            .unwrap_or_else(|e| panic!("frame {n}: {e}"))
            .unwrap_or_else(|| panic!("frame {n} is not OBU traffic"));
        let record = datagram.layers.c2p.expect("a C2P record");
        assert_eq!(
            u128::from(record.time().unix_ms()) * 1_000_000,
            frame.time_unix_ns,
            "frame {n}: C2P time"
        );
        let its_ms = truth[expected.step]["timestamp_its_ms"].as_u64().unwrap();
        let Some(message) = &expected.message else {
            assert!(matches!(record, c2p::Repr::Nav { .. }), "frame {n}");
            assert!(datagram.pdu.is_none());
            frames.push(Frame {
                expected,
                record,
                view: None,
                message: None,
            });
            continue;
        };
        match (message["record"].as_str().unwrap(), record) {
            ("dsrc_rx", c2p::Repr::DsrcRx { .. }) | ("dsrc_tx", c2p::Repr::DsrcTx { .. }) => {}
            (want, got) => panic!("frame {n}: {want} expected, {got:?} found"),
        }
        let geonet = datagram.layers.geonet.as_ref().expect("GeoNetworking");
        let extended::Repr::SingleHop { source, .. } = &geonet.extended else {
            panic!("frame {n}: not a single-hop broadcast");
        };
        assert_eq!(
            u64::from(source.timestamp_ms),
            its_ms % (1 << 32),
            "frame {n}: GN timestamp"
        );
        let pdu = datagram.pdu.expect("a facilities PDU");
        let decoded =
            decode_with_port(pdu, datagram.btp_port()).unwrap_or_else(|e| panic!("frame {n}: {e}"));
        assert_eq!(encode(&decoded).unwrap(), pdu, "frame {n}: canonical UPER");
        assert_eq!(
            u64::from(decoded.station_id()),
            message["station_id"].as_u64().unwrap(),
            "frame {n}"
        );
        let kind = match decoded.message_type() {
            MessageType::Cam => "cam",
            MessageType::CpmV1 => "cpm_v1",
            MessageType::CpmV2 => "cpm_v2",
            MessageType::Denm => "denm",
        };
        assert_eq!(kind, message["message"], "frame {n}");
        let view = view::view(&decoded);
        match view.time {
            GenerationTime::DeltaMs(delta) => {
                assert_eq!(
                    u64::from(delta),
                    its_ms % 65_536,
                    "frame {n}: generationDeltaTime"
                )
            }
            GenerationTime::TimestampItsMs(ms) => assert_eq!(ms, its_ms, "frame {n}"),
        }
        for object in &view.objects {
            assert_eq!(object.measurement_delta_ms, 0, "frame {n}");
        }
        frames.push(Frame {
            expected,
            record,
            view: Some(view),
            message: Some(decoded.message_type()),
        });
    }
    frames
}

#[test]
fn every_fixture_frame_decodes_with_the_expected_counts() {
    let truth = truth();
    assert_eq!(truth.len(), 100);
    let frames = frames(&truth);
    let mut counts: BTreeMap<(u32, String), usize> = BTreeMap::new();
    let mut objects: BTreeMap<(u32, String), usize> = BTreeMap::new();
    for frame in &frames {
        let record = match frame.record {
            c2p::Repr::DsrcRx { .. } => "rx",
            c2p::Repr::DsrcTx { .. } => "tx",
            c2p::Repr::Nav { .. } => "nav",
        };
        let (station, message) = match (&frame.view, frame.message) {
            (Some(view), Some(message)) => (view.station_id, format!("{message:?} {record}")),
            _ => (1001, "NAV".to_owned()),
        };
        *counts.entry((station, message)).or_default() += 1;
        if let Some(message) = &frame.expected.message {
            for object in message["objects"].as_array().into_iter().flatten() {
                let user = object["road_user"].as_str().unwrap().to_owned();
                *objects.entry((station, user)).or_default() += 1;
            }
        }
    }
    let expected: BTreeMap<(u32, String), usize> = [
        ((1001, "NAV"), 100),
        ((1001, "Cam tx"), 100),
        ((1001, "CpmV1 tx"), 100),
        ((1002, "Cam rx"), 100),
        ((1003, "Cam rx"), 100),
        ((1003, "CpmV1 rx"), 100),
        ((2001, "CpmV2 rx"), 100),
    ]
    .into_iter()
    .map(|((s, m), n)| ((s, m.to_owned()), n))
    .collect();
    assert_eq!(counts, expected);
    // The EV sees the PV throughout and the SV once it is within 80 m (from step 9); never the
    // pedestrian, whom the SV and the RSU report in every CPM.
    let expected_objects: BTreeMap<(u32, String), usize> = [
        ((1001, "pv"), 100),
        ((1001, "sv"), 91),
        ((1003, "pedestrian"), 100),
        ((1003, "pv"), 100),
        ((2001, "pedestrian"), 100),
        ((2001, "pv"), 100),
        ((2001, "sv"), 100),
    ]
    .into_iter()
    .map(|((s, u), n)| ((s, u.to_owned()), n))
    .collect();
    assert_eq!(objects, expected_objects);
}

/// The scenario's origin and `[station_types]`, as the daemon would read them.
struct Bounds {
    frame: LocalTangentFrame,
    types: BTreeMap<String, StationBounds>,
}

impl Bounds {
    fn load() -> Self {
        let table: toml::Table = std::fs::read_to_string(repo(SCENARIO))
            .unwrap()
            .parse()
            .unwrap();
        let origin = &table["origin"];
        let frame = LocalTangentFrame::new(
            Geodetic::new(
                origin["latitude_deg"].as_float().unwrap(),
                origin["longitude_deg"].as_float().unwrap(),
                origin["altitude_m"].as_float().unwrap(),
            )
            .unwrap(),
        )
        .unwrap();
        let types = table["station_types"].clone().try_into().unwrap();
        Self { frame, types }
    }

    /// `[station_types.<type>]`, else `default` (the daemon's rule).
    fn for_type(&self, station_type: StationType) -> &StationBounds {
        self.types
            .get(station_type.name())
            .unwrap_or(&self.types["default"])
    }
}

/// Counts of what was checked.
#[derive(Debug, Default)]
struct Containment {
    strips: usize,
    measurements: usize,
    by_kind: BTreeMap<&'static str, usize>,
    headings: usize,
    footprints: usize,
}

impl Containment {
    /// Asserts that `m` contains the truth `user` (every strip, the heading, the footprint).
    fn check(&mut self, kind: &'static str, what: &str, m: &Observation, user: &Value) {
        assert!(!m.fallbacks.any(), "{what}: fell back: {:?}", m.fallbacks);
        let f = |key: &str| user[key].as_f64().unwrap();
        let x = DVector::from_vec(vec![f("east_m"), f("north_m"), f("speed_mps")]);
        for (i, strip) in m.strips.iter().enumerate() {
            assert!(
                strip.contains(&x),
                "{what}: strip {i} {strip:?} misses the truth {x:?} by {} ({})",
                strip.excess(&x),
                user["name"]
            );
            self.strips += 1;
        }
        let yaw = yaw_rad_from_heading_deg(f("heading_deg"));
        assert!(
            m.heading.contains(yaw),
            "{what}: heading {:?} misses {yaw}",
            m.heading
        );
        self.headings += 1;
        assert!(
            m.footprint.length.contains(f("length_m")) && m.footprint.width.contains(f("width_m")),
            "{what}: footprint {:?} misses {user}",
            m.footprint
        );
        self.footprints += 1;
        self.measurements += 1;
        *self.by_kind.entry(kind).or_default() += 1;
    }
}

#[test]
fn every_cam_and_cpm_object_maps_to_strips_that_contain_the_truth() {
    let truth = truth();
    let bounds = Bounds::load();
    let mut counted = Containment::default();
    for frame in frames(&truth) {
        let (Some(view), Some(message)) = (&frame.view, &frame.expected.message) else {
            continue;
        };
        let step = &truth[frame.expected.step];
        let users = step["road_users"].as_array().unwrap();
        let by_name = |name: &str| users.iter().find(|u| u["name"] == name).unwrap();
        let what = format!(
            "step {} station {} {:?}",
            step["step"], view.station_id, view.message
        );
        let pose = StationPose::from_view(view, 0.0).unwrap();
        let sender =
            SenderFrame::resolve(&pose, &bounds.frame, bounds.for_type(pose.station_type)).unwrap();
        // The sender itself (CAMs, and a CPM v1 vehicle's originating container).
        if !pose.station_type.is_rsu() && view.message != MessageType::CpmV2 {
            let own = users
                .iter()
                .find(|u| u["station_id"].as_u64() == Some(u64::from(view.station_id)))
                .unwrap();
            let m = station_observation(&sender, StripAxes::Sender).unwrap();
            let kind = if view.message == MessageType::Cam {
                "cam"
            } else {
                "cpm sender"
            };
            counted.check(kind, &what, &m, own);
        }
        let ids: BTreeMap<u64, &str> = message["objects"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|o| {
                (
                    o["object_id"].as_u64().unwrap(),
                    o["road_user"].as_str().unwrap(),
                )
            })
            .collect();
        assert_eq!(ids.len(), view.objects.len(), "{what}");
        for object in &view.objects {
            let id = u64::from(object.object_id.unwrap());
            let user = by_name(ids[&id]);
            let kind = match object.frame {
                ObjectFrame::SenderReferencePoint => "cpm v1 object",
                ObjectFrame::EastNorthAtReference => "cpm v2 object",
            };
            let m = measure_object(object, &sender, &CpmConventions::default()).unwrap();
            counted.check(kind, &format!("{what} object {id}"), &m, user);
        }
    }
    println!(
        "containment: {} strips of {} measurements ({:?}), {} heading intervals, {} footprints \
         contain the truth; 0 misses",
        counted.strips, counted.measurements, counted.by_kind, counted.headings, counted.footprints
    );
    // 300 CAMs, 200 CPM v1 senders (EV and SV), 191 + 200 CPM v1 objects, 300 CPM v2 objects.
    assert_eq!(counted.measurements, 300 + 200 + 391 + 300);
    assert_eq!(counted.strips, 3 * counted.measurements);
}
