//! Fuzz target `config`: `v2xgw_fuzz::config_loads_or_says_why` on what libFuzzer makes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| v2xgw_fuzz::config_loads_or_says_why(data));
