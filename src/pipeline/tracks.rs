//! The tracks: one set-membership filter per (source station, object), with what the
//! publisher needs beside the state set (class, sender, footprint, consistency).

use std::collections::BTreeMap;

use v2xgw_estimator::{LengthInterval, Track, TrackConfig, TrackKey};
use v2xgw_frames::Observation;
use v2xgw_its::StationType;

/// Object id of a station's own track (its CAM), beside the 0..65535 of perceived objects.
pub const STATION_ITSELF: u64 = 1 << 32;

/// The key of a station's own track.
pub fn station_key(station_id: u32) -> TrackKey {
    TrackKey {
        source: u64::from(station_id),
        object: STATION_ITSELF,
    }
}

/// One track and its bookkeeping.
#[derive(Debug, Clone)]
pub struct TrackEntry {
    /// The filter.
    pub track: Track,
    /// Road-user class name.
    pub class: String,
    /// Station type of the sender.
    pub sender_type: StationType,
    /// Footprint bounds from the latest measurement.
    pub length: LengthInterval,
    /// Width bounds from the latest measurement.
    pub width: LengthInterval,
    /// Receive time (TimestampIts ms) of the latest update.
    pub updated_ms: f64,
    /// Strips rejected as inconsistent over the track's life.
    pub inconsistent_strips: u64,
    /// Whether the latest update rejected something (a strip or the heading).
    pub last_update_inconsistent: bool,
    /// Whether the latest measurement used a configured fallback.
    pub fallbacks: bool,
}

/// Why a measurement did not update a track.
#[derive(Debug, Clone, PartialEq)]
pub enum NotTracked {
    /// Older than the track's current time.
    OutOfOrder,
    /// The table is full.
    MaxObjects,
    /// The estimator refused the numbers.
    Estimator(String),
}

impl NotTracked {
    /// The counter name.
    pub fn as_str(&self) -> &'static str {
        match self {
            NotTracked::OutOfOrder => "out_of_order",
            NotTracked::MaxObjects => "max_objects",
            NotTracked::Estimator(_) => "estimator",
        }
    }
}

/// What one measurement did to its track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Updated {
    /// Strips the measurement had.
    pub strips: u64,
    /// Of those, rejected as inconsistent with the track.
    pub rejected_strips: u64,
}

/// What is known of a new report besides its measurement.
#[derive(Debug, Clone)]
pub struct Report<'a> {
    /// Road-user class name.
    pub class: String,
    /// Sender station type.
    pub sender_type: StationType,
    /// Track configuration for the class.
    pub config: TrackConfig,
    /// The observation in ENU.
    pub observation: &'a Observation,
    /// Its time of validity, s of TimestampIts.
    pub time_s: f64,
    /// Receive time, TimestampIts ms.
    pub received_ms: f64,
}

/// All tracks, ordered by key (so every walk over them is deterministic).
#[derive(Debug, Clone, Default)]
pub struct TrackTable {
    tracks: BTreeMap<TrackKey, TrackEntry>,
}

impl TrackTable {
    /// Updates the track of `key` with `report`, or starts it (when there is room for
    /// `max_objects`).
    pub fn update(
        &mut self,
        key: TrackKey,
        report: Report<'_>,
        max_objects: usize,
    ) -> Result<Updated, NotTracked> {
        let measurement = report
            .observation
            .measurement_at(report.time_s)
            .map_err(|e| NotTracked::Estimator(e.to_string()))?;
        let footprint = report.observation.footprint;
        let fallbacks = report.observation.fallbacks.any();
        let strips = measurement.strips.len() as u64;
        if let Some(entry) = self.tracks.get_mut(&key) {
            if measurement.time < entry.track.time() {
                return Err(NotTracked::OutOfOrder);
            }
            let outcome = entry
                .track
                .update(&measurement)
                .map_err(|e| NotTracked::Estimator(e.to_string()))?;
            entry.inconsistent_strips += outcome.inconsistent.len() as u64;
            entry.last_update_inconsistent =
                !outcome.inconsistent.is_empty() || outcome.heading_inconsistent;
            entry.length = footprint.length;
            entry.width = footprint.width;
            entry.updated_ms = report.received_ms;
            entry.fallbacks = fallbacks;
            return Ok(Updated {
                strips,
                rejected_strips: outcome.inconsistent.len() as u64,
            });
        }
        if self.tracks.len() >= max_objects {
            return Err(NotTracked::MaxObjects);
        }
        let track = Track::from_measurement(&measurement, report.config)
            .map_err(|e| NotTracked::Estimator(e.to_string()))?;
        self.tracks.insert(
            key,
            TrackEntry {
                track,
                class: report.class,
                sender_type: report.sender_type,
                length: footprint.length,
                width: footprint.width,
                updated_ms: report.received_ms,
                inconsistent_strips: 0,
                last_update_inconsistent: false,
                fallbacks,
            },
        );
        Ok(Updated {
            strips,
            rejected_strips: 0,
        })
    }

    /// Removes the tracks last updated before `oldest_ms`; returns how many.
    pub fn expire(&mut self, oldest_ms: f64) -> usize {
        let before = self.tracks.len();
        self.tracks.retain(|_, e| e.updated_ms >= oldest_ms);
        before - self.tracks.len()
    }

    /// The tracks, by key.
    pub fn iter(&self) -> impl Iterator<Item = (&TrackKey, &TrackEntry)> {
        self.tracks.iter()
    }

    /// The track of `key`.
    pub fn get(&self, key: &TrackKey) -> Option<&TrackEntry> {
        self.tracks.get(key)
    }

    /// Number of tracks.
    pub fn count(&self) -> usize {
        self.tracks.len()
    }
}
