//! What each codec fuzz target checks, one function per target. The fuzz targets call them on
//! what libFuzzer makes; `crates/codec/tests/fuzz_corpus.rs` calls them on the corpora kept in
//! `corpus/`, so that `cargo test` replays every input a fuzzer ever kept.

use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT, LINKTYPE_ETHERNET};
use v2xgw_codec::link::{parse_datagram, Framing};
use v2xgw_codec::{decode, decode_with_port, encode, its_client, json, view::view};

/// Any bytes through `decode` (with and without a BTP port hint): whatever decodes must
/// re-encode, re-decode to the same value, survive the JSON round trip, and have an its-client
/// form (or say why not). Built with debug assertions (cargo fuzz's default and `cargo test`'s),
/// the fast UPER decoder checks each answer against rasn's, so the check is differential.
pub fn decode_round_trips(data: &[u8]) {
    let _ = decode_with_port(data, Some(2009));
    if let Ok(message) = decode(data) {
        let bytes = encode(&message).expect("a decoded message encodes");
        assert_eq!(decode(&bytes).expect("re-encoded bytes decode"), message);
        let text = json::to_string(&message).expect("a decoded message has JSON");
        assert_eq!(json::from_str(&text).expect("its JSON parses"), message);
        let _ = view(&message);
        let _ = its_client::to_its_client(&message);
    }
}

/// The whole datagram path: any bytes through every OBU framing (auto-detected too) and, where
/// a facilities PDU comes out, through `decode` with the BTP port hint; also through the capture
/// reader. Errors are fine; panics are not.
pub fn datagram_parses(data: &[u8]) {
    for framing in [
        Framing::Auto,
        Framing::C2p,
        Framing::Ethernet,
        Framing::Gn,
        Framing::Btp,
        Framing::Ieee80211,
        Framing::Radiotap,
    ] {
        if let Ok(datagram) = parse_datagram(framing, data) {
            let _ = serde_json::to_string(&datagram);
            if let Some(pdu) = datagram.pdu {
                if let Ok(message) = decode_with_port(pdu, datagram.btp_port()) {
                    json::to_string(&message).expect("a decoded message has JSON");
                }
            }
        }
    }
    let _ = frame_datagram(LINKTYPE_ETHERNET, data, C2P_UDP_PORT, Framing::C2p);
    let _ = read_capture(data);
}

/// Any text through the JSON form `v2xgw encode` reads (`json::from_str`), then `encode`: every
/// input gets a message or a typed error, and a message that encodes decodes back to itself.
pub fn json_encodes(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(message) = json::from_str(text) else {
        return;
    };
    if let Ok(bytes) = encode(&message) {
        assert_eq!(decode(&bytes).expect("encoded bytes decode"), message);
    }
}
