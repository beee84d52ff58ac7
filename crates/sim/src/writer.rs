//! How a station writes its CPM objects: the standards' literal reading (the default, what
//! `geometry::observe` measures) or one of the readings other implementations use
//! (`v2xgw_frames::convention`), so that the daemon can be tested against senders that write
//! CPM v1 the way several public implementations do.

use nalgebra::{Rotation2, Vector2};
use serde::Deserialize;
use v2xgw_frames::{
    wrap_360, DimensionOrder, MeasurementTimeSign, ObjectRefPoint, VelocityConvention,
    YawConvention,
};

use super::geometry::{ExactObservation, StationGeometry};

/// `[stations.writes]`: how a station fills the CPM fields implementations write differently.
/// Every key is optional; the defaults are the literal readings, and objects measured at the
/// message's generation time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WriterStyle {
    /// CPM v1 `xSpeed`/`ySpeed` of a vehicle sender.
    pub velocity: VelocityConvention,
    /// CPM v1 `planarObjectDimension1`/`2`.
    pub dimensions: DimensionOrder,
    /// The sign of `timeOfMeasurement` / `measurementDeltaTime`.
    pub measurement_time: MeasurementTimeSign,
    /// CPM v1 `yawAngle`.
    pub yaw: YawConvention,
    /// Which point of the box a CPM v1 object's position is, and how it is labelled.
    pub reference_point: WrittenPoint,
    /// How long before the message's generation its objects are measured, ms (0..=1000).
    pub measured_before_ms: u64,
    /// How it numbers its objects.
    pub object_ids: ObjectIds,
}

/// How a station numbers the objects it perceives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectIds {
    /// 1, 2, ... in the order it first perceives them.
    #[default]
    Sequential,
    /// A station's own station id for a road user that is a station (as some senders do),
    /// otherwise sequential from 1.
    StationIds,
}

/// The point of the box a CPM v1 object's position gives, and its `objectRefPoint` label.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WrittenPoint {
    /// The box centre, labelled `mid`.
    #[default]
    Centre,
    /// The centre of the box's front, labelled `topMid` (top = front, as v2xgw reads the TR).
    FrontAsTopMid,
    /// The centre of the box's front, labelled `mid` anyway.
    FrontAsMid,
}

impl WriterStyle {
    /// What a CPM v1 sender writing this way puts for `exact` (the literal reading: box
    /// centre, velocity relative to a vehicle sender, yaw counter-clockwise from the frame's x
    /// axis) of an object `length_m` long; `body` says whether the frame is the sender's body
    /// frame (a vehicle) or its local east/north (an RSU).
    pub fn write_v1(
        &self,
        exact: &ExactObservation,
        sender: &StationGeometry,
        body: bool,
        length_m: f64,
    ) -> (ExactObservation, ObjectRefPoint) {
        let frame_yaw_rad = if body { sender.local_yaw_rad } else { 0.0 };
        let yaw_rad = exact.yaw_deg.to_radians();
        let (point, label) = match self.reference_point {
            WrittenPoint::Centre => (Vector2::zeros(), ObjectRefPoint::Mid),
            WrittenPoint::FrontAsTopMid => {
                (Vector2::new(0.5 * length_m, 0.0), ObjectRefPoint::TopMid)
            }
            WrittenPoint::FrontAsMid => (Vector2::new(0.5 * length_m, 0.0), ObjectRefPoint::Mid),
        };
        let position = Vector2::from(exact.position_m) + Rotation2::new(yaw_rad) * point;
        let relative = Vector2::from(exact.velocity_mps);
        // The sender's own velocity in its body axes (an RSU stands still and reports in
        // east/north, where every reading coincides).
        let own = Vector2::new(if body { sender.speed_mps } else { 0.0 }, 0.0);
        let velocity = match self.velocity {
            VelocityConvention::Relative => relative,
            VelocityConvention::GroundBody => relative + own,
            VelocityConvention::GroundEastNorth => Rotation2::new(frame_yaw_rad) * (relative + own),
        };
        let yaw_deg = match self.yaw {
            YawConvention::CounterClockwise => exact.yaw_deg,
            YawConvention::Clockwise => wrap_360(-exact.yaw_deg),
            YawConvention::EastCounterClockwise => {
                wrap_360(exact.yaw_deg + frame_yaw_rad.to_degrees())
            }
        };
        (
            ExactObservation {
                position_m: [position.x, position.y],
                velocity_mps: [velocity.x, velocity.y],
                yaw_deg,
            },
            label,
        )
    }

    /// The measurement time field for objects measured `age_ms` before generation.
    pub fn measurement_delta_ms(&self, age_ms: u64) -> anyhow::Result<i16> {
        let age = i16::try_from(age_ms)?;
        Ok(match self.measurement_time {
            MeasurementTimeSign::MeasuredMinusGenerated => -age,
            MeasurementTimeSign::GeneratedMinusMeasured => age,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use v2xgw_frames::{Geodetic, LocalTangentFrame};

    fn sender_heading_north_at(speed_mps: f64) -> StationGeometry {
        let frame = LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 30.0).unwrap()).unwrap();
        let mut sender = StationGeometry::at(&frame, Vector2::zeros()).unwrap();
        sender.local_yaw_rad = std::f64::consts::FRAC_PI_2;
        sender.speed_mps = speed_mps;
        sender
    }

    #[test]
    fn each_reading_writes_what_its_implementations_write() {
        // A sender heading north at 8 m/s; a parked car 10 m ahead, 2 m to the right, facing
        // north: relative velocity -8 m/s along x, yaw 0 in the body frame.
        let sender = sender_heading_north_at(8.0);
        let exact = ExactObservation {
            position_m: [10.0, -2.0],
            velocity_mps: [-8.0, 0.0],
            yaw_deg: 0.0,
        };
        let literal = WriterStyle::default();
        assert_eq!(
            literal.write_v1(&exact, &sender, true, 4.5),
            (exact, ObjectRefPoint::Mid)
        );
        let ground_body = WriterStyle {
            velocity: VelocityConvention::GroundBody,
            ..literal
        };
        assert_eq!(
            ground_body
                .write_v1(&exact, &sender, true, 4.5)
                .0
                .velocity_mps,
            [0.0, 0.0]
        );
        let walker = ExactObservation {
            velocity_mps: [-8.0, 1.0],
            ..exact
        };
        let enu = WriterStyle {
            velocity: VelocityConvention::GroundEastNorth,
            ..literal
        };
        // 1 m/s to the sender's left (west), in east/north.
        let v = enu.write_v1(&walker, &sender, true, 4.5).0.velocity_mps;
        assert!((v[0] + 1.0).abs() < 1e-12 && v[1].abs() < 1e-12, "{v:?}");
        let east = WriterStyle {
            yaw: YawConvention::EastCounterClockwise,
            ..literal
        };
        assert!((east.write_v1(&exact, &sender, true, 4.5).0.yaw_deg - 90.0).abs() < 1e-9);
        let clockwise = WriterStyle {
            yaw: YawConvention::Clockwise,
            ..literal
        };
        let turned = ExactObservation {
            yaw_deg: 30.0,
            ..exact
        };
        assert_eq!(
            clockwise.write_v1(&turned, &sender, true, 4.5).0.yaw_deg,
            330.0
        );
        let front = WriterStyle {
            reference_point: WrittenPoint::FrontAsMid,
            ..literal
        };
        let (written, label) = front.write_v1(&exact, &sender, true, 4.5);
        assert_eq!(
            (written.position_m, label),
            ([12.25, -2.0], ObjectRefPoint::Mid)
        );
        let late = WriterStyle {
            measurement_time: MeasurementTimeSign::GeneratedMinusMeasured,
            ..literal
        };
        assert_eq!(late.measurement_delta_ms(80).unwrap(), 80);
        assert_eq!(literal.measurement_delta_ms(80).unwrap(), -80);
    }
}
