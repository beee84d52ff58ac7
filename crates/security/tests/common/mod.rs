//! The real recording the security tests and benchmark use.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::PathBuf;

use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT};
use v2xgw_codec::link::Framing;

/// One frame of the recording.
pub struct SignedFrame {
    /// Its secured envelope (`Ieee1609Dot2Data`).
    pub envelope: Vec<u8>,
    /// The CAM it carries (the facilities PDU).
    pub cam: Vec<u8>,
}

/// The frames of `../shared/real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng`
/// (nine signed CAMs), or `None` (said) without `../shared`.
pub fn recording() -> Option<Vec<SignedFrame>> {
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
                SignedFrame {
                    envelope: datagram.secured_envelope.expect("secured").to_vec(),
                    cam: datagram.pdu.expect("a CAM").to_vec(),
                }
            })
            .collect(),
    )
}

/// The secured envelope of each frame of the recording.
pub fn recording_envelopes() -> Option<Vec<Vec<u8>>> {
    Some(recording()?.into_iter().map(|f| f.envelope).collect())
}
