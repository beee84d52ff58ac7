//! A fixed ego pose (`pose_source = "fixed"`): the configured position and heading, exact.

use v2xgw_frames::{
    EgoPose, Geodetic, LocalTangentFrame, PositionConfidence, SenderFrame, StationPose,
};
use v2xgw_its::StationType;

use super::Pipeline;

impl Pipeline {
    /// Sets the ego pose from `[ego.fixed_pose]`, creating the frame there if there is none.
    pub(super) fn set_fixed_ego(&mut self) -> Result<(), String> {
        let Some(fixed) = self.fixed_pose else {
            return Err("pose_source = \"fixed\" without [ego.fixed_pose]".into());
        };
        let position = Geodetic::new(fixed.latitude_deg, fixed.longitude_deg, fixed.altitude_m)
            .map_err(|e| format!("ego.fixed_pose: {e}"))?;
        if self.frame.is_none() {
            self.frame = Some(LocalTangentFrame::new(position).map_err(|e| e.to_string())?);
        }
        let pose = StationPose {
            station_type: StationType::Unknown,
            position,
            position_confidence: Some(PositionConfidence {
                semi_major_m: 0.0,
                semi_minor_m: 0.0,
                semi_major_orientation_deg: Some(0.0),
            }),
            heading_deg: Some(fixed.heading_deg),
            heading_confidence_deg: Some(0.0),
            speed_mps: Some(0.0),
            speed_confidence_mps: Some(0.0),
            length_m: None,
            width_m: None,
        };
        let frame = self.frame.ok_or("no frame")?;
        let bounds = self.settings.bounds.for_station(pose.station_type);
        let sender = SenderFrame::resolve(&pose, &frame, bounds).map_err(|e| e.to_string())?;
        self.fixed_ego = Some(EgoPose::from_station(&sender));
        Ok(())
    }
}
