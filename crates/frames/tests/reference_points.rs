//! Reference-point and heading conventions, with hand-computed numbers.
//!
//! Every sender sits at the frame origin, so its local axes are exactly the frame's, and
//! reports zero confidences (a 0 m ellipse, 0 deg heading), so strips have zero width and their
//! values can be checked against arithmetic done by hand.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::Vector2;
use v2xgw_frames::{
    measure_object, station_observation, CpmConventions, Geodetic, LocalTangentFrame,
    ObjectRefPoint, ObjectView, Observation, PositionConfidence, SenderFrame, StationBounds,
    StationPose, StationType, StripAxes,
};
use v2xgw_its::{Measured, ObjectFrame, ObjectVelocity};

const TOL: f64 = 1e-9;

fn frame() -> LocalTangentFrame {
    LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 40.0).unwrap()).unwrap()
}

fn exact_bounds() -> StationBounds {
    StationBounds {
        size_error_m: 0.0,
        vertical_offset_m: 0.0,
        ..StationBounds::vehicle_default()
    }
}

fn sender(station_type: StationType, heading_deg: f64, length_m: f64) -> SenderFrame {
    let pose = StationPose {
        station_type,
        position: frame().origin(),
        position_confidence: Some(PositionConfidence {
            semi_major_m: 0.0,
            semi_minor_m: 0.0,
            semi_major_orientation_deg: Some(0.0),
        }),
        heading_deg: Some(heading_deg),
        heading_confidence_deg: Some(0.0),
        speed_mps: Some(0.0),
        speed_confidence_mps: Some(0.0),
        length_m: Some(length_m),
        width_m: Some(2.0),
    };
    SenderFrame::resolve(&pose, &frame(), &exact_bounds()).unwrap()
}

/// The (east, north) point where the two position strips of `m` cross.
fn position(m: &Observation) -> Vector2<f64> {
    let h = nalgebra::Matrix2::new(
        m.strips[0].h()[0],
        m.strips[0].h()[1],
        m.strips[1].h()[0],
        m.strips[1].h()[1],
    );
    h.try_inverse().unwrap() * Vector2::new(m.strips[0].y(), m.strips[1].y())
}

/// A value known exactly (zero confidence).
fn known(value: f64) -> Measured {
    Measured {
        value,
        confidence: Some(0.0),
    }
}

/// An available value known exactly.
fn exact(value: f64) -> Option<Measured> {
    Some(known(value))
}

/// A Cartesian velocity known exactly, m/s.
fn exact_cartesian(x_mps: f64, y_mps: f64) -> Option<ObjectVelocity> {
    Some(ObjectVelocity::Cartesian {
        x_mps: known(x_mps),
        y_mps: known(y_mps),
    })
}

/// A CPM v1 object at rest at (x, y) of the reporting frame: yaw 0, 4 m long, 2 m wide, all
/// known exactly, reference point `Mid`.
fn v1_object(x_m: f64, y_m: f64) -> ObjectView {
    ObjectView {
        object_id: Some(1),
        measurement_delta_ms: 0,
        frame: ObjectFrame::SenderReferencePoint,
        x_m: exact(x_m),
        y_m: exact(y_m),
        z_m: None,
        velocity: exact_cartesian(0.0, 0.0),
        yaw_deg: exact(0.0),
        length_m: exact(4.0),
        width_m: exact(2.0),
        height_m: None,
        reference_point: ObjectRefPoint::Mid,
        classification: Vec::new(),
    }
}

fn assert_close(a: Vector2<f64>, b: Vector2<f64>) {
    assert!((a - b).norm() < TOL, "{a:?} vs {b:?}");
}

#[test]
fn vehicle_box_centre_is_half_a_length_behind_the_front_centre_heading_east() {
    let m = station_observation(
        &sender(StationType::PassengerCar, 90.0, 4.0),
        StripAxes::Sender,
    )
    .unwrap();
    assert_close(position(&m), Vector2::new(-2.0, 0.0));
    assert!(m.strips.iter().all(|s| s.r() < 1e-6), "{:?}", m.strips);
    // Strip rows are the vehicle's axes: forward = east, left = north.
    assert!((m.strips[0].h()[0] - 1.0).abs() < TOL && (m.strips[1].h()[1] - 1.0).abs() < TOL);
}

#[test]
fn vehicle_box_centre_heading_north_and_heading_south_west() {
    let m = station_observation(
        &sender(StationType::HeavyTruck, 0.0, 12.0),
        StripAxes::Sender,
    )
    .unwrap();
    assert_close(position(&m), Vector2::new(0.0, -6.0));
    let m = station_observation(
        &sender(StationType::PassengerCar, 225.0, 4.0),
        StripAxes::Sender,
    )
    .unwrap();
    let c = 2.0 / 2.0_f64.sqrt();
    assert_close(position(&m), Vector2::new(c, c));
}

#[test]
fn unknown_station_type_box_centre_is_anywhere_from_its_position_to_half_a_length_behind() {
    // Heading east, 4 m long: a vehicle's centre would be at (-2, 0), a point-like station's
    // at (0, 0); an unknown type may be either, and the strip along its x axis spans both.
    let m =
        station_observation(&sender(StationType::Unknown, 90.0, 4.0), StripAxes::Sender).unwrap();
    let along_x = &m.strips[0];
    assert!((along_x.h()[0] - 1.0).abs() < TOL, "{along_x:?}");
    assert!(
        (along_x.y() + 1.0).abs() < TOL && (along_x.r() - 1.0).abs() < 1e-6,
        "{along_x:?}"
    );
    assert!(
        m.strips[1].y().abs() < TOL && m.strips[1].r() < 1e-6,
        "{:?}",
        m.strips[1]
    );
}

#[test]
fn rsu_reference_point_is_its_position() {
    let m = station_observation(
        &sender(StationType::RoadSideUnit, 0.0, 4.0),
        StripAxes::Sender,
    )
    .unwrap();
    assert_close(position(&m), Vector2::zeros());
}

#[test]
fn cpm_v1_from_an_rsu_is_east_north_whatever_its_heading() {
    let s = sender(StationType::RoadSideUnit, 45.0, 0.0);
    let m = measure_object(&v1_object(10.0, 5.0), &s, &CpmConventions::default()).unwrap();
    assert_close(position(&m), Vector2::new(10.0, 5.0));
    assert!((m.strips[0].h()[0] - 1.0).abs() < TOL && (m.strips[1].h()[1] - 1.0).abs() < TOL);
}

#[test]
fn cpm_v1_from_a_vehicle_is_in_its_body_frame() {
    // Heading north: x forward = north, y left = west.
    let s = sender(StationType::PassengerCar, 0.0, 4.0);
    let m = measure_object(&v1_object(10.0, 5.0), &s, &CpmConventions::default()).unwrap();
    assert_close(position(&m), Vector2::new(-5.0, 10.0));
    assert!((m.strips[0].h()[1] - 1.0).abs() < TOL, "{:?}", m.strips[0]);
    assert!((m.strips[0].y() - 10.0).abs() < TOL);
    assert!((m.strips[1].h()[0] + 1.0).abs() < TOL && (m.strips[1].y() - 5.0).abs() < TOL);
    // Heading east: x = east, y = north.
    let s = sender(StationType::PassengerCar, 90.0, 4.0);
    assert_close(
        position(&measure_object(&v1_object(10.0, 5.0), &s, &CpmConventions::default()).unwrap()),
        Vector2::new(10.0, 5.0),
    );
}

#[test]
fn every_object_ref_point_offsets_to_the_box_centre() {
    // Object yaw 0 in an RSU frame: object x = east, y = north; length 4 m, width 2 m, so the
    // centre is the reported point minus (sx * 2, sy * 1).
    let s = sender(StationType::RoadSideUnit, 0.0, 0.0);
    let cases = [
        (ObjectRefPoint::Mid, (10.0, 5.0)),
        (ObjectRefPoint::BottomLeft, (12.0, 4.0)),
        (ObjectRefPoint::MidLeft, (10.0, 4.0)),
        (ObjectRefPoint::TopLeft, (8.0, 4.0)),
        (ObjectRefPoint::BottomMid, (12.0, 5.0)),
        (ObjectRefPoint::TopMid, (8.0, 5.0)),
        (ObjectRefPoint::BottomRight, (12.0, 6.0)),
        (ObjectRefPoint::MidRight, (10.0, 6.0)),
        (ObjectRefPoint::TopRight, (8.0, 6.0)),
    ];
    for (code, (rp, (e, n))) in cases.into_iter().enumerate() {
        assert_eq!(ObjectRefPoint::from_code(code as u8), Some(rp));
        let mut o = v1_object(10.0, 5.0);
        o.reference_point = rp;
        let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
        assert_close(position(&m), Vector2::new(e, n));
    }
    assert_eq!(ObjectRefPoint::from_code(9), None);
}

#[test]
fn object_ref_point_follows_the_object_yaw() {
    // Object facing north (yaw 90 deg): its front is north, its left is west. The front-left
    // corner at (10, 5) puts the centre 2 m south and 1 m east: (11, 3).
    let s = sender(StationType::RoadSideUnit, 0.0, 0.0);
    let mut o = v1_object(10.0, 5.0);
    o.yaw_deg = exact(90.0);
    o.reference_point = ObjectRefPoint::TopLeft;
    assert_close(
        position(&measure_object(&o, &s, &CpmConventions::default()).unwrap()),
        Vector2::new(11.0, 3.0),
    );
    // Same report from a vehicle heading east (body = east/north) gives the same centre. From a
    // vehicle heading north everything turns by +90 deg: point (-5, 10), object facing west
    // with its left to the south, centre = point - 2 m west - 1 m south = (-3, 11).
    let s = sender(StationType::PassengerCar, 90.0, 4.0);
    assert_close(
        position(&measure_object(&o, &s, &CpmConventions::default()).unwrap()),
        Vector2::new(11.0, 3.0),
    );
    let s = sender(StationType::PassengerCar, 0.0, 4.0);
    assert_close(
        position(&measure_object(&o, &s, &CpmConventions::default()).unwrap()),
        Vector2::new(-3.0, 11.0),
    );
}

#[test]
fn cpm_v1_yaw_is_counter_clockwise_from_the_sender_axis() {
    // Sender heading east (yaw 0); object yawAngle 90 -> facing north (yaw pi/2).
    let s = sender(StationType::PassengerCar, 90.0, 4.0);
    let mut o = v1_object(10.0, 0.0);
    o.yaw_deg = exact(90.0);
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    assert!(
        (m.heading.theta() - FRAC_PI_2).abs() < 1e-9,
        "{:?}",
        m.heading
    );
    // Sender heading 359.9 (just west of north, yaw pi/2 + 0.1 deg); object yaw 90 -> west-ish.
    let s = sender(StationType::PassengerCar, 359.9, 4.0);
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    let expected = PI + 0.1_f64.to_radians() - 2.0 * PI;
    assert!(
        (m.heading.theta() - expected).abs() < 1e-9,
        "{:?}",
        m.heading
    );
}

#[test]
fn cpm_v1_vehicle_speeds_are_relative_to_the_sender() {
    let mut pose = sender(StationType::PassengerCar, 0.0, 4.0).pose;
    pose.speed_mps = Some(10.0);
    let s = SenderFrame::resolve(&pose, &frame(), &exact_bounds()).unwrap();
    // An object 10 m ahead closing at 10 m/s relative is standing still.
    let mut o = v1_object(10.0, 0.0);
    o.velocity = exact_cartesian(-10.0, 0.0);
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    assert!(
        m.strips[2].y().abs() < TOL && m.strips[2].r() < TOL,
        "{:?}",
        m.strips[2]
    );
    // Moving left at 3 m/s relative: ground velocity (-3, 10), speed sqrt(109).
    o.velocity = exact_cartesian(0.0, 3.0);
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    assert!(
        (m.strips[2].y() - 109.0_f64.sqrt()).abs() < TOL,
        "{:?}",
        m.strips[2]
    );
}

#[test]
fn cpm_v2_is_east_north_at_the_reference_position_for_vehicles_too() {
    let s = sender(StationType::PassengerCar, 30.0, 4.0);
    let o = ObjectView {
        object_id: Some(1),
        measurement_delta_ms: -50,
        frame: ObjectFrame::EastNorthAtReference,
        x_m: exact(3.0),
        y_m: exact(4.0),
        z_m: None,
        velocity: Some(ObjectVelocity::Polar {
            speed_mps: known(2.5),
            direction_deg: known(180.0),
        }),
        yaw_deg: exact(90.0),
        length_m: exact(4.0),
        width_m: exact(2.0),
        height_m: None,
        reference_point: ObjectRefPoint::Mid,
        classification: Vec::new(),
    };
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    assert_close(position(&m), Vector2::new(3.0, 4.0));
    // zAngle 90: counter-clockwise from east = north.
    assert!((m.heading.theta() - FRAC_PI_2).abs() < 1e-9);
    assert!((m.strips[2].y() - 2.5).abs() < TOL);
    assert_eq!(m.time_offset_s, -0.05);
    assert!((m.footprint.length.mid_m() - 4.0).abs() < TOL);
    // Without zAngle the heading comes from the polar velocity direction (180 = west).
    let m = measure_object(
        &ObjectView { yaw_deg: None, ..o },
        &s,
        &CpmConventions::default(),
    )
    .unwrap();
    assert!(m.fallbacks.object_yaw);
    assert!(
        (m.heading.theta().abs() - PI).abs() < 1e-9,
        "{:?}",
        m.heading
    );
}

#[test]
fn cpm_v1_dimension_two_is_the_length_and_one_the_width() {
    let s = sender(StationType::RoadSideUnit, 0.0, 0.0);
    let m = measure_object(&v1_object(0.0, 0.0), &s, &CpmConventions::default()).unwrap();
    assert!((m.footprint.length.mid_m() - 4.0).abs() < TOL);
    assert!((m.footprint.width.mid_m() - 2.0).abs() < TOL);
}

#[test]
fn confidences_become_hard_bounds_by_the_configured_scale() {
    // RSU at the origin with a 1 m circle and object confidences of 0.5 m, scale 2:
    // r = 2 * 0.5 + 2 * 1 (+ a micro-radian meridian-convergence term times 11 m).
    let mut pose = sender(StationType::RoadSideUnit, 0.0, 0.0).pose;
    pose.position_confidence = Some(PositionConfidence {
        semi_major_m: 1.0,
        semi_minor_m: 1.0,
        semi_major_orientation_deg: None,
    });
    let s = SenderFrame::resolve(&pose, &frame(), &exact_bounds()).unwrap();
    let mut o = v1_object(10.0, 5.0);
    o.x_m = Some(Measured {
        value: 10.0,
        confidence: Some(0.5),
    });
    o.y_m = Some(Measured {
        value: 5.0,
        confidence: Some(0.5),
    });
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    for strip in &m.strips[..2] {
        assert!((strip.r() - 3.0).abs() < 1e-4, "{strip:?}");
        assert!(strip.r() >= 3.0);
    }
}
