//! What the per-message handlers share: the frame origin, each sender's frame, the station
//! types announced in CAMs and a station's own track.

use tracing::debug;
use v2xgw_frames::{Geodetic, LocalTangentFrame, Observation, SenderFrame, StationPose};
use v2xgw_its::StationType;

use super::accounting::Outcome;
use super::classes::class_of_station;
use super::reasons::{Decoded, DropReason};
use super::senders::Evidence;
use super::tracks::{station_key, Report, Updated, STATION_ITSELF};
use super::Pipeline;

/// Most station types remembered from CAMs.
const MAX_REMEMBERED_STATIONS: usize = 4096;

impl Pipeline {
    /// The frame, creating it at `position` when the origin is the first ego fix (a fixed
    /// ego pose made it already, in [`Pipeline::new`]).
    pub(super) fn frame_at(&mut self, position: &Geodetic) -> Option<LocalTangentFrame> {
        if self.frame.is_none() {
            self.frame = LocalTangentFrame::new(*position).ok();
        }
        self.frame
    }

    /// The sender's frame: its pose resolved in `frame` with its station type's bounds.
    pub(super) fn resolve_sender(
        &self,
        pose: &StationPose,
        frame: &LocalTangentFrame,
    ) -> Result<SenderFrame, DropReason> {
        let bounds = self.settings.bounds.for_station(pose.station_type);
        SenderFrame::resolve(pose, frame, bounds).map_err(|e| DropReason::of_sender(&e))
    }

    /// Remembers the type a station announced (bounded: a flood of station ids cannot grow
    /// the table beyond [`MAX_REMEMBERED_STATIONS`]).
    pub(super) fn remember_station_type(&mut self, station_id: u32, station_type: StationType) {
        if self.station_types.len() < MAX_REMEMBERED_STATIONS
            || self.station_types.contains_key(&station_id)
        {
            self.station_types.insert(station_id, station_type);
        }
    }

    /// Updates the track of a station itself with its own report (valid at `time_ms`).
    pub(super) fn track_station(
        &mut self,
        station_id: u32,
        station_type: StationType,
        observation: &Observation,
        time_ms: f64,
        now_ms: f64,
        kind: Decoded,
    ) -> Outcome {
        let class = class_of_station(station_type);
        let report = Report {
            config: self.settings.track_config(&class),
            class,
            sender_type: station_type,
            observation,
            time_s: (time_ms + observation.time_offset_s * 1000.0) / 1000.0,
            received_ms: now_ms,
        };
        match self
            .tracks
            .update(station_key(station_id), report, self.settings.max_objects)
        {
            Ok(updated) => {
                self.record_update(station_id, STATION_ITSELF, now_ms, updated);
                Outcome::Decoded(kind)
            }
            Err(e) => Outcome::Dropped(DropReason::from(&e)),
        }
    }

    /// Counts what an update of the track (`station_id`, `object`) says about its sender, and
    /// logs rejected strips (the first sign of a misread or biased sender).
    pub(super) fn record_update(
        &mut self,
        station_id: u32,
        object: u64,
        now_ms: f64,
        updated: Updated,
    ) {
        if updated.rejected_strips > 0 {
            debug!(
                station_id,
                object = (object != STATION_ITSELF).then_some(object),
                rejected = updated.rejected_strips,
                strips = updated.strips,
                "strips inconsistent with their track were not applied"
            );
        }
        self.senders.record(
            station_id,
            now_ms,
            Evidence {
                strips: updated.strips,
                rejected_strips: updated.rejected_strips,
                ..Evidence::default()
            },
        );
    }
}
