//! Fuzz target `decode`: `v2xgw_codec_fuzz::decode_round_trips` on what libFuzzer makes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| v2xgw_codec_fuzz::decode_round_trips(data));
