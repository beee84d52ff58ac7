//! Benchmarks of the hot paths on the 3-D road-user state, order <= 20:
//! predict + correct with 3 strips, fusion of 3 estimates, intersection (pre-checks and the
//! exact test in 3-D, 4-D and 6-D).
//!
//! Only the current code is benched: a speed-up is measured against an older commit with
//! criterion's saved baselines, `bench/compare-baseline.sh REF -p v2xgw-estimator --bench
//! estimator` (the benchmark names are what it matches across the two trees).
//!
//! Run: `cargo bench -p v2xgw-estimator --bench estimator -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use nalgebra::{DMatrix, DVector};
use v2xgw_estimator::{
    correct, fuse, intersection_margin, intersects, predict, Decision, FusionOptions,
    HeadingInterval, MotionBounds, Strip, Zonotope,
};

const CAR: MotionBounds = MotionBounds {
    max_accel: 4.0,
    max_turn_rate: 0.6,
};

fn strips() -> Vec<Strip> {
    let (ca, sa) = (0.6f64, 0.8f64);
    vec![
        Strip::new(DVector::from_vec(vec![ca, sa, 0.0]), 0.3, 1.5).unwrap(),
        Strip::new(DVector::from_vec(vec![-sa, ca, 0.0]), -0.1, 0.4).unwrap(),
        Strip::axis(3, 2, 10.0, 0.3).unwrap(),
    ]
}

fn predict_correct(c: &mut Criterion) {
    let heading = HeadingInterval::new(0.3, 0.1).unwrap();
    let s = strips();
    // 60 generators is order 20 in 3-D, the bound the targets are stated for.
    for e in [15, 20, 60] {
        let z = zonotope(&[0.0, 0.0, 10.0], e, 1, 0.2);
        c.bench_function(&format!("predict+correct 3 strips, {e} generators"), |b| {
            b.iter(|| {
                let p = predict(black_box(&z), &heading, 0.1, &CAR).unwrap();
                correct(&p, black_box(&s)).unwrap()
            })
        });
        c.bench_function(&format!("predict+correct+reduce(5), {e} generators"), |b| {
            b.iter(|| {
                let p = predict(black_box(&z), &heading, 0.1, &CAR).unwrap();
                correct(&p, black_box(&s))
                    .unwrap()
                    .set
                    .reduce_girard(5)
                    .unwrap()
            })
        });
    }
}

fn fusion(c: &mut Criterion) {
    let options = FusionOptions::default();
    let reduced = FusionOptions {
        max_order: Some(5),
        ..options
    };
    for e in [15, 60] {
        let sets: Vec<Zonotope> = (0..3)
            .map(|i| zonotope(&[0.1 * i as f64, 0.0, 10.0], e, 10 + i, 0.3))
            .collect();
        c.bench_function(
            &format!("fuse 3 estimates ({e} generators each), matrix weights"),
            |b| b.iter(|| fuse(black_box(&sets), &options).unwrap()),
        );
        c.bench_function(
            &format!("fuse 3 estimates ({e} generators each) + reduce to order 5"),
            |b| b.iter(|| fuse(black_box(&sets), &reduced).unwrap()),
        );
    }
}

/// A deterministic zonotope of dimension `c.len()` with `e` generators around `c` (entries
/// from a fixed LCG).
fn zonotope(c: &[f64], e: usize, seed: u64, scale: f64) -> Zonotope {
    let mut state = seed;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let g = DMatrix::from_fn(c.len(), e, |_, _| scale * next());
    Zonotope::new(DVector::from_column_slice(c), g).unwrap()
}

fn intersection(c: &mut Criterion) {
    let a = zonotope(&[0.0, 0.0, 10.0], 20, 20, 0.3);
    let far = zonotope(&[40.0, 0.0, 10.0], 20, 22, 0.3);
    let near = zonotope(&[0.5, 0.2, 10.0], 20, 21, 0.3);
    for (what, b, decision) in [
        ("interval-hull", &far, Decision::IntervalHull),
        ("least-norm", &near, Decision::LeastNorm),
    ] {
        assert_eq!(intersects(&a, b).unwrap().decided_by, decision);
        c.bench_function(
            &format!("intersects, 3-D 20 + 20, {what} pre-check, now"),
            |bench| bench.iter(|| intersects(black_box(&a), black_box(b)).unwrap()),
        );
    }
    // The same pair with the sets' Gram matrices not yet cached (fresh copies per call, made
    // and dropped outside the timing).
    let fresh = |z: &Zonotope| Zonotope::new(z.center().clone(), z.generators().clone()).unwrap();
    c.bench_function(
        "intersects, 3-D 20 + 20, least-norm pre-check, now, Gram matrices not cached",
        |bench| {
            bench.iter_batched_ref(
                || (fresh(&a), fresh(&near)),
                |(a, b)| intersects(a, b).unwrap(),
                BatchSize::SmallInput,
            )
        },
    );
    // Pairs the pre-checks cannot decide, near the boundary t* ~ 1: the whole test and the
    // margin to convergence.
    for (dim, e) in [(3usize, 20usize), (3, 40), (3, 60), (4, 20), (6, 30)] {
        let mut centre = vec![0.0; dim];
        centre[dim - 1] = 10.0;
        let a = zonotope(&centre, e, 20, 0.3);
        // Of the pairs along a diagonal that the pre-checks cannot decide, the one with t*
        // closest to 1.
        let (hard, margin) = (1..400)
            .map(|k| {
                let mut cb = centre.clone();
                cb[0] += 0.02 * k as f64;
                cb[1] += 0.012 * k as f64;
                zonotope(&cb, e, 30 + k, 0.3)
            })
            .filter(|b| !intersects(&a, b).unwrap().decided_by.is_precheck())
            .map(|b| {
                let margin = intersection_margin(&a, &b).unwrap();
                (b, margin)
            })
            .min_by(|x, y| (x.1 - 1.0).abs().total_cmp(&(y.1 - 1.0).abs()))
            .expect("some pair needs more than the pre-checks");
        let now = intersects(&a, &hard).unwrap();
        let label = format!("{dim}-D {e} + {e}, t* = {margin:.4}");
        c.bench_function(
            &format!("intersects, {label}, now ({:?})", now.decided_by),
            |b| b.iter(|| intersects(black_box(&a), black_box(&hard)).unwrap()),
        );
        c.bench_function(&format!("intersection_margin, {label}, now"), |b| {
            b.iter(|| intersection_margin(black_box(&a), black_box(&hard)).unwrap())
        });
    }
}

criterion_group!(benches, predict_correct, fusion, intersection);
criterion_main!(benches);
