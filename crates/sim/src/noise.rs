//! Bounded noise, rounded to the wire's units: every reported value is the truth plus an
//! error drawn uniformly within `bound_fraction` of the hard bound the daemon derives from the
//! reported confidence (confidence x `confidence_scale`), and the error that is left *after*
//! rounding to the ETSI unit is checked to lie within that too (a draw that rounds outside is
//! drawn again).
//!
//! The generator is ChaCha8 seeded from a `u64` (rand's `seed_from_u64`), and floats are made
//! from its 64-bit outputs here, so a seed gives the same draws on every platform.

use anyhow::bail;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

use super::scenario::ConfidenceRange;

/// An ETSI integer field: the wire unit and the raw values that carry a number (sentinels
/// such as "unavailable" or "out of range" excluded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WireUnit {
    /// Raw units per SI unit (100 for 0.01 m); decoding is `raw / per_unit`, as the codec's
    /// view does it.
    pub per_unit: f64,
    /// Smallest raw value that is a number.
    pub min: i64,
    /// Largest raw value that is a number.
    pub max: i64,
}

impl WireUnit {
    /// The SI value of `raw`, exactly as the codec's view computes it.
    pub fn decode(&self, raw: i64) -> f64 {
        raw as f64 / self.per_unit
    }

    /// The raw value nearest to `value`, clamped to the range of numbers.
    pub fn nearest(&self, value: f64) -> i64 {
        ((value * self.per_unit).round() as i64).clamp(self.min, self.max)
    }
}

/// How many draws to try before settling for the raw value nearest to the truth.
const MAX_DRAWS: usize = 64;

/// The scenario's noise source.
#[derive(Debug)]
pub struct Noise {
    rng: ChaCha8Rng,
    /// Fraction of each bound an error may use.
    pub bound_fraction: f64,
}

impl Noise {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64, bound_fraction: f64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            bound_fraction,
        }
    }

    /// A float uniform in [0, 1) from the top 53 bits of one output.
    pub fn unit(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A float uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A 95 % confidence drawn from `range`, as a raw value of `unit` (at least one unit, so
    /// that its bound is never zero).
    pub fn confidence(&mut self, range: ConfidenceRange, unit: WireUnit) -> i64 {
        let value = self.uniform(range[0], range[1]);
        unit.nearest(value).max(unit.min.max(1))
    }

    /// The raw report of `truth` in `unit` with an error of at most `bound_fraction * bound`
    /// after rounding. Fails when no raw value is that close (a bound below half a unit).
    pub fn value(&mut self, truth: f64, bound: f64, unit: WireUnit) -> anyhow::Result<i64> {
        let limit = self.bound_fraction * bound;
        for _ in 0..MAX_DRAWS {
            let raw = ((truth + self.uniform(-limit, limit)) * unit.per_unit).round() as i64;
            if (unit.min..=unit.max).contains(&raw) && (unit.decode(raw) - truth).abs() <= limit {
                return Ok(raw);
            }
        }
        let raw = unit.nearest(truth);
        if (unit.decode(raw) - truth).abs() <= limit {
            return Ok(raw);
        }
        bail!(
            "no value in units of {} within {limit} of {truth}",
            1.0 / unit.per_unit
        )
    }

    /// Like [`Noise::value`] for an angle in degrees on a circle of raw values `unit.min ..=
    /// unit.max` (e.g. 0..=3599 for 0.1 deg): the error is measured around the circle.
    pub fn angle(&mut self, truth_deg: f64, bound_deg: f64, unit: WireUnit) -> anyhow::Result<i64> {
        let limit = self.bound_fraction * bound_deg;
        let turn = (unit.max - unit.min + 1) as f64 / unit.per_unit;
        let wrap = |raw: i64| (raw - unit.min).rem_euclid(unit.max - unit.min + 1) + unit.min;
        let error = |raw: i64| {
            let d = (unit.decode(raw) - truth_deg).rem_euclid(turn);
            d.min(turn - d)
        };
        for _ in 0..MAX_DRAWS {
            let raw =
                wrap(((truth_deg + self.uniform(-limit, limit)) * unit.per_unit).round() as i64);
            if error(raw) <= limit {
                return Ok(raw);
            }
        }
        let raw = wrap((truth_deg * unit.per_unit).round() as i64);
        if error(raw) <= limit {
            return Ok(raw);
        }
        bail!(
            "no angle in units of {} within {limit} deg of {truth_deg}",
            1.0 / unit.per_unit
        )
    }

    /// A point uniform in the ellipse with semi-axes `a` along the first axis and `b` along
    /// the second (each scaled by `bound_fraction`).
    pub fn in_ellipse(&mut self, a: f64, b: f64) -> [f64; 2] {
        loop {
            let u = self.uniform(-1.0, 1.0);
            let v = self.uniform(-1.0, 1.0);
            if u * u + v * v <= 1.0 {
                return [self.bound_fraction * a * u, self.bound_fraction * b * v];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CM: WireUnit = WireUnit {
        per_unit: 100.0,
        min: -100_000,
        max: 100_000,
    };
    const DECIDEG: WireUnit = WireUnit {
        per_unit: 10.0,
        min: 0,
        max: 3599,
    };

    #[test]
    fn the_same_seed_gives_the_same_draws_and_another_seed_others() {
        let draw = |seed| {
            let mut n = Noise::new(seed, 1.0);
            (0..5).map(|_| n.unit()).collect::<Vec<_>>()
        };
        assert_eq!(draw(7), draw(7));
        assert_ne!(draw(7), draw(8));
        assert!(draw(7).iter().all(|u| (0.0..1.0).contains(u)));
    }

    #[test]
    fn rounded_values_stay_within_the_fraction_of_the_bound() {
        let mut n = Noise::new(1, 0.9);
        let mut largest: f64 = 0.0;
        for i in 0..10_000 {
            let truth = -3.0 + i as f64 * 0.000_7;
            let raw = n.value(truth, 0.05, CM).unwrap();
            let error = (CM.decode(raw) - truth).abs();
            assert!(error <= 0.045, "{truth} -> {raw}");
            largest = largest.max(error);
        }
        // The draws reach out to the bound: uniform, not clustered at the truth.
        assert!(largest > 0.04, "{largest}");
    }

    #[test]
    fn a_bound_below_half_a_unit_is_refused_unless_the_truth_is_on_the_grid() {
        let mut n = Noise::new(1, 1.0);
        assert!(n.value(0.123, 0.001, CM).is_err());
        assert_eq!(n.value(0.12, 0.001, CM).unwrap(), 12);
    }

    #[test]
    fn values_outside_the_field_are_never_reported() {
        let unsigned = WireUnit {
            per_unit: 100.0,
            min: 0,
            max: 16_381,
        };
        let mut n = Noise::new(3, 1.0);
        for _ in 0..1000 {
            let raw = n.value(0.0, 0.1, unsigned).unwrap();
            assert!((0..=10).contains(&raw), "{raw}");
        }
    }

    #[test]
    fn angles_wrap_around_north() {
        let mut n = Noise::new(5, 1.0);
        let mut seen_high = false;
        let mut seen_low = false;
        for _ in 0..1000 {
            let raw = n.angle(359.95, 0.5, DECIDEG).unwrap();
            assert!(raw >= 3595 || raw <= 4, "{raw}");
            seen_high |= raw >= 3595;
            seen_low |= raw <= 4;
        }
        assert!(seen_high && seen_low);
    }

    #[test]
    fn ellipse_points_lie_inside_the_scaled_ellipse() {
        let mut n = Noise::new(9, 0.5);
        for _ in 0..1000 {
            let [x, y] = n.in_ellipse(3.0, 1.0);
            assert!((x / 1.5).powi(2) + (y / 0.5).powi(2) <= 1.0 + 1e-12);
        }
    }

    #[test]
    fn confidences_are_at_least_one_unit() {
        let mut n = Noise::new(2, 1.0);
        assert_eq!(n.confidence([0.0, 0.001], CM), 1);
        let raw = n.confidence([0.5, 1.5], CM);
        assert!((50..=150).contains(&raw));
    }
}
