//! Per-station-type bounds: how reported confidences become hard bounds, and what to assume
//! when a report leaves something out.

use serde::{Deserialize, Serialize};

use crate::error::{non_negative, FramesError};
use v2xgw_its::StationType;

/// Hard-bound configuration for one station type (the sender of a CAM or CPM).
///
/// ETSI confidences are 95 % values; `confidence_scale` turns them into bounds the estimator
/// may treat as hard (e.g. 1.5 to 3). Every `fallback_*` is used when the matching confidence
/// is unavailable, every `max_*` when the value itself is unavailable; either sets a flag on
/// the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationBounds {
    /// Multiplier from a 95 % confidence to a hard bound (dimensionless, >= 0).
    pub confidence_scale: f64,
    /// Sender position bound (radius, m) when its confidence ellipse is unavailable.
    pub fallback_position_m: f64,
    /// Sender heading bound (half-width, deg) when its heading confidence is unavailable.
    pub fallback_heading_deg: f64,
    /// Sender speed bound (m/s) when its speed confidence is unavailable.
    pub fallback_speed_mps: f64,
    /// Bound on the sender's speed magnitude (m/s) when its speed is unavailable.
    pub max_speed_mps: f64,
    /// Bound on the error of a reported sender length or width (m); CAM sizes carry none.
    pub size_error_m: f64,
    /// Sender length (m) assumed as the upper bound when its length is unavailable.
    pub max_length_m: f64,
    /// Sender width (m) assumed as the upper bound when its width is unavailable.
    pub max_width_m: f64,
    /// Bound (m) on the sender's altitude error plus the height of a perceived object above
    /// the sender's tangent plane; it leaks into the origin's east/north plane by the tilt of
    /// the local vertical (3e-3 at 20 km).
    pub vertical_offset_m: f64,
    /// Perceived-object distance bound (m, per axis) when its confidence is unavailable.
    pub fallback_object_distance_m: f64,
    /// Perceived-object velocity bound (m/s, per component or magnitude) when its confidence
    /// is unavailable.
    pub fallback_object_speed_mps: f64,
    /// Bound on a perceived object's speed magnitude (m/s) when its velocity is unavailable.
    pub max_object_speed_mps: f64,
    /// Perceived-object yaw bound (half-width, deg) when its confidence is unavailable.
    pub fallback_object_yaw_deg: f64,
    /// Perceived-object dimension bound (m) when a dimension confidence is unavailable.
    pub fallback_object_dimension_m: f64,
    /// Perceived-object length (m) assumed as the upper bound when it is unavailable.
    pub max_object_length_m: f64,
    /// Perceived-object width (m) assumed as the upper bound when it is unavailable.
    pub max_object_width_m: f64,
}

impl StationBounds {
    /// Conservative defaults for a road vehicle (truck-sized fallbacks).
    pub fn vehicle_default() -> Self {
        Self {
            confidence_scale: 2.0,
            fallback_position_m: 5.0,
            fallback_heading_deg: 10.0,
            fallback_speed_mps: 1.0,
            max_speed_mps: 40.0,
            size_error_m: 0.2,
            max_length_m: 20.0,
            max_width_m: 3.0,
            vertical_offset_m: 10.0,
            fallback_object_distance_m: 2.0,
            fallback_object_speed_mps: 2.0,
            max_object_speed_mps: 40.0,
            fallback_object_yaw_deg: 20.0,
            fallback_object_dimension_m: 1.0,
            max_object_length_m: 20.0,
            max_object_width_m: 3.0,
        }
    }

    /// Defaults for a road-side unit: surveyed position, no motion.
    pub fn rsu_default() -> Self {
        Self {
            fallback_position_m: 0.5,
            max_speed_mps: 0.0,
            max_length_m: 0.0,
            max_width_m: 0.0,
            ..Self::vehicle_default()
        }
    }

    /// Checks that every field is finite and non-negative.
    pub fn validate(&self) -> Result<(), FramesError> {
        let fields = [
            ("bounds.confidence_scale", self.confidence_scale),
            ("bounds.fallback_position_m", self.fallback_position_m),
            ("bounds.fallback_heading_deg", self.fallback_heading_deg),
            ("bounds.fallback_speed_mps", self.fallback_speed_mps),
            ("bounds.max_speed_mps", self.max_speed_mps),
            ("bounds.size_error_m", self.size_error_m),
            ("bounds.max_length_m", self.max_length_m),
            ("bounds.max_width_m", self.max_width_m),
            ("bounds.vertical_offset_m", self.vertical_offset_m),
            (
                "bounds.fallback_object_distance_m",
                self.fallback_object_distance_m,
            ),
            (
                "bounds.fallback_object_speed_mps",
                self.fallback_object_speed_mps,
            ),
            ("bounds.max_object_speed_mps", self.max_object_speed_mps),
            (
                "bounds.fallback_object_yaw_deg",
                self.fallback_object_yaw_deg,
            ),
            (
                "bounds.fallback_object_dimension_m",
                self.fallback_object_dimension_m,
            ),
            ("bounds.max_object_length_m", self.max_object_length_m),
            ("bounds.max_object_width_m", self.max_object_width_m),
        ];
        for (field, value) in fields {
            non_negative(field, value)?;
        }
        Ok(())
    }
}

/// Bounds for every station type: one default plus per-type overrides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsConfig {
    /// Bounds for every station type without an override.
    pub default: StationBounds,
    /// Per-type overrides; the first match wins.
    pub overrides: Vec<(StationType, StationBounds)>,
}

impl BoundsConfig {
    /// The bounds that apply to `station_type` (a reserved code: those of `Unknown`).
    pub fn for_station(&self, station_type: StationType) -> &StationBounds {
        let station_type = station_type.configured_as();
        self.overrides
            .iter()
            .find(|(t, _)| *t == station_type)
            .map(|(_, b)| b)
            .unwrap_or(&self.default)
    }

    /// Validates the default and every override.
    pub fn validate(&self) -> Result<(), FramesError> {
        self.default.validate()?;
        self.overrides.iter().try_for_each(|(_, b)| b.validate())
    }
}

impl Default for BoundsConfig {
    /// Vehicle defaults, with RSU defaults for road-side units.
    fn default() -> Self {
        Self {
            default: StationBounds::vehicle_default(),
            overrides: vec![(StationType::RoadSideUnit, StationBounds::rsu_default())],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rsu_override_applies_only_to_rsus() {
        let cfg = BoundsConfig::default();
        assert_eq!(
            cfg.for_station(StationType::RoadSideUnit).max_speed_mps,
            0.0
        );
        assert_eq!(
            cfg.for_station(StationType::PassengerCar).max_speed_mps,
            40.0
        );
        assert!(cfg.validate().is_ok());
    }

    #[test]
    fn negative_or_nan_bounds_are_rejected() {
        let mut b = StationBounds::vehicle_default();
        b.confidence_scale = -1.0;
        assert!(matches!(b.validate(), Err(FramesError::OutOfRange { .. })));
        b.confidence_scale = f64::NAN;
        assert!(matches!(b.validate(), Err(FramesError::NonFinite { .. })));
    }
}
