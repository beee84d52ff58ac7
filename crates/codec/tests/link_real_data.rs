//! The link layers on the public captures under `../shared/real-data/captures/`: every frame
//! goes capture -> Ethernet -> GeoNetworking (plain or secured) -> BTP -> facilities decode.
//! Skips with a message when the shared folder is absent.

mod common;

use std::collections::BTreeMap;

use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT, LINKTYPE_ETHERNET};
use v2xgw_codec::link::geonet::common::HeaderType;
use v2xgw_codec::link::geonet::secured::Signer;
use v2xgw_codec::link::Framing;
use v2xgw_codec::{decode_with_port, MessageType};

/// The capture `name` under `shared/real-data/captures/`, or `None` after printing why.
fn capture(name: &str) -> Option<Vec<u8>> {
    common::shared_bytes(&format!("real-data/captures/{name}"))
}

#[test]
fn ms_van3t_trace_all_929_frames_decode_367_cam_562_cpm_v2() {
    let Some(bytes) = capture("ms-van3t_sample_trace.pcapng") else {
        return;
    };
    let frames = read_capture(&bytes).unwrap();
    assert_eq!(frames.len(), 929);
    let mut counts: std::collections::HashMap<MessageType, usize> = Default::default();
    for frame in &frames {
        assert_eq!(frame.link_type, LINKTYPE_ETHERNET);
        let datagram = frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::Auto)
            .unwrap_or_else(|e| panic!("frame {}: {e}", frame.number))
            .expect("a GN frame");
        assert_eq!(datagram.framing, Framing::Ethernet);
        let gn = datagram.layers.geonet.as_ref().unwrap();
        assert_eq!(gn.common.header_type, HeaderType::SingleHopBroadcast);
        assert!(gn.secured.is_none());
        if frame.number == 1 {
            // ms-van3t's first station, near Turin; some later frames carry i32::MIN positions.
            let source = gn.extended.source();
            assert!(
                (source.latitude_deg - 45.014_765_3).abs() < 1e-9,
                "{source:?}"
            );
            assert!(
                (source.longitude_deg - 7.568_490_8).abs() < 1e-9,
                "{source:?}"
            );
            assert_eq!(source.address.station_type, 5);
        }
        let pdu = datagram.pdu.unwrap();
        assert_eq!(datagram.pdu_offset, Some(frame.data.len() - pdu.len()));
        let message = decode_with_port(pdu, datagram.btp_port())
            .unwrap_or_else(|e| panic!("frame {}: {e}", frame.number));
        *counts.entry(message.message_type()).or_default() += 1;
    }
    assert_eq!(counts.get(&MessageType::Cam), Some(&367));
    assert_eq!(counts.get(&MessageType::CpmV2), Some(&562));
    // Classic pcap, microseconds: the first frame is from 2024 (ms-van3t's own run).
    let year_2024_ns = 1_704_067_200u128 * 1_000_000_000;
    assert!(
        frames[0].time_unix_ns > year_2024_ns,
        "{}",
        frames[0].time_unix_ns
    );
}

#[test]
fn boslx_secured_cams_all_9_decode_through_the_1609_2_envelope() {
    let Some(bytes) = capture("boslx-scapy-etsi-its_CAM_Recording.pcapng") else {
        return;
    };
    let frames = read_capture(&bytes).unwrap();
    assert_eq!(frames.len(), 9);
    let mut signers = BTreeMap::new();
    for frame in &frames {
        let datagram = frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::Auto)
            .unwrap_or_else(|e| panic!("frame {}: {e}", frame.number))
            .expect("a GN frame");
        let gn = datagram.layers.geonet.as_ref().unwrap();
        let secured = gn.secured.as_ref().expect("secured GN");
        assert_eq!(secured.psid, Some(36), "PSID 36 is the CA basic service");
        let generation = secured.generation_time_tai_us.expect("generation time");
        // TAI microseconds since 2004: the recording is from 2024 (20..21 years in).
        let years = generation as f64 / 1e6 / 86_400.0 / 365.25;
        assert!((20.0..21.5).contains(&years), "{years}");
        let kind = match &secured.signer {
            Signer::Digest { hashed_id8 } => {
                assert_eq!(hashed_id8.len(), 16);
                "digest"
            }
            Signer::Certificate {
                count,
                issuer,
                certificate_id,
                validity_start_tai_s,
            } => {
                assert!(*count >= 1);
                assert_eq!(issuer.len(), 16, "issuer HashedId8");
                eprintln!(
                    "certificate id {certificate_id}, validity from {validity_start_tai_s} s"
                );
                // TS 103 097 profiles the AT certificate id as `none`.
                assert_eq!(certificate_id, "none");
                "certificate"
            }
            other => panic!("frame {}: signer {other:?}", frame.number),
        };
        *signers.entry(kind).or_insert(0) += 1;
        assert_eq!(datagram.btp_port(), Some(2001));
        let message = decode_with_port(datagram.pdu.unwrap(), datagram.btp_port())
            .unwrap_or_else(|e| panic!("frame {}: {e}", frame.number));
        assert_eq!(message.message_type(), MessageType::Cam);
        // The JSON form names every layer.
        let json = serde_json::to_value(&datagram).unwrap();
        assert!(json["geonet"]["secured"]["psid"] == 36, "{json}");
    }
    assert_eq!(signers.values().sum::<usize>(), 9);
    eprintln!("signers: {signers:?}");
}
