//! Finding `../shared` (the workplace's read-only data beside the clone) from the codec's
//! tests and benchmarks, and skipping with a message where it is absent. Included by path
//! from the benches (and `bench/peer`), which sit at the same depth below the repository.

use std::path::PathBuf;

/// `../shared` beside the repository (or `$V2XGW_SHARED`), or `None` after printing that the
/// caller skips.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("V2XGW_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIP: {} is absent (set V2XGW_SHARED to its path)",
            dir.display()
        );
        None
    }
}

/// The file `relative` under the shared folder, or `None` after printing why the caller skips.
pub fn shared_file(relative: &str) -> Option<PathBuf> {
    let path = shared_dir()?.join(relative);
    if path.is_file() {
        Some(path)
    } else {
        eprintln!("SKIP: {} is absent", path.display());
        None
    }
}

/// The bytes of `relative` under the shared folder, or `None` after printing why.
pub fn shared_bytes(relative: &str) -> Option<Vec<u8>> {
    Some(std::fs::read(shared_file(relative)?).expect("readable shared file"))
}

/// The message `name` ("cam", "cpm1", "cpm2") of `bench-messages/`, decoded from its hex.
pub fn bench_message(name: &str) -> Option<Vec<u8>> {
    let text = std::fs::read_to_string(shared_file(&format!("bench-messages/{name}.hex"))?)
        .expect("readable bench message");
    Some(hex::decode(text.trim()).expect("bench message is hex"))
}
