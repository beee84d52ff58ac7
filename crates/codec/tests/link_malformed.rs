//! Malformed datagrams give typed errors naming layer and offset, never a panic: every
//! truncation point of every frame of `fixtures/link/*.pcap` and of the shared captures, and
//! single-field corruptions (wrong lengths, bad versions, unknown header types).

mod common;

use std::collections::HashSet;
use std::path::PathBuf;

use v2xgw_codec::link::capture::{frame_datagram, read_capture, CapturedFrame, C2P_UDP_PORT};
use v2xgw_codec::link::{parse_datagram, Datagram, Framing, Layer, LinkError};

fn fixture_frames() -> Vec<(String, CapturedFrame)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/link");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| Some(e.ok()?.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "pcap"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "fixtures in {}", dir.display());
    for name in [
        "ms-van3t_sample_trace.pcapng",
        "boslx-scapy-etsi-its_CAM_Recording.pcapng",
    ] {
        files.extend(common::shared_file(&format!("real-data/captures/{name}")));
    }
    files
        .iter()
        .flat_map(|path| {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            read_capture(&std::fs::read(path).unwrap())
                .unwrap()
                .into_iter()
                .map(move |frame| (name.clone(), frame))
        })
        .collect()
}

/// The layers a parsed datagram went through (an error of a cut copy must name one of them).
fn layers_of(datagram: &Datagram<'_>) -> HashSet<Layer> {
    let l = &datagram.layers;
    let mut set = HashSet::from([Layer::Capture]);
    if l.c2p.is_some() {
        set.insert(Layer::C2p);
    }
    if l.radiotap.is_some() {
        set.insert(Layer::Radiotap);
    }
    if l.ieee80211.is_some() {
        set.extend([Layer::Ieee80211, Layer::LlcSnap]);
    }
    if l.ethernet.is_some() {
        set.insert(Layer::Ethernet);
    }
    if let Some(gn) = &l.geonet {
        set.extend([Layer::GnBasic, Layer::GnCommon, Layer::GnExtended]);
        if gn.secured.is_some() {
            set.insert(Layer::GnSecured);
        }
    }
    if l.btp.is_some() {
        set.insert(Layer::Btp);
    }
    set
}

/// Checks one cut: an error within the bytes present and in a layer of the full frame, or a
/// parse whose PDU is the full frame's (only an FCS or bytes after the GN payload were cut).
fn check_cut(
    what: &str,
    cut: usize,
    full: &Datagram<'_>,
    result: Result<Option<Datagram<'_>>, LinkError>,
) {
    match result {
        Err(e) => {
            assert!(e.offset() <= cut, "{what} cut {cut}: {e}");
            assert!(
                layers_of(full).contains(&e.layer()),
                "{what} cut {cut}: {e}"
            );
            assert!(!e.to_string().is_empty());
        }
        Ok(Some(datagram)) => assert_eq!(datagram.pdu, full.pdu, "{what} cut {cut}"),
        Ok(None) => panic!("{what} cut {cut}: no datagram"),
    }
}

#[test]
fn every_truncation_point_of_every_frame_is_a_typed_error() {
    let mut points = 0usize;
    for (file, frame) in fixture_frames() {
        let what = format!("{file} frame {}", frame.number);
        let full = frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::Auto)
            .unwrap()
            .unwrap();
        for cut in 0..frame.data.len() {
            let result = frame_datagram(
                frame.link_type,
                &frame.data[..cut],
                C2P_UDP_PORT,
                Framing::Auto,
            );
            check_cut(&what, cut, &full, result);
            points += 1;
        }
        // A UDP-carried datagram is also cut inside its own layers (the IP/UDP lengths would
        // otherwise catch every cut first).
        if full.framing == Framing::C2p {
            let start = frame.data.len() - udp_payload_len(&frame.data);
            let payload = &frame.data[start..];
            let full = parse_datagram(Framing::C2p, payload).unwrap();
            for cut in 0..payload.len() {
                let result = parse_datagram(Framing::C2p, &payload[..cut]).map(Some);
                check_cut(&what, cut, &full, result);
                points += 1;
            }
        }
    }
    eprintln!("{points} truncation points checked");
    assert!(points > 2_000);
}

/// Length of the UDP payload of an Ethernet/IPv4/UDP frame (from the UDP length field).
fn udp_payload_len(frame: &[u8]) -> usize {
    let ihl = usize::from(frame[14] & 0x0f) * 4;
    let udp = 14 + ihl;
    usize::from(u16::from_be_bytes([frame[udp + 4], frame[udp + 5]])) - 8
}

/// The first frame of a fixture capture.
fn fixture(file: &str, index: usize) -> Vec<u8> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/link")
        .join(file);
    read_capture(&std::fs::read(path).unwrap()).unwrap()[index]
        .data
        .clone()
}

/// Parses `bytes` with one byte replaced and returns the error's (layer, kind, offset).
fn corrupt(framing: Framing, bytes: &[u8], at: usize, value: u8) -> (Layer, &'static str, usize) {
    let mut bytes = bytes.to_vec();
    bytes[at] = value;
    let err = parse_datagram(framing, &bytes).unwrap_err();
    (err.layer(), err.kind(), err.offset())
}

#[test]
fn corrupted_gn_fields_name_layer_and_offset() {
    // Ethernet (14) + basic (4) + common (8) + SHB (28) + BTP-B (4) + CAM.
    let frame = fixture("ethernet_gn.pcap", 0);
    let e = Framing::Ethernet;
    assert_eq!(
        corrupt(e, &frame, 14, 0x01),
        (Layer::GnBasic, "bad_version", 14)
    );
    assert_eq!(
        corrupt(e, &frame, 14, 0x21),
        (Layer::GnBasic, "bad_version", 14)
    );
    assert_eq!(
        corrupt(e, &frame, 14, 0x13),
        (Layer::GnBasic, "unknown_next_header", 14)
    );
    assert_eq!(
        corrupt(e, &frame, 18, 0x40),
        (Layer::GnCommon, "unknown_next_header", 18)
    );
    assert_eq!(
        corrupt(e, &frame, 19, 0x70),
        (Layer::GnCommon, "unknown_header_type", 19)
    );
    assert_eq!(
        corrupt(e, &frame, 19, 0x00),
        (Layer::GnCommon, "unknown_header_type", 19)
    );
    assert_eq!(
        corrupt(e, &frame, 19, 0x52),
        (Layer::GnCommon, "unknown_header_type", 19)
    );
    assert_eq!(
        corrupt(e, &frame, 12, 0x08),
        (Layer::Ethernet, "not_geonetworking", 12)
    );
    // Payload length one more than present, and 3 (less than a BTP header).
    let pl = u16::from_be_bytes([frame[22], frame[23]]);
    let mut long = frame.clone();
    long[22..24].copy_from_slice(&(pl + 1).to_be_bytes());
    let err = parse_datagram(e, &long).unwrap_err();
    assert_eq!(
        (err.layer(), err.kind(), err.offset()),
        (Layer::GnCommon, "bad_length", 22)
    );
    assert!(
        matches!(err, LinkError::BadLength { declared, present, .. } if declared == present + 1)
    );
    long[22..24].copy_from_slice(&3u16.to_be_bytes());
    let err = parse_datagram(e, &long).unwrap_err();
    assert_eq!(
        (err.layer(), err.kind(), err.offset()),
        (Layer::Btp, "truncated", 54)
    );
}

#[test]
fn corrupted_secured_envelope_names_gn_secured() {
    let frame = fixture("secured_unsigned.pcap", 0);
    let e = Framing::Ethernet;
    assert_eq!(
        corrupt(e, &frame, 18, 0x02),
        (Layer::GnSecured, "bad_version", 18)
    );
    let (layer, _, offset) = corrupt(e, &frame, 19, 0x82);
    assert_eq!((layer, offset), (Layer::GnSecured, 18));
    // An unsecuredData length (0x81 LL: one length byte follows) beyond the frame.
    assert_eq!(frame[20], 0x81);
    assert_eq!(
        corrupt(e, &frame, 21, 0xff),
        (Layer::GnSecured, "truncated", 18)
    );
}

#[test]
fn corrupted_c2p_and_wlan_fields_name_layer_and_offset() {
    let frame = fixture("c2p_udp7943.pcap", 0);
    let start = frame.len() - udp_payload_len(&frame);
    let c2p = &frame[start..];
    let c = Framing::C2p;
    assert_eq!(corrupt(c, c2p, 0, 0x01), (Layer::C2p, "bad_version", 0));
    assert_eq!(
        corrupt(c, c2p, 0, 0x14),
        (Layer::C2p, "unknown_next_header", 0)
    );
    assert_eq!(
        corrupt(c, c2p, 34, 0x80),
        (Layer::Ieee80211, "unsupported_frame", 34)
    );
    assert_eq!(
        corrupt(c, c2p, 35, 0x03),
        (Layer::Ieee80211, "unsupported_frame", 34)
    );
    assert_eq!(
        corrupt(c, c2p, 60, 0x42),
        (Layer::LlcSnap, "not_geonetworking", 60)
    );
    assert_eq!(
        corrupt(c, c2p, 67, 0xdd),
        (Layer::LlcSnap, "not_geonetworking", 60)
    );
    assert_eq!(
        corrupt(c, c2p, 68, 0x01),
        (Layer::GnBasic, "bad_version", 68)
    );

    let radiotap = fixture("radiotap.pcap", 0);
    let r = Framing::Radiotap;
    assert_eq!(
        corrupt(r, &radiotap, 0, 1),
        (Layer::Radiotap, "bad_version", 0)
    );
    assert_eq!(
        corrupt(r, &radiotap, 2, 200),
        (Layer::Radiotap, "bad_length", 2)
    );
    assert_eq!(
        corrupt(r, &radiotap, 2, 4),
        (Layer::Radiotap, "bad_length", 2)
    );
    // With the FCS flag set, a broken FCS is reported as such, the frame still parses.
    let mut bad_fcs = radiotap.clone();
    let last = bad_fcs.len() - 1;
    bad_fcs[last] ^= 0xff;
    let datagram = parse_datagram(r, &bad_fcs).unwrap();
    let wlan = datagram.layers.ieee80211.unwrap();
    assert!(wlan.fcs && !wlan.fcs_valid);
}
