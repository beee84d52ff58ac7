//! A C2P NAV record: the OBU's own fix, tracked as the ego's report of itself.

use v2xgw_codec::link::c2p::NavFix;
use v2xgw_frames::{station_observation, Geodetic, PositionConfidence, StationPose, StripAxes};
use v2xgw_its::StationType;

use super::accounting::Outcome;
use super::clock::its_ms_from_unix_ns;
use super::reasons::{Decoded, DropReason};
use super::Pipeline;

impl Pipeline {
    /// Tracks the ego from the OBU's fix, received at `now_ms` (TimestampIts ms).
    pub(super) fn on_nav(&mut self, nav: &NavFix, now_ms: f64) -> Outcome {
        self.track_nav(nav, now_ms).unwrap_or_else(Outcome::Dropped)
    }

    fn track_nav(&mut self, nav: &NavFix, now_ms: f64) -> Result<Outcome, DropReason> {
        let (Some(lat), Some(lon)) = (nav.latitude_deg, nav.longitude_deg) else {
            return Err(DropReason::PositionUnavailable);
        };
        if !nav.valid {
            return Err(DropReason::NavFixInvalid);
        }
        let position = Geodetic::new(lat, lon, nav.altitude_m.unwrap_or(0.0))
            .map_err(|_| DropReason::PositionInvalid)?;
        // The OBU's fix is taken as the ego's reference point; the configured size and the
        // type of the ego's own CAMs (if it sends any; else any type, a looser bound) place
        // the box.
        let station_type = self
            .station_types
            .get(&self.settings.ego_station_id)
            .copied()
            .unwrap_or(StationType::Unknown);
        let pose = StationPose {
            station_type,
            position,
            position_confidence: PositionConfidence::from_parts(
                nav.semi_major_m,
                nav.semi_minor_m,
                nav.semi_major_orientation_deg,
            ),
            heading_deg: nav.heading_deg,
            heading_confidence_deg: nav.heading_accuracy_deg,
            speed_mps: nav.speed_mps,
            speed_confidence_mps: nav.speed_accuracy_mps,
            length_m: Some(self.settings.ego_length_m),
            width_m: Some(self.settings.ego_width_m),
        };
        let frame = self
            .frame_at(&position)
            .ok_or(DropReason::PositionInvalid)?;
        let sender = self.resolve_sender(&pose, &frame)?;
        let observation = station_observation(&sender, StripAxes::Sender)
            .map_err(|e| DropReason::of_sender(&e))?;
        let fix_ms = nav
            .gps_time_unix_ms
            .map_or(now_ms, |ms| its_ms_from_unix_ns(i128::from(ms) * 1_000_000));
        Ok(self.track_station(
            self.settings.ego_station_id,
            pose.station_type,
            &observation,
            fix_ms,
            now_ms,
            Decoded::Nav,
        ))
    }
}
