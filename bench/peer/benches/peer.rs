//! v2xgw-codec against c-its-parser 2.4.2 and asn1c 0.9.28 on the exact bytes of
//! `../shared/bench-messages/`.
//!
//! v2xgw and c-its-parser decode to rasn types, asn1c to its own C structures (released in
//! the same call, as the other rows drop their values). c-its-parser's `decode` (its public
//! entry point, no link headers) keeps CPM v2's containers as opaque bytes; v2xgw's `decode`
//! decodes them too, so the CPM v2 rows also show v2xgw with containers opaque (the generated
//! type decoded by plain rasn).

#[path = "../../../crates/codec/tests/common/shared.rs"]
#[allow(dead_code)]
mod shared;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};

fn peer(c: &mut Criterion) {
    for name in ["cam", "cpm1", "cpm2"] {
        let Some(bytes) = shared::bench_message(name) else {
            return;
        };
        assert!(v2xgw_codec::decode(&bytes).is_ok());
        assert!(c_its_parser::de::decode(&bytes, c_its_parser::Headers::None).is_ok());
        let mut group = c.benchmark_group(name);
        group.bench_function("v2xgw_decode", |b| {
            b.iter(|| v2xgw_codec::decode(black_box(&bytes)))
        });
        group.bench_function("c_its_parser_decode", |b| {
            b.iter(|| c_its_parser::de::decode(black_box(&bytes), c_its_parser::Headers::None))
        });
        match v2xgw_peer_bench::asn1c_decoder(name) {
            Some(asn1c) => {
                assert!(asn1c(&bytes), "asn1c decodes {name}");
                group.bench_function("asn1c_decode", |b| b.iter(|| asn1c(black_box(&bytes))));
            }
            None if name != "cpm2" => eprintln!("SKIP: asn1c rows (asn1c is not installed)"),
            None => {}
        }
        if name == "cpm2" {
            group.bench_function("v2xgw_decode_containers_opaque", |b| {
                b.iter(|| {
                    rasn::uper::decode::<
                        v2xgw_codec::asn1::cdd_v2::cpm_pdu_descriptions::CollectivePerceptionMessage,
                    >(black_box(&bytes))
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, peer);
criterion_main!(benches);
