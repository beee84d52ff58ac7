//! A CAM: the sender's own state, tracked as a road user (the ego's own CAM is the ego pose).

use v2xgw_frames::{station_observation, StationPose, StripAxes};
use v2xgw_its::MessageView;

use super::accounting::Outcome;
use super::reasons::{Decoded, DropReason};
use super::Pipeline;
use crate::config::PoseSource;

impl Pipeline {
    /// Tracks the sender of a CAM generated at `generated_ms` (TimestampIts ms).
    pub(super) fn on_cam(
        &mut self,
        view: &MessageView,
        kind: Decoded,
        generated_ms: f64,
        now_ms: f64,
    ) -> Outcome {
        self.track_cam(view, kind, generated_ms, now_ms)
            .unwrap_or_else(Outcome::Dropped)
    }

    fn track_cam(
        &mut self,
        view: &MessageView,
        kind: Decoded,
        generated_ms: f64,
        now_ms: f64,
    ) -> Result<Outcome, DropReason> {
        let is_ego_station = view.station_id == self.settings.ego_station_id;
        if is_ego_station && self.settings.pose_source != PoseSource::Cam {
            self.remember_station_type(view.station_id, view.station_type);
            return Err(DropReason::EgoCamNotPoseSource);
        }
        let default_alt_m = self.frame.as_ref().map_or(0.0, |f| f.origin().alt_m);
        let pose =
            StationPose::from_view(view, default_alt_m).map_err(|e| DropReason::of_sender(&e))?;
        if !is_ego_station && self.frame.is_none() {
            return Err(DropReason::NoOriginYet);
        }
        let frame = self
            .frame_at(&pose.position)
            .ok_or(DropReason::PositionInvalid)?;
        let sender = self.resolve_sender(&pose, &frame)?;
        let observation = station_observation(&sender, StripAxes::Sender)
            .map_err(|e| DropReason::of_sender(&e))?;
        self.remember_station_type(view.station_id, pose.station_type);
        Ok(self.track_station(
            view.station_id,
            pose.station_type,
            &observation,
            generated_ms,
            now_ms,
            kind,
        ))
    }
}
