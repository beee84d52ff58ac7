//! CPM TS 103 324 V2.1.1 in its-client's CPM schema 2.1.1.
//!
//! Beyond the module rules: `cpmContainers` become one member per container id
//! (`originating_vehicle_container`, `originating_rsu_container` as an array of its map
//! reference, `sensor_information_container`, `perception_region_container`,
//! `perceived_object_container` as the array of objects; containers of other ids have no member
//! and are left out); the object counts (`numberOfPerceivedObjects`) are left out, as the
//! schema has no place for them; the ObjectClass alternatives are `vehicle`, `vru`, `group`,
//! `other`, and the motorcyclist VRU profile is `motorcylist`, as the schema spells it.
//!
//! Where v2xgw's output differs from the schema: a correlation matrix is its columns of cells
//! (two levels, as the ASN.1 and its-client's Rust SDK have it; the schema has a third level
//! that nothing defines); a radial shape list's `horizontalOpeningAngleStart/End` are under the
//! schema's `stationary_horizontal_opening_angle_start/end` (the schema reuses the radial
//! shape there; the values stay Cartesian angles); a VRU group's shape and a rectangle's
//! half-length above 10.2 m are emitted as sent, though the schema requires the one and caps
//! the other.

use serde_json::Value;

use super::json_object::{array, choice, measured, named_bits, reference_position_of, Object};
use crate::asn1::cdd_v2::{
    cpm_originating_station_containers as osc, cpm_pdu_descriptions as pdu,
    cpm_perception_region_container as prc, cpm_sensor_information_container as sic,
    etsi_its_cdd as cdd,
};
use crate::cpm_v2::{CpmContainer, CpmV2};

/// MatrixIncludedComponents' named bits, in bit order.
const MATRIX_COMPONENTS: [&str; 13] = [
    "x_position",
    "y_position",
    "z_position",
    "x_velocity_or_velocity_magnitude",
    "y_velocity_or_velocity_direction",
    "z_speed",
    "x_accel_or_accel_magnitude",
    "y_accel_or_accel_direction",
    "z_acceleration",
    "z_angle",
    "y_angle",
    "x_angle",
    "z_angular_velocity",
];

/// VruClusterProfiles' named bits, in bit order.
const CLUSTER_PROFILES: [&str; 4] = ["pedestrian", "bicyclist", "motorcyclist", "animal"];

/// The `message` of a CPM.
pub(super) fn message(cpm: &CpmV2) -> Value {
    let mut message = Object::new()
        .with("protocol_version", cpm.header.protocol_version.0)
        .with("station_id", cpm.header.station_id.0)
        .with("management_container", management(&cpm.management));
    for container in &cpm.containers {
        message = match container {
            CpmContainer::OriginatingVehicleContainer(vehicle) => message.with(
                "originating_vehicle_container",
                originating_vehicle(vehicle),
            ),
            CpmContainer::OriginatingRsuContainer(rsu) => message.with(
                "originating_rsu_container",
                Value::Array(rsu.map_reference.iter().map(map_reference).collect()),
            ),
            CpmContainer::SensorInformationContainer(sensors) => {
                message.with("sensor_information_container", array(&sensors.0, sensor))
            }
            CpmContainer::PerceptionRegionContainer(regions) => {
                message.with("perception_region_container", array(&regions.0, region))
            }
            CpmContainer::PerceivedObjectContainer(objects) => message.with(
                "perceived_object_container",
                array(&objects.perceived_objects.0, perceived_object),
            ),
            CpmContainer::Unknown { .. } => message,
        };
    }
    message.into()
}

fn management(management: &pdu::ManagementContainer) -> Value {
    Object::new()
        .with("reference_time", management.reference_time.0)
        .with(
            "reference_position",
            reference_position(&management.reference_position),
        )
        .maybe(
            "segmentation_info",
            management.segmentation_info.as_ref(),
            |info| {
                Object::new()
                    .with("total_msg_no", info.total_msg_no.0)
                    .with("this_msg_no", info.this_msg_no.0)
            },
        )
        .maybe(
            "message_rate_range",
            management.message_rate_range.as_ref(),
            |range| {
                Object::new()
                    .with("message_rate_min", message_rate(&range.message_rate_min))
                    .with("message_rate_max", message_rate(&range.message_rate_max))
            },
        )
        .into()
}

fn message_rate(rate: &cdd::MessageRateHz) -> Value {
    Object::new()
        .with("mantissa", rate.mantissa)
        .with("exponent", rate.exponent)
        .into()
}

fn reference_position(position: &cdd::ReferencePosition) -> Value {
    reference_position_of!(position).into()
}

fn originating_vehicle(vehicle: &osc::OriginatingVehicleContainer) -> Value {
    Object::new()
        .with(
            "orientation_angle",
            measured(
                vehicle.orientation_angle.value.0,
                vehicle.orientation_angle.confidence.0,
            ),
        )
        .maybe("pitch_angle", vehicle.pitch_angle.as_ref(), cartesian_angle)
        .maybe("roll_angle", vehicle.roll_angle.as_ref(), cartesian_angle)
        .maybe(
            "trailer_data_set",
            vehicle.trailer_data_set.as_ref(),
            |trailers| array(&trailers.0, trailer),
        )
        .into()
}

fn trailer(trailer: &cdd::TrailerData) -> Value {
    Object::new()
        .with("ref_point_id", trailer.ref_point_id.0)
        .with("hitch_point_offset", trailer.hitch_point_offset.0)
        .with("hitch_angle", cartesian_angle(&trailer.hitch_angle))
        .maybe("front_overhang", trailer.front_overhang.as_ref(), |l| l.0)
        .maybe("rear_overhang", trailer.rear_overhang.as_ref(), |l| l.0)
        .maybe("trailer_width", trailer.trailer_width.as_ref(), |w| w.0)
        .into()
}

fn cartesian_angle(angle: &cdd::CartesianAngle) -> Value {
    measured(angle.value.0, angle.confidence.0)
}

fn map_reference(reference: &cdd::MapReference) -> Value {
    let (alternative, region, id) = match reference {
        cdd::MapReference::roadsegment(segment) => ("road_segment", &segment.region, segment.id.0),
        cdd::MapReference::intersection(crossing) => {
            ("intersection", &crossing.region, crossing.id.0)
        }
    };
    choice(
        alternative,
        Object::new()
            .with("id", id)
            .maybe("region", region.as_ref(), |r| r.0),
    )
}

fn sensor(sensor: &sic::SensorInformation) -> Value {
    Object::new()
        .with("sensor_id", sensor.sensor_id.0)
        .with("sensor_type", sensor.sensor_type.0)
        .maybe(
            "perception_region_shape",
            sensor.perception_region_shape.as_ref(),
            shape,
        )
        .maybe(
            "perception_region_confidence",
            sensor.perception_region_confidence.as_ref(),
            |c| c.0,
        )
        .with("shadowing_applies", sensor.shadowing_applies)
        .into()
}

fn region(region: &prc::PerceptionRegion) -> Value {
    Object::new()
        .with("measurement_delta_time", region.measurement_delta_time.0)
        .with(
            "perception_region_confidence",
            region.perception_region_confidence.0,
        )
        .with(
            "perception_region_shape",
            shape(&region.perception_region_shape),
        )
        .with("shadowing_applies", region.shadowing_applies)
        .maybe("sensor_id_list", region.sensor_id_list.as_ref(), |ids| {
            array(&ids.0, |id| id.0.into())
        })
        .maybe(
            "perceived_object_ids",
            region.perceived_object_ids.as_ref(),
            |ids| array(&ids.0, |id| id.0.into()),
        )
        .into()
}

fn point(point: &cdd::CartesianPosition3d) -> Value {
    Object::new()
        .with("x_coordinate", point.x_coordinate.0)
        .with("y_coordinate", point.y_coordinate.0)
        .maybe("z_coordinate", point.z_coordinate.as_ref(), |z| z.0)
        .into()
}

fn shape(shape: &cdd::Shape) -> Value {
    use cdd::Shape;
    match shape {
        Shape::rectangular(rectangle) => choice(
            "rectangular",
            Object::new()
                .maybe("center_point", rectangle.center_point.as_ref(), point)
                .with("semi_length", rectangle.semi_length.0)
                .with("semi_breadth", rectangle.semi_breadth.0)
                .maybe("orientation", rectangle.orientation.as_ref(), |o| o.0)
                .maybe("height", rectangle.height.as_ref(), |h| h.0),
        ),
        Shape::circular(circle) => choice(
            "circular",
            Object::new()
                .maybe(
                    "shape_reference_point",
                    circle.shape_reference_point.as_ref(),
                    point,
                )
                .with("radius", circle.radius.0)
                .maybe("height", circle.height.as_ref(), |h| h.0),
        ),
        Shape::polygonal(polygon) => choice(
            "polygonal",
            Object::new()
                .maybe(
                    "shape_reference_point",
                    polygon.shape_reference_point.as_ref(),
                    point,
                )
                .with("polygon", array(&polygon.polygon.0, point))
                .maybe("height", polygon.height.as_ref(), |h| h.0),
        ),
        Shape::elliptical(ellipse) => choice(
            "elliptical",
            Object::new()
                .maybe(
                    "shape_reference_point",
                    ellipse.shape_reference_point.as_ref(),
                    point,
                )
                .with("semi_major_axis_length", ellipse.semi_major_axis_length.0)
                .with("semi_minor_axis_length", ellipse.semi_minor_axis_length.0)
                .maybe("orientation", ellipse.orientation.as_ref(), |o| o.0)
                .maybe("height", ellipse.height.as_ref(), |h| h.0),
        ),
        Shape::radial(radial) => choice(
            "radial",
            Object::new()
                .maybe(
                    "shape_reference_point",
                    radial.shape_reference_point.as_ref(),
                    point,
                )
                .with("range", radial.range.0)
                .with(
                    "stationary_horizontal_opening_angle_start",
                    radial.stationary_horizontal_opening_angle_start.0,
                )
                .with(
                    "stationary_horizontal_opening_angle_end",
                    radial.stationary_horizontal_opening_angle_end.0,
                )
                .maybe(
                    "vertical_opening_angle_start",
                    radial.vertical_opening_angle_start.as_ref(),
                    |a| a.0,
                )
                .maybe(
                    "vertical_opening_angle_end",
                    radial.vertical_opening_angle_end.as_ref(),
                    |a| a.0,
                ),
        ),
        Shape::radialShapes(shapes) => choice(
            "radial_shapes",
            Object::new()
                .with("ref_point_id", shapes.ref_point_id.0)
                .with("x_coordinate", shapes.x_coordinate.0)
                .with("y_coordinate", shapes.y_coordinate.0)
                .maybe("z_coordinate", shapes.z_coordinate.as_ref(), |z| z.0)
                .with(
                    "radial_shapes_list",
                    array(&shapes.radial_shapes_list.0, radial_details),
                ),
        ),
    }
}

fn radial_details(details: &cdd::RadialShapeDetails) -> Value {
    Object::new()
        .with("range", details.range.0)
        .with(
            "stationary_horizontal_opening_angle_start",
            details.horizontal_opening_angle_start.0,
        )
        .with(
            "stationary_horizontal_opening_angle_end",
            details.horizontal_opening_angle_end.0,
        )
        .maybe(
            "vertical_opening_angle_start",
            details.vertical_opening_angle_start.as_ref(),
            |a| a.0,
        )
        .maybe(
            "vertical_opening_angle_end",
            details.vertical_opening_angle_end.as_ref(),
            |a| a.0,
        )
        .into()
}

fn perceived_object(object: &cdd::PerceivedObject) -> Value {
    Object::new()
        .maybe("object_id", object.object_id.as_ref(), |id| id.0)
        .with("measurement_delta_time", object.measurement_delta_time.0)
        .with("position", position(&object.position))
        .maybe("velocity", object.velocity.as_ref(), velocity)
        .maybe("acceleration", object.acceleration.as_ref(), acceleration)
        .maybe("angles", object.angles.as_ref(), |angles| {
            Object::new()
                .with("z_angle", cartesian_angle(&angles.z_angle))
                .maybe("y_angle", angles.y_angle.as_ref(), cartesian_angle)
                .maybe("x_angle", angles.x_angle.as_ref(), cartesian_angle)
        })
        .maybe(
            "z_angular_velocity",
            object.z_angular_velocity.as_ref(),
            |rate| measured(rate.value.0, rate.confidence as u8),
        )
        .maybe(
            "lower_triangular_correlation_matrices",
            object.lower_triangular_correlation_matrices.as_ref(),
            |matrices| array(&matrices.0, correlation),
        )
        .maybe(
            "object_dimension_z",
            object.object_dimension_z.as_ref(),
            dimension,
        )
        .maybe(
            "object_dimension_y",
            object.object_dimension_y.as_ref(),
            dimension,
        )
        .maybe(
            "object_dimension_x",
            object.object_dimension_x.as_ref(),
            dimension,
        )
        .maybe("object_age", object.object_age.as_ref(), |age| age.0)
        .maybe(
            "object_perception_quality",
            object.object_perception_quality.as_ref(),
            |quality| quality.0,
        )
        .maybe("sensor_id_list", object.sensor_id_list.as_ref(), |ids| {
            array(&ids.0, |id| id.0.into())
        })
        .maybe(
            "classification",
            object.classification.as_ref(),
            |classes| array(&classes.0, classification),
        )
        .maybe("map_position", object.map_position.as_ref(), map_position)
        .into()
}

fn position(position: &cdd::CartesianPosition3dWithConfidence) -> Value {
    let coordinate =
        |c: &cdd::CartesianCoordinateWithConfidence| measured(c.value.0, c.confidence.0);
    Object::new()
        .with("x_coordinate", coordinate(&position.x_coordinate))
        .with("y_coordinate", coordinate(&position.y_coordinate))
        .maybe("z_coordinate", position.z_coordinate.as_ref(), coordinate)
        .into()
}

fn component(component: &cdd::VelocityComponent) -> Value {
    measured(component.value.0, component.confidence.0)
}

fn velocity(velocity: &cdd::Velocity3dWithConfidence) -> Value {
    match velocity {
        cdd::Velocity3dWithConfidence::polarVelocity(polar) => choice(
            "polar_velocity",
            Object::new()
                .with(
                    "velocity_magnitude",
                    measured(
                        polar.velocity_magnitude.speed_value.0,
                        polar.velocity_magnitude.speed_confidence.0,
                    ),
                )
                .with(
                    "velocity_direction",
                    cartesian_angle(&polar.velocity_direction),
                )
                .maybe("z_velocity", polar.z_velocity.as_ref(), component),
        ),
        cdd::Velocity3dWithConfidence::cartesianVelocity(cartesian) => choice(
            "cartesian_velocity",
            Object::new()
                .with("x_velocity", component(&cartesian.x_velocity))
                .with("y_velocity", component(&cartesian.y_velocity))
                .maybe("z_velocity", cartesian.z_velocity.as_ref(), component),
        ),
    }
}

fn acceleration_component(component: &cdd::AccelerationComponent) -> Value {
    measured(component.value.0, component.confidence.0)
}

fn acceleration(acceleration: &cdd::Acceleration3dWithConfidence) -> Value {
    match acceleration {
        cdd::Acceleration3dWithConfidence::polarAcceleration(polar) => choice(
            "polar_acceleration",
            Object::new()
                .with(
                    "acceleration_magnitude",
                    measured(
                        polar.acceleration_magnitude.acceleration_magnitude_value.0,
                        polar.acceleration_magnitude.acceleration_confidence.0,
                    ),
                )
                .with(
                    "acceleration_direction",
                    cartesian_angle(&polar.acceleration_direction),
                )
                .maybe(
                    "z_acceleration",
                    polar.z_acceleration.as_ref(),
                    acceleration_component,
                ),
        ),
        cdd::Acceleration3dWithConfidence::cartesianAcceleration(cartesian) => choice(
            "cartesian_acceleration",
            Object::new()
                .with(
                    "x_acceleration",
                    acceleration_component(&cartesian.x_acceleration),
                )
                .with(
                    "y_acceleration",
                    acceleration_component(&cartesian.y_acceleration),
                )
                .maybe(
                    "z_acceleration",
                    cartesian.z_acceleration.as_ref(),
                    acceleration_component,
                ),
        ),
    }
}

fn correlation(matrix: &cdd::LowerTriangularPositiveSemidefiniteMatrix) -> Value {
    Object::new()
        .with(
            "components_included_in_the_matrix",
            named_bits(
                &matrix.components_included_inthe_matrix.0,
                &MATRIX_COMPONENTS,
            ),
        )
        .with(
            "matrix",
            array(&matrix.matrix.0, |column| {
                array(&column.0, |cell| cell.0.into())
            }),
        )
        .into()
}

fn dimension(dimension: &cdd::ObjectDimension) -> Value {
    measured(dimension.value.0, dimension.confidence.0)
}

fn classification(class: &cdd::ObjectClassWithConfidence) -> Value {
    use cdd::{ObjectClass, VruProfileAndSubprofile as Vru};
    let object_class = match &class.object_class {
        ObjectClass::vehicleSubClass(vehicle) => choice("vehicle", vehicle.0),
        ObjectClass::vruSubClass(vru) => choice(
            "vru",
            match vru {
                Vru::pedestrian(profile) => choice("pedestrian", *profile as u8),
                Vru::bicyclistAndLightVruVehicle(profile) => {
                    choice("bicyclist_and_light_vru_vehicle", *profile as u8)
                }
                Vru::motorcyclist(profile) => choice("motorcylist", *profile as u8),
                Vru::animal(profile) => choice("animal", *profile as u8),
            },
        ),
        ObjectClass::groupSubClass(group) => choice(
            "group",
            Object::new()
                .maybe(
                    "cluster_bounding_box_shape",
                    group.cluster_bounding_box_shape.as_ref(),
                    shape,
                )
                .with("cluster_cardinality_size", group.cluster_cardinality_size.0)
                .maybe("cluster_id", group.cluster_id.as_ref(), |id| id.0)
                .maybe(
                    "cluster_profiles",
                    group.cluster_profiles.as_ref(),
                    |profiles| named_bits(&profiles.0, &CLUSTER_PROFILES),
                ),
        ),
        ObjectClass::otherSubClass(other) => choice("other", other.0),
    };
    Object::new()
        .with("object_class", object_class)
        .with("confidence", class.confidence.0)
        .into()
}

fn map_position(position: &cdd::MapPosition) -> Value {
    Object::new()
        .maybe(
            "map_reference",
            position.map_reference.as_ref(),
            map_reference,
        )
        .maybe("lane_id", position.lane_id.as_ref(), |id| id.0)
        .maybe("connection_id", position.connection_id.as_ref(), |id| id.0)
        .maybe(
            "longitudinal_lane_position",
            position.longitudinal_lane_position.as_ref(),
            |lane| {
                measured(
                    lane.longitudinal_lane_position_value.0,
                    lane.longitudinal_lane_position_confidence.0,
                )
            },
        )
        .into()
}
