//! Fuzz target: any bytes as a secured envelope, twice through one verifier (so that a
//! certificate the first pass learnt is used by the second): a verdict every time, never a
//! panic. Seeded with real signed packets, the mutations reach the signature check itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use v2xgw_security::Verifier;

fuzz_target!(|data: &[u8]| {
    let mut verifier = Verifier::new(4);
    let first = verifier.verify(data);
    let second = verifier.verify(data);
    let _ = (first.label(), second.label());
});
