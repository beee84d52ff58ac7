//! Heading intervals [theta - d, theta + d] on the circle (rad, ENU yaw: counter-clockwise
//! from east).

use std::f64::consts::PI;

use crate::error::{check_finite, EstimatorError, Result};

/// An arc of headings: centre `theta` (rad) and half-width `d` (rad, 0 <= d <= pi; d = pi is
/// the full circle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingInterval {
    theta: f64,
    d: f64,
}

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI {
        PI
    } else {
        w
    }
}

impl HeadingInterval {
    /// Builds [theta - d, theta + d]; `theta` is wrapped, `d` is capped at pi. Fails on
    /// non-finite values or d < 0.
    pub fn new(theta: f64, d: f64) -> Result<Self> {
        check_finite([theta, d].iter(), "heading interval")?;
        if d < 0.0 {
            return Err(EstimatorError::InvalidParameter {
                name: "d",
                reason: "a heading half-width must be >= 0",
            });
        }
        Ok(Self {
            theta: wrap_angle(theta),
            d: d.min(PI),
        })
    }

    /// An arc computed from bounds that are sound but not checked: `theta` wrapped, `d`
    /// clamped to [0, pi] (an overflowing `d` is the full circle). A NaN stays NaN, so callers
    /// that compute `theta` or `d` from untrusted numbers check the result with
    /// [`HeadingInterval::is_finite`] (or use [`HeadingInterval::new`]).
    pub fn clamped(theta: f64, d: f64) -> Self {
        Self {
            theta: wrap_angle(theta),
            d: d.clamp(0.0, PI),
        }
    }

    /// The full circle: heading unknown.
    pub fn unknown() -> Self {
        Self { theta: 0.0, d: PI }
    }

    /// Whether the arc is the full circle (nothing is known of the heading).
    pub fn is_unknown(&self) -> bool {
        self.d >= PI
    }

    /// Whether centre and half-width are finite numbers.
    pub fn is_finite(&self) -> bool {
        self.theta.is_finite() && self.d.is_finite()
    }

    /// Centre theta (rad, in (-pi, pi]).
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// Half-width d (rad).
    pub fn half_width(&self) -> f64 {
        self.d
    }

    /// True when `angle` (rad) lies on the arc (boundary included, 1e-12 rad slack).
    pub fn contains(&self, angle: f64) -> bool {
        self.d >= PI || wrap_angle(angle - self.theta).abs() <= self.d + 1e-12
    }

    /// The arc widened by `delta` >= 0 on each side (e.g. max turn rate times time, rad).
    pub fn widen(&self, delta: f64) -> Result<Self> {
        Self::new(self.theta, self.d + delta)
    }

    /// The narrowest arc holding both arcs (their union): the circle less the wider of the
    /// two gaps between them, which is the one on the far side of the nearer centres; the
    /// full circle when the arcs leave no gap there.
    pub fn hull(&self, other: &HeadingInterval) -> HeadingInterval {
        let delta = wrap_angle(other.theta - self.theta);
        let lo = (-self.d).min(delta - other.d);
        let hi = self.d.max(delta + other.d);
        HeadingInterval::clamped(self.theta + 0.5 * (lo + hi), 0.5 * (hi - lo))
    }

    /// A sound enclosure of the intersection of two arcs that both contain the true heading,
    /// or `None` when they are disjoint (an inconsistent heading). When the arcs together
    /// cover more than half the circle their intersection may be two pieces; the narrower
    /// arc is returned then.
    pub fn intersect(&self, other: &HeadingInterval) -> Option<HeadingInterval> {
        if self.d >= PI {
            return Some(*other);
        }
        if other.d >= PI {
            return Some(*self);
        }
        if self.d + other.d >= PI {
            return Some(if self.d <= other.d { *self } else { *other });
        }
        // On the line around self.theta the other arc is [delta - d_o, delta + d_o];
        // its copies at delta -/+ 2 pi are farther than d + d_o < pi away.
        let delta = wrap_angle(other.theta - self.theta);
        let lo = (-self.d).max(delta - other.d);
        let hi = self.d.min(delta + other.d);
        if lo > hi {
            return None;
        }
        Some(HeadingInterval {
            theta: wrap_angle(self.theta + 0.5 * (lo + hi)),
            d: 0.5 * (hi - lo),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_keeps_angles_in_half_open_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 - 2.0 * PI) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_hull_holds_both_arcs_across_the_cut_and_nothing_beyond() {
        let a = HeadingInterval::new(PI - 0.1, 0.2).unwrap();
        let b = HeadingInterval::new(-PI + 0.3, 0.1).unwrap();
        // a = [pi - 0.3, pi + 0.1], b = [pi + 0.2, pi + 0.4]: the hull is [pi - 0.3, pi + 0.4].
        for hull in [a.hull(&b), b.hull(&a)] {
            assert!((hull.half_width() - 0.35).abs() < 1e-12);
            assert!(wrap_angle(hull.theta() - (PI + 0.05)).abs() < 1e-12);
            assert!(hull.contains(PI - 0.3) && hull.contains(PI + 0.4));
            assert!(!hull.contains(PI - 0.31) && !hull.contains(PI + 0.41));
        }
        let inner = HeadingInterval::new(0.1, 0.05).unwrap();
        let outer = HeadingInterval::new(0.0, 0.5).unwrap();
        assert_eq!(outer.hull(&inner), outer);
        let east = HeadingInterval::new(0.0, 1.5).unwrap();
        let west = HeadingInterval::new(PI, 1.7).unwrap();
        // Overlapping on both sides: nothing is left out.
        assert!(east.hull(&west).is_unknown());
        // A gap of 0.04 rad on each side: the hull leaves one out.
        let narrower_west = HeadingInterval::new(PI, 1.6).unwrap();
        assert!(!east.hull(&narrower_west).is_unknown());
        assert!(east.hull(&HeadingInterval::unknown()).is_unknown());
    }

    #[test]
    fn intersection_across_the_cut_at_pi() {
        let a = HeadingInterval::new(PI - 0.1, 0.2).unwrap();
        let b = HeadingInterval::new(-PI + 0.2, 0.2).unwrap();
        // a = [pi - 0.3, pi + 0.1], b = [pi, pi + 0.4]: meet in [pi, pi + 0.1].
        let i = a.intersect(&b).unwrap();
        assert!((i.half_width() - 0.05).abs() < 1e-12);
        assert!((wrap_angle(i.theta() - (PI + 0.05))).abs() < 1e-12);
        assert!(i.contains(PI + 0.01) && !i.contains(PI - 0.01));
    }

    #[test]
    fn disjoint_and_wide_arcs() {
        let a = HeadingInterval::new(0.0, 0.1).unwrap();
        let b = HeadingInterval::new(1.0, 0.1).unwrap();
        assert!(a.intersect(&b).is_none());
        let wide = HeadingInterval::new(2.0, 3.0).unwrap();
        assert_eq!(a.intersect(&wide), Some(a));
        assert_eq!(HeadingInterval::unknown().intersect(&a), Some(a));
        assert!(HeadingInterval::new(0.0, -0.1).is_err());
        assert!(HeadingInterval::new(f64::NAN, 0.1).is_err());
        assert_eq!(a.widen(10.0).unwrap().half_width(), PI);
    }

    #[test]
    fn clamped_arcs_wrap_and_cap_without_checks() {
        let c = HeadingInterval::clamped(3.0 * PI, f64::INFINITY);
        assert!((c.theta() - PI).abs() < 1e-12 && c.is_unknown() && c.is_finite());
        assert_eq!(HeadingInterval::clamped(0.5, -1.0).half_width(), 0.0);
        assert!(!HeadingInterval::clamped(f64::NAN, 0.1).is_finite());
        assert!(!HeadingInterval::new(0.0, 0.1).unwrap().is_unknown());
    }
}
