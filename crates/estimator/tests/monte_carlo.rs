//! Monte Carlo soundness and tightness: simulated pedestrians, cars and trucks seen by 2-3
//! sources (plus, in some scenarios, a lying one) with bounded noise, dropouts, outages and
//! irregular time steps. Every corrected set and every fused set must contain the true state.
//!
//! The long run (>= 10^6 corrected steps) is ignored by default; run it in release:
//! `cargo test -p v2xgw-estimator --release -- --ignored --nocapture`.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::Instant;

use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use v2xgw_estimator::{
    align, fuse, Associator, Estimate, FusedFrom, FusionOptions, FusionWeights, Gain,
    HeadingInterval, Measurement, MotionBounds, Strip, Track, TrackConfig, TrackKey, Zonotope,
};

/// Girard order of tracks and fused sets.
const ORDER: usize = 5;
/// Truth integration step, s.
const TRUTH_STEP: f64 = 0.005;
/// Fusion period, s.
const TICK: f64 = 0.1;
/// A track not updated for this long is restarted from the next measurement, s.
const TRACK_TIMEOUT: f64 = 3.0;

#[derive(Clone, Copy)]
struct Class {
    bounds: MotionBounds,
    max_speed: f64,
}

const CLASSES: [Class; 3] = [
    // pedestrian
    Class {
        bounds: MotionBounds {
            max_accel: 1.5,
            max_turn_rate: 1.5,
        },
        max_speed: 2.5,
    },
    // car
    Class {
        bounds: MotionBounds {
            max_accel: 4.0,
            max_turn_rate: 0.6,
        },
        max_speed: 20.0,
    },
    // truck
    Class {
        bounds: MotionBounds {
            max_accel: 2.0,
            max_turn_rate: 0.3,
        },
        max_speed: 15.0,
    },
];

/// True state of a road user with its current (piecewise-constant) controls.
struct Truth {
    class: Class,
    e: f64,
    n: f64,
    s: f64,
    psi: f64,
    accel: f64,
    turn: f64,
    next_control: f64,
}

impl Truth {
    fn new(rng: &mut StdRng, class: Class) -> Self {
        Self {
            class,
            e: rng.random_range(-50.0..50.0),
            n: rng.random_range(-50.0..50.0),
            s: rng.random_range(0.0..class.max_speed),
            psi: rng.random_range(-PI..PI),
            accel: 0.0,
            turn: 0.0,
            next_control: 0.0,
        }
    }

    /// Draws controls within the bounds; a third of the time exactly at a bound.
    fn draw_controls(&mut self, rng: &mut StdRng, now: f64) {
        let b = self.class.bounds;
        let pick = |rng: &mut StdRng, max: f64| {
            if rng.random_bool(0.33) {
                if rng.random_bool(0.5) {
                    max
                } else {
                    -max
                }
            } else {
                rng.random_range(-max..=max)
            }
        };
        self.accel = pick(rng, b.max_accel);
        self.turn = pick(rng, b.max_turn_rate);
        self.next_control = now + rng.random_range(0.2..1.0);
    }

    /// Forward Euler from `from` to `to` (position with the old speed and heading, then
    /// speed clamped to [0, max speed], then heading): the discretisation the prediction's
    /// derivation covers.
    fn advance(&mut self, rng: &mut StdRng, from: f64, to: f64) {
        let mut t = from;
        while t < to {
            if t >= self.next_control {
                self.draw_controls(rng, t);
            }
            let h = TRUTH_STEP
                .min(to - t)
                .min((self.next_control - t).max(1e-9));
            self.e += self.s * self.psi.cos() * h;
            self.n += self.s * self.psi.sin() * h;
            self.s = (self.s + self.accel * h).clamp(0.0, self.class.max_speed);
            self.psi += self.turn * h;
            t += h;
        }
    }

    fn state(&self) -> DVector<f64> {
        DVector::from_vec(vec![self.e, self.n, self.s])
    }
}

/// A sensing source: its noise bounds, the orientation of its axes and whether it lies.
struct Source {
    alpha: f64,
    r_long: f64,
    r_lat: f64,
    r_speed: f64,
    d_heading: f64,
    liar: bool,
}

impl Source {
    fn new(rng: &mut StdRng, liar: bool) -> Self {
        Self {
            alpha: rng.random_range(-PI..PI),
            r_long: rng.random_range(0.3..2.0),
            r_lat: rng.random_range(0.2..0.8),
            r_speed: rng.random_range(0.1..0.8),
            d_heading: rng.random_range(0.03..0.3),
            liar,
        }
    }

    /// A measurement of `truth` at `time`: strips along the sender's axes (its orientation
    /// alpha, jittered by +/- 0.1 rad), noise uniform inside the bounds. A lie is 50-100 m
    /// (and 15-30 m/s) off.
    fn measure(&self, rng: &mut StdRng, truth: &Truth, time: f64, lie: bool) -> Measurement {
        let alpha: f64 = self.alpha + rng.random_range(-0.1..0.1);
        let x = truth.state();
        let (ca, sa) = (alpha.cos(), alpha.sin());
        let rows = [
            (DVector::from_vec(vec![ca, sa, 0.0]), self.r_long),
            (DVector::from_vec(vec![-sa, ca, 0.0]), self.r_lat),
            (DVector::from_vec(vec![0.0, 0.0, 1.0]), self.r_speed),
        ];
        let offset = if lie {
            rng.random_range(50.0..100.0)
        } else {
            0.0
        };
        let strips = rows
            .into_iter()
            .enumerate()
            .map(|(i, (h, r))| {
                let noise = rng.random_range(-r..r);
                let lie_part = if i == 2 { 0.3 * offset } else { offset };
                Strip::new(h.clone(), h.dot(&x) + noise + lie_part, r).unwrap()
            })
            .collect();
        let heading_noise = rng.random_range(-self.d_heading..self.d_heading);
        let heading = HeadingInterval::new(truth.psi + heading_noise, self.d_heading).unwrap();
        Measurement {
            time,
            strips,
            heading: Some(heading),
        }
    }
}

#[derive(Default, Debug)]
struct Stats {
    corrected_steps: u64,
    corrected_misses: u64,
    fused_steps: u64,
    fused_misses: u64,
    scalar_misses: u64,
    fused_larger_than_min: u64,
    fallbacks_matrix: u64,
    fallbacks_scalar: u64,
    /// Fused steps whose set is strictly smaller than the smallest input.
    fused_smaller_than_min: u64,
    split_true_pairs: u64,
    lies: u64,
    lies_detected: u64,
    false_alarms: u64,
    dropped: u64,
    sum_fused_area: f64,
    sum_min_input_area: f64,
    sum_fr_matrix: f64,
    matrix_worse_than_scalar: u64,
    sum_fr_scalar: f64,
    max_corrected_area: f64,
    pairs_tested: u64,
    pairs_prechecked: u64,
    sum_corrected_area: f64,
    /// Intersection tests of every pair of estimates from different sources, by the test
    /// that decided them.
    decisions: BTreeMap<String, u64>,
    groups_pure: u64,
    groups_total: u64,
    /// Groups of several road users whose fused set misses one of their truths.
    mixed_groups_missing_a_truth: u64,
}

fn area(z: &Zonotope) -> f64 {
    z.project(&[0, 1]).unwrap().area().unwrap()
}

/// One scenario: 2 road users, 2-3 honest sources (plus a liar one time in five), `duration`
/// seconds.
fn scenario(rng: &mut StdRng, duration: f64, gain: Gain, stats: &mut Stats) {
    let users: Vec<Truth> = (0..2)
        .map(|_| {
            let class = CLASSES[rng.random_range(0..3)];
            Truth::new(rng, class)
        })
        .collect();
    let mut users = users;
    let honest = rng.random_range(2..=3);
    let mut sources: Vec<Source> = (0..honest).map(|_| Source::new(rng, false)).collect();
    if rng.random_bool(0.2) {
        sources.push(Source::new(rng, true));
    }
    // tracks[source][user]
    let mut tracks: Vec<Vec<Option<Track>>> = sources.iter().map(|_| vec![None, None]).collect();
    // Next measurement time and outage end per (source, user).
    let mut next: Vec<Vec<f64>> = sources
        .iter()
        .map(|_| (0..2).map(|_| rng.random_range(0.0..0.1)).collect())
        .collect();
    let mut outage_until = vec![vec![0.0f64; 2]; sources.len()];
    let mut associator = Associator::new();
    let mut now = 0.0;
    let mut next_tick = TICK;
    for u in users.iter_mut() {
        u.draw_controls(rng, 0.0);
    }
    while now < duration {
        // Next event: the earliest measurement, or the fusion tick.
        let (mut es, mut eu, mut et) = (usize::MAX, 0, next_tick);
        for (s, row) in next.iter().enumerate() {
            for (u, &t) in row.iter().enumerate() {
                if t < et {
                    (es, eu, et) = (s, u, t);
                }
            }
        }
        for u in users.iter_mut() {
            u.advance(rng, now, et);
        }
        now = et;
        if es == usize::MAX {
            next_tick += TICK;
            fusion_tick(&tracks, &users, now, &mut associator, stats);
            continue;
        }
        // Irregular period: 0.1 s +/- 30 ms.
        next[es][eu] = now + rng.random_range(0.07..0.13);
        if now < outage_until[es][eu] || rng.random_bool(0.1) {
            stats.dropped += 1;
            continue;
        }
        if rng.random_bool(0.005) {
            outage_until[es][eu] = now + rng.random_range(0.5..2.5);
        }
        let source = &sources[es];
        let truth = &users[eu];
        let config = TrackConfig {
            bounds: truth.class.bounds,
            max_order: ORDER,
            gain,
        };
        let slot = &mut tracks[es][eu];
        let stale = slot.as_ref().is_none_or(|t| now - t.time() > TRACK_TIMEOUT);
        if stale {
            // (Re)start from an honest measurement.
            let m = source.measure(rng, truth, now, false);
            *slot = Some(Track::from_measurement(&m, config).unwrap());
        } else {
            let lie = source.liar && rng.random_bool(0.05);
            let m = source.measure(rng, truth, now, lie);
            let track = slot.as_mut().unwrap();
            let report = track.update(&m).unwrap();
            if lie {
                stats.lies += 1;
                if !report.inconsistent.is_empty() {
                    stats.lies_detected += 1;
                }
            } else if !report.inconsistent.is_empty() {
                stats.false_alarms += 1;
            }
        }
        let track = slot.as_ref().unwrap();
        stats.corrected_steps += 1;
        if !track.set().contains(&truth.state()).unwrap() {
            stats.corrected_misses += 1;
        }
        let corrected_area = area(track.set());
        stats.sum_corrected_area += corrected_area;
        stats.max_corrected_area = stats.max_corrected_area.max(corrected_area);
    }
}

/// The fusion the tests run: `weights`, reduced to [`ORDER`].
fn fusion_options(weights: FusionWeights) -> FusionOptions {
    FusionOptions {
        weights,
        max_order: Some(ORDER),
    }
}

/// Aligns every road user's tracks to `now`, fuses them with both weightings and checks
/// containment; runs the association over all tracks for its statistics and checks that
/// estimates of one road user always intersect.
fn fusion_tick(
    tracks: &[Vec<Option<Track>>],
    users: &[Truth],
    now: f64,
    associator: &mut Associator,
    stats: &mut Stats,
) {
    let mut estimates = Vec::new();
    let mut owner = Vec::new();
    for (u, truth) in users.iter().enumerate() {
        let live: Vec<(usize, &Track)> = tracks
            .iter()
            .enumerate()
            .filter_map(|(s, row)| row[u].as_ref().map(|t| (s, t)))
            .filter(|(_, t)| now - t.time() <= TRACK_TIMEOUT)
            .collect();
        if live.is_empty() {
            continue;
        }
        let refs: Vec<&Track> = live.iter().map(|(_, t)| *t).collect();
        let sets = align(&refs, now).unwrap();
        for ((s, _), set) in live.iter().zip(&sets) {
            estimates.push(Estimate {
                key: TrackKey {
                    source: *s as u64,
                    object: u as u64,
                },
                set: set.clone(),
            });
            owner.push(u);
        }
        if sets.len() < 2 {
            continue;
        }
        let x = truth.state();
        let matrix = fuse(&sets, &fusion_options(FusionWeights::default())).unwrap();
        let scalar = fuse(&sets, &fusion_options(FusionWeights::Scalar)).unwrap();
        let min_area = sets.iter().map(area).fold(f64::INFINITY, f64::min);
        stats.fused_steps += 1;
        if !matrix.set.contains(&x).unwrap() {
            stats.fused_misses += 1;
        }
        if !scalar.set.contains(&x).unwrap() {
            stats.scalar_misses += 1;
        }
        if matrix.position_area > min_area {
            stats.fused_larger_than_min += 1;
        }
        if matches!(matrix.from, FusedFrom::Input(_)) {
            stats.fallbacks_matrix += 1;
        }
        if matches!(scalar.from, FusedFrom::Input(_)) {
            stats.fallbacks_scalar += 1;
        }
        if matrix.position_area < min_area * (1.0 - 1e-9) {
            stats.fused_smaller_than_min += 1;
        }
        stats.sum_fused_area += matrix.position_area;
        stats.sum_min_input_area += min_area;
        stats.sum_fr_matrix += matrix.combined_f_radius;
        stats.sum_fr_scalar += scalar.combined_f_radius;
        if matrix.combined_f_radius > scalar.combined_f_radius * (1.0 + 1e-6) {
            stats.matrix_worse_than_scalar += 1;
        }
        // Both contain the truth, so all pairs of one road user's estimates intersect.
        for i in 0..sets.len() {
            for j in (i + 1)..sets.len() {
                if !v2xgw_estimator::intersects(&sets[i], &sets[j])
                    .unwrap()
                    .intersects
                {
                    stats.split_true_pairs += 1;
                }
            }
        }
    }
    for i in 0..estimates.len() {
        for j in (i + 1)..estimates.len() {
            if estimates[i].key.source != estimates[j].key.source {
                let r = v2xgw_estimator::intersects(&estimates[i].set, &estimates[j].set).unwrap();
                *stats
                    .decisions
                    .entry(format!("{:?}", r.decided_by))
                    .or_insert(0) += 1;
            }
        }
    }
    let result = associator.associate(&estimates).unwrap();
    stats.pairs_tested += result.pairs_tested as u64;
    stats.pairs_prechecked += result.decided_by_precheck as u64;
    for g in &result.groups {
        stats.groups_total += 1;
        if g.members.iter().all(|&i| owner[i] == owner[g.members[0]]) {
            stats.groups_pure += 1;
            continue;
        }
        // Road users whose sets meet share a group (a group that intersects is never split),
        // but their fused set holds only the inputs' intersection, which need not hold every
        // member's truth: measured, not asserted (the guarantee is per road user).
        let sets: Vec<Zonotope> = g
            .members
            .iter()
            .map(|&i| estimates[i].set.clone())
            .collect();
        let fused = fuse(&sets, &fusion_options(FusionWeights::default())).unwrap();
        if g.members
            .iter()
            .any(|&i| !fused.set.contains(&users[owner[i]].state()).unwrap())
        {
            stats.mixed_groups_missing_a_truth += 1;
        }
    }
}

/// Runs scenarios until `min_steps` corrected steps and `min_steps` fused steps are done,
/// prints the figures and checks them.
fn run(seed: u64, min_steps: u64, duration: f64, gain: Gain) -> Stats {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut stats = Stats::default();
    let start = Instant::now();
    let mut scenarios = 0;
    while stats.corrected_steps < min_steps || stats.fused_steps < min_steps {
        scenario(&mut rng, duration, gain, &mut stats);
        scenarios += 1;
    }
    let f = stats.fused_steps.max(1) as f64;
    println!(
        "monte carlo ({gain:?} gain): {scenarios} scenarios in {:.1} s\n\
         corrected steps {} (misses {}), fused steps {} (misses {}, scalar misses {})\n\
         dropped measurements {}, lies {} (detected {}), false alarms {}\n\
         mean fused area {:.3} m^2 vs mean min input area {:.3} m^2; fused > min: {}\n\
         mean F-radius of the combination: matrix {:.4} vs scalar {:.4} (matrix larger {} times)\n\
         fallbacks to an input: matrix {} scalar {}; smaller than the smallest input {} \
         ({:.1} %)\n\
         mean corrected area {:.3} m^2, max {:.1} m^2; true pairs not intersecting {}\n\
         association: {} pairs, {:.1} % decided by pre-check, {} of {} groups pure, \
         {} mixed groups whose fused set misses a member's truth\n\
         intersection tests by deciding test: {}",
        start.elapsed().as_secs_f64(),
        stats.corrected_steps,
        stats.corrected_misses,
        stats.fused_steps,
        stats.fused_misses,
        stats.scalar_misses,
        stats.dropped,
        stats.lies,
        stats.lies_detected,
        stats.false_alarms,
        stats.sum_fused_area / f,
        stats.sum_min_input_area / f,
        stats.fused_larger_than_min,
        stats.sum_fr_matrix / f,
        stats.sum_fr_scalar / f,
        stats.matrix_worse_than_scalar,
        stats.fallbacks_matrix,
        stats.fallbacks_scalar,
        stats.fused_smaller_than_min,
        100.0 * stats.fused_smaller_than_min as f64 / f,
        stats.sum_corrected_area / stats.corrected_steps.max(1) as f64,
        stats.max_corrected_area,
        stats.split_true_pairs,
        stats.pairs_tested,
        100.0 * stats.pairs_prechecked as f64 / stats.pairs_tested.max(1) as f64,
        stats.groups_pure,
        stats.groups_total,
        stats.mixed_groups_missing_a_truth,
        decision_shares(&stats.decisions),
    );
    assert_eq!(
        stats.corrected_misses, 0,
        "true state outside a corrected set"
    );
    assert_eq!(stats.fused_misses, 0, "true state outside a fused set");
    assert_eq!(
        stats.scalar_misses, 0,
        "true state outside a scalar-fused set"
    );
    assert_eq!(stats.fused_larger_than_min, 0);
    assert_eq!(stats.split_true_pairs, 0);
    assert_eq!(stats.false_alarms, 0, "honest measurement flagged");
    assert_eq!(stats.lies_detected, stats.lies, "lie not detected");
    assert!(stats.sum_fused_area <= stats.sum_min_input_area);
    assert!(stats.sum_fr_matrix < stats.sum_fr_scalar);
    assert_eq!(stats.matrix_worse_than_scalar, 0);
    stats
}

/// "Kind n (p %)" for each deciding test, and the pre-checks' total share.
fn decision_shares(decisions: &BTreeMap<String, u64>) -> String {
    let total: u64 = decisions.values().sum();
    let pct = |n: u64| 100.0 * n as f64 / total.max(1) as f64;
    let pre: u64 = ["IntervalHull", "CentreDirection", "LeastNorm"]
        .iter()
        .filter_map(|k| decisions.get(*k))
        .sum();
    let kinds: Vec<String> = decisions
        .iter()
        .map(|(k, n)| format!("{k} {n} ({:.2} %)", pct(*n)))
        .collect();
    format!(
        "{}; pre-checks {:.2} % of {total}",
        kinds.join(", "),
        pct(pre)
    )
}

/// Over a long, outage-free run the corrected area must settle, not creep up.
fn area_stays_bounded(seed: u64, seconds: f64, gain: Gain) {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut truth = Truth::new(&mut rng, CLASSES[1]);
    truth.draw_controls(&mut rng, 0.0);
    let source = Source::new(&mut rng, false);
    let config = TrackConfig {
        bounds: truth.class.bounds,
        max_order: ORDER,
        gain,
    };
    let mut track =
        Track::from_measurement(&source.measure(&mut rng, &truth, 0.0, false), config).unwrap();
    let (mut now, mut areas) = (0.0, Vec::new());
    while now < seconds {
        let next = now + rng.random_range(0.07..0.13);
        truth.advance(&mut rng, now, next);
        now = next;
        let report = track
            .update(&source.measure(&mut rng, &truth, now, false))
            .unwrap();
        assert!(report.inconsistent.is_empty());
        assert!(track.set().contains(&truth.state()).unwrap());
        areas.push(area(track.set()));
    }
    let k = areas.len() / 10;
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (early, late) = (mean(&areas[k..2 * k]), mean(&areas[areas.len() - k..]));
    println!(
        "{gain:?} gain, area over {} steps: early mean {early:.3} m^2, late mean {late:.3} m^2",
        areas.len()
    );
    assert!(
        late < 2.0 * early && early < 2.0 * late,
        "early {early}, late {late}"
    );
}

#[test]
fn monte_carlo_small_is_sound() {
    let design = run(1, 3_500, 20.0, Gain::FRadius);
    let scaled = run(1, 3_500, 20.0, Gain::GeneratorScaled);
    // Same seed, same scenarios: the scaled gain gives smaller sets.
    assert!(scaled.sum_min_input_area < design.sum_min_input_area);
}

#[test]
fn area_stays_bounded_over_a_short_run() {
    area_stays_bounded(3, 200.0, Gain::FRadius);
    area_stays_bounded(3, 200.0, Gain::GeneratorScaled);
}

#[test]
#[ignore = "long: run in release with --ignored"]
fn monte_carlo_million_steps_is_sound() {
    for gain in [Gain::FRadius, Gain::GeneratorScaled] {
        let stats = run(2, 1_000_000, 30.0, gain);
        assert!(stats.corrected_steps >= 1_000_000 && stats.fused_steps >= 1_000_000);
    }
}

#[test]
#[ignore = "long: run in release with --ignored"]
fn area_stays_bounded_over_a_long_run() {
    area_stays_bounded(4, 20_000.0, Gain::FRadius);
    area_stays_bounded(4, 20_000.0, Gain::GeneratorScaled);
}
