//! CAM EN 302 637-2 V1.4.1 in its-client's CAM schema 2.4.0 (`message_format` `json/raw`).
//!
//! Beyond the module rules: `camParameters`' containers sit beside `generation_delta_time`;
//! `roadworksSubCauseCode` is `road_works_sub_cause_code` and `inner/outerhardShoulderStatus`
//! `inner/outer_hard_shoulder_status`; a lane closure bit string is `lane_1_closed` (bit 0,
//! the innermost lane) to `lane_13_closed`; an incident's cause code sits under `cc_and_scc`,
//! as the schema (TS 103 900's CauseCodeV2) has it.
//!
//! Where v2xgw's output differs from the schema: `pt_activation_data`, an OCTET STRING, is one
//! character per byte (U+0000 to U+00FF), the only reading that keeps every byte within the
//! schema's length; the schema leaves the encoding open.

use serde_json::Value;

use super::its_v2::{cause_code, heading, path_history, reference_position, speed};
use super::json_object::{array, choice, integer, measured, named_bits, Object};
use crate::asn1::its_v2::cam_pdu_descriptions as pdu;
use crate::asn1::its_v2::its_container as its;

const ACCELERATION_CONTROL: [&str; 7] = [
    "brake_pedal_engaged",
    "gas_pedal_engaged",
    "emergency_brake_engaged",
    "collision_warning_engaged",
    "acc_engaged",
    "cruise_control_engaged",
    "speed_limiter_engaged",
];

const EXTERIOR_LIGHTS: [&str; 8] = [
    "low_beam_headlights_on",
    "high_beam_headlights_on",
    "left_turn_signal_on",
    "right_turn_signal_on",
    "daytime_running_lights_on",
    "reverse_light_on",
    "fog_light_on",
    "parking_lights_on",
];

const SPECIAL_TRANSPORT_TYPE: [&str; 4] = [
    "heavy_load",
    "excess_width",
    "excess_length",
    "excess_height",
];

const LIGHT_BAR_SIREN: [&str; 2] = ["light_bar_activated", "siren_activated"];

const EMERGENCY_PRIORITY: [&str; 2] = [
    "request_for_right_of_way",
    "request_for_free_crossing_at_a_traffic_light",
];

const DRIVING_LANES: [&str; 13] = [
    "lane_1_closed",
    "lane_2_closed",
    "lane_3_closed",
    "lane_4_closed",
    "lane_5_closed",
    "lane_6_closed",
    "lane_7_closed",
    "lane_8_closed",
    "lane_9_closed",
    "lane_10_closed",
    "lane_11_closed",
    "lane_12_closed",
    "lane_13_closed",
];

/// The `message` of a CAM.
pub(super) fn message(cam: &pdu::CAM) -> Value {
    let parameters = &cam.cam.cam_parameters;
    let basic = &parameters.basic_container;
    Object::new()
        .with("protocol_version", cam.header.protocol_version)
        .with("station_id", cam.header.station_id.0)
        .with("generation_delta_time", cam.cam.generation_delta_time.0)
        .with(
            "basic_container",
            Object::new()
                .with("station_type", basic.station_type.0)
                .with(
                    "reference_position",
                    reference_position(&basic.reference_position),
                ),
        )
        .with(
            "high_frequency_container",
            high_frequency(&parameters.high_frequency_container),
        )
        .maybe(
            "low_frequency_container",
            parameters.low_frequency_container.as_ref(),
            |low| {
                let pdu::LowFrequencyContainer::basicVehicleContainerLowFrequency(low) = low;
                choice(
                    "basic_vehicle_container_low_frequency",
                    Object::new()
                        .with("vehicle_role", low.vehicle_role as u8)
                        .with(
                            "exterior_lights",
                            named_bits(&low.exterior_lights.0, &EXTERIOR_LIGHTS),
                        )
                        .with("path_history", path_history(&low.path_history)),
                )
            },
        )
        .maybe(
            "special_vehicle_container",
            parameters.special_vehicle_container.as_ref(),
            special_vehicle,
        )
        .into()
}

fn high_frequency(container: &pdu::HighFrequencyContainer) -> Value {
    match container {
        pdu::HighFrequencyContainer::basicVehicleContainerHighFrequency(vehicle) => choice(
            "basic_vehicle_container_high_frequency",
            basic_vehicle(vehicle),
        ),
        pdu::HighFrequencyContainer::rsuContainerHighFrequency(rsu) => choice(
            "rsu_container_high_frequency",
            Object::new().maybe(
                "protected_communication_zones_rsu",
                rsu.protected_communication_zones_rsu.as_ref(),
                |zones| array(&zones.0, protected_zone),
            ),
        ),
    }
}

fn basic_vehicle(vehicle: &pdu::BasicVehicleContainerHighFrequency) -> Value {
    let acceleration = |value: i16, confidence: u8| measured(value, confidence);
    Object::new()
        .with("heading", heading(&vehicle.heading))
        .with("speed", speed(&vehicle.speed))
        .with("drive_direction", vehicle.drive_direction as u8)
        .with(
            "vehicle_length",
            measured(
                vehicle.vehicle_length.vehicle_length_value.0,
                vehicle.vehicle_length.vehicle_length_confidence_indication as u8,
            ),
        )
        .with("vehicle_width", vehicle.vehicle_width.0)
        .with(
            "longitudinal_acceleration",
            acceleration(
                vehicle
                    .longitudinal_acceleration
                    .longitudinal_acceleration_value
                    .0,
                vehicle
                    .longitudinal_acceleration
                    .longitudinal_acceleration_confidence
                    .0,
            ),
        )
        .with(
            "curvature",
            measured(
                vehicle.curvature.curvature_value.0,
                vehicle.curvature.curvature_confidence as u8,
            ),
        )
        .with(
            "curvature_calculation_mode",
            vehicle.curvature_calculation_mode as u8,
        )
        .with(
            "yaw_rate",
            measured(
                vehicle.yaw_rate.yaw_rate_value.0,
                vehicle.yaw_rate.yaw_rate_confidence as u8,
            ),
        )
        .maybe(
            "acceleration_control",
            vehicle.acceleration_control.as_ref(),
            |bits| named_bits(&bits.0, &ACCELERATION_CONTROL),
        )
        .maybe("lane_position", vehicle.lane_position.as_ref(), |l| l.0)
        .maybe(
            "steering_wheel_angle",
            vehicle.steering_wheel_angle.as_ref(),
            |angle| {
                measured(
                    angle.steering_wheel_angle_value.0,
                    angle.steering_wheel_angle_confidence.0,
                )
            },
        )
        .maybe(
            "lateral_acceleration",
            vehicle.lateral_acceleration.as_ref(),
            |a| {
                acceleration(
                    a.lateral_acceleration_value.0,
                    a.lateral_acceleration_confidence.0,
                )
            },
        )
        .maybe(
            "vertical_acceleration",
            vehicle.vertical_acceleration.as_ref(),
            |a| {
                acceleration(
                    a.vertical_acceleration_value.0,
                    a.vertical_acceleration_confidence.0,
                )
            },
        )
        .maybe(
            "performance_class",
            vehicle.performance_class.as_ref(),
            |p| p.0,
        )
        .maybe(
            "cen_dsrc_tolling_zone",
            vehicle.cen_dsrc_tolling_zone.as_ref(),
            |zone| {
                Object::new()
                    .with("protected_zone_latitude", zone.protected_zone_latitude.0)
                    .with("protected_zone_longitude", zone.protected_zone_longitude.0)
                    .maybe(
                        "cen_dsrc_tolling_zone_id",
                        zone.cen_dsrc_tolling_zone_id.as_ref(),
                        |id| id.0 .0,
                    )
            },
        )
        .into()
}

fn protected_zone(zone: &its::ProtectedCommunicationZone) -> Value {
    Object::new()
        .with("protected_zone_type", zone.protected_zone_type as u8)
        .maybe("expiry_time", zone.expiry_time.as_ref(), |t| t.0)
        .with("protected_zone_latitude", zone.protected_zone_latitude.0)
        .with("protected_zone_longitude", zone.protected_zone_longitude.0)
        .maybe(
            "protected_zone_radius",
            zone.protected_zone_radius.as_ref(),
            |r| integer(&r.0),
        )
        .maybe("protected_zone_id", zone.protected_zone_id.as_ref(), |id| {
            id.0
        })
        .into()
}

fn light_bar_siren(bits: &its::LightBarSirenInUse) -> Value {
    named_bits(&bits.0, &LIGHT_BAR_SIREN)
}

fn incident(cause: &its::CauseCode) -> Value {
    choice("cc_and_scc", cause_code(cause))
}

fn special_vehicle(container: &pdu::SpecialVehicleContainer) -> Value {
    use pdu::SpecialVehicleContainer as Special;
    match container {
        Special::publicTransportContainer(transport) => choice(
            "public_transport_container",
            Object::new()
                .with("embarkation_status", transport.embarkation_status.0)
                .maybe(
                    "pt_activation",
                    transport.pt_activation.as_ref(),
                    |activation| {
                        Object::new()
                            .with("pt_activation_type", activation.pt_activation_type.0)
                            .with(
                                "pt_activation_data",
                                activation
                                    .pt_activation_data
                                    .0
                                    .iter()
                                    .map(|&byte| char::from(byte))
                                    .collect::<String>(),
                            )
                    },
                ),
        ),
        Special::specialTransportContainer(transport) => choice(
            "special_transport_container",
            Object::new()
                .with(
                    "special_transport_type",
                    named_bits(&transport.special_transport_type.0, &SPECIAL_TRANSPORT_TYPE),
                )
                .with(
                    "light_bar_siren_in_use",
                    light_bar_siren(&transport.light_bar_siren_in_use),
                ),
        ),
        Special::dangerousGoodsContainer(goods) => choice(
            "dangerous_goods_container",
            Object::new().with("dangerous_goods_basic", goods.dangerous_goods_basic as u8),
        ),
        Special::roadWorksContainerBasic(works) => choice(
            "road_works_container_basic",
            Object::new()
                .maybe(
                    "road_works_sub_cause_code",
                    works.roadworks_sub_cause_code.as_ref(),
                    |c| c.0,
                )
                .with(
                    "light_bar_siren_in_use",
                    light_bar_siren(&works.light_bar_siren_in_use),
                )
                .maybe("closed_lanes", works.closed_lanes.as_ref(), |lanes| {
                    Object::new()
                        .maybe(
                            "inner_hard_shoulder_status",
                            lanes.innerhard_shoulder_status,
                            |s| s as u8,
                        )
                        .maybe(
                            "outer_hard_shoulder_status",
                            lanes.outerhard_shoulder_status,
                            |s| s as u8,
                        )
                        .maybe(
                            "driving_lane_status",
                            lanes.driving_lane_status.as_ref(),
                            |bits| named_bits(&bits.0, &DRIVING_LANES),
                        )
                }),
        ),
        Special::rescueContainer(rescue) => choice(
            "rescue_container",
            Object::new().with(
                "light_bar_siren_in_use",
                light_bar_siren(&rescue.light_bar_siren_in_use),
            ),
        ),
        Special::emergencyContainer(emergency) => choice(
            "emergency_container",
            Object::new()
                .with(
                    "light_bar_siren_in_use",
                    light_bar_siren(&emergency.light_bar_siren_in_use),
                )
                .maybe(
                    "incident_indication",
                    emergency.incident_indication.as_ref(),
                    incident,
                )
                .maybe(
                    "emergency_priority",
                    emergency.emergency_priority.as_ref(),
                    |bits| named_bits(&bits.0, &EMERGENCY_PRIORITY),
                ),
        ),
        Special::safetyCarContainer(car) => choice(
            "safety_car_container",
            Object::new()
                .with(
                    "light_bar_siren_in_use",
                    light_bar_siren(&car.light_bar_siren_in_use),
                )
                .maybe(
                    "incident_indication",
                    car.incident_indication.as_ref(),
                    incident,
                )
                .maybe("traffic_rule", car.traffic_rule, |r| r as u8)
                .maybe("speed_limit", car.speed_limit.as_ref(), |l| l.0),
        ),
    }
}
