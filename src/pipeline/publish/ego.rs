//! The ego pose of a step, from the ego's own track, and sets in the ego frame.

use nalgebra::{Matrix2xX, Vector2};
use v2xgw_estimator::{HeadingInterval, Zonotope};
use v2xgw_frames::EgoPose;

use super::records::{set_record, SetRecord};
use crate::pipeline::tracks::TrackEntry;

/// `z` in the ego frame.
pub fn ego_zonotope(ego: &EgoPose, z: &Zonotope) -> Result<Zonotope, String> {
    ego.to_ego(z).map_err(|e| e.to_string())
}

/// The published form of a state set in the ego frame.
pub fn ego_set(ego: &EgoPose, z: &Zonotope) -> Result<SetRecord, String> {
    set_record(&ego_zonotope(ego, z)?)
}

/// The ego's own track predicted to a step's time: its box-centre state set and heading
/// interval, both holding the truth.
pub struct EgoPrediction<'a> {
    /// The ego's track.
    pub entry: &'a TrackEntry,
    /// Its state set at the step's time.
    pub set: Zonotope,
    /// Its heading interval at the step's time.
    pub heading: HeadingInterval,
}

impl<'a> EgoPrediction<'a> {
    /// Predicts the ego's track `entry` to `time_s`.
    pub fn new(entry: &'a TrackEntry, time_s: f64) -> Result<Self, String> {
        let (set, heading) = entry.track.predicted(time_s).map_err(|e| e.to_string())?;
        Ok(Self {
            entry,
            set,
            heading,
        })
    }

    /// The ego pose it gives: the position set as the centre's uncertainty, the heading
    /// interval as the yaw bound, so the ego-frame sets stay sound.
    pub fn pose(&self) -> EgoPose {
        let c = self.set.center();
        let g = self.set.generators();
        let mut generators = Matrix2xX::zeros(g.ncols());
        for j in 0..g.ncols() {
            generators.set_column(j, &Vector2::new(g[(0, j)], g[(1, j)]));
        }
        EgoPose {
            centre_enu_m: Vector2::new(c[0], c[1]),
            yaw_rad: self.heading.theta(),
            yaw_bound_rad: self.heading.half_width(),
            position_generators_m: generators,
        }
    }
}
