//! One CPM object -> measurement in ENU (target < 1 us), for both CPM versions.
//!
//! Run: `cargo bench -p v2xgw-frames --bench cpm_object -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use v2xgw_frames::{
    measure_object, CpmConventions, Geodetic, LocalTangentFrame, ObjectRefPoint, ObjectView,
    PositionConfidence, SenderFrame, StationBounds, StationPose, StationType,
};
use v2xgw_its::{Measured, ObjectFrame, ObjectVelocity};

/// An available value with its 95 % confidence.
fn measured(value: f64, confidence: f64) -> Option<Measured> {
    Some(Measured {
        value,
        confidence: Some(confidence),
    })
}

/// A Cartesian velocity from its two (available) components.
fn cartesian(x: Option<Measured>, y: Option<Measured>) -> Option<ObjectVelocity> {
    Some(ObjectVelocity::Cartesian {
        x_mps: x?,
        y_mps: y?,
    })
}

fn sender() -> SenderFrame {
    let frame = LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 40.0).unwrap()).unwrap();
    let pose = StationPose {
        station_type: StationType::PassengerCar,
        position: Geodetic::new(59.1712, 17.6345, 42.0).unwrap(),
        position_confidence: Some(PositionConfidence {
            semi_major_m: 0.8,
            semi_minor_m: 0.5,
            semi_major_orientation_deg: Some(30.0),
        }),
        heading_deg: Some(37.5),
        heading_confidence_deg: Some(0.6),
        speed_mps: Some(8.3),
        speed_confidence_mps: Some(0.1),
        length_m: Some(4.6),
        width_m: Some(1.8),
    };
    SenderFrame::resolve(&pose, &frame, &StationBounds::vehicle_default()).unwrap()
}

fn bench(c: &mut Criterion) {
    let s = sender();
    let v1 = ObjectView {
        object_id: Some(12),
        measurement_delta_ms: -40,
        frame: ObjectFrame::SenderReferencePoint,
        x_m: measured(23.4, 0.3),
        y_m: measured(-4.2, 0.2),
        z_m: None,
        velocity: cartesian(measured(-7.0, 0.3), measured(1.1, 0.3)),
        yaw_deg: measured(80.0, 3.0),
        length_m: measured(0.5, 0.1),
        width_m: measured(0.6, 0.1),
        height_m: None,
        reference_point: ObjectRefPoint::BottomLeft,
        classification: Vec::new(),
    };
    let v2 = ObjectView {
        object_id: Some(12),
        measurement_delta_ms: -30,
        frame: ObjectFrame::EastNorthAtReference,
        x_m: measured(12.0, 0.3),
        y_m: measured(19.0, 0.3),
        z_m: None,
        velocity: cartesian(measured(0.9, 0.2), measured(-1.0, 0.2)),
        yaw_deg: measured(300.0, 4.0),
        length_m: measured(0.5, 0.1),
        width_m: measured(0.6, 0.1),
        height_m: None,
        reference_point: ObjectRefPoint::Mid,
        classification: Vec::new(),
    };
    c.bench_function("cpm_v1_object_to_measurement", |b| {
        b.iter(|| {
            measure_object(black_box(&v1), black_box(&s), &CpmConventions::default()).unwrap()
        })
    });
    c.bench_function("cpm_v2_object_to_measurement", |b| {
        b.iter(|| {
            measure_object(black_box(&v2), black_box(&s), &CpmConventions::default()).unwrap()
        })
    });
    let frame = LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 40.0).unwrap()).unwrap();
    let pose = s.pose;
    let bounds = s.bounds;
    c.bench_function("sender_resolve", |b| {
        b.iter(|| {
            SenderFrame::resolve(black_box(&pose), black_box(&frame), black_box(&bounds)).unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
