//! Helpers shared by the end-to-end tests: running the binary, reading its NDJSON output and
//! the scenario's ground truth.
#![allow(dead_code)] // each test binary uses its own subset

pub mod broker;
pub mod daemon;
pub mod truth_check;

use std::process::Command;

use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use v2xgw_codec::link::capture::{frame_payload, read_capture, C2P_UDP_PORT};
use v2xgw_codec::link::{c2p, parse_datagram, Framing};
use v2xgw_estimator::Zonotope;
use v2xgw_frames::yaw_rad_from_heading_deg;
use v2xgw_sim::truth::{read_ndjson, TruthRoadUser, TruthStep};

/// What a run of the binary printed.
pub struct Output {
    /// Exit status.
    pub status: std::process::ExitStatus,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

impl Output {
    /// The JSON summary `v2xgw replay` prints last on stderr.
    pub fn summary(&self) -> Value {
        let line = self
            .stderr
            .lines()
            .rev()
            .find(|l| l.starts_with('{'))
            .unwrap_or_else(|| panic!("no summary in stderr: {}", self.stderr));
        serde_json::from_str(line).expect("summary JSON")
    }
}

/// Runs the binary with `args` from the repository root.
pub fn v2xgw(args: &[&str]) -> Output {
    let output = Command::new(env!("CARGO_BIN_EXE_v2xgw"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RUST_LOG")
        .output()
        .expect("run v2xgw");
    Output {
        status: output.status,
        stdout: String::from_utf8(output.stdout).expect("utf-8 stdout"),
        stderr: String::from_utf8(output.stderr).expect("utf-8 stderr"),
    }
}

/// `path` below the repository root.
pub fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The UDP payloads to port 7943 (the OBU datagrams) of a capture, with their time stamps.
pub fn capture_datagrams(capture: &str) -> Vec<(u128, Vec<u8>)> {
    let bytes = std::fs::read(repo(capture)).expect("capture");
    read_capture(&bytes)
        .expect("pcap")
        .iter()
        .map(|f| {
            let payload = frame_payload(f.link_type, &f.data, &[C2P_UDP_PORT])
                .expect("frame")
                .expect("UDP to 7943");
            (f.time_unix_ns, payload.bytes.to_vec())
        })
        .collect()
}

/// `v2xgw replay CAPTURE --config CONFIG --ndjson -`.
pub fn replay(capture: &str, config: &str) -> Output {
    v2xgw(&["replay", capture, "--config", config, "--ndjson", "-"])
}

/// [`replay`] writing its objects in `form` (`full` or `compact`: `--form`).
pub fn replay_in_form(capture: &str, config: &str, form: &str) -> Output {
    v2xgw(&[
        "replay", capture, "--config", config, "--ndjson", "-", "--form", form,
    ])
}

/// The fused objects of NDJSON output.
pub fn fused_objects(ndjson: &str) -> Vec<Value> {
    ndjson
        .lines()
        .map(|l| serde_json::from_str(l).expect("NDJSON line"))
        .collect()
}

/// A published set (`{"centre": [...], "generators": [[...], ...]}`) as a zonotope.
pub fn zonotope(set: &Value) -> Zonotope {
    let numbers = |v: &Value| -> Vec<f64> {
        v.as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect()
    };
    let centre = numbers(&set["centre"]);
    let generators: Vec<Vec<f64>> = set["generators"]
        .as_array()
        .expect("generators")
        .iter()
        .map(numbers)
        .collect();
    let g = DMatrix::from_fn(centre.len(), generators.len(), |i, j| generators[j][i]);
    Zonotope::new(DVector::from_vec(centre), g).expect("zonotope")
}

/// The geometry of a true road user in the forms the published sets are checked against.
pub trait TruthGeometry {
    /// The true state [east_m, north_m, speed_mps].
    fn state(&self) -> DVector<f64>;
    /// `p` ([east_m, north_m, ...]) in this road user's frame: x forward, y left, origin at its
    /// box centre; further coordinates unchanged.
    fn to_ego(&self, p: &DVector<f64>) -> DVector<f64>;
}

impl TruthGeometry for TruthRoadUser {
    fn state(&self) -> DVector<f64> {
        DVector::from_vec(vec![self.east_m, self.north_m, self.speed_mps])
    }

    fn to_ego(&self, p: &DVector<f64>) -> DVector<f64> {
        let (s, c) = yaw_rad_from_heading_deg(self.heading_deg).sin_cos();
        let (de, dn) = (p[0] - self.east_m, p[1] - self.north_m);
        let mut out = p.clone();
        out[0] = c * de + s * dn;
        out[1] = -s * de + c * dn;
        out
    }
}

/// The road user a published source (`{"station_id": ..., "object_id": ...}`) refers to at
/// `step`: the station itself (no object id) or the sender's object of that id.
pub fn source_road_user<'a>(step: &'a TruthStep, source: &Value) -> Option<&'a TruthRoadUser> {
    let station_id = u32::try_from(source["station_id"].as_u64()?).ok()?;
    let object_id = source["object_id"]
        .as_u64()
        .map(u16::try_from)
        .transpose()
        .ok()?;
    step.reported_road_user(station_id, object_id)
}

/// Reads a truth NDJSON file below the repository root.
pub fn truth_steps(path: &str) -> Vec<TruthStep> {
    let file = std::fs::File::open(repo(path)).expect("truth file");
    read_ndjson(std::io::BufReader::new(file)).expect("truth lines")
}

/// Where the facilities PDU of a C2P `datagram` starts, if it parses and carries one.
pub fn pdu_offset(datagram: &[u8]) -> Option<usize> {
    parse_datagram(Framing::C2p, datagram).ok()?.pdu_offset
}

/// Malformed versions of a C2P `datagram`: every truncation, and one wrong byte in each
/// header that names what follows: the C2P version, the 802.11 frame control (a management
/// frame), the BTP destination port (MAPEM, not decoded), the ITS PDU header's protocol
/// version and message id.
fn malformed(datagram: &[u8]) -> Vec<Vec<u8>> {
    let mut out: Vec<Vec<u8>> = (0..datagram.len())
        .map(|n| datagram[..n].to_vec())
        .collect();
    let parsed = parse_datagram(Framing::C2p, datagram).expect("a good datagram");
    let c2p_len = c2p::Packet::new_checked(datagram)
        .expect("C2P")
        .header_len();
    let mut edits = vec![(0, 0xee), (c2p_len, 0x00)];
    if let Some(pdu) = parsed.pdu_offset {
        edits.extend([(pdu - 3, 0xd3), (pdu, 0x7f), (pdu + 1, 0x63)]);
    }
    for (offset, value) in edits.into_iter().filter(|(o, _)| *o < datagram.len()) {
        let mut d = datagram.to_vec();
        d[offset] = value;
        if offset == pdu_port_low(&parsed) {
            d[offset - 1] = 0x07; // both bytes of the port: 0x07d3 = 2003
        }
        out.push(d);
    }
    out
}

/// Offset of the BTP destination port's low byte, if there is a PDU.
fn pdu_port_low(parsed: &v2xgw_codec::link::Datagram<'_>) -> usize {
    parsed.pdu_offset.map_or(usize::MAX, |p| p - 3)
}

/// Malformed versions of the first seven `good` C2P datagrams (one scenario step: NAV, CAMs,
/// CPMs) and 120 random datagrams of 1 to 1400 bytes from a fixed generator.
pub fn bad_datagrams(good: &[Vec<u8>]) -> Vec<Vec<u8>> {
    let mut bad: Vec<Vec<u8>> = good.iter().take(7).flat_map(|d| malformed(d)).collect();
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    for len in [1usize, 7, 24, 60, 200, 1400] {
        for _ in 0..20 {
            let d: Vec<u8> = (0..len)
                .map(|_| {
                    x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                    (x >> 56) as u8
                })
                .collect();
            bad.push(d);
        }
    }
    bad
}

/// A place in an interleaved sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// The good datagram of this index.
    Good(usize),
    /// The bad datagram of this index, placed after the good one of the second index.
    Bad(usize, usize),
}

/// Good datagrams in order, each followed by three bad ones; the rest of the bad ones last.
pub fn interleave(good: usize, bad: usize) -> Vec<Slot> {
    let mut out = Vec::with_capacity(good + bad);
    let mut next_bad = 0..bad;
    for g in 0..good {
        out.push(Slot::Good(g));
        out.extend(next_bad.by_ref().take(3).map(|b| Slot::Bad(b, g)));
    }
    out.extend(next_bad.map(|b| Slot::Bad(b, good.saturating_sub(1))));
    out
}
