//! Builds asn1c's decoder of CAM (EN 302 637-2) and CPM v1 (TR 103 562) from `../../asn1`
//! when `asn1c` (Debian's 0.9.28: `apt-get install asn1c`) is on the PATH, so that the bench
//! times it in the same run as v2xgw and c-its-parser. Nothing asn1c generates is kept outside
//! `OUT_DIR`; without asn1c the bench prints a SKIP line for its rows.
//!
//! asn1c 0.9.28 drops the extension marker of `SEQUENCE SIZE(1..128, ...) OF` written without
//! parentheses around the constraint (and then decodes CPM v1 one bit off), so the modules are
//! handed to it with `SEQUENCE (SIZE(...)) OF`, the same type in the other notation.

use std::path::PathBuf;
use std::process::Command;

/// The ETSI modules asn1c needs for CAM and CPM v1, under `asn1/its-container-v2/`.
const MODULES: [&str; 4] = [
    "ITS-Container.asn",
    "CAM-PDU-Descriptions.asn",
    "TR103562v211-CPM.asn",
    "ISO_TS_19091_CPM.asn",
];

fn main() {
    println!("cargo:rustc-check-cfg=cfg(asn1c)");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/asn1c_shim.c");
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let asn1 = manifest.join("../../asn1/its-container-v2");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("asn1c");
    std::fs::create_dir_all(&out).expect("OUT_DIR is writable");
    let modules: Vec<PathBuf> = MODULES
        .iter()
        .map(|module| {
            let path = asn1.join(module);
            println!("cargo:rerun-if-changed={}", path.display());
            let text = std::fs::read_to_string(&path).expect("an ETSI module under asn1/");
            let copy = out.join(module);
            std::fs::write(&copy, parenthesise_sequence_of_sizes(&text)).expect("OUT_DIR");
            copy
        })
        .collect();
    let generated = Command::new("asn1c")
        .args([
            "-fcompound-names",
            "-fincludes-quoted",
            "-gen-PER",
            "-pdu=auto",
        ])
        .args(&modules)
        .current_dir(&out)
        .output();
    match generated {
        Ok(output) if output.status.success() => {}
        Ok(output) => panic!(
            "asn1c failed on the modules:\n{}",
            String::from_utf8_lossy(&output.stderr)
        ),
        Err(_) => {
            println!("cargo:warning=asn1c is not installed: the bench skips its rows");
            return;
        }
    }
    let sources: Vec<PathBuf> = std::fs::read_dir(&out)
        .expect("asn1c's output folder")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "c"))
        // The sample command-line program has its own main().
        .filter(|p| p.file_name() != Some("converter-sample.c".as_ref()))
        .collect();
    cc::Build::new()
        .files(&sources)
        .file(manifest.join("src/asn1c_shim.c"))
        .include(&out)
        .opt_level(2)
        .warnings(false)
        .compile("asn1c_its");
    println!("cargo:rustc-cfg=asn1c");
}

/// `SEQUENCE SIZE(c) OF` -> `SEQUENCE (SIZE(c)) OF` (c may hold nested parentheses).
fn parenthesise_sequence_of_sizes(text: &str) -> String {
    const OPEN: &str = "SEQUENCE SIZE(";
    let mut result = String::with_capacity(text.len() + 64);
    let mut rest = text;
    while let Some(at) = rest.find(OPEN) {
        result.push_str(&rest[..at]);
        let constraint_start = at + OPEN.len();
        let mut depth = 1;
        let close = rest[constraint_start..].char_indices().find_map(|(i, c)| {
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                _ => {}
            }
            (depth == 0).then_some(constraint_start + i)
        });
        let Some(close) = close else {
            result.push_str(&rest[at..]);
            return result;
        };
        result.push_str("SEQUENCE (SIZE(");
        result.push_str(&rest[constraint_start..close]);
        result.push_str("))");
        rest = &rest[close + 1..];
    }
    result.push_str(rest);
    result
}
