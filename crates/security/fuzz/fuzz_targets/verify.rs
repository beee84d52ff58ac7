//! Fuzz target `verify`: `v2xgw_security_fuzz::verify_gives_a_verdict` on what libFuzzer makes.
//! Seeded with real signed packets, the mutations reach the signature check itself.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| v2xgw_security_fuzz::verify_gives_a_verdict(data));
