//! The cost of a signature check on real packets (`../shared/real-data/captures/
//! boslx-scapy-etsi-its_CAM_Recording.pcapng`), against decoding the CAM the packet carries,
//! measured in the same run: frame 2 (signed with a digest, its certificate learnt) and frame
//! 1 (carrying the certificate, whose key is decoded and whose hash is taken each time).
//!
//! `cargo bench -p v2xgw-security`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use v2xgw_security::{Verdict, Verifier};

fn bench(c: &mut Criterion) {
    let Some(frames) = common::recording() else {
        return;
    };
    let mut learnt = Verifier::new(16);
    assert!(matches!(
        learnt.verify(&frames[0].envelope),
        Verdict::Verified { .. }
    ));
    let (certificate_signed, digest_signed) = (&frames[0].envelope, &frames[1].envelope);
    let mut group = c.benchmark_group("signature");
    group.bench_function("decode CAM (baseline)", |b| {
        b.iter(|| v2xgw_codec::decode(black_box(&frames[1].cam)))
    });
    group.bench_function("verify digest-signed (certificate learnt)", |b| {
        b.iter(|| learnt.verify(black_box(digest_signed)))
    });
    group.bench_function("verify certificate-signed", |b| {
        let mut verifier = Verifier::new(16);
        b.iter(|| verifier.verify(black_box(certificate_signed)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
