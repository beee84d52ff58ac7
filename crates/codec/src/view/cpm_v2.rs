//! CPM TS 103 324 V2.1.1 -> [`MessageView`].
//!
//! Conventions (ETSI-ITS-CDD V2.1.1 comments): `position` is "the position of the geometric
//! centre of the object's bounding box" in the CPM's coordinate system, x east and y north of
//! the reference position of the management container; `zAngle` turns counter-clockwise
//! (right-hand rule about z) from the x axis; objectDimensionX is "measured along the direction
//! of the x-axis after all the rotations" (length), Y across it (width), Z height;
//! measurementDeltaTime is relative to referenceTime, positive after it.

use super::{
    units, ClassKind, GenerationTime, GeoPosition, Measured, MessageView, ObjectClass, ObjectFrame,
    ObjectRefPoint, ObjectVelocity, ObjectView, StationType,
};
use crate::asn1::cdd_v2::etsi_its_cdd::{
    CartesianAngle, CartesianCoordinateWithConfidence, ObjectClass as RawClass, ObjectDimension,
    PerceivedObject, ReferencePosition, Velocity3dWithConfidence, VelocityComponent,
    VruProfileAndSubprofile,
};
use crate::cpm_v2::{CpmContainer, CpmV2};
use crate::error::MessageType;

pub(super) fn view(cpm: &CpmV2) -> MessageView {
    let vehicle = cpm.containers.iter().find_map(|c| match c {
        CpmContainer::OriginatingVehicleContainer(v) => Some(v),
        _ => None,
    });
    let is_rsu = cpm
        .containers
        .iter()
        .any(|c| matches!(c, CpmContainer::OriginatingRsuContainer(_)));
    MessageView {
        message: MessageType::CpmV2,
        station_id: cpm.header.station_id.0,
        // CPM v2's management container has no station type: the originating container says
        // vehicle or RSU.
        station_type: if is_rsu {
            StationType::RoadSideUnit
        } else {
            StationType::Unknown
        },
        time: GenerationTime::TimestampItsMs(cpm.management.reference_time.0),
        reference_position: position(&cpm.management.reference_position),
        heading_deg: vehicle.and_then(|v| units::wgs84_angle_deg(v.orientation_angle.value.0)),
        heading_confidence_deg: vehicle
            .and_then(|v| units::angle_confidence_deg(v.orientation_angle.confidence.0)),
        speed_mps: None,
        speed_confidence_mps: None,
        vehicle_length_m: None,
        vehicle_width_m: None,
        objects: cpm.perceived_objects().map(object).collect(),
    }
}

fn position(position: &ReferencePosition) -> GeoPosition {
    let ellipse = &position.position_confidence_ellipse;
    super::geo_position(
        position.latitude.0,
        position.longitude.0,
        position.altitude.altitude_value.0,
        position.altitude.altitude_confidence as u8,
        ellipse.semi_major_confidence.0,
        ellipse.semi_minor_confidence.0,
        ellipse.semi_major_orientation.0,
    )
}

/// CartesianCoordinateLarge (0.01 m; -131072 / 131071 out of range) with CoordinateConfidence
/// (0.01 m; 4095 out of range, 4096 unavailable).
fn coordinate(c: &CartesianCoordinateWithConfidence) -> Option<Measured> {
    Some(Measured {
        value: units::scaled(c.value.0, 100.0, &[-131_072, 131_071])?,
        confidence: units::scaled(c.confidence.0, 100.0, &[4095, 4096]),
    })
}

/// VelocityComponentValue (0.01 m/s; -16383 / 16382 out of range, 16383 unavailable).
fn velocity_component(v: &VelocityComponent) -> Option<Measured> {
    Some(Measured {
        value: units::scaled(v.value.0, 100.0, &[-16_383, 16_382, 16_383])?,
        confidence: units::speed_confidence_mps(v.confidence.0),
    })
}

fn angle(a: &CartesianAngle) -> Option<Measured> {
    Some(Measured {
        value: units::cartesian_angle_deg(a.value.0)?,
        confidence: units::angle_confidence_deg(a.confidence.0),
    })
}

/// ObjectDimensionValue (0.1 m; 255 out of range, 256 unavailable) with
/// ObjectDimensionConfidence (0.1 m; 31 out of range, 32 unavailable).
fn dimension(d: &ObjectDimension) -> Option<Measured> {
    Some(Measured {
        value: units::scaled(d.value.0, 10.0, &[255, 256])?,
        confidence: units::scaled(d.confidence.0, 10.0, &[31, 32]),
    })
}

fn velocity(v: &Velocity3dWithConfidence) -> Option<ObjectVelocity> {
    match v {
        Velocity3dWithConfidence::cartesianVelocity(c) => Some(ObjectVelocity::Cartesian {
            x_mps: velocity_component(&c.x_velocity)?,
            y_mps: velocity_component(&c.y_velocity)?,
        }),
        Velocity3dWithConfidence::polarVelocity(p) => Some(ObjectVelocity::Polar {
            speed_mps: Measured {
                value: units::speed_mps(p.velocity_magnitude.speed_value.0)?,
                confidence: units::speed_confidence_mps(p.velocity_magnitude.speed_confidence.0),
            },
            direction_deg: angle(&p.velocity_direction)?,
        }),
    }
}

fn class(class: &RawClass) -> ClassKind {
    match class {
        RawClass::vehicleSubClass(t) => ClassKind::Vehicle(StationType::from_code(t.0)),
        RawClass::vruSubClass(vru) => match vru {
            VruProfileAndSubprofile::pedestrian(_) => ClassKind::Person,
            VruProfileAndSubprofile::bicyclistAndLightVruVehicle(_) => ClassKind::Cyclist,
            VruProfileAndSubprofile::motorcyclist(_) => ClassKind::Motorcyclist,
            VruProfileAndSubprofile::animal(_) => ClassKind::Animal,
        },
        RawClass::groupSubClass(_) => ClassKind::Group,
        RawClass::otherSubClass(other) => ClassKind::Other(other.0),
    }
}

fn object(o: &PerceivedObject) -> ObjectView {
    ObjectView {
        object_id: o.object_id.as_ref().map(|id| id.0),
        measurement_delta_ms: o.measurement_delta_time.0,
        frame: ObjectFrame::EastNorthAtReference,
        x_m: coordinate(&o.position.x_coordinate),
        y_m: coordinate(&o.position.y_coordinate),
        z_m: o.position.z_coordinate.as_ref().and_then(coordinate),
        velocity: o.velocity.as_ref().and_then(velocity),
        yaw_deg: o.angles.as_ref().and_then(|a| angle(&a.z_angle)),
        length_m: o.object_dimension_x.as_ref().and_then(dimension),
        width_m: o.object_dimension_y.as_ref().and_then(dimension),
        height_m: o.object_dimension_z.as_ref().and_then(dimension),
        reference_point: ObjectRefPoint::Mid,
        classification: o
            .classification
            .iter()
            .flat_map(|description| description.0.iter())
            .map(|c| ObjectClass {
                class: class(&c.object_class),
                // ConfidenceLevel: percent 1..100, 101 unavailable.
                confidence_pct: (c.confidence.0 <= 100).then_some(c.confidence.0),
            })
            .collect(),
    }
}
