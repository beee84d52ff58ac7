//! Unavailable inputs fall back to the configured bounds and say so; NaN or infinite inputs
//! are errors, never propagated.

use std::f64::consts::PI;

use v2xgw_frames::{
    measure_object, station_observation, CpmConventions, FramesError, Geodetic, LocalTangentFrame,
    ObjectRefPoint, ObjectView, SenderFrame, StationBounds, StationPose, StationType, StripAxes,
};
use v2xgw_its::{Measured, ObjectFrame, ObjectVelocity};

fn frame() -> LocalTangentFrame {
    LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 40.0).unwrap()).unwrap()
}

fn full_pose() -> StationPose {
    StationPose {
        station_type: StationType::PassengerCar,
        position: frame().origin(),
        position_confidence: Some(v2xgw_frames::PositionConfidence {
            semi_major_m: 0.5,
            semi_minor_m: 0.5,
            semi_major_orientation_deg: Some(0.0),
        }),
        heading_deg: Some(90.0),
        heading_confidence_deg: Some(0.5),
        speed_mps: Some(5.0),
        speed_confidence_mps: Some(0.1),
        length_m: Some(4.0),
        width_m: Some(1.8),
    }
}

fn measured(value: f64, confidence: Option<f64>) -> Option<Measured> {
    Some(Measured { value, confidence })
}

/// A Cartesian velocity: `(value, confidence)` along x and along y, m/s.
fn cartesian(x: (f64, Option<f64>), y: (f64, Option<f64>)) -> Option<ObjectVelocity> {
    Some(ObjectVelocity::Cartesian {
        x_mps: Measured {
            value: x.0,
            confidence: x.1,
        },
        y_mps: Measured {
            value: y.0,
            confidence: y.1,
        },
    })
}

/// A CPM v1 object with every input available.
fn full_object() -> ObjectView {
    ObjectView {
        object_id: Some(7),
        measurement_delta_ms: 10,
        frame: ObjectFrame::SenderReferencePoint,
        x_m: measured(20.0, Some(0.2)),
        y_m: measured(3.0, Some(0.2)),
        z_m: None,
        velocity: cartesian((1.0, Some(0.1)), (0.0, Some(0.1))),
        yaw_deg: measured(10.0, Some(1.0)),
        length_m: measured(4.2, Some(0.1)),
        width_m: measured(1.8, Some(0.1)),
        height_m: None,
        reference_point: ObjectRefPoint::BottomMid,
        classification: Vec::new(),
    }
}

fn resolve(pose: &StationPose) -> SenderFrame {
    SenderFrame::resolve(pose, &frame(), &StationBounds::vehicle_default()).unwrap()
}

#[test]
fn complete_inputs_raise_no_flag() {
    let m = measure_object(
        &full_object(),
        &resolve(&full_pose()),
        &CpmConventions::default(),
    )
    .unwrap();
    assert!(!m.fallbacks.any(), "{:?}", m.fallbacks);
}

#[test]
fn missing_sender_heading_means_any_rotation_and_a_flag() {
    let full = measure_object(
        &full_object(),
        &resolve(&full_pose()),
        &CpmConventions::default(),
    )
    .unwrap();
    let pose = StationPose {
        heading_deg: None,
        ..full_pose()
    };
    let m = measure_object(&full_object(), &resolve(&pose), &CpmConventions::default()).unwrap();
    assert!(m.fallbacks.sender_heading);
    assert!(m.heading.is_unknown());
    // The object could be anywhere on a circle of ~20 m: strips grow to at least that radius.
    assert!(
        m.strips[0].r() > 19.0 && m.strips[1].r() > 19.0,
        "{:?}",
        m.strips
    );
    assert!(full.strips[0].r() < 2.0);
}

#[test]
fn missing_sender_confidences_use_the_configured_fallbacks() {
    let b = StationBounds::vehicle_default();
    let pose = StationPose {
        position_confidence: None,
        heading_confidence_deg: None,
        speed_confidence_mps: None,
        ..full_pose()
    };
    let s = resolve(&pose);
    assert!(s.fallbacks.sender_position_confidence);
    assert!(s.fallbacks.sender_heading_confidence);
    assert!(s.fallbacks.sender_speed_confidence);
    assert!((s.heading_bound_rad - b.fallback_heading_deg.to_radians()).abs() < 1e-12);
    assert_eq!(s.speed_bound_mps, b.fallback_speed_mps);
    let m = station_observation(&s, StripAxes::Sender).unwrap();
    // The fallback position radius enters every position strip.
    assert!(m.strips[0].r() >= b.fallback_position_m && m.strips[1].r() >= b.fallback_position_m);
    assert!(m.fallbacks.sender_position_confidence);
}

#[test]
fn missing_sender_length_uses_zero_to_max_length() {
    let pose = StationPose {
        length_m: None,
        ..full_pose()
    };
    let s = resolve(&pose);
    let m = station_observation(&s, StripAxes::Sender).unwrap();
    assert!(m.fallbacks.sender_length);
    // Heading east, centre somewhere in [-max/2, 0] east of the front: strip along x covers it.
    let max = StationBounds::vehicle_default().max_length_m;
    assert!(
        (m.strips[0].y() + 0.25 * max).abs() < 1e-6,
        "{:?}",
        m.strips[0]
    );
    assert!(m.strips[0].r() >= 0.25 * max);
    assert_eq!(m.footprint.length.hi_m, max);
}

#[test]
fn missing_object_confidences_and_values_are_flagged() {
    let b = StationBounds::vehicle_default();
    let s = resolve(&full_pose());
    let o = ObjectView {
        x_m: measured(20.0, None),
        velocity: None,
        yaw_deg: None,
        width_m: None,
        length_m: measured(4.2, None),
        ..full_object()
    };
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    let f = m.fallbacks;
    assert!(f.object_distance_confidence && f.object_velocity && f.object_yaw);
    assert!(f.object_width && f.object_dimension_confidence);
    assert!(!f.object_length && !f.sender_heading);
    // Velocity unavailable: speed strip is [0, max_object_speed].
    assert_eq!(m.strips[2].y(), 0.5 * b.max_object_speed_mps);
    assert_eq!(m.strips[2].r(), 0.5 * b.max_object_speed_mps);
    // Yaw and velocity unavailable: any heading.
    assert!((m.heading.half_width() - PI).abs() < 1e-12);
    assert_eq!(m.footprint.width.hi_m, b.max_object_width_m);
    assert!((m.footprint.length.half_m() - b.fallback_object_dimension_m).abs() < 1e-12);
}

#[test]
fn missing_yaw_takes_the_heading_from_the_velocity() {
    let s = resolve(&StationPose {
        speed_mps: Some(0.0),
        ..full_pose()
    });
    let o = ObjectView {
        yaw_deg: None,
        velocity: cartesian((0.0, Some(0.1)), (4.0, Some(0.1))),
        ..full_object()
    };
    let m = measure_object(&o, &s, &CpmConventions::default()).unwrap();
    assert!(m.fallbacks.object_yaw);
    // Sender heading east, object moving left = north.
    assert!(
        (m.heading.theta() - PI / 2.0).abs() < 1e-9,
        "{:?}",
        m.heading
    );
    assert!(m.heading.half_width() < 0.2);
}

#[test]
fn unavailable_object_positions_are_errors() {
    let s = resolve(&full_pose());
    for o in [
        ObjectView {
            x_m: None,
            ..full_object()
        },
        ObjectView {
            y_m: None,
            frame: ObjectFrame::EastNorthAtReference,
            reference_point: ObjectRefPoint::Mid,
            ..full_object()
        },
    ] {
        assert!(
            matches!(
                measure_object(&o, &s, &CpmConventions::default()),
                Err(FramesError::PositionUnavailable { field: "object" })
            ),
            "{o:?}"
        );
    }
}

#[test]
fn a_polar_velocity_in_a_cpm_v1_object_is_a_frame_mismatch() {
    let s = resolve(&full_pose());
    let o = ObjectView {
        velocity: Some(ObjectVelocity::Polar {
            speed_mps: Measured {
                value: 1.0,
                confidence: Some(0.1),
            },
            direction_deg: Measured {
                value: 0.0,
                confidence: Some(1.0),
            },
        }),
        ..full_object()
    };
    assert!(matches!(
        measure_object(&o, &s, &CpmConventions::default()),
        Err(FramesError::FrameMismatch {
            field: "object.velocity",
            ..
        })
    ));
}

#[test]
fn nan_and_infinite_inputs_are_errors_naming_the_field() {
    let s = resolve(&full_pose());
    let bad = ObjectView {
        x_m: measured(f64::NAN, Some(0.2)),
        ..full_object()
    };
    assert!(matches!(
        measure_object(&bad, &s, &CpmConventions::default()),
        Err(FramesError::NonFinite {
            field: "object.x_m",
            ..
        })
    ));
    let bad = ObjectView {
        velocity: cartesian((1.0, Some(0.1)), (f64::INFINITY, Some(0.1))),
        ..full_object()
    };
    assert!(matches!(
        measure_object(&bad, &s, &CpmConventions::default()),
        Err(FramesError::NonFinite {
            field: "object.velocity.y_mps",
            ..
        })
    ));
    let bad = ObjectView {
        yaw_deg: measured(10.0, Some(f64::NEG_INFINITY)),
        ..full_object()
    };
    assert!(measure_object(&bad, &s, &CpmConventions::default()).is_err());
    let pose = StationPose {
        speed_mps: Some(f64::NAN),
        ..full_pose()
    };
    assert!(matches!(
        SenderFrame::resolve(&pose, &frame(), &StationBounds::vehicle_default()),
        Err(FramesError::NonFinite {
            field: "pose.speed_mps",
            ..
        })
    ));
    let v2 = ObjectView {
        object_id: None,
        measurement_delta_ms: 0,
        frame: ObjectFrame::EastNorthAtReference,
        x_m: measured(1.0, None),
        y_m: measured(2.0, None),
        z_m: None,
        velocity: Some(ObjectVelocity::Polar {
            speed_mps: Measured {
                value: 1.0,
                confidence: None,
            },
            direction_deg: Measured {
                value: f64::NAN,
                confidence: None,
            },
        }),
        yaw_deg: None,
        length_m: None,
        width_m: None,
        height_m: None,
        reference_point: ObjectRefPoint::Mid,
        classification: Vec::new(),
    };
    assert!(matches!(
        measure_object(&v2, &s, &CpmConventions::default()),
        Err(FramesError::NonFinite {
            field: "object.velocity.direction_deg",
            ..
        })
    ));
}

#[test]
fn negative_confidences_are_out_of_range_errors() {
    let s = resolve(&full_pose());
    let bad = ObjectView {
        x_m: measured(20.0, Some(-0.1)),
        ..full_object()
    };
    assert!(matches!(
        measure_object(&bad, &s, &CpmConventions::default()),
        Err(FramesError::OutOfRange { .. })
    ));
}

#[test]
fn finite_inputs_that_overflow_are_errors_not_nan_outputs() {
    // Each number is finite, but scaling or summing them overflows to infinity (and then NaN).
    let s = resolve(&full_pose());
    let huge = ObjectView {
        x_m: measured(20.0, Some(1e308)),
        ..full_object()
    };
    assert!(matches!(
        measure_object(&huge, &s, &CpmConventions::default()),
        Err(FramesError::NonFinite { .. })
    ));
    let huge = ObjectView {
        length_m: measured(f64::MAX, Some(f64::MAX)),
        ..full_object()
    };
    assert!(matches!(
        measure_object(&huge, &s, &CpmConventions::default()),
        Err(FramesError::NonFinite { .. })
    ));
    let pose = StationPose {
        speed_confidence_mps: Some(1e308),
        ..full_pose()
    };
    assert!(matches!(
        SenderFrame::resolve(&pose, &frame(), &StationBounds::vehicle_default()),
        Err(FramesError::NonFinite { .. })
    ));
    // A length of f64::MAX resolves, but the box-centre offset overflows in its strips.
    let pose = StationPose {
        length_m: Some(f64::MAX),
        ..full_pose()
    };
    assert!(matches!(
        station_observation(&resolve(&pose), StripAxes::Sender),
        Err(FramesError::NonFinite { .. })
    ));
}
