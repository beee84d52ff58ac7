//! What keeps a track's set from shrinking: one track of a parked road user, corrected every
//! 100 ms by three strips (east, north, speed) whose noise is uniform within their bounds, with
//! each part of the model switched off in turn. Prints the mean position-set area over 30 runs
//! after the first update and later, beside the exact intersection of every strip so far
//! (for axis-aligned strips of a road user that does not move: a box).
//!
//! `cargo run -p v2xgw-estimator --release --example area_budget` (docs/tightening.md has the
//! figures and what they say).

use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use v2xgw_estimator::{
    Gain, HeadingInterval, Measurement, MotionBounds, Strip, Track, TrackConfig,
};

/// Strip half-widths: east, north (m) and speed (m/s).
const HALF_WIDTHS: [f64; 3] = [0.5, 0.5, 0.3];
/// Updates per run (10 s at 10 Hz) and runs per variant.
const STEPS: usize = 100;
const RUNS: u64 = 30;
/// Steps whose mean area is printed.
const REPORTED: [usize; 5] = [0, 1, 10, 50, 99];

/// One way of running the track.
struct Variant {
    name: &'static str,
    bounds: MotionBounds,
    gain: Gain,
    order: usize,
    /// Heading interval half-width of every measurement, rad.
    heading_half_width_rad: f64,
    /// Strips along directions turning by 45 deg per update (four senders' lines of sight)
    /// instead of east and north.
    turning: bool,
}

/// Mean position-set area after each update, and the exact intersection's at the end (NaN
/// for turning strips, whose intersection is not a box).
fn run(variant: &Variant, seed: u64) -> (Vec<f64>, f64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let config = TrackConfig {
        bounds: variant.bounds,
        max_order: variant.order,
        gain: variant.gain,
    };
    let truth = DVector::from_row_slice(&[0.0, 0.0, 0.0]);
    let (mut lo, mut hi) = ([f64::NEG_INFINITY; 2], [f64::INFINITY; 2]);
    let mut areas = Vec::with_capacity(STEPS);
    let mut track: Option<Track> = None;
    for k in 0..STEPS {
        let angle = if variant.turning {
            (k % 4) as f64 * std::f64::consts::FRAC_PI_4
        } else {
            0.0
        };
        let (c, s) = (angle.cos(), angle.sin());
        let mut strips = Vec::new();
        for (i, h) in [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]
            .iter()
            .enumerate()
        {
            let h = DVector::from_row_slice(h);
            let r = HALF_WIDTHS[i];
            let y = h.dot(&truth) + rng.random_range(-0.999..0.999) * r;
            if i < 2 {
                lo[i] = lo[i].max(y - r);
                hi[i] = hi[i].min(y + r);
            }
            strips.push(Strip::new(h, y, r).expect("strip"));
        }
        let heading = HeadingInterval::new(0.0, variant.heading_half_width_rad).expect("heading");
        let measurement = Measurement {
            time: 0.1 * k as f64,
            strips,
            heading: Some(heading),
        };
        let track = match &mut track {
            None => track.insert(Track::from_measurement(&measurement, config).expect("track")),
            Some(t) => {
                t.update(&measurement).expect("update");
                t
            }
        };
        assert!(track.set().contains(&truth).expect("contains"), "a miss");
        areas.push(
            track
                .set()
                .project(&[0, 1])
                .expect("2-D")
                .area()
                .expect("area"),
        );
    }
    let exact = if variant.turning {
        f64::NAN
    } else {
        (hi[0] - lo[0]) * (hi[1] - lo[1])
    };
    (areas, exact)
}

fn main() {
    let car = MotionBounds {
        max_accel: 10.0,
        max_turn_rate: 1.4,
    };
    let still = MotionBounds {
        max_accel: 0.0,
        max_turn_rate: 0.0,
    };
    let base = Variant {
        name: "passenger-car bounds (the daemon's)",
        bounds: car,
        gain: Gain::GeneratorScaled,
        order: 5,
        heading_half_width_rad: 0.05,
        turning: false,
    };
    let variants = [
        Variant {
            name: "F-radius gain",
            gain: Gain::FRadius,
            ..base
        },
        Variant {
            name: "reduction order 50",
            order: 50,
            ..base
        },
        Variant {
            name: "heading known to 0.5 rad",
            heading_half_width_rad: 0.5,
            ..base
        },
        Variant {
            name: "no turn rate",
            bounds: MotionBounds {
                max_turn_rate: 0.0,
                ..car
            },
            ..base
        },
        Variant {
            name: "acceleration 1 m/s^2",
            bounds: MotionBounds {
                max_accel: 1.0,
                ..car
            },
            ..base
        },
        Variant {
            name: "no process noise",
            bounds: still,
            ..base
        },
        Variant {
            name: "no process noise, turning strips",
            bounds: still,
            turning: true,
            ..base
        },
        Variant {
            name: "turning strips",
            turning: true,
            ..base
        },
    ];
    print!("{:<40}", "mean position-set area, m^2, after update");
    for k in REPORTED {
        print!(" {:>7}", k + 1);
    }
    println!(" {:>9}", "exact 100");
    for variant in std::iter::once(&base).chain(&variants) {
        let mut sums = [0.0; REPORTED.len()];
        let mut exact = 0.0;
        for seed in 0..RUNS {
            let (areas, e) = run(variant, seed);
            for (sum, k) in sums.iter_mut().zip(REPORTED) {
                *sum += areas[k];
            }
            exact += e;
        }
        print!("{:<40}", variant.name);
        for sum in sums {
            print!(" {:>7.3}", sum / RUNS as f64);
        }
        println!(" {:>9.4}", exact / RUNS as f64);
    }
}
