//! The fast UPER decoder against rasn's on the same bytes: wherever the fast one answers, the
//! answer is rasn's (value and remainder), and it answers for real traffic, our fixtures and
//! the benchmark messages. Mutated messages (every truncation, every single bit flip) check
//! that it is never more lenient than rasn.

mod common;

use std::path::PathBuf;

/// The hex fixtures under `fixtures/facilities/`.
fn fixtures() -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/facilities");
    let mut all: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "hex"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                hex::decode(text.trim()).unwrap(),
            )
        })
        .collect();
    all.sort();
    all
}

/// The three messages of `../shared/bench-messages/`, when present.
fn bench_messages() -> Vec<(String, Vec<u8>)> {
    ["cam", "cpm1", "cpm2"]
        .iter()
        .filter_map(|name| Some((name.to_string(), common::bench_message(name)?)))
        .collect()
}

#[test]
fn fast_decoder_decides_every_real_frame_as_rasn_does() {
    for tsv in [
        "ms-van3t_sample_trace.extracted-uper.tsv",
        "boslx-scapy-etsi-its_CAM_Recording.extracted-uper.tsv",
    ] {
        let Some(rows) = common::tsv_rows(tsv) else {
            return;
        };
        // The boslx recording is CAM v1 (protocolVersion 1): not ours to decode.
        let ours: Vec<_> = rows.iter().filter(|r| r.protocol_version == 2).collect();
        let decided = ours
            .iter()
            .filter(|r| common::fast_agrees(&r.bytes))
            .count();
        println!(
            "{tsv}: fast decoder decided {decided} of {} frames",
            ours.len()
        );
        assert_eq!(decided, ours.len(), "{tsv}");
    }
}

#[test]
fn fast_decoder_decides_the_fixtures_and_bench_messages_as_rasn_does() {
    let mut undecided = Vec::new();
    for (name, bytes) in fixtures().into_iter().chain(bench_messages()) {
        if !common::fast_agrees(&bytes) {
            undecided.push(name);
        }
    }
    // denm_full carries the IA5String, NumericString and UTF8String of dangerous goods.
    assert!(undecided.is_empty(), "left to rasn: {undecided:?}");
}

#[test]
fn truncated_and_bit_flipped_messages_are_never_accepted_more_readily_than_by_rasn() {
    let mut inputs = fixtures();
    inputs.extend(bench_messages());
    let (mut cases, mut decided) = (0usize, 0usize);
    for (_, bytes) in &inputs {
        for len in 0..bytes.len() {
            cases += 1;
            decided += usize::from(common::fast_agrees(&bytes[..len]));
        }
        let mut longer = bytes.clone();
        longer.push(0);
        cases += 1;
        decided += usize::from(common::fast_agrees(&longer));
        // The header selects the type: flip only the bits after it.
        for bit in 48..bytes.len() * 8 {
            let mut flipped = bytes.clone();
            flipped[bit / 8] ^= 0x80 >> (bit % 8);
            cases += 1;
            decided += usize::from(common::fast_agrees(&flipped));
        }
    }
    println!("{cases} mutated inputs, {decided} decided by the fast decoder, all as rasn");
    assert!(
        decided > cases / 10,
        "the fast decoder decided only {decided} of {cases}"
    );
}
