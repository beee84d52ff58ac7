//! its-client's `json/raw` form against its-client's published schemas (`../shared/
//! its-client-schemas/`), made strict: every object of the schema takes no member it does not
//! define, so a misspelt or invented field fails, not only a missing or out-of-range one. Every
//! integer of the message (its JER form) must reappear in the its-client form, so that a field
//! left out fails too. Messages: the bundled fixtures, the benchmark messages and the real
//! traffic of `../shared/real-data/`.

mod common;

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde_json::{json, Value};
use v2xgw_codec::its_client::{to_its_client, Unsupported};
use v2xgw_codec::{decode, decode_prefix, json as jer, ItsMessage};

/// Where v2xgw's output is known to differ from a schema (the codec's `its_client` modules
/// say why): these schema nodes are replaced before validating.
fn patch_known_differences(message_type: &str, schema: &mut Value) {
    match message_type {
        "cpm" => {
            // A correlation matrix is columns of cells (two levels), as in the ASN.1.
            let matrices = &mut schema["properties"]["message"]["properties"]
                ["perceived_object_container"]["items"]["properties"]
                ["lower_triangular_correlation_matrices"]["items"]["properties"]["matrix"];
            matrices["items"]["items"] =
                json!({"type": "integer", "minimum": -100, "maximum": 101});
            // A rectangle's half-length and half-breadth are StandardLength12b (0..4095 cm).
            let rectangle =
                &mut schema["$defs"]["shape"]["properties"]["rectangular"]["properties"];
            for side in ["semi_length", "semi_breadth"] {
                rectangle[side]["maximum"] = json!(4095);
            }
        }
        "cam" => {
            // The schema's key carries two trailing spaces, which no message can match.
            let low = &mut schema["properties"]["message"]["oneOf"][0]["properties"]
                ["low_frequency_container"]["properties"];
            if let Some(container) = low
                .as_object_mut()
                .and_then(|low| low.remove("basic_vehicle_container_low_frequency  "))
            {
                low["basic_vehicle_container_low_frequency"] = container;
            }
        }
        _ => {}
    }
}

/// Sets `additionalProperties: false` on every object schema that lists its properties.
fn make_strict(schema: &mut Value) {
    match schema {
        Value::Object(object) => {
            if object.contains_key("properties") && !object.contains_key("additionalProperties") {
                object.insert("additionalProperties".to_owned(), Value::Bool(false));
            }
            object.values_mut().for_each(make_strict);
        }
        Value::Array(items) => items.iter_mut().for_each(make_strict),
        _ => {}
    }
}

/// The strict validator of `message_type`'s schema, or `None` (said) without `../shared`.
fn validator(message_type: &str) -> Option<jsonschema::Validator> {
    let file = match message_type {
        "cam" => "cam_schema_2-4-0.json",
        "cpm" => "cpm_schema_2-1-1.json",
        _ => "denm_schema_2-3-0.json",
    };
    let path = common::shared_file(&format!("its-client-schemas/{file}"))?;
    let mut schema: Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("schema")).expect("JSON");
    patch_known_differences(message_type, &mut schema);
    make_strict(&mut schema);
    Some(jsonschema::validator_for(&schema).expect("a valid JSON Schema"))
}

/// The envelope its-client's schemas describe, around `message`.
fn envelope(message: &ItsMessage) -> Value {
    let its_client = to_its_client(message).expect("an its-client form");
    let mut envelope = json!({
        "message_type": its_client.message_type,
        "source_uuid": "v2xgw_test",
        "timestamp": 1_766_361_600_000u64,
        "version": its_client.version,
        "message": its_client.message,
    });
    if its_client.message_type == "cam" {
        envelope["message_format"] = json!("json/raw");
    }
    envelope
}

/// Counts of every integer in `value`.
fn integers(value: &Value, counts: &mut BTreeMap<i64, usize>) {
    match value {
        Value::Number(n) => {
            if let Some(n) = n.as_i64() {
                *counts.entry(n).or_default() += 1;
            }
        }
        Value::Array(items) => items.iter().for_each(|v| integers(v, counts)),
        // JER's BIT STRING: `{"value": hex, "length": bits}`, whose length is no field.
        Value::Object(members) if members.get("value").is_some_and(Value::is_string) => {}
        Value::Object(members) => members.values().for_each(|v| integers(v, counts)),
        _ => {}
    }
}

/// The integers of the JER form that the its-client form lacks, beyond the ones it leaves out
/// by design (the header's messageId, the CPM's object counts, what the DENM schema lacks).
fn integers_left_out(message: &ItsMessage, its_client: &Value) -> Vec<i64> {
    let mut jer_form = jer::to_value(message).expect("JER");
    let mut dropped_by_design = vec![jer_form["header"]["messageId"].take()];
    dropped_by_design.push(jer_form["header"]["messageID"].take());
    // What the DENM schema has no place for (the codec's `its_client::denm` says so).
    let alacarte = &mut jer_form["denm"]["alacarte"];
    for field in ["impactReduction", "externalTemperature"] {
        dropped_by_design.push(alacarte[field].take());
    }
    dropped_by_design.push(alacarte["roadWorks"]["recommendedPath"].take());
    if let ItsMessage::CpmV2(cpm) = message {
        for container in &cpm.containers {
            use v2xgw_codec::cpm_v2::CpmContainer;
            match container {
                CpmContainer::PerceivedObjectContainer(objects) => {
                    dropped_by_design.push(json!(objects.number_of_perceived_objects.0));
                }
                CpmContainer::PerceptionRegionContainer(regions) => {
                    for region in &regions.0 {
                        if let Some(n) = &region.number_of_perceived_objects {
                            dropped_by_design.push(json!(n.0));
                        }
                    }
                }
                _ => {}
            }
        }
        // containerId: the member's name says it.
        for container in &cpm.containers {
            dropped_by_design.push(json!(container.container_id()));
        }
    }
    let (mut expected, mut found, mut dropped) = Default::default();
    integers(&jer_form, &mut expected);
    integers(its_client, &mut found);
    integers(&Value::Array(dropped_by_design), &mut dropped);
    expected
        .into_iter()
        .filter_map(|(n, count)| {
            let have = found.get(&n).copied().unwrap_or(0) + dropped.get(&n).copied().unwrap_or(0);
            (have < count).then_some(n)
        })
        .collect()
}

/// Every message the tests have: the fixtures, the benchmark messages, real traffic.
fn messages() -> Vec<(String, ItsMessage)> {
    let mut messages = Vec::new();
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/facilities");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("fixtures")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "hex"))
        .collect();
    files.sort();
    for path in files {
        let bytes = hex::decode(std::fs::read_to_string(&path).expect("hex").trim()).expect("hex");
        let name = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        messages.push((name, decode(&bytes).expect("a fixture decodes")));
    }
    for name in ["cam", "cpm1", "cpm2"] {
        if let Some(bytes) = common::bench_message(name) {
            messages.push((format!("bench {name}"), decode(&bytes).expect("decodes")));
        }
    }
    if let Some(path) = common::shared_file(
        "real-data/vectors/alexvoronov-geonetworking_CoopItsTest_cam_denm_v1.hex",
    ) {
        let text = std::fs::read_to_string(path).expect("vectors");
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let fields: Vec<&str> = line.split_whitespace().collect();
            let Some(bytes) = fields.last().and_then(|h| hex::decode(h).ok()) else {
                continue;
            };
            if let Ok(message) = decode(&bytes) {
                messages.push((format!("GCDC vector {}", fields[0]), message));
            }
        }
    }
    for tsv in [
        "ms-van3t_sample_trace.extracted-uper.tsv",
        "boslx-scapy-etsi-its_CAM_Recording.extracted-uper.tsv",
    ] {
        // A row's bytes run to the end of the frame (a signed packet's trailer included).
        for row in common::tsv_rows(tsv).unwrap_or_default() {
            let (message, _) = decode_prefix(&row.bytes, None).expect("a real message decodes");
            messages.push((format!("{tsv} frame {}", row.frame), message));
        }
    }
    messages
}

#[test]
fn every_message_fits_its_client_schema_strictly_and_keeps_every_number() {
    let mut validators = BTreeMap::new();
    let mut checked = BTreeMap::<String, usize>::new();
    for (name, message) in messages() {
        if matches!(message, ItsMessage::CpmV1(_)) {
            assert_eq!(to_its_client(&message), Err(Unsupported::CpmV1), "{name}");
            continue;
        }
        let envelope = envelope(&message);
        let message_type = envelope["message_type"].as_str().expect("type").to_owned();
        let left_out = integers_left_out(&message, &envelope["message"]);
        assert!(left_out.is_empty(), "{name}: numbers left out {left_out:?}");
        let Some(validator) = validators
            .entry(message_type.clone())
            .or_insert_with(|| validator(&message_type))
        else {
            continue;
        };
        let errors: Vec<String> = validator
            .iter_errors(&envelope)
            .map(|e| format!("{} at {}", e, e.instance_path()))
            .collect();
        assert!(
            errors.is_empty(),
            "{name}: {errors:#?}\n{}",
            serde_json::to_string_pretty(&envelope).expect("JSON")
        );
        *checked.entry(message_type).or_default() += 1;
    }
    println!("checked against the strict schemas: {checked:?}");
}

/// The fixture `name` (`fixtures/facilities/<name>.hex`), decoded.
fn fixture(name: &str) -> ItsMessage {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../fixtures/facilities/{name}.hex"));
    let bytes = hex::decode(std::fs::read_to_string(path).expect("hex").trim()).expect("hex");
    decode(&bytes).expect("decodes")
}

/// The its-client form of the fixture `name`.
fn fixture_form(name: &str) -> Value {
    to_its_client(&fixture(name))
        .expect("an its-client form")
        .message
}

/// Asserts `form`'s values at the JSON pointers of `expected`.
fn assert_values(name: &str, form: &Value, expected: &[(&str, Value)]) {
    for (pointer, value) in expected {
        assert_eq!(form.pointer(pointer), Some(value), "{name}: {pointer}");
    }
}

/// Values read off the fixtures' ASN.1 (ENUMERATED numbers, named bits, CHOICE names), not
/// off the converter.
#[test]
fn fixtures_have_the_values_the_standards_give() {
    let hf = "/high_frequency_container/basic_vehicle_container_high_frequency";
    let lf = "/low_frequency_container/basic_vehicle_container_low_frequency";
    let special = "/special_vehicle_container/emergency_container";
    assert_values(
        "cam_full",
        &fixture_form("cam_full"),
        &[
            ("/protocol_version", json!(2)),
            ("/station_id", json!(1001)),
            ("/generation_delta_time", json!(12345)),
            // AltitudeConfidence alt-001-00 is 6.
            (
                "/basic_container/reference_position/altitude/confidence",
                json!(6),
            ),
            (
                "/basic_container/reference_position/position_confidence_ellipse/semi_major",
                json!(500),
            ),
            (
                &format!("{hf}/heading"),
                json!({"value": 900, "confidence": 10}),
            ),
            // CurvatureConfidence onePerMeter-0-01 is 4; YawRateConfidence degSec-001-00 is 3.
            (&format!("{hf}/curvature/confidence"), json!(4)),
            (&format!("{hf}/yaw_rate/confidence"), json!(3)),
            // AccelerationControl '88'H: bits 0 and 4.
            (
                &format!("{hf}/acceleration_control/brake_pedal_engaged"),
                json!(true),
            ),
            (
                &format!("{hf}/acceleration_control/acc_engaged"),
                json!(true),
            ),
            (
                &format!("{hf}/acceleration_control/gas_pedal_engaged"),
                json!(false),
            ),
            // ExteriorLights 'A0'H: bits 0 and 2; VehicleRole emergency is 6.
            (
                &format!("{lf}/exterior_lights/low_beam_headlights_on"),
                json!(true),
            ),
            (
                &format!("{lf}/exterior_lights/left_turn_signal_on"),
                json!(true),
            ),
            (
                &format!("{lf}/exterior_lights/high_beam_headlights_on"),
                json!(false),
            ),
            (&format!("{lf}/vehicle_role"), json!(6)),
            (
                &format!("{lf}/path_history/1/path_position/delta_latitude"),
                json!(-2000),
            ),
            (
                &format!("{special}/incident_indication/cc_and_scc"),
                json!({"cause": 2, "subcause": 1}),
            ),
        ],
    );
    let object = "/perceived_object_container/0";
    assert_values(
        "cpm2_full",
        &fixture_form("cpm2_full"),
        &[
            ("/management_container/reference_time", json!(662_774_442_000u64)),
            ("/management_container/segmentation_info", json!({"total_msg_no": 3, "this_msg_no": 2})),
            ("/originating_vehicle_container/orientation_angle", json!({"value": 1350, "confidence": 20})),
            ("/sensor_information_container/0/perception_region_shape/radial/range", json!(2000)),
            (&format!("{object}/position/x_coordinate"), json!({"value": 1500, "confidence": 50})),
            (&format!("{object}/velocity/cartesian_velocity/y_velocity/value"), json!(-50)),
            (&format!("{object}/classification/0/object_class"), json!({"vehicle": 0})),
            (&format!("{object}/map_position/map_reference/intersection"), json!({"id": 1234, "region": 7})),
            (&format!("{object}/lower_triangular_correlation_matrices/0/matrix"), json!([[30, -20], [10]])),
            (&format!("{object}/lower_triangular_correlation_matrices/0/components_included_in_the_matrix/x_velocity_or_velocity_magnitude"), json!(true)),
            (&format!("{object}/lower_triangular_correlation_matrices/0/components_included_in_the_matrix/z_position"), json!(false)),
        ],
    );
    let works = "/alacarte/road_works";
    let vehicle = "/alacarte/stationary_vehicle";
    assert_values(
        "denm_full",
        &fixture_form("denm_full"),
        &[
            ("/management/action_id", json!({"originating_station_id": 2002, "sequence_number": 7})),
            ("/management/validity_duration", json!(120)),
            ("/situation/event_type", json!({"cause": 94, "subcause": 2})),
            ("/situation/event_zone/1/event_position/delta_longitude", json!(600)),
            ("/location/detection_zones_to_event_position/1/path/0/path_position/delta_longitude", json!(-1500)),
            // RoadType nonUrban-WithStructuralSeparationToOppositeLanes is 3.
            ("/location/road_type", json!(3)),
            // PositioningSolutionType dGNSSplusDR is 4.
            ("/alacarte/positioning_solution", json!(4)),
            // LightBarSirenInUse '40'H: bit 1 (siren) only, so 2^1.
            (&format!("{works}/light_bar_siren_in_use"), json!(2)),
            // DrivingLaneStatus '001'B: bit 2, so 2^2; the outer hard shoulder is closed (1).
            (&format!("{works}/closed_lanes"), json!({"driving_lane_status": 4, "hard_shoulder_status": 1})),
            // TrafficRule passToLeft is 3.
            (&format!("{works}/traffic_flow_rule"), json!(3)),
            // EnergyStorageType '08'H of 7 bits: bit 4 (diesel), so 2^4.
            (&format!("{vehicle}/energy_storage_type"), json!(16)),
            // StationarySince lessThan15Minutes is 2; DangerousGoodsBasic flammableLiquids is 9.
            (&format!("{vehicle}/stationary_since"), json!(2)),
            (&format!("{vehicle}/carrying_dangerous_goods/dangerous_goods_type"), json!(9)),
            (&format!("{vehicle}/carrying_dangerous_goods/company_name"), json!("\u{c5}keri AB")),
            (&format!("{vehicle}/vehicle_identification"), json!({"w_m_inumber": "YV1", "v_d_s": "CZ59H4"})),
        ],
    );
}

/// The strict schemas reject a member they do not define, anywhere in the message, which the
/// published ones (strict only at the top) let through.
#[test]
fn strict_schemas_reject_an_invented_member() {
    let Some(strict) = validator("cam") else {
        return;
    };
    let mut envelope = envelope(&fixture("cam_full"));
    assert!(strict.is_valid(&envelope));
    envelope["message"]["high_frequency_container"]["basic_vehicle_container_high_frequency"]
        ["yaw_rate"]["yaw_rate_confidence"] = json!(3);
    assert!(!strict.is_valid(&envelope), "an invented member passed");
    let path = common::shared_file("its-client-schemas/cam_schema_2-4-0.json").expect("schema");
    let published: Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("schema")).expect("JSON");
    assert!(jsonschema::validator_for(&published)
        .expect("schema")
        .is_valid(&envelope));
}
