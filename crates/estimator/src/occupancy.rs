//! Occupancy set: the ground area a road user may cover, the position set (+) its rotated
//! footprint box. This is the set the planner needs and the one the paper's Table I measures.

use nalgebra::{DMatrix, DVector};

use crate::error::{check_finite, EstimatorError, Result};
use crate::fusion::POSITION_COORDS;
use crate::heading::HeadingInterval;
use crate::zonotope::Zonotope;

/// A closed interval `[lo_m, hi_m]` of a length, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthInterval {
    /// Lower bound, metres (>= 0).
    pub lo_m: f64,
    /// Upper bound, metres.
    pub hi_m: f64,
}

impl LengthInterval {
    /// `value ± bound`, clamped at zero.
    pub fn around(value_m: f64, bound_m: f64) -> Self {
        Self {
            lo_m: (value_m - bound_m).max(0.0),
            hi_m: value_m + bound_m,
        }
    }

    /// Midpoint, metres.
    pub fn mid_m(&self) -> f64 {
        0.5 * (self.lo_m + self.hi_m)
    }

    /// Half-width, metres.
    pub fn half_m(&self) -> f64 {
        0.5 * (self.hi_m - self.lo_m)
    }

    /// Whether `value_m` lies in the interval.
    pub fn contains(&self, value_m: f64) -> bool {
        value_m >= self.lo_m && value_m <= self.hi_m
    }

    /// The smallest interval holding both.
    pub fn hull(&self, other: &LengthInterval) -> LengthInterval {
        LengthInterval {
            lo_m: self.lo_m.min(other.lo_m),
            hi_m: self.hi_m.max(other.hi_m),
        }
    }

    /// Whether the two intervals share a value.
    pub fn meets(&self, other: &LengthInterval) -> bool {
        self.lo_m <= other.hi_m && other.lo_m <= self.hi_m
    }
}

/// A road user's footprint: bounds on its length (along the heading) and width (across it).
/// The reference point is the centre of the box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Length interval, metres.
    pub length: LengthInterval,
    /// Width interval, metres.
    pub width: LengthInterval,
}

impl Footprint {
    /// Half-extents (m) of the largest box the bounds allow: (hi_length / 2, hi_width / 2),
    /// computed as (mid + half) / 2. Every smaller box with the same centre and axes lies
    /// inside it.
    fn half_extents(&self) -> Result<(f64, f64)> {
        let v = [
            self.length.mid_m(),
            self.width.mid_m(),
            self.length.half_m(),
            self.width.half_m(),
        ];
        check_finite(v.iter(), "footprint")?;
        if v.iter().any(|x| *x < 0.0) {
            return Err(EstimatorError::InvalidParameter {
                name: "footprint",
                reason: "sizes and bounds must be >= 0",
            });
        }
        Ok((0.5 * (v[0] + v[2]), 0.5 * (v[1] + v[3])))
    }
}

/// The set of ground points covered by the road user: pos(z) (+) B, with pos(z) the
/// projection of `z` onto coordinates 0, 1 and B a sound enclosure of
/// { R(psi) [a, b] : psi in `heading`, |a| <= L, |b| <= W } (L, W the half-extents).
///
/// With psi = theta + phi, |phi| <= d: R(phi) v = cos(phi) v + sin(phi) J v (J the rotation by
/// 90 degrees). For v in the box B0, cos(phi) v stays in B0 (symmetric, convex, |cos| <= 1)
/// and sin(phi) J v in sin(D) J B0, D = min(d, pi/2). So B is the box at theta with
/// half-extents (L + W sin D, W + L sin D). When the heading is poorly known, the
/// axis-aligned box around the circle of radius sqrt(L^2 + W^2) is used if it is smaller.
pub fn occupancy(
    z: &Zonotope,
    footprint: &Footprint,
    heading: &HeadingInterval,
) -> Result<Zonotope> {
    let pos = z.project(&POSITION_COORDS)?;
    let (l, w) = footprint.half_extents()?;
    let s = heading.half_width().min(std::f64::consts::FRAC_PI_2).sin();
    let (along, across) = (l + w * s, w + l * s);
    let radius = l.hypot(w);
    let mut g = DMatrix::zeros(2, 2);
    if along * across <= radius * radius {
        let (c, sn) = (heading.theta().cos(), heading.theta().sin());
        g[(0, 0)] = along * c;
        g[(1, 0)] = along * sn;
        g[(0, 1)] = -across * sn;
        g[(1, 1)] = across * c;
    } else {
        g[(0, 0)] = radius;
        g[(1, 1)] = radius;
    }
    let body = Zonotope::new(DVector::zeros(2), g)?;
    pos.minkowski_sum(&body)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dvector;

    const TRUCK: Footprint = Footprint {
        length: LengthInterval {
            lo_m: 11.7,
            hi_m: 11.7,
        },
        width: LengthInterval {
            lo_m: 2.4,
            hi_m: 2.4,
        },
    };

    #[test]
    fn exact_pose_gives_the_footprint_area() {
        // 11.7 m x 2.4 m = 28.08 m^2, the ground-truth area of the paper's Table I.
        let p = Zonotope::point(dvector![3.0, 4.0, 1.0]).unwrap();
        let h = HeadingInterval::new(0.7, 0.0).unwrap();
        let o = occupancy(&p, &TRUCK, &h).unwrap();
        assert!((o.area().unwrap() - 28.08).abs() < 1e-9);
        assert_eq!(o.center(), &dvector![3.0, 4.0]);
    }

    #[test]
    fn heading_interval_widens_across_by_length_times_sine() {
        let p = Zonotope::point(dvector![0.0, 0.0]).unwrap();
        let h = HeadingInterval::new(0.0, 0.1).unwrap();
        let o = occupancy(&p, &TRUCK, &h).unwrap();
        let hull = o.interval_hull();
        let s = 0.1f64.sin();
        assert!((hull.hi[0] - (5.85 + 1.2 * s)).abs() < 1e-12);
        assert!((hull.hi[1] - (1.2 + 5.85 * s)).abs() < 1e-12);
        // A full-circle heading falls back to the circumscribed square.
        let o = occupancy(&p, &TRUCK, &HeadingInterval::unknown()).unwrap();
        let r = 5.85f64.hypot(1.2);
        assert!((o.area().unwrap() - 4.0 * r * r).abs() < 1e-9);
    }

    #[test]
    fn size_bounds_grow_the_box() {
        let p = Zonotope::point(dvector![0.0, 0.0]).unwrap();
        let f = Footprint {
            length: LengthInterval::around(4.0, 0.5),
            width: LengthInterval::around(2.0, 0.2),
        };
        let o = occupancy(&p, &f, &HeadingInterval::new(0.0, 0.0).unwrap()).unwrap();
        assert!((o.area().unwrap() - 4.5 * 2.2).abs() < 1e-9);
        let bad = Footprint {
            length: LengthInterval {
                lo_m: 2.0,
                hi_m: 1.0,
            },
            ..f
        };
        assert!(occupancy(&p, &bad, &HeadingInterval::unknown()).is_err());
    }
}
