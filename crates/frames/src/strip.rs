//! What frames gives the estimator: strips `|h x - y| <= r` on the state `x = [east, north,
//! speed]`, a heading interval, a footprint (the estimator's types), and flags saying which
//! inputs fell back to configured bounds.

use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};
use v2xgw_estimator::{Footprint, HeadingInterval, Measurement, Strip};

use crate::error::{finite_all, FramesError};

/// One strip `{ x : |h x - y| <= r }` on the state `x = [east_m, north_m, speed_mps]`: the
/// estimator's, built from frames' numbers. Position strips have a unit `h` in the east/north
/// plane (a sender axis in ENU) and `y`, `r` in metres; the speed strip has `h = [0, 0, 1]`
/// and `y`, `r` in m/s. A number that overflowed is an error.
pub(crate) fn strip(h: [f64; 3], y: f64, r: f64) -> Result<Strip, FramesError> {
    finite_all("measurement (overflow)", [h[0], h[1], h[2], y, r])?;
    Ok(Strip::new(DVector::from_row_slice(&h), y, r)?)
}

/// Which inputs were unavailable and replaced by configured bounds (`true` = fell back).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Fallbacks {
    /// Sender position confidence ellipse unavailable: `fallback_position_m` used.
    pub sender_position_confidence: bool,
    /// Sender heading unavailable: any heading assumed.
    pub sender_heading: bool,
    /// Sender heading confidence unavailable: `fallback_heading_deg` used.
    pub sender_heading_confidence: bool,
    /// Sender speed unavailable: `max_speed_mps` used.
    pub sender_speed: bool,
    /// Sender speed confidence unavailable: `fallback_speed_mps` used.
    pub sender_speed_confidence: bool,
    /// Sender length unavailable: `[0, max_length_m]` used.
    pub sender_length: bool,
    /// Sender width unavailable: `[0, max_width_m]` used.
    pub sender_width: bool,
    /// Object distance confidence unavailable: `fallback_object_distance_m` used.
    pub object_distance_confidence: bool,
    /// Object velocity unavailable: speed in `[0, max_object_speed_mps]`.
    pub object_velocity: bool,
    /// Object velocity confidence unavailable: `fallback_object_speed_mps` used.
    pub object_velocity_confidence: bool,
    /// Object yaw unavailable: heading taken from the velocity direction, or any heading; the
    /// box orientation (for the reference-point offset) is then taken as unknown.
    pub object_yaw: bool,
    /// Object yaw confidence unavailable: `fallback_object_yaw_deg` used.
    pub object_yaw_confidence: bool,
    /// Object length unavailable: `[0, max_object_length_m]` used.
    pub object_length: bool,
    /// Object width unavailable: `[0, max_object_width_m]` used.
    pub object_width: bool,
    /// An object dimension confidence unavailable: `fallback_object_dimension_m` used.
    pub object_dimension_confidence: bool,
}

impl Fallbacks {
    /// Whether any input fell back.
    pub fn any(&self) -> bool {
        *self != Fallbacks::default()
    }

    /// Every input that fell back in either.
    pub fn union(&self, other: &Fallbacks) -> Fallbacks {
        Fallbacks {
            sender_position_confidence: self.sender_position_confidence
                || other.sender_position_confidence,
            sender_heading: self.sender_heading || other.sender_heading,
            sender_heading_confidence: self.sender_heading_confidence
                || other.sender_heading_confidence,
            sender_speed: self.sender_speed || other.sender_speed,
            sender_speed_confidence: self.sender_speed_confidence || other.sender_speed_confidence,
            sender_length: self.sender_length || other.sender_length,
            sender_width: self.sender_width || other.sender_width,
            object_distance_confidence: self.object_distance_confidence
                || other.object_distance_confidence,
            object_velocity: self.object_velocity || other.object_velocity,
            object_velocity_confidence: self.object_velocity_confidence
                || other.object_velocity_confidence,
            object_yaw: self.object_yaw || other.object_yaw,
            object_yaw_confidence: self.object_yaw_confidence || other.object_yaw_confidence,
            object_length: self.object_length || other.object_length,
            object_width: self.object_width || other.object_width,
            object_dimension_confidence: self.object_dimension_confidence
                || other.object_dimension_confidence,
        }
    }
}

/// Everything one report says about one road user, as sets in the origin's ENU frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// `[first position strip, second position strip, speed strip]`. The position rows are the
    /// reporting frame's axes in ENU (sender x/y for vehicles in CPM v1, local east/north for
    /// RSUs and CPM v2), or east/north when asked for the axis-aligned alternative.
    pub strips: [Strip; 3],
    /// Heading of the road user (yaw in ENU, counter-clockwise from east).
    pub heading: HeadingInterval,
    /// Footprint bounds for the occupancy set.
    pub footprint: Footprint,
    /// Time of the measurement minus the message's reference time, seconds.
    pub time_offset_s: f64,
    /// Inputs that fell back to configured bounds.
    pub fallbacks: Fallbacks,
}

impl Observation {
    /// Whether the state `x = [east_m, north_m, speed_mps]` lies in every strip.
    pub fn contains(&self, x: &Vector3<f64>) -> bool {
        let x = DVector::from_column_slice(x.as_slice());
        self.strips.iter().all(|s| s.contains(&x))
    }

    /// The estimator's measurement, valid at `time_s`: the strips, and the heading interval
    /// unless it is the full circle (validated again: finite and wrapped).
    pub fn measurement_at(&self, time_s: f64) -> Result<Measurement, FramesError> {
        let heading = if self.heading.is_unknown() {
            None
        } else {
            Some(HeadingInterval::new(
                self.heading.theta(),
                self.heading.half_width(),
            )?)
        };
        Ok(Measurement {
            time: time_s,
            strips: self.strips.to_vec(),
            heading,
        })
    }

    /// The smallest observation holding both (the same road user read two ways, at the same
    /// time): each strip's union, the heading arcs' and footprint bounds' hulls, the
    /// fallbacks of either. An error if their strips lie along different rows.
    pub fn hull(&self, other: &Observation) -> Result<Observation, FramesError> {
        let mut strips = self.strips.clone();
        for (mine, theirs) in strips.iter_mut().zip(&other.strips) {
            *mine = mine.hull(theirs).ok_or(FramesError::FrameMismatch {
                field: "strips",
                expected: "the same rows in both readings",
            })?;
        }
        Ok(Observation {
            strips,
            heading: self.heading.hull(&other.heading),
            footprint: Footprint {
                length: self.footprint.length.hull(&other.footprint.length),
                width: self.footprint.width.hull(&other.footprint.width),
            },
            time_offset_s: self.time_offset_s,
            fallbacks: self.fallbacks.union(&other.fallbacks),
        })
    }

    /// The observation itself if every number in it is finite (huge inputs can overflow; the
    /// strips are checked when built).
    pub(crate) fn checked(self) -> Result<Self, FramesError> {
        let rest = [
            self.heading.theta(),
            self.heading.half_width(),
            self.footprint.length.lo_m,
            self.footprint.length.hi_m,
            self.footprint.width.lo_m,
            self.footprint.width.hi_m,
            self.time_offset_s,
        ];
        finite_all("measurement (overflow)", rest)?;
        Ok(self)
    }
}

/// Which axes the two position strips are taken along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum StripAxes {
    /// The reporting frame's axes in ENU (tight: the default).
    #[default]
    Sender,
    /// East and north: the axis-aligned-box alternative (for comparison, or consumers that
    /// need boxes).
    EastNorth,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_of_overflowed_numbers_are_errors() {
        let s = strip([0.6, 0.8, 0.0], 10.0, 1.0).unwrap();
        assert!(s.contains(&DVector::from_vec(vec![6.6, 8.8, 0.0])));
        assert!(!s.contains(&DVector::from_vec(vec![6.7, 8.8, 0.0])));
        assert!(matches!(
            strip([0.0, 0.0, 1.0], 1.0, f64::INFINITY),
            Err(FramesError::NonFinite { .. })
        ));
    }

    #[test]
    fn default_fallbacks_report_none() {
        assert!(!Fallbacks::default().any());
        let f = Fallbacks {
            object_width: true,
            ..Fallbacks::default()
        };
        assert!(f.any());
    }
}
