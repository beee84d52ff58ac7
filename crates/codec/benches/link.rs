//! The link layers against the facilities decode, in one run: a C2P DSRC RX datagram (C2P,
//! 802.11 QoS, LLC/SNAP, GN SHB, BTP-B) parsed to the PDU slice, with and without framing
//! auto-detection, the CAM decode of that slice, and a secured GN frame of the boslx capture
//! (its 1609.2 envelope is COER-decoded in full).
//!
//! `cargo bench -p v2xgw-codec --bench link`

#[path = "../tests/common/shared.rs"]
#[allow(dead_code)]
mod shared;

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT};
use v2xgw_codec::link::{parse_datagram, Framing};

/// Ethernet (14), IPv4 (20) and UDP (8) headers in front of the OBU datagram in our fixture.
const ETHERNET_IPV4_UDP_LEN: usize = 42;

fn link(c: &mut Criterion) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/link/c2p_udp7943.pcap");
    let frames = read_capture(&std::fs::read(path).expect("fixture")).expect("pcap");
    let frame = &frames[0].data;
    let datagram = frame_datagram(frames[0].link_type, frame, C2P_UDP_PORT, Framing::C2p)
        .expect("C2P frame")
        .expect("on the C2P port");
    let udp_payload = frame[ETHERNET_IPV4_UDP_LEN..].to_vec();
    let pdu = datagram.pdu.expect("a PDU").to_vec();
    let port = datagram.btp_port();
    assert_eq!(
        parse_datagram(Framing::C2p, &udp_payload).unwrap().pdu,
        Some(&pdu[..])
    );

    let mut group = c.benchmark_group("c2p_cam");
    group.bench_function("link_parse", |b| {
        b.iter(|| parse_datagram(Framing::C2p, black_box(&udp_payload)))
    });
    group.bench_function("link_parse_auto", |b| {
        b.iter(|| parse_datagram(Framing::Auto, black_box(&udp_payload)))
    });
    group.bench_function("cam_decode", |b| {
        b.iter(|| v2xgw_codec::decode_with_port(black_box(&pdu), port))
    });
    group.finish();

    if let Some(bytes) =
        shared::shared_bytes("real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng")
    {
        let frames = read_capture(&bytes).expect("pcapng");
        let secured = frames[0].data.clone();
        c.bench_function("secured_gn_cam/link_parse", |b| {
            b.iter(|| parse_datagram(Framing::Ethernet, black_box(&secured)))
        });
    }
}

criterion_group!(benches, link);
criterion_main!(benches);
