//! `v2xgw decode`: captures (pcap/pcapng), hex or raw files to NDJSON, one object per frame.
//!
//! Every frame ends as a record: decoded (every layer's header and the message), skipped (not
//! OBU traffic, or a datagram without a facilities PDU) or rejected (the error's kind, layer,
//! offset or field); decoding goes on after an error.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde_json::{json, Value};
use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT};
use v2xgw_codec::link::{parse_datagram, Datagram, Framing, LinkError};
use v2xgw_codec::{decode_with_port, json as message_json, view::view, DecodeError};
use v2xgw_security::Verifier;

use v2xgw::config::Security;

/// Arguments of `v2xgw decode`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Files to decode: pcap or pcapng captures (link types Ethernet, 802.11, radiotap, Linux
    /// cooked, raw IP), or text files with one datagram per line as hex (blank lines and `#`
    /// lines are skipped; a name may precede the hex), or any other file as one raw datagram.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Framing of hex and raw inputs: facilities, btp, gn, ethernet, c2p or auto.
    #[arg(long, default_value = "facilities")]
    framing: Framing,
    /// UDP port of OBU datagrams inside captures.
    #[arg(long, default_value_t = C2P_UDP_PORT)]
    udp_port: u16,
    /// Framing of the UDP payloads on `--udp-port` inside captures.
    #[arg(long, default_value = "c2p")]
    udp_framing: Framing,
    /// Also print each message's SI view (units in the field names, unavailable values null).
    #[arg(long)]
    view: bool,
    /// Print only counts per message type, station and error kind.
    #[arg(long)]
    summary: bool,
}

/// One unit of input: a captured frame or a hex line / raw file.
struct Unit {
    /// Where it came from: `{"file", "frame"}` or `{"file", "line"}` (and a name).
    origin: Value,
    /// Capture link type, for captured frames.
    link_type: Option<u32>,
    /// The bytes, or why the line is not hex.
    bytes: Result<Vec<u8>, String>,
}

/// Counts for `--summary`.
#[derive(Default)]
struct DecodeSummary {
    frames: u64,
    decoded: BTreeMap<String, u64>,
    stations: BTreeMap<u32, u64>,
    skipped: BTreeMap<String, u64>,
    rejected: BTreeMap<String, u64>,
    signatures: BTreeMap<String, u64>,
}

/// Decodes every frame of every file; `Ok(false)` when some frame was rejected.
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut summary = DecodeSummary::default();
    // One verifier for the whole run: a certificate seen in one file verifies the digest-signed
    // packets of the next.
    let mut verifier = Verifier::new(Security::default().certificates as usize);
    for file in &args.files {
        for unit in read_units(file)? {
            let record = record(args, &unit, &mut verifier, &mut summary);
            if !args.summary {
                writeln!(out, "{record}")?;
            }
        }
    }
    if args.summary {
        let stations: BTreeMap<String, u64> = summary
            .stations
            .iter()
            .map(|(id, n)| (id.to_string(), *n))
            .collect();
        let total = |m: &BTreeMap<String, u64>| m.values().sum::<u64>();
        writeln!(
            out,
            "{}",
            json!({
                "frames": summary.frames,
                "decoded": total(&summary.decoded),
                "skipped": total(&summary.skipped),
                "rejected": total(&summary.rejected),
                "decoded_by_type": summary.decoded,
                "decoded_by_station": stations,
                "skipped_by_reason": summary.skipped,
                "rejected_by_kind": summary.rejected,
                "signatures_by_verdict": summary.signatures,
            })
        )?;
    }
    Ok(summary.rejected.is_empty())
}

/// The output record of one unit, counted into `summary`; a secured packet's signature is
/// checked by `verifier` (its verdict in `layers.geonet.secured.signature`).
fn record(args: &Args, unit: &Unit, verifier: &mut Verifier, summary: &mut DecodeSummary) -> Value {
    summary.frames += 1;
    let mut record = unit.origin.clone();
    let bytes = match &unit.bytes {
        Ok(bytes) => bytes,
        Err(reason) => return reject(record, summary, "input", "not_hex", json!(reason)),
    };
    let datagram = match unit.link_type {
        Some(link_type) => frame_datagram(link_type, bytes, args.udp_port, args.udp_framing),
        None => parse_datagram(args.framing, bytes).map(Some),
    };
    let datagram: Datagram<'_> = match datagram {
        Ok(Some(datagram)) => datagram,
        Ok(None) => return skip(record, summary, "not_obu_traffic"),
        Err(e) => return reject_link(record, summary, &e),
    };
    record["layers"] = serde_json::to_value(&datagram).unwrap_or(Value::Null);
    if let Some(envelope) = datagram.secured_envelope {
        let verdict = verifier.verify(envelope);
        *summary
            .signatures
            .entry(verdict.label().to_owned())
            .or_default() += 1;
        record["layers"]["geonet"]["secured"]["signature"] = json!(verdict.label());
    }
    let Some(pdu) = datagram.pdu else {
        return skip(record, summary, "no_facilities_pdu");
    };
    match decode_with_port(pdu, datagram.btp_port()) {
        Ok(message) => {
            let message_type = message.message_type().name();
            *summary.decoded.entry(message_type.to_owned()).or_default() += 1;
            *summary.stations.entry(message.station_id()).or_default() += 1;
            record["message"] = message_json::to_value(&message).unwrap_or(Value::Null);
            if args.view {
                record["view"] = serde_json::to_value(view(&message)).unwrap_or(Value::Null);
            }
            record
        }
        Err(e) => reject_facilities(record, summary, &e),
    }
}

fn skip(mut record: Value, summary: &mut DecodeSummary, reason: &str) -> Value {
    *summary.skipped.entry(reason.to_owned()).or_default() += 1;
    record["skipped"] = Value::from(reason);
    record
}

fn reject(
    mut record: Value,
    summary: &mut DecodeSummary,
    layer: &str,
    kind: &str,
    detail: Value,
) -> Value {
    *summary
        .rejected
        .entry(format!("{layer}/{kind}"))
        .or_default() += 1;
    record["error"] = json!({ "layer": layer, "kind": kind, "detail": detail });
    record
}

fn reject_link(record: Value, summary: &mut DecodeSummary, e: &LinkError) -> Value {
    let mut record = reject(
        record,
        summary,
        e.layer().name(),
        e.kind(),
        json!(e.to_string()),
    );
    record["error"]["offset"] = Value::from(e.offset());
    record
}

fn reject_facilities(record: Value, summary: &mut DecodeSummary, e: &DecodeError) -> Value {
    reject(
        record,
        summary,
        "facilities",
        e.kind(),
        json!(e.to_string()),
    )
}

/// The units of one file: the frames of a capture, the hex lines of a text file, or the whole
/// file as one raw datagram.
fn read_units(path: &Path) -> anyhow::Result<Vec<Unit>> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let file = path.display().to_string();
    if let Ok(frames) = read_capture(&bytes) {
        return Ok(frames
            .into_iter()
            .map(|frame| Unit {
                origin: json!({ "file": file, "frame": frame.number, "time_unix_ns": frame.time_unix_ns.to_string() }),
                link_type: Some(frame.link_type),
                bytes: Ok(frame.data),
            })
            .collect());
    }
    let hex_text = std::str::from_utf8(&bytes)
        .ok()
        .filter(|text| {
            text.chars()
                .all(|c| c.is_ascii_graphic() || c.is_ascii_whitespace())
        })
        .filter(|text| text.lines().any(is_datagram_line));
    let Some(text) = hex_text else {
        return Ok(vec![Unit {
            origin: json!({ "file": file, "line": 1 }),
            link_type: None,
            bytes: Ok(bytes),
        }]);
    };
    Ok(text
        .lines()
        .enumerate()
        .filter(|(_, line)| is_datagram_line(line))
        .map(|(index, line)| {
            let mut words = line.split_whitespace();
            let hex = words.next_back().unwrap_or_default();
            let mut origin = json!({ "file": file, "line": index + 1 });
            if let Some(name) = words.next() {
                origin["name"] = Value::from(name);
            }
            Unit {
                origin,
                link_type: None,
                bytes: hex::decode(hex).map_err(|e| e.to_string()),
            }
        })
        .collect())
}

fn is_datagram_line(line: &str) -> bool {
    let line = line.trim();
    !line.is_empty() && !line.starts_with('#')
}
