//! Property tests: random valid messages of each type survive encode -> decode and
//! encode -> JSON -> decode unchanged, and any bit-flipped fixture that still decodes
//! re-encodes canonically. The fast UPER decoder decides every random message, and every
//! flipped one exactly as rasn does.
//!
//! Random messages start from our asn1tools fixtures (so every optional container is in play)
//! and draw the fields the gateway relies on across their whole ranges, drop optional parts at
//! random, and reorder and resize the lists.

mod common;

use std::path::PathBuf;

use proptest::prelude::*;
use proptest::sample::subsequence;
use v2xgw_codec::cpm_v2::CpmContainer;
use v2xgw_codec::{decode, encode, json, ItsMessage};

fn fixture(name: &str) -> ItsMessage {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/facilities")
        .join(format!("{name}.hex"));
    decode(&hex::decode(std::fs::read_to_string(path).unwrap().trim()).unwrap()).unwrap()
}

/// Asserts the two round trips a user relies on.
fn assert_round_trips(message: &ItsMessage) -> Result<(), TestCaseError> {
    let bytes = encode(message).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let decoded = decode(&bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(&decoded, message);
    prop_assert!(common::fast_agrees(&bytes), "left to rasn");
    let text = json::to_string(message).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let from_json = json::from_str(&text).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(&from_json, message);
    prop_assert_eq!(encode(&from_json).unwrap(), bytes);
    Ok(())
}

/// Header and reference-position fields every message has.
#[derive(Debug, Clone)]
struct Common {
    station_id: u32,
    delta_time_ms: u16,
    latitude: i32,
    longitude: i32,
    altitude: i32,
    semi_major: u16,
    semi_minor: u16,
    orientation: u16,
}

fn common() -> impl Strategy<Value = Common> {
    (
        any::<u32>(),
        any::<u16>(),
        -900_000_000..=900_000_001i32,
        -1_800_000_000..=1_800_000_001i32,
        -100_000..=800_001i32,
        0..=4095u16,
        0..=4095u16,
        0..=3601u16,
    )
        .prop_map(
            |(
                station_id,
                delta_time_ms,
                latitude,
                longitude,
                altitude,
                semi_major,
                semi_minor,
                orientation,
            )| Common {
                station_id,
                delta_time_ms,
                latitude,
                longitude,
                altitude,
                semi_major,
                semi_minor,
                orientation,
            },
        )
}

/// Sets the reference position fields of an ITS-Container v2 or CDD v2 position.
macro_rules! set_position {
    ($position:expr, $c:expr) => {{
        let position = &mut $position;
        position.latitude.0 = $c.latitude;
        position.longitude.0 = $c.longitude;
        position.altitude.altitude_value.0 = $c.altitude;
        position.position_confidence_ellipse.semi_major_confidence.0 = $c.semi_major;
        position.position_confidence_ellipse.semi_minor_confidence.0 = $c.semi_minor;
        position
            .position_confidence_ellipse
            .semi_major_orientation
            .0 = $c.orientation;
    }};
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn random_cams_round_trip(
        c in common(),
        special in 0..5usize,
        keep_low_frequency in any::<bool>(),
        heading in 0..=3601u16,
        speed in 0..=16_383u16,
        length in 1..=1023u16,
        width in 1..=62u8,
    ) {
        let mut message = fixture("cam_full");
        let specials = ["cam_public_transport", "cam_dangerous_goods", "cam_roadworks", "cam_full"];
        let ItsMessage::Cam(cam) = &mut message else { unreachable!() };
        cam.header.station_id.0 = c.station_id;
        cam.cam.generation_delta_time.0 = c.delta_time_ms;
        let parameters = &mut cam.cam.cam_parameters;
        set_position!(parameters.basic_container.reference_position, c);
        parameters.special_vehicle_container = specials.get(special).and_then(|name| match fixture(name) {
            ItsMessage::Cam(other) => other.cam.cam_parameters.special_vehicle_container,
            _ => None,
        });
        if !keep_low_frequency {
            parameters.low_frequency_container = None;
        }
        use v2xgw_codec::asn1::its_v2::cam_pdu_descriptions::HighFrequencyContainer;
        if let HighFrequencyContainer::basicVehicleContainerHighFrequency(hf) = &mut parameters.high_frequency_container {
            hf.heading.heading_value.0 = heading;
            hf.speed.speed_value.0 = speed;
            hf.vehicle_length.vehicle_length_value.0 = length;
            hf.vehicle_width.0 = width;
        }
        assert_round_trips(&message)?;
    }

    #[test]
    fn random_cpm_v1s_round_trip(
        c in common(),
        objects in subsequence((0..9usize).collect::<Vec<_>>(), 1..=9),
        distances in proptest::collection::vec((-132_768..=132_767i32, -132_768..=132_767i32), 9),
        speeds in proptest::collection::vec((-16_383..=16_383i16, -16_383..=16_383i16), 9),
        drop_optional in proptest::collection::vec(any::<bool>(), 9),
        keep_sensors in any::<bool>(),
        keep_free_space in any::<bool>(),
    ) {
        let mut message = fixture("cpm1_full");
        let ItsMessage::CpmV1(cpm) = &mut message else { unreachable!() };
        cpm.header.station_id.0 = c.station_id;
        cpm.cpm.generation_delta_time.0 = c.delta_time_ms;
        let parameters = &mut cpm.cpm.cpm_parameters;
        set_position!(parameters.management_container.reference_position, c);
        if !keep_sensors {
            parameters.sensor_information_container = None;
        }
        if !keep_free_space {
            parameters.free_space_addendum_container = None;
        }
        let all = parameters.perceived_object_container.take().unwrap().0;
        let mut chosen: Vec<_> = objects.iter().map(|&i| all[i].clone()).collect();
        for (i, object) in chosen.iter_mut().enumerate() {
            object.x_distance.value.0 = distances[i].0;
            object.y_distance.value.0 = distances[i].1;
            object.x_speed.value.0 = speeds[i].0;
            object.y_speed.value.0 = speeds[i].1;
            if drop_optional[i] {
                object.z_distance = None;
                object.yaw_angle = None;
                object.planar_object_dimension1 = None;
                object.classification = None;
                object.matched_position = None;
            }
        }
        parameters.number_of_perceived_objects.0 = chosen.len() as u8;
        parameters.perceived_object_container =
            Some(v2xgw_codec::asn1::its_v2::cpm_pdu_descriptions::PerceivedObjectContainer(chosen));
        assert_round_trips(&message)?;
    }

    #[test]
    fn random_cpm_v2s_round_trip(
        c in common(),
        reference_time in 0..=4_398_046_511_103u64,
        containers in subsequence((0..4usize).collect::<Vec<_>>(), 1..=4),
        positions in proptest::collection::vec((-131_072..=131_071i32, -131_072..=131_071i32, -2048..=2047i16), 4),
        with_unknown in any::<bool>(),
    ) {
        let mut message = fixture("cpm2_full");
        let ItsMessage::CpmV2(cpm) = &mut message else { unreachable!() };
        cpm.header.station_id.0 = c.station_id;
        cpm.management.reference_time.0 = reference_time;
        set_position!(cpm.management.reference_position, c);
        let all = std::mem::take(&mut cpm.containers);
        cpm.containers = containers.iter().map(|&i| all[i].clone()).collect();
        for container in &mut cpm.containers {
            if let CpmContainer::PerceivedObjectContainer(poc) = container {
                for (object, (x, y, dt)) in poc.perceived_objects.0.iter_mut().zip(&positions) {
                    object.position.x_coordinate.value.0 = *x;
                    object.position.y_coordinate.value.0 = *y;
                    object.measurement_delta_time.0 = *dt;
                }
            }
        }
        if with_unknown {
            cpm.containers.push(CpmContainer::Unknown { container_id: 16, data: vec![0x01, 0x02] });
        }
        assert_round_trips(&message)?;
    }

    #[test]
    fn random_denms_round_trip(
        c in common(),
        detection_time in 0..=4_398_046_511_103u64,
        keep in (any::<bool>(), any::<bool>(), any::<bool>()),
    ) {
        let mut message = fixture("denm_full");
        let ItsMessage::Denm(denm) = &mut message else { unreachable!() };
        denm.header.station_id.0 = c.station_id;
        let d = &mut denm.denm;
        d.management.detection_time.0 = detection_time;
        set_position!(d.management.event_position, c);
        if !keep.0 { d.situation = None; }
        if !keep.1 { d.location = None; }
        if !keep.2 { d.alacarte = None; }
        assert_round_trips(&message)?;
    }

    /// Flip up to 4 bits of any fixture: whatever still decodes is a valid message, and it
    /// must re-encode to bytes that decode to the same value.
    #[test]
    fn bit_flipped_fixtures_that_decode_round_trip(
        which in 0..11usize,
        flips in proptest::collection::vec(any::<usize>(), 1..=4),
    ) {
        let names = [
            "cam_full", "cam_public_transport", "cam_dangerous_goods", "cam_roadworks", "cam_rsu",
            "cam_unavailable", "denm_full", "cpm1_full", "cpm1_rsu", "cpm2_full", "cpm2_rsu",
        ];
        let mut bytes = encode(&fixture(names[which])).unwrap();
        for flip in flips {
            // Keep the header: its fields are free integers, and it selects the message type.
            let bit = 48 + flip % (bytes.len() * 8 - 48);
            bytes[bit / 8] ^= 0x80 >> (bit % 8);
        }
        common::fast_agrees(&bytes);
        if let Ok(message) = decode(&bytes) {
            assert_round_trips(&message)?;
        }
    }
}
