//! Fuzz target: any bytes through `decode` (with and without a BTP port hint); whatever
//! decodes must re-encode, re-decode to the same value, survive the JSON round trip, and have
//! an its-client form (or say why not).
#![no_main]

use libfuzzer_sys::fuzz_target;
use v2xgw_codec::{decode, decode_with_port, encode, its_client, json, view::view};

fuzz_target!(|data: &[u8]| {
    let _ = decode_with_port(data, Some(2009));
    if let Ok(message) = decode(data) {
        let bytes = encode(&message).expect("a decoded message encodes");
        assert_eq!(decode(&bytes).expect("re-encoded bytes decode"), message);
        let text = json::to_string(&message).expect("a decoded message has JSON");
        assert_eq!(json::from_str(&text).expect("its JSON parses"), message);
        let _ = view(&message);
        let _ = its_client::to_its_client(&message);
    }
});
