//! A CPM (v1 or v2): each perceived object updates the track (sender, object id).

use v2xgw_estimator::TrackKey;
use v2xgw_frames::{
    read_object, CpmCandidates, Reading, SenderFrame, SenderReadings, StationPose, StripAxes,
};
use v2xgw_its::{MessageView, ObjectFrame, ObjectView, StationType};

use super::accounting::Outcome;
use super::classes::class_of_object;
use super::publish::is_ego;
use super::reasons::{Decoded, DropReason};
use super::senders::Evidence;
use super::tracks::Report;
use super::Pipeline;

impl Pipeline {
    /// Tracks every object of a CPM generated at `generated_ms` (TimestampIts ms); each one
    /// is counted as tracked or dropped, and all of them are dropped when the sender cannot
    /// be placed.
    pub(super) fn on_cpm(
        &mut self,
        view: &MessageView,
        kind: Decoded,
        generated_ms: f64,
        now_ms: f64,
    ) -> Outcome {
        self.accounting.objects_in += view.objects.len() as u64;
        let sender = match self.cpm_sender(view) {
            Ok(sender) => sender,
            Err(reason) => {
                for _ in &view.objects {
                    self.accounting.drop_object(reason);
                }
                return Outcome::Dropped(reason);
            }
        };
        // How this sender is read: resolved once per message, not per object. Only CPM v1
        // objects are read in more than one way (the measurement time aside).
        let readings = self
            .settings
            .conventions
            .for_sender(view.station_id, sender.pose.station_type);
        let rsu = sender.pose.station_type.is_rsu();
        let v1 = view
            .objects
            .iter()
            .any(|o| o.frame == ObjectFrame::SenderReferencePoint);
        let candidates = if v1 {
            self.senders
                .candidates(view.station_id, &readings, rsu, now_ms)
                .to_measure()
        } else {
            CpmCandidates::of(&readings, rsu)
        };
        let test = v1 && self.senders.test_due(view.station_id, now_ms);
        let reading = MessageReading {
            readings,
            candidates,
            test,
        };
        for object in &view.objects {
            let tracked = self.track_object(
                view.station_id,
                &sender,
                &reading,
                object,
                generated_ms,
                now_ms,
            );
            match tracked {
                Ok(()) => self.accounting.objects_tracked += 1,
                Err(reason) => self.accounting.drop_object(reason),
            }
        }
        Outcome::Decoded(kind)
    }

    /// The CPM sender's frame.
    fn cpm_sender(&self, view: &MessageView) -> Result<SenderFrame, DropReason> {
        let frame = self.frame.ok_or(DropReason::NoOriginYet)?;
        let mut pose = StationPose::from_view(view, frame.origin().alt_m)
            .map_err(|e| DropReason::of_sender(&e))?;
        // A CPM v2 names no station type (only vehicle or RSU by its container): the type
        // the same station gave in its CAMs selects the tighter bounds of that type.
        if pose.station_type == StationType::Unknown {
            if let Some(known) = self.station_types.get(&view.station_id) {
                pose.station_type = *known;
            }
        }
        self.resolve_sender(&pose, &frame)
    }

    fn track_object(
        &mut self,
        station_id: u32,
        sender: &SenderFrame,
        reading: &MessageReading,
        object: &ObjectView,
        generated_ms: f64,
        now_ms: f64,
    ) -> Result<(), DropReason> {
        let id = object.object_id.ok_or(DropReason::NoObjectId)?;
        let time = match reading.readings.measurement_time {
            Reading::Declared(sign) => sign,
            Reading::Auto => {
                self.senders
                    .measurement_time(station_id, object.measurement_delta_ms, now_ms)
            }
        };
        if object.measurement_delta_ms != 0 {
            let future = time.offset_s(object.measurement_delta_ms) > 0.0;
            self.senders.record(
                station_id,
                now_ms,
                Evidence {
                    timed_objects: 1,
                    future_objects: u64::from(future),
                    ..Evidence::default()
                },
            );
        }
        let read = read_object(object, sender, &reading.candidates, time, StripAxes::Sender)
            .map_err(|e| DropReason::of_object(&e))?;
        let class = class_of_object(object);
        let time_s = (generated_ms + read.cover.time_offset_s * 1000.0) / 1000.0;
        if reading.test && !read.readings.is_empty() {
            self.test_readings(station_id, &class, object, &read, time_s, now_ms);
        }
        let observation = read.cover;
        let report = Report {
            config: self.settings.track_config(&class),
            class,
            sender_type: sender.pose.station_type,
            observation: &observation,
            time_s,
            received_ms: now_ms,
        };
        let key = TrackKey {
            source: u64::from(station_id),
            object: u64::from(id),
        };
        debug_assert!(!is_ego(&key, self.settings.ego_station_id));
        let updated = self
            .tracks
            .update(key, report, self.settings.max_objects)
            .map_err(|e| DropReason::from(&e))?;
        self.record_update(station_id, id.into(), now_ms, updated);
        Ok(())
    }
}

/// How one CPM's sender is read: its configured readings, the ones still possible, and
/// whether its objects test them.
struct MessageReading {
    readings: SenderReadings,
    candidates: CpmCandidates,
    test: bool,
}
