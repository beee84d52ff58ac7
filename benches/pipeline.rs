//! Replay throughput of the daemon's pipeline on a capture whose CPMs carry 10 objects each
//! (fixtures/scenario/bench_10_objects.pcap: 50 steps of an EV CAM and NAV record, a car's CAM
//! and CPM v1 and an RSU's CPM v2, both CPMs with the same 10 road users), and what each
//! stage costs: link layers, facilities decode, SI view, and one publication step
//! (prediction of every track, association, fusion, occupancy, ego frame).
//!
//! `cargo bench --bench pipeline`; datagrams/s = 250 / (time of `replay/all`, which feeds the
//! captured frames as `v2xgw replay` does); the busy junction's speed-up over real time =
//! 10 s / (time of `replay/busy_junction_10s`).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use v2xgw::config;
use v2xgw::pipeline::Pipeline;
use v2xgw_codec::link::capture::{frame_payload, read_capture, CapturedFrame};
use v2xgw_codec::link::{parse_datagram, Framing};
use v2xgw_codec::{decode_with_port, view::view};

/// The capture's frames.
fn frames() -> Vec<CapturedFrame> {
    let root = env!("CARGO_MANIFEST_DIR");
    let bytes =
        std::fs::read(format!("{root}/fixtures/scenario/bench_10_objects.pcap")).expect("capture");
    read_capture(&bytes).expect("pcap")
}

/// The frames of `config/scenarios/busy_junction.toml` (10 s, 22 road users, four CPM
/// senders), simulated into a scratch directory.
fn busy_junction_frames() -> Vec<CapturedFrame> {
    let root = env!("CARGO_MANIFEST_DIR");
    let scenario =
        v2xgw_sim::Scenario::read(format!("{root}/config/scenarios/busy_junction.toml").as_ref())
            .expect("scenario");
    let dir = std::env::temp_dir().join(format!("v2xgw-bench-junction-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let options = v2xgw_sim::Options {
        pcap: dir.join("junction.pcap"),
        truth: dir.join("junction.truth.ndjson"),
        seed: None,
    };
    v2xgw_sim::run(&scenario, &options).expect("simulated");
    let bytes = std::fs::read(&options.pcap).expect("capture");
    std::fs::remove_dir_all(&dir).ok();
    read_capture(&bytes).expect("pcap")
}

fn config() -> config::Config {
    let root = env!("CARGO_MANIFEST_DIR");
    let path = format!("{root}/config/v2xgw.toml");
    let text = std::fs::read_to_string(&path).expect("config");
    config::load(&path, &text).expect("valid config")
}

/// Feeds every frame to `pipeline` as `v2xgw replay` does; returns the objects published.
fn replay(pipeline: &mut Pipeline, frames: &[CapturedFrame]) -> usize {
    frames
        .iter()
        .filter_map(|frame| pipeline.ingest_frame(frame))
        .flat_map(|ingested| ingested.publications)
        .map(|p| p.objects.len())
        .sum()
}

fn bench(c: &mut Criterion) {
    let frames = frames();
    let config = config();
    let ports: Vec<u16> = Pipeline::new(&config)
        .expect("pipeline")
        .inputs()
        .iter()
        .map(|i| i.port)
        .collect();
    // The UDP payloads, for the stage benchmarks.
    let datagrams: Vec<Vec<u8>> = frames
        .iter()
        .filter_map(|f| frame_payload(f.link_type, &f.data, &ports).ok().flatten())
        .map(|p| p.bytes.to_vec())
        .collect();
    let mut group = c.benchmark_group("replay");
    group.throughput(Throughput::Elements(datagrams.len() as u64));
    group.bench_function("all", |b| {
        b.iter_batched(
            || Pipeline::new(&config).expect("pipeline"),
            |mut pipeline| replay(&mut pipeline, &frames),
            BatchSize::SmallInput,
        )
    });
    group.bench_function("link", |b| {
        b.iter(|| {
            datagrams
                .iter()
                .filter_map(|d| parse_datagram(Framing::C2p, d).ok())
                .count()
        })
    });
    group.bench_function("link+decode", |b| {
        b.iter(|| {
            datagrams
                .iter()
                .filter_map(|d| parse_datagram(Framing::C2p, d).ok())
                .filter_map(|d| decode_with_port(d.pdu?, d.btp_port()).ok())
                .count()
        })
    });
    group.bench_function("link+decode+view", |b| {
        b.iter(|| {
            datagrams
                .iter()
                .filter_map(|d| parse_datagram(Framing::C2p, d).ok())
                .filter_map(|d| decode_with_port(d.pdu?, d.btp_port()).ok())
                .map(|m| view(&m).objects.len())
                .sum::<usize>()
        })
    });
    group.finish();

    // The busy junction: 10 s of data; real time over this is the replay's speed-up.
    let junction = busy_junction_frames();
    let mut group = c.benchmark_group("replay");
    group.sample_size(10);
    group.bench_function("busy_junction_10s", |b| {
        b.iter_batched(
            || Pipeline::new(&config).expect("pipeline"),
            |mut pipeline| replay(&mut pipeline, &junction),
            BatchSize::SmallInput,
        )
    });
    group.finish();

    // One publication step with every track of the capture live (22 tracks, 11 road users).
    let mut loaded = Pipeline::new(&config).expect("pipeline");
    replay(&mut loaded, &frames);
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
