//! Fuzz target `json_encode`: `v2xgw_codec_fuzz::json_encodes` on what libFuzzer makes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| v2xgw_codec_fuzz::json_encodes(data));
