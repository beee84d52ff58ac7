//! What a station would measure if it measured exactly: the inverse of `v2xgw-frames`'
//! conventions, so that frames maps a report back onto the truth (up to the noise).
//!
//! - A vehicle's reference point is the centre of the front of its box (frames:
//!   `may_have_front_reference_point`), half a length ahead of the centre along the heading;
//!   other stations report the point itself.
//! - Headings and directions are taken in the station's *local* east/north axes at its true
//!   reference point (frames rotates them back with `LocalAxes::east_north` and bounds the
//!   difference to the reported point's axes).
//! - CPM v1: offsets from the sender's reference point to the object's box centre
//!   (`objectRefPoint` mid), in the body frame (x along the heading, y left) of a vehicle or
//!   in local east/north for an RSU; velocities relative to the sender (its speed along x
//!   subtracted); yaw counter-clockwise from the frame's x axis.
//! - CPM v2: box-centre offsets and ground velocities in local east/north, `zAngle`
//!   counter-clockwise from east.

use anyhow::Context;
use nalgebra::{Matrix2, Rotation2, Vector2, Vector3};
use v2xgw_frames::{heading_deg_from_yaw_rad, wrap_360, Geodetic, LocalTangentFrame, StationType};

use super::motion::MotionState;

/// A station's true pose, in the forms the inverse conventions need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationGeometry {
    /// True reference point, m east/north of the origin (on the tangent plane).
    pub reference_enu_m: Vector2<f64>,
    /// The same point, geodetic.
    pub reference: Geodetic,
    /// Inverse of the station's local east/north axes in the origin's plane: maps an ENU
    /// vector to local east/north components.
    pub enu_to_local: Matrix2<f64>,
    /// Its local east/north axes in the origin's plane (frames' `LocalAxes::east_north`).
    pub local_to_enu: Matrix2<f64>,
    /// True yaw of the body x axis in the local plane, rad counter-clockwise from local east
    /// (0 for an RSU).
    pub local_yaw_rad: f64,
    /// True speed along the heading, m/s (0 for an RSU).
    pub speed_mps: f64,
}

impl StationGeometry {
    /// A vehicle (or any road user carrying a station) of type `station_type` and length
    /// `length_m` in `state`.
    pub fn vehicle(
        frame: &LocalTangentFrame,
        station_type: StationType,
        length_m: f64,
        state: &MotionState,
    ) -> anyhow::Result<Self> {
        let [de, dn] = state.direction();
        let offset = if station_type.may_have_front_reference_point() {
            0.5 * length_m
        } else {
            0.0
        };
        let reference = Vector2::new(state.east_m + offset * de, state.north_m + offset * dn);
        let mut geometry = Self::at(frame, reference)?;
        geometry.local_yaw_rad = geometry.local_yaw(Vector2::new(de, dn));
        geometry.speed_mps = state.speed_mps;
        Ok(geometry)
    }

    /// A road-side unit (or any fixed point) at `reference_enu_m`.
    pub fn at(frame: &LocalTangentFrame, reference_enu_m: Vector2<f64>) -> anyhow::Result<Self> {
        let reference =
            frame.geodetic_from_enu(&Vector3::new(reference_enu_m.x, reference_enu_m.y, 0.0));
        let local_to_enu = frame.local_axes_at(&reference).east_north;
        let enu_to_local = local_to_enu
            .try_inverse()
            .context("the local axes are singular")?;
        Ok(Self {
            reference_enu_m,
            reference,
            enu_to_local,
            local_to_enu,
            local_yaw_rad: 0.0,
            speed_mps: 0.0,
        })
    }

    /// Yaw of the ENU direction `d` in the station's local plane, rad counter-clockwise from
    /// local east.
    pub fn local_yaw(&self, d: Vector2<f64>) -> f64 {
        let v = self.enu_to_local * d;
        v.y.atan2(v.x)
    }

    /// The true ETSI heading in the local frame, deg clockwise from local north.
    pub fn local_heading_deg(&self) -> f64 {
        heading_deg_from_yaw_rad(self.local_yaw_rad)
    }
}

/// Which frame a CPM expresses an object in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReportFrame {
    /// The sender's body frame (CPM v1 from a vehicle), velocities relative to the sender.
    Body,
    /// The sender's local east/north (CPM v1 from an RSU: velocities relative to the RSU,
    /// which stands still; CPM v2: ground velocities).
    EastNorth,
}

/// An object as the sender would report it without error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactObservation {
    /// Box-centre offset from the sender's reference point, m (frame x, y).
    pub position_m: [f64; 2],
    /// Velocity, m/s (frame x, y): relative to the sender in the body frame.
    pub velocity_mps: [f64; 2],
    /// Yaw of the object's box, deg counter-clockwise from the frame's x axis, in [0, 360).
    pub yaw_deg: f64,
}

/// What `sender` measures of a road user in `object` state, in `frame`.
pub fn observe(
    sender: &StationGeometry,
    frame: ReportFrame,
    object: &MotionState,
) -> ExactObservation {
    let [de, dn] = object.direction();
    let offset_local = sender.enu_to_local
        * (Vector2::new(object.east_m, object.north_m) - sender.reference_enu_m);
    let velocity_local = sender.enu_to_local * Vector2::new(de, dn) * object.speed_mps;
    let object_yaw = sender.local_yaw(Vector2::new(de, dn));
    let (position, velocity, yaw_rad) = match frame {
        ReportFrame::Body => {
            let to_body = Rotation2::new(-sender.local_yaw_rad);
            (
                to_body * offset_local,
                to_body * velocity_local - Vector2::new(sender.speed_mps, 0.0),
                object_yaw - sender.local_yaw_rad,
            )
        }
        ReportFrame::EastNorth => (offset_local, velocity_local, object_yaw),
    };
    ExactObservation {
        position_m: [position.x, position.y],
        velocity_mps: [velocity.x, velocity.y],
        yaw_deg: wrap_360(yaw_rad.to_degrees()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> LocalTangentFrame {
        LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 45.0).unwrap()).unwrap()
    }

    fn state(east_m: f64, north_m: f64, heading_deg: f64, speed_mps: f64) -> MotionState {
        MotionState {
            east_m,
            north_m,
            speed_mps,
            heading_deg,
            acceleration_mps2: 0.0,
            heading_rate_degps: 0.0,
        }
    }

    #[test]
    fn a_vehicle_heading_north_reports_from_its_front() {
        let truck = state(1.6, -40.0, 0.0, 8.0);
        let s = StationGeometry::vehicle(&frame(), StationType::HeavyTruck, 12.0, &truck).unwrap();
        assert!((s.reference_enu_m - Vector2::new(1.6, -34.0)).norm() < 1e-12);
        assert!((s.local_heading_deg() - 0.0).abs() < 1e-4 || s.local_heading_deg() > 359.9999);
        // A parked car 30 m ahead and 2.6 m to the right, facing north.
        let car = state(4.2, -4.0, 0.0, 0.0);
        let o = observe(&s, ReportFrame::Body, &car);
        assert!((o.position_m[0] - 30.0).abs() < 1e-3, "{:?}", o.position_m);
        assert!((o.position_m[1] + 2.6).abs() < 1e-3, "{:?}", o.position_m);
        // Seen from the moving truck it comes closer at 8 m/s.
        assert!((o.velocity_mps[0] + 8.0).abs() < 1e-9);
        assert!(o.velocity_mps[1].abs() < 1e-3);
        assert!(o.yaw_deg < 1e-3 || o.yaw_deg > 359.999);
    }

    #[test]
    fn an_rsu_reports_east_north_offsets_and_yaw_from_east() {
        let rsu = StationGeometry::at(&frame(), Vector2::new(-6.0, 0.5)).unwrap();
        // A pedestrian walking west at 1.2 m/s.
        let walker = state(4.0, -2.0, 270.0, 1.2);
        let o = observe(&rsu, ReportFrame::EastNorth, &walker);
        assert!((o.position_m[0] - 10.0).abs() < 1e-3);
        assert!((o.position_m[1] + 2.5).abs() < 1e-3);
        assert!((o.velocity_mps[0] + 1.2).abs() < 1e-6);
        assert!((o.yaw_deg - 180.0).abs() < 1e-3);
    }

    #[test]
    fn a_southbound_car_sees_the_right_as_its_left() {
        let car = state(-1.6, 30.0, 180.0, 5.0);
        let s = StationGeometry::vehicle(&frame(), StationType::PassengerCar, 4.0, &car).unwrap();
        // Reference point 2 m further south; an object 10 m south-east of it.
        let object = state(-1.6 + 3.0, 28.0 - 10.0, 90.0, 0.0);
        let o = observe(&s, ReportFrame::Body, &object);
        assert!((o.position_m[0] - 10.0).abs() < 1e-3);
        assert!(
            (o.position_m[1] - 3.0).abs() < 1e-3,
            "east is left when facing south"
        );
        assert!(
            (o.yaw_deg - 90.0).abs() < 1e-3,
            "east is 90 deg left of south"
        );
    }
}
