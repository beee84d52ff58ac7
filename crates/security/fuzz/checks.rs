//! What the security fuzz target checks. The target calls it on what libFuzzer makes;
//! `crates/security/tests/fuzz_corpus.rs` calls it on the corpus kept in `corpus/verify`.

use v2xgw_security::Verifier;

/// Any bytes as a secured envelope, twice through one verifier (so that a certificate the first
/// pass learnt is used by the second): a verdict every time, never a panic.
pub fn verify_gives_a_verdict(data: &[u8]) {
    let mut verifier = Verifier::new(4);
    let first = verifier.verify(data);
    let second = verifier.verify(data);
    let _ = (first.label(), second.label());
}
