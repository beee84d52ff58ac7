//! Fuzz target `datagram`: `v2xgw_codec_fuzz::datagram_parses` on what libFuzzer makes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| v2xgw_codec_fuzz::datagram_parses(data));
