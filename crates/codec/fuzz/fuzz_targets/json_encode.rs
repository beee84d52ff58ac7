//! Fuzz target: any text through the JSON form `v2xgw encode` reads (`json::from_str`), then
//! `encode`: every input gets a message or a typed error, and a message that encodes decodes
//! back to itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use v2xgw_codec::{decode, encode, json};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(message) = json::from_str(text) else {
        return;
    };
    if let Ok(bytes) = encode(&message) {
        assert_eq!(decode(&bytes).expect("encoded bytes decode"), message);
    }
});
