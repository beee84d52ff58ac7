//! The real recording the security tests use.

use std::path::PathBuf;

use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT};
use v2xgw_codec::link::Framing;

/// The secured envelope of each frame of `../shared/real-data/captures/
/// boslx-scapy-etsi-its_CAM_Recording.pcapng` (nine signed CAMs), or `None` (said) without
/// `../shared`.
pub fn recording_envelopes() -> Option<Vec<Vec<u8>>> {
    let shared = std::env::var_os("V2XGW_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let path = shared.join("real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng");
    let Ok(bytes) = std::fs::read(&path) else {
        eprintln!("SKIP: {} is absent", path.display());
        return None;
    };
    let frames = read_capture(&bytes).expect("a capture");
    Some(
        frames
            .iter()
            .map(|frame| {
                let datagram =
                    frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::Auto)
                        .expect("parses")
                        .expect("a GN frame");
                datagram.secured_envelope.expect("secured").to_vec()
            })
            .collect(),
    )
}
