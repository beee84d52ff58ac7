//! What the daemon's fuzz target checks. The target calls it on what libFuzzer makes;
//! `tests/fuzz_corpus.rs` calls it on the corpus kept in `fuzz/corpus/config`.

/// Any text through the daemon's configuration loader (`v2xgw check-config`, `run` and SIGHUP
/// use it): a configuration or at least one error, each with its place, and never a panic.
pub fn config_loads_or_says_why(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Err(errors) = v2xgw::config::load("fuzz.toml", text) {
        assert!(!errors.is_empty(), "a refusal says why");
        for error in &errors {
            let _ = error.to_string();
        }
    }
}
