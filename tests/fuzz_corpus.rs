//! Every fuzz corpus kept in the repository, replayed through its target's check: the inputs a
//! fuzzer found interesting (and any crash it was fixed for) stay tested by `cargo test`, with
//! no fuzzer and no nightly compiler. The checks are the fuzz crates' own (`checks.rs` beside
//! each `fuzz_targets/`), included here so that a target and its replay cannot drift apart.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

#[path = "../crates/codec/fuzz/checks.rs"]
mod codec_checks;
#[path = "../fuzz/checks.rs"]
mod daemon_checks;
#[path = "../crates/security/fuzz/checks.rs"]
mod security_checks;

/// Runs `check` on every file of `dir` (the repository's corpus of one target) and fails with
/// the names of the inputs it panicked on. An empty or missing corpus fails too: the corpora are
/// part of the repository, so a missing one is a mistake, not a skip.
fn replay(dir: &str, check: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|error| panic!("{}: {error}", dir.display()))
        .map(|entry| entry.expect("a directory entry").path())
        .collect();
    inputs.sort();
    assert!(!inputs.is_empty(), "{} holds no inputs", dir.display());
    let failed: Vec<String> = inputs
        .iter()
        .filter(|path| {
            let data = std::fs::read(path).expect("a corpus input reads");
            catch_unwind(AssertUnwindSafe(|| check(&data))).is_err()
        })
        .map(|path| path.display().to_string())
        .collect();
    assert!(
        failed.is_empty(),
        "{} of {} inputs failed their check: {failed:?}",
        failed.len(),
        inputs.len()
    );
}

#[test]
fn decode_corpus_round_trips() {
    replay(
        "crates/codec/fuzz/corpus/decode",
        codec_checks::decode_round_trips,
    );
}

#[test]
fn datagram_corpus_parses() {
    replay(
        "crates/codec/fuzz/corpus/datagram",
        codec_checks::datagram_parses,
    );
}

#[test]
fn json_encode_corpus_encodes() {
    replay(
        "crates/codec/fuzz/corpus/json_encode",
        codec_checks::json_encodes,
    );
}

#[test]
fn verify_corpus_gives_verdicts() {
    replay(
        "crates/security/fuzz/corpus/verify",
        security_checks::verify_gives_a_verdict,
    );
}

#[test]
fn config_corpus_loads_or_says_why() {
    replay(
        "fuzz/corpus/config",
        daemon_checks::config_loads_or_says_why,
    );
}
