//! CPM TR 103 562 V2.1.1 -> [`MessageView`].
//!
//! Conventions (TR 103 562 clause 7.6): xDistance/yDistance are measured from the sender's
//! reference point, along the sender's heading (x) and to its left (y) for a vehicle, east (x)
//! and north (y) for an RSU; the distances refer to the object's `objectRefPoint`. yawAngle is
//! counter-clockwise from the frame's x axis. The TR's field descriptions put
//! planarObjectDimension1 "perpendicular to the direction of the angle indicated by the
//! yawAngle" (the width) and planarObjectDimension2 along it (the length). Some senders
//! (ms-van3t, vanetza-based ones) fill them the other way round; we follow the TR.

use super::{
    cam::position, units, ClassKind, GenerationTime, Measured, MessageView, ObjectClass,
    ObjectFrame, ObjectRefPoint, ObjectVelocity, ObjectView, StationType,
};
use crate::asn1::its_v2::cpm_pdu_descriptions::{
    CartesianAngle, ObjectClassClass, ObjectDimension, ObjectDistanceWithConfidence,
    PerceivedObject, SpeedExtended, StationDataContainer, CPM,
};
use crate::error::MessageType;

pub(super) fn view(cpm: &CPM) -> MessageView {
    let parameters = &cpm.cpm.cpm_parameters;
    let management = &parameters.management_container;
    let mut view = MessageView {
        objects: parameters
            .perceived_object_container
            .iter()
            .flat_map(|container| container.0.iter())
            .map(object)
            .collect(),
        ..MessageView::new(
            MessageType::CpmV1,
            cpm.header.station_id.0,
            StationType::from_code(management.station_type.0),
            GenerationTime::DeltaMs(cpm.cpm.generation_delta_time.0),
            position(&management.reference_position),
        )
    };
    if let Some(StationDataContainer::originatingVehicleContainer(vehicle)) =
        &parameters.station_data_container
    {
        view.heading_deg = units::wgs84_angle_deg(vehicle.heading.heading_value.0);
        view.heading_confidence_deg =
            units::angle_confidence_deg(vehicle.heading.heading_confidence.0);
        view.speed_mps = units::speed_mps(vehicle.speed.speed_value.0);
        view.speed_confidence_mps = units::speed_confidence_mps(vehicle.speed.speed_confidence.0);
        view.vehicle_length_m = vehicle
            .vehicle_length
            .as_ref()
            .and_then(|l| units::vehicle_length_m(l.vehicle_length_value.0));
        view.vehicle_width_m = vehicle
            .vehicle_width
            .as_ref()
            .and_then(|w| units::vehicle_width_m(w.0));
    }
    view
}

/// DistanceValue (0.01 m, no sentinel) with DistanceConfidence (0.01 m; 101 out of range,
/// 102 unavailable).
fn distance(d: &ObjectDistanceWithConfidence) -> Option<Measured> {
    Some(Measured {
        value: f64::from(d.value.0) / 100.0,
        confidence: units::scaled(d.confidence.0, 100.0, &[101, 102]),
    })
}

/// SpeedValueExtended (0.01 m/s; 16383 unavailable) with SpeedConfidence.
fn speed(s: &SpeedExtended) -> Option<Measured> {
    Some(Measured {
        value: units::scaled(s.value.0, 100.0, &[16_383])?,
        confidence: units::speed_confidence_mps(s.confidence.0),
    })
}

/// CartesianAngleValue (0.1 degree) with AngleConfidence.
fn angle(a: &CartesianAngle) -> Option<Measured> {
    Some(Measured {
        value: units::cartesian_angle_deg(a.value.0)?,
        confidence: units::angle_confidence_deg(a.confidence.0),
    })
}

/// ObjectDimensionValue (0.1 m, no sentinel) with ObjectDimensionConfidence (0.01 m; 101 out
/// of range, 102 unavailable).
fn dimension(d: &ObjectDimension) -> Option<Measured> {
    Some(Measured {
        value: f64::from(d.value.0) / 10.0,
        confidence: units::scaled(d.confidence.0, 100.0, &[101, 102]),
    })
}

fn reference_point(code: u8) -> ObjectRefPoint {
    // The ASN.1 constraint (0..8) rules out any other code.
    ObjectRefPoint::from_code(code).unwrap_or_default()
}

/// ClassConfidence: percent 0..100, 101 unavailable.
fn class_confidence(raw: u8) -> Option<u8> {
    (raw <= 100).then_some(raw)
}

fn object(o: &PerceivedObject) -> ObjectView {
    ObjectView {
        object_id: Some(u16::from(o.object_id.0)),
        measurement_delta_ms: o.time_of_measurement.0,
        frame: ObjectFrame::SenderReferencePoint,
        x_m: distance(&o.x_distance),
        y_m: distance(&o.y_distance),
        z_m: o.z_distance.as_ref().and_then(distance),
        velocity: match (speed(&o.x_speed), speed(&o.y_speed)) {
            (Some(x_mps), Some(y_mps)) => Some(ObjectVelocity::Cartesian { x_mps, y_mps }),
            _ => None,
        },
        yaw_deg: o.yaw_angle.as_ref().and_then(angle),
        length_m: o.planar_object_dimension2.as_ref().and_then(dimension),
        width_m: o.planar_object_dimension1.as_ref().and_then(dimension),
        height_m: o.vertical_object_dimension.as_ref().and_then(dimension),
        reference_point: reference_point(o.object_ref_point.0),
        classification: o
            .classification
            .iter()
            .flat_map(|description| description.0.iter())
            .map(|class| ObjectClass {
                class: match &class.class {
                    ObjectClassClass::vehicle(v) => ClassKind::Vehicle(match v.r_type.0 {
                        // VehicleSubclassType codes differ from StationType's.
                        1 => StationType::Moped,
                        2 => StationType::Motorcycle,
                        3 => StationType::PassengerCar,
                        4 => StationType::Bus,
                        5 => StationType::LightTruck,
                        6 => StationType::HeavyTruck,
                        7 => StationType::Trailer,
                        8 | 10 => StationType::SpecialVehicle,
                        9 => StationType::Tram,
                        11 => StationType::Agricultural,
                        0 => StationType::Unknown,
                        other => StationType::Other(other),
                    }),
                    ObjectClassClass::person(p) => match p.r_type.0 {
                        3 => ClassKind::Cyclist,
                        _ => ClassKind::Person,
                    },
                    ObjectClassClass::animal(_) => ClassKind::Animal,
                    ObjectClassClass::other(other) => ClassKind::Other(other.r_type.0),
                },
                confidence_pct: class_confidence(class.confidence.0),
            })
            .collect(),
    }
}
