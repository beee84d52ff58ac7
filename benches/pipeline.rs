//! Replay throughput of the daemon's pipeline on a capture whose CPMs carry 10 objects each
//! (fixtures/scenario/bench_10_objects.pcap: 50 steps of an EV CAM and NAV record, a car's CAM
//! and CPM v1 and an RSU's CPM v2, both CPMs with the same 10 road users), and what each
//! stage costs: link layers, facilities decode, SI view, and one publication step
//! (prediction of every track, association, fusion, occupancy, ego frame).
//!
//! `cargo bench --bench pipeline`; datagrams/s = 250 / (time of `replay/all`).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use v2xgw::config;
use v2xgw::pipeline::{Arrival, Pipeline};
use v2xgw_codec::link::{parse_datagram, Framing};
use v2xgw_codec::{decode_with_port, view::view};

#[path = "../tests/common/mod.rs"]
mod common;

/// The capture's UDP payloads and their time stamps.
fn datagrams() -> Vec<(i128, Vec<u8>)> {
    common::capture_datagrams("fixtures/scenario/bench_10_objects.pcap")
        .into_iter()
        .map(|(time, bytes)| (time as i128, bytes))
        .collect()
}

fn config() -> config::Config {
    let root = env!("CARGO_MANIFEST_DIR");
    let path = format!("{root}/config/v2xgw.toml");
    let text = std::fs::read_to_string(&path).expect("config");
    config::load(&path, &text).expect("valid config")
}

/// Feeds every datagram to `pipeline`.
fn replay(pipeline: &mut Pipeline, datagrams: &[(i128, Vec<u8>)]) -> usize {
    let mut published = 0;
    for (time, bytes) in datagrams {
        let ingested = pipeline.ingest(&Arrival {
            input: Some(0),
            framing: Framing::C2p,
            received_unix_ns: *time,
            source: None,
            bytes,
        });
        published += ingested
            .publications
            .iter()
            .map(|p| p.objects.len())
            .sum::<usize>();
    }
    published
}

fn bench(c: &mut Criterion) {
    let datagrams = datagrams();
    let config = config();
    let mut group = c.benchmark_group("replay");
    group.throughput(Throughput::Elements(datagrams.len() as u64));
    group.bench_function("all", |b| {
        b.iter_batched(
            || Pipeline::new(&config).expect("pipeline"),
            |mut pipeline| replay(&mut pipeline, &datagrams),
            BatchSize::SmallInput,
        )
    });
    group.bench_function("link", |b| {
        b.iter(|| {
            datagrams
                .iter()
                .filter_map(|(_, d)| parse_datagram(Framing::C2p, d).ok())
                .count()
        })
    });
    group.bench_function("link+decode", |b| {
        b.iter(|| {
            datagrams
                .iter()
                .filter_map(|(_, d)| parse_datagram(Framing::C2p, d).ok())
                .filter_map(|d| decode_with_port(d.pdu?, d.btp_port()).ok())
                .count()
        })
    });
    group.bench_function("link+decode+view", |b| {
        b.iter(|| {
            datagrams
                .iter()
                .filter_map(|(_, d)| parse_datagram(Framing::C2p, d).ok())
                .filter_map(|d| decode_with_port(d.pdu?, d.btp_port()).ok())
                .map(|m| view(&m).objects.len())
                .sum::<usize>()
        })
    });
    group.finish();

    // One publication step with every track of the capture live (22 tracks, 11 road users).
    let mut loaded = Pipeline::new(&config).expect("pipeline");
    replay(&mut loaded, &datagrams);
    c.bench_function("publish_step", |b| {
        b.iter_batched(
            || loaded.clone(),
            |mut pipeline| pipeline.flush().map(|p| p.objects.len()),
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
