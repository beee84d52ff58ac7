//! One publication step as the road users grow: prediction of every track, association,
//! fusion, occupancy, ego frame, and the serialisation of every object in both forms (full for
//! NDJSON, compact for the planner). The scenes are `v2xgw_sim::load`'s family: N road users
//! on a 40 m grid driving east, each a station sending a CAM and, for K > 1 sources per road
//! user, a CPM v2 of its K - 1 nearest others every 100 ms, so that each road user is seen by
//! K sources (its own CAM and K - 1 CPMs) and the step has N x K tracks. One simulated second
//! builds the tracks; the step is then timed on copies of that pipeline.
//!
//! `cargo bench --bench scale`; `cargo bench --bench scale -- 'step/500x3'` for one point.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use v2xgw::config;
use v2xgw::outputs::{compact::compact_json, object_json};
use v2xgw::pipeline::Pipeline;
use v2xgw_codec::link::capture::{CapturedFrame, LINKTYPE_ETHERNET};
use v2xgw_sim::load::{load_scenario, LoadShape};
use v2xgw_sim::Scenario;

/// (road users, sources per road user) of the curve.
const POINTS: &[(usize, usize)] = &[
    (10, 1),
    (50, 1),
    (200, 1),
    (500, 1),
    (1000, 1),
    (10, 3),
    (50, 3),
    (200, 3),
    (500, 3),
    (1000, 3),
    (50, 20),
    (200, 20),
];

fn config() -> config::Config {
    let root = env!("CARGO_MANIFEST_DIR");
    let path = format!("{root}/config/v2xgw.toml");
    let text = std::fs::read_to_string(&path).expect("config");
    let mut config = config::load(&path, &text).expect("valid config");
    // Room for every track of the largest point.
    config.tracking.max_objects = 100_000;
    config
}

/// The first simulated second of `road_users` road users seen by `sources` sources each.
fn frames(road_users: usize, sources: usize) -> Vec<CapturedFrame> {
    let root = env!("CARGO_MANIFEST_DIR");
    let template =
        Scenario::read(format!("{root}/config/scenarios/bench_10_objects.toml").as_ref())
            .expect("template");
    let per_period = road_users * if sources > 1 { 2 } else { 1 };
    let shape = LoadShape {
        stations: road_users,
        objects: sources - 1,
        // One CAM (and CPM) from every station every 100 ms.
        rate_hz: per_period as f64 * 10.0,
        duration_s: 1.0,
        start_unix_ms: 1_700_000_000_000,
    };
    let scenario = load_scenario(&template, &shape).expect("load scenario");
    let simulation = v2xgw_sim::simulate(&scenario, scenario.scenario.seed).expect("simulated");
    simulation
        .frames
        .into_iter()
        .enumerate()
        .map(|(i, (time_unix_ns, data))| CapturedFrame {
            number: i + 1,
            time_unix_ns,
            link_type: LINKTYPE_ETHERNET,
            data,
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let config = config();
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for &(road_users, sources) in POINTS {
        let mut loaded = Pipeline::new(&config).expect("pipeline");
        for frame in frames(road_users, sources) {
            loaded.ingest_frame(&frame);
        }
        let tracks = loaded.track_count();
        group.bench_function(format!("{road_users}x{sources}"), |b| {
            b.iter_batched(
                || loaded.clone(),
                |mut pipeline| {
                    let publication = pipeline.flush().expect("a step");
                    let bytes = publication
                        .objects
                        .iter()
                        .map(|object| {
                            object_json(object).len() + compact_json(object).expect("compact").len()
                        })
                        .sum::<usize>();
                    // Returned, the copy is dropped after the clock stops: the daemon keeps
                    // its pipeline.
                    (pipeline, bytes)
                },
                BatchSize::LargeInput,
            )
        });
        eprintln!("step/{road_users}x{sources}: {tracks} tracks");
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
