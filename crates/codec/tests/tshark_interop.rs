//! Interoperability with Wireshark's `tshark` (4.0), a decoder we did not write: for every frame
//! of our link fixtures, of C2P datagrams re-wrapped as 802.11 frames (tshark 4.0 has no C2P
//! dissector) and of the ms-van3t capture, tshark's decode (`tshark -T json`) and ours agree on
//! the GeoNetworking headers, the BTP port and every integer field of the CAM, DENM and CPM v1
//! that tshark decodes (it has no CPM v2 dissector, and none for the pre-standard messageID 255).
//!
//! Skipped with a message when `tshark` is not installed (`.ci/run` installs it).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use v2xgw_codec::link::capture::{
    frame_datagram, read_capture, write_pcap, C2P_UDP_PORT, LINKTYPE_IEEE802_11,
};
use v2xgw_codec::link::{parse_datagram, Datagram, Framing};
use v2xgw_codec::{decode_with_port, json};

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// `tshark -T json` of a capture: one `_source.layers` object per frame, or `None` (skip).
fn tshark_layers(pcap: &Path) -> Option<Vec<Value>> {
    let output = match Command::new("tshark")
        .arg("-r")
        .arg(pcap)
        .args(["-T", "json"])
        .output()
    {
        Ok(output) => output,
        Err(_) => {
            eprintln!("SKIP: tshark is not installed");
            return None;
        }
    };
    assert!(
        output.status.success(),
        "tshark failed on {}",
        pcap.display()
    );
    let frames: Vec<Value> = serde_json::from_slice(&output.stdout).expect("tshark JSON");
    Some(
        frames
            .into_iter()
            .map(|f| f["_source"]["layers"].clone())
            .collect(),
    )
}

/// tshark's value of a field as an integer (it writes numbers as decimal or 0x-hex strings).
fn int(value: &Value) -> Option<i64> {
    let text = value.as_str()?;
    match text.strip_prefix("0x") {
        Some(hex) => i64::from_str_radix(hex, 16).ok(),
        None => text.parse().ok(),
    }
}

/// The first value of `field` anywhere under `tree`.
fn find<'a>(tree: &'a Value, field: &str) -> Option<&'a Value> {
    match tree {
        Value::Object(map) => map
            .get(field)
            .or_else(|| map.values().find_map(|v| find(v, field))),
        Value::Array(items) => items.iter().find_map(|v| find(v, field)),
        _ => None,
    }
}

/// The subtree tshark 4.0 mis-decodes: in `denm_full`, after the non-ASCII UTF8String
/// companyName ("Åkeri AB", 9 octets) tshark reads "8p" and garbage for the rest of
/// stationaryVehicle, where asn1tools, pycrate and we agree. `known_divergence_*` pins it.
const TSHARK_DIVERGES_IN: &str = "stationaryVehicle";

/// An ASN.1 identifier as both sides can compare it (tshark writes `-` as `_`).
fn identifier(name: &str) -> String {
    name.replace('-', "_")
}

/// Integer leaves as (ASN.1 identifier, value), and SEQUENCE OF lengths as (name, count):
/// from tshark's `its` tree (field names `its.x`, `cam.x`, `denm.x`, `cpm.x`; PER bookkeeping
/// `per.*` left out; SEQUENCE OF items of a plain type are named by their type, upper case,
/// and left out: their count is compared) ...
fn tshark_integers(tree: &Value, out: &mut Vec<(String, i64)>) {
    let Value::Object(map) = tree else {
        if let Value::Array(items) = tree {
            items.iter().for_each(|v| tshark_integers(v, out));
        }
        return;
    };
    for (key, value) in map {
        let name = key.rsplit('.').next().unwrap_or(key);
        if key.starts_with("per.") || name.starts_with(TSHARK_DIVERGES_IN) {
            continue;
        }
        match value {
            Value::String(_) if name.starts_with(|c: char| c.is_ascii_uppercase()) => {}
            Value::String(_) => out.extend(int(value).map(|v| (identifier(name), v))),
            other => tshark_integers(other, out),
        }
    }
}

/// ... and from our JSON form (JER), where enumerations and bit strings are strings (a
/// variable-size BIT STRING is `{"length", "value"}`).
fn our_integers(tree: &Value, name: &str, out: &mut Vec<(String, i64)>) {
    match tree {
        Value::Object(map)
            if map.len() == 2 && map.contains_key("length") && map["value"].is_string() => {}
        Value::Object(map) => map
            .iter()
            .filter(|(k, _)| *k != TSHARK_DIVERGES_IN)
            .for_each(|(k, v)| our_integers(v, k, out)),
        Value::Array(items) => {
            // A SEQUENCE OF inside a SEQUENCE OF has no field name: tshark names it by type.
            if !name.is_empty() {
                out.push((identifier(name), items.len() as i64));
            }
            for item in items {
                match item {
                    Value::Array(_) => our_integers(item, "", out),
                    Value::Object(_) => our_integers(item, name, out),
                    _ => {}
                }
            }
        }
        Value::Number(n) => out.push((identifier(name), n.as_i64().expect("integer"))),
        _ => {}
    }
}

/// tshark's GN header type value of our header type name.
fn header_type_code(name: &str) -> i64 {
    match name {
        "single_hop_broadcast" => 0x50,
        "topo_scoped_broadcast" => 0x51,
        "geo_broadcast_circle" => 0x40,
        other => panic!("no tshark code listed for {other}"),
    }
}

/// Compares one frame; returns whether the facilities message was compared too.
fn compare_frame(what: &str, ours: &Datagram<'_>, theirs: &Value) -> bool {
    let layers = serde_json::to_value(ours).unwrap();
    let gn = &layers["geonet"];
    let tg = &theirs["gnw"];
    let eq = |field: &str, expected: i64| {
        let value = find(tg, field).and_then(int);
        assert_eq!(value, Some(expected), "{what}: {field}");
    };
    eq("geonw.bh.version", 1);
    eq(
        "geonw.bh.rhl",
        gn["basic"]["remaining_hop_limit"].as_i64().unwrap(),
    );
    eq(
        "geonw.bh.lt.mult",
        gn["basic"]["lifetime_multiplier"].as_i64().unwrap(),
    );
    eq(
        "geonw.ch.htype",
        header_type_code(gn["common"]["header_type"].as_str().unwrap()),
    );
    eq(
        "geonw.ch.plength",
        gn["common"]["payload_len"].as_i64().unwrap(),
    );
    eq(
        "geonw.ch.mhl",
        gn["common"]["max_hop_limit"].as_i64().unwrap(),
    );
    eq(
        "geonw.ch.tclass",
        gn["common"]["traffic_class"].as_i64().unwrap(),
    );
    let source = &gn["extended"]["source"];
    let scaled = |v: &Value, per_unit: f64| (v.as_f64().unwrap() * per_unit).round() as i64;
    eq("geonw.src_pos.lat", scaled(&source["latitude_deg"], 1e7));
    eq("geonw.src_pos.long", scaled(&source["longitude_deg"], 1e7));
    eq("geonw.src_pos.speed", scaled(&source["speed_mps"], 100.0));
    eq("geonw.src_pos.hdg", scaled(&source["heading_deg"], 10.0));
    eq(
        "geonw.src_pos.tst",
        source["timestamp_ms"].as_i64().unwrap(),
    );
    eq(
        "geonw.src_pos.addr.type",
        source["address"]["station_type"].as_i64().unwrap(),
    );
    let port = ours.btp_port().unwrap();
    let their_port = find(&theirs["btpb"], "btpb.dstport").and_then(int);
    assert_eq!(their_port, Some(i64::from(port)), "{what}: BTP port");

    // tshark marks a PDU it could not dissect with a trailing "data" protocol.
    let protocols = theirs["frame"]["frame.protocols"]
        .as_str()
        .unwrap_or_default();
    if !protocols.ends_with(":its") {
        return false;
    }
    let message = decode_with_port(ours.pdu.unwrap(), Some(port)).unwrap();
    let mut mine = Vec::new();
    our_integers(&json::to_value(&message).unwrap(), "", &mut mine);
    let mut tshark = Vec::new();
    tshark_integers(&theirs["its"], &mut tshark);
    mine.sort();
    tshark.retain(|(name, _)| mine.iter().any(|(n, _)| n == name));
    tshark.sort();
    assert!(mine.len() > 10, "{what}: {mine:?}");
    let (only_ours, only_tshark) = multiset_difference(&mine, &tshark);
    assert!(
        only_ours.is_empty() && only_tshark.is_empty(),
        "{what}: only in ours {only_ours:?}, only in tshark's {only_tshark:?}"
    );
    true
}

/// The elements of sorted `a` missing from sorted `b`, and those of `b` missing from `a`.
fn multiset_difference<T: Ord + Clone>(a: &[T], b: &[T]) -> (Vec<T>, Vec<T>) {
    let (mut i, mut j, mut only_a, mut only_b) = (0, 0, Vec::new(), Vec::new());
    while i < a.len() || j < b.len() {
        match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if x == y => (i, j) = (i + 1, j + 1),
            (Some(x), Some(y)) if x < y => (only_a.push(x.clone()), i += 1).1,
            (Some(_), Some(y)) => (only_b.push(y.clone()), j += 1).1,
            (Some(x), None) => (only_a.push(x.clone()), i += 1).1,
            (None, Some(y)) => (only_b.push(y.clone()), j += 1).1,
            (None, None) => unreachable!(),
        }
    }
    (only_a, only_b)
}

/// Compares every GN frame of `pcap`; returns (frames compared, messages compared).
fn compare_capture(pcap: &Path, udp_framing: Framing) -> Option<(usize, usize)> {
    let theirs = tshark_layers(pcap)?;
    let frames = read_capture(&std::fs::read(pcap).unwrap()).unwrap();
    assert_eq!(frames.len(), theirs.len());
    let (mut compared, mut messages) = (0, 0);
    for (frame, theirs) in frames.iter().zip(&theirs) {
        let what = format!("{} frame {}", pcap.display(), frame.number);
        let Some(ours) = frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, udp_framing)
            .unwrap_or_else(|e| panic!("{what}: {e}"))
        else {
            continue;
        };
        if ours.layers.geonet.is_none() || theirs.get("gnw").is_none() {
            continue;
        }
        compared += 1;
        messages += usize::from(compare_frame(&what, &ours, theirs));
    }
    Some((compared, messages))
}

#[test]
fn tshark_agrees_with_our_decode_of_our_fixtures() {
    let mut totals = (0, 0);
    for name in ["ethernet_gn.pcap", "ieee80211_fcs.pcap", "radiotap.pcap"] {
        let Some((frames, messages)) =
            compare_capture(&repo("fixtures/link").join(name), Framing::C2p)
        else {
            return;
        };
        totals = (totals.0 + frames, totals.1 + messages);
    }
    // 7 GN frames; tshark decodes the CAMs, the DENMs and none of the two CPMs (v2, and v1
    // with messageID 255).
    assert_eq!(totals, (7, 5));
}

#[test]
fn tshark_agrees_on_c2p_datagrams_rewrapped_as_802_11() {
    let c2p =
        read_capture(&std::fs::read(repo("fixtures/link/c2p_udp7943.pcap")).unwrap()).unwrap();
    let mut wrapped = Vec::new();
    for frame in &c2p {
        let udp = frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::C2p)
            .unwrap()
            .unwrap();
        if udp.layers.ieee80211.is_none() {
            continue; // the NAV record carries no radio frame
        }
        // The 802.11 frame is what follows the C2P header in the UDP payload.
        let c2p_len = udp.layers.c2p.as_ref().unwrap().buffer_len();
        let radio = &frame.data[udp_payload_offset(&frame.data) + c2p_len..];
        assert!(parse_datagram(Framing::Ieee80211, radio).is_ok());
        wrapped.push((frame.time_unix_ns, radio.to_vec()));
    }
    assert_eq!(wrapped.len(), 5);
    let dir = std::env::temp_dir().join(format!("v2xgw-tshark-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pcap = dir.join("c2p_as_802_11.pcap");
    write_pcap(
        std::fs::File::create(&pcap).unwrap(),
        LINKTYPE_IEEE802_11,
        &wrapped,
    )
    .unwrap();
    let result = compare_capture(&pcap, Framing::C2p);
    std::fs::remove_dir_all(&dir).unwrap();
    let Some((frames, messages)) = result else {
        return;
    };
    // CAM, CPM v2, CPM v1 (messageID 14: tshark decodes it), DENM, RSU CAM.
    assert_eq!((frames, messages), (5, 4));
}

/// Offset of the UDP payload (the C2P record) in an Ethernet/IPv4/UDP frame.
fn udp_payload_offset(frame: &[u8]) -> usize {
    let sliced = etherparse::SlicedPacket::from_ethernet(frame).expect("Ethernet/IP/UDP");
    let payload = sliced.transport.and_then(|t| match t {
        etherparse::TransportSlice::Udp(udp) => Some(udp.payload().as_ptr()),
        _ => None,
    });
    payload.expect("a UDP payload") as usize - frame.as_ptr() as usize
}

#[test]
fn tshark_agrees_on_every_cam_of_the_ms_van3t_capture() {
    let Some(pcap) = common::shared_file("real-data/captures/ms-van3t_sample_trace.pcapng") else {
        return;
    };
    let Some((frames, messages)) = compare_capture(&pcap, Framing::C2p) else {
        return;
    };
    assert_eq!((frames, messages), (929, 367));
}

#[test]
fn known_divergence_tshark_4_misreads_a_non_ascii_utf8_string() {
    let pcap = repo("fixtures/link/ethernet_gn.pcap");
    let Some(theirs) = tshark_layers(&pcap) else {
        return;
    };
    // Frame 3 is denm_full, whose companyName is "Åkeri AB" (asn1tools and pycrate agree).
    let company = find(&theirs[2]["its"], "its.companyName").and_then(Value::as_str);
    assert_ne!(
        company,
        Some("Åkeri AB"),
        "tshark now decodes it: drop TSHARK_DIVERGES_IN"
    );
}
