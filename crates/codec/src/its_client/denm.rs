//! DENM EN 302 637-3 V1.3.1 in its-client's DENM schema 2.3.0.
//!
//! The schema follows TS 103 831 V2.2.1, whose names v2xgw uses for the V1.3.1 fields:
//! `relevanceDistance` is `awareness_distance`, `relevanceTrafficDirection` is
//! `traffic_direction`, `eventHistory` is `situation.event_zone`, `traces` are
//! `location.detection_zones_to_event_position` (each path as `{"path": [...]}`), a cause code
//! is `{cause, subcause}`; BIT STRINGs are integers (bit n of the ASN.1 is 2^n).
//!
//! Left out, as the schema has no place for them: `alacarte.impactReduction` and
//! `alacarte.externalTemperature`; the inner hard shoulder's status (the schema has one
//! `hard_shoulder_status`, which carries the outer one: the hard shoulder in the usual sense);
//! and `roadWorks.recommendedPath`, whose points are absolute positions where the schema
//! expects offsets from an unnamed reference (giving them as offsets would be a guess).

use serde_json::Value;

use super::its_v2::{cause_code, delta_position, heading, path_history, reference_position, speed};
use super::json_object::{array, bits_integer, integer, Object};
use crate::asn1::its_v2::denm_pdu_descriptions as pdu;
use crate::asn1::its_v2::its_container as its;

/// The `message` of a DENM.
pub(super) fn message(denm: &pdu::DENM) -> Value {
    let body = &denm.denm;
    Object::new()
        .with("protocol_version", denm.header.protocol_version)
        .with("station_id", denm.header.station_id.0)
        .with("management", management(&body.management))
        .maybe("situation", body.situation.as_ref(), situation)
        .maybe("location", body.location.as_ref(), location)
        .maybe("alacarte", body.alacarte.as_ref(), alacarte)
        .into()
}

fn action_id(action: &its::ActionID) -> Value {
    Object::new()
        .with("originating_station_id", action.originating_station_id.0)
        .with("sequence_number", action.sequence_number.0)
        .into()
}

fn management(management: &pdu::ManagementContainer) -> Value {
    Object::new()
        .with("action_id", action_id(&management.action_id))
        .with("detection_time", management.detection_time.0)
        .with("reference_time", management.reference_time.0)
        .maybe("termination", management.termination, |t| t as u8)
        .with(
            "event_position",
            reference_position(&management.event_position),
        )
        .maybe("awareness_distance", management.relevance_distance, |d| {
            d as u8
        })
        .maybe(
            "traffic_direction",
            management.relevance_traffic_direction,
            |d| d as u8,
        )
        .with("validity_duration", management.validity_duration.0)
        .maybe(
            "transmission_interval",
            management.transmission_interval.as_ref(),
            |t| t.0,
        )
        .with("station_type", management.station_type.0)
        .into()
}

fn situation(situation: &pdu::SituationContainer) -> Value {
    Object::new()
        .with("information_quality", situation.information_quality.0)
        .with("event_type", cause_code(&situation.event_type))
        .maybe("linked_cause", situation.linked_cause.as_ref(), cause_code)
        .maybe("event_zone", situation.event_history.as_ref(), |history| {
            array(&history.0, |point| {
                Object::new()
                    .with("event_position", delta_position(&point.event_position))
                    .maybe("event_delta_time", point.event_delta_time.as_ref(), |t| {
                        integer(&t.0)
                    })
                    .with("information_quality", point.information_quality.0)
                    .into()
            })
        })
        .into()
}

fn location(location: &pdu::LocationContainer) -> Value {
    Object::new()
        .maybe("event_speed", location.event_speed.as_ref(), speed)
        .maybe(
            "event_position_heading",
            location.event_position_heading.as_ref(),
            heading,
        )
        .with(
            "detection_zones_to_event_position",
            array(&location.traces.0, |path| {
                Object::new().with("path", path_history(path)).into()
            }),
        )
        .maybe("road_type", location.road_type, |r| r as u8)
        .into()
}

fn alacarte(alacarte: &pdu::AlacarteContainer) -> Value {
    Object::new()
        .maybe("lane_position", alacarte.lane_position.as_ref(), |l| l.0)
        .maybe("road_works", alacarte.road_works.as_ref(), road_works)
        .maybe("positioning_solution", alacarte.positioning_solution, |p| {
            p as u8
        })
        .maybe(
            "stationary_vehicle",
            alacarte.stationary_vehicle.as_ref(),
            stationary_vehicle,
        )
        .into()
}

fn road_works(works: &pdu::RoadWorksContainerExtended) -> Value {
    Object::new()
        .maybe(
            "light_bar_siren_in_use",
            works.light_bar_siren_in_use.as_ref(),
            |bits| bits_integer(&bits.0),
        )
        .maybe("closed_lanes", works.closed_lanes.as_ref(), |lanes| {
            Object::new()
                .maybe(
                    "hard_shoulder_status",
                    lanes.outerhard_shoulder_status,
                    |s| s as u8,
                )
                .maybe(
                    "driving_lane_status",
                    lanes.driving_lane_status.as_ref(),
                    |bits| bits_integer(&bits.0),
                )
        })
        .maybe("restriction", works.restriction.as_ref(), |types| {
            array(&types.0, |t| t.0.into())
        })
        .maybe("speed_limit", works.speed_limit.as_ref(), |l| l.0)
        .maybe(
            "incident_indication",
            works.incident_indication.as_ref(),
            cause_code,
        )
        .maybe(
            "starting_point_speed_limit",
            works.starting_point_speed_limit.as_ref(),
            delta_position,
        )
        .maybe("traffic_flow_rule", works.traffic_flow_rule, |r| r as u8)
        .maybe("reference_denms", works.reference_denms.as_ref(), |denms| {
            array(&denms.0, action_id)
        })
        .into()
}

fn stationary_vehicle(vehicle: &pdu::StationaryVehicleContainer) -> Value {
    Object::new()
        .maybe("stationary_since", vehicle.stationary_since, |s| s as u8)
        .maybe(
            "stationary_cause",
            vehicle.stationary_cause.as_ref(),
            cause_code,
        )
        .maybe(
            "carrying_dangerous_goods",
            vehicle.carrying_dangerous_goods.as_ref(),
            |goods| {
                Object::new()
                    .with("dangerous_goods_type", goods.dangerous_goods_type as u8)
                    .with("un_number", goods.un_number)
                    .with("elevated_temperature", goods.elevated_temperature)
                    .with("tunnels_restricted", goods.tunnels_restricted)
                    .with("limited_quantity", goods.limited_quantity)
                    .maybe(
                        "emergency_action_code",
                        goods.emergency_action_code.as_ref(),
                        |code| code.to_string(),
                    )
                    .maybe("phone_number", goods.phone_number.as_ref(), |phone| {
                        String::from_utf8_lossy(phone.0.as_bytes()).into_owned()
                    })
                    .maybe("company_name", goods.company_name.clone(), |name| name)
            },
        )
        .maybe(
            "number_of_occupants",
            vehicle.number_of_occupants.as_ref(),
            |n| n.0,
        )
        .maybe(
            "vehicle_identification",
            vehicle.vehicle_identification.as_ref(),
            |identity| {
                Object::new()
                    .maybe("w_m_inumber", identity.w_minumber.as_ref(), |w| {
                        w.0.to_string()
                    })
                    .maybe("v_d_s", identity.v_ds.as_ref(), |v| v.0.to_string())
            },
        )
        .maybe(
            "energy_storage_type",
            vehicle.energy_storage_type.as_ref(),
            |bits| bits_integer(&bits.0),
        )
        .into()
}
