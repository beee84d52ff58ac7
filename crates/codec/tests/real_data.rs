//! Real traffic and other projects' vectors from `../shared/real-data` (skipped when absent).

mod common;

use v2xgw_codec::cpm_v2::CpmContainer;
use v2xgw_codec::header::port;
use v2xgw_codec::view::{view, GenerationTime, StationType};
use v2xgw_codec::{decode, decode_prefix, decode_with_port, encode, json, DecodeError, ItsMessage};

#[test]
fn ms_van3t_all_367_cams_and_562_cpms_decode_reencode_and_round_trip_json() {
    let Some(rows) = common::tsv_rows("ms-van3t_sample_trace.extracted-uper.tsv") else {
        return;
    };
    let (mut cams, mut cpms) = (0, 0);
    let (mut vehicle_containers, mut object_containers, mut sensor_containers) = (0, 0, 0);
    for row in &rows {
        let hint = if row.message == "CAM" {
            port::CAM
        } else {
            port::CPM
        };
        let message = decode_with_port(&row.bytes, Some(hint))
            .unwrap_or_else(|e| panic!("frame {}: {e}", row.frame));
        assert_eq!(
            encode(&message).unwrap(),
            row.bytes,
            "frame {} re-encodes",
            row.frame
        );
        let text = json::to_string(&message).unwrap();
        let back = json::from_str(&text).unwrap_or_else(|e| panic!("frame {}: {e}", row.frame));
        assert_eq!(
            encode(&back).unwrap(),
            row.bytes,
            "frame {} via JSON",
            row.frame
        );
        match &message {
            ItsMessage::Cam(_) => cams += 1,
            ItsMessage::CpmV2(cpm) => {
                cpms += 1;
                for container in &cpm.containers {
                    match container {
                        CpmContainer::OriginatingVehicleContainer(_) => vehicle_containers += 1,
                        CpmContainer::PerceivedObjectContainer(_) => object_containers += 1,
                        CpmContainer::SensorInformationContainer(_) => sensor_containers += 1,
                        other => panic!("frame {}: unexpected container {other:?}", row.frame),
                    }
                }
            }
            other => panic!("frame {}: {:?}", row.frame, other.message_type()),
        }
    }
    assert_eq!((cams, cpms), (367, 562));
    // Container counts from real-data/PROVENANCE.md (counted there with asn1tools).
    assert_eq!(
        (vehicle_containers, object_containers, sensor_containers),
        (562, 464, 140)
    );
}

#[test]
fn ms_van3t_first_cpm_has_the_values_asn1tools_reports() {
    let Some(rows) = common::tsv_rows("ms-van3t_sample_trace.extracted-uper.tsv") else {
        return;
    };
    let first = rows.iter().find(|r| r.frame == 1).expect("frame 1");
    let message = decode(&first.bytes).unwrap();
    let si = view(&message);
    assert_eq!(si.station_id, 100);
    // referenceTime 40172 is ms-van3t's simulation clock, not a real TimestampIts.
    assert_eq!(si.time, GenerationTime::TimestampItsMs(40_172));
    assert_eq!(si.reference_position.latitude_deg, Some(45.0147653));
    assert_eq!(si.reference_position.longitude_deg, Some(7.5684908));
    assert_eq!(si.reference_position.altitude_m, None);
    assert_eq!(si.reference_position.semi_major_m, None);
    assert_eq!(si.reference_position.semi_major_orientation_deg, None);
}

#[test]
fn boslx_secured_cams_decode_from_the_signed_payload() {
    let Some(rows) = common::tsv_rows("boslx-scapy-etsi-its_CAM_Recording.extracted-uper.tsv")
    else {
        return;
    };
    assert_eq!(rows.len(), 9);
    for row in &rows {
        // The rows run to the end of the frame: the 1609.2 trailer follows the PDU.
        let (message, pdu_len) = decode_prefix(&row.bytes, Some(port::CAM))
            .unwrap_or_else(|e| panic!("frame {}: {e}", row.frame));
        assert!(pdu_len < row.bytes.len());
        assert!(matches!(
            decode(&row.bytes),
            Err(DecodeError::TrailingBytes { pdu_len: p, .. }) if p == pdu_len
        ));
        assert_eq!(encode(&message).unwrap(), row.bytes[..pdu_len]);
        let si = view(&message);
        assert_eq!(si.station_type, StationType::PassengerCar);
        let lat = si.reference_position.latitude_deg.unwrap();
        let lon = si.reference_position.longitude_deg.unwrap();
        assert!(
            (lat - 48.84).abs() < 0.01 && (lon - 9.16).abs() < 0.01,
            "{lat} {lon}"
        );
    }
}

/// The two CPM v1 vectors of vanetza's tests, with the values its EXPECT_EQ lines assert.
#[test]
fn vanetza_cpm_v1_vectors_decode_to_vanetzas_values() {
    let Some(path) = common::shared_file("real-data/vectors/vanetza_cpm_tr103562_v1.hex") else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    let vectors: Vec<(String, Vec<u8>)> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.split_once(' '))
        .map(|(name, hex)| (name.to_owned(), hex::decode(hex.trim()).unwrap()))
        .collect();
    assert_eq!(vectors.len(), 2);
    for (name, bytes) in &vectors {
        let message = decode_with_port(bytes, Some(port::CPM)).unwrap();
        let ItsMessage::CpmV1(cpm) = &message else {
            panic!("{name}: not CPM v1");
        };
        assert_eq!(cpm.header.protocol_version, 1);
        assert_eq!(cpm.header.message_id, 255);
        assert_eq!(cpm.header.station_id.0, 1337);
        assert_eq!(cpm.cpm.generation_delta_time.0, 42);
        let parameters = &cpm.cpm.cpm_parameters;
        assert_eq!(parameters.number_of_perceived_objects.0, 3);
        assert_eq!(parameters.management_container.station_type.0, 1);
        let position = &parameters.management_container.reference_position;
        assert_eq!(position.latitude.0, 480_000_000);
        assert_eq!(position.longitude.0, 110_000_000);
        assert_eq!(position.altitude.altitude_value.0, 800_001);
        let ellipse = &position.position_confidence_ellipse;
        assert_eq!(
            (
                ellipse.semi_major_confidence.0,
                ellipse.semi_minor_confidence.0,
                ellipse.semi_major_orientation.0
            ),
            (500, 250, 900)
        );
        assert_eq!(
            encode(&message).unwrap(),
            *bytes,
            "{name}: vanetza's round trip"
        );
        let si = view(&message);
        assert_eq!(si.reference_position.latitude_deg, Some(48.0));
        assert_eq!(si.reference_position.altitude_m, None);
        assert_eq!(si.reference_position.semi_major_m, Some(5.0));
        assert_eq!(si.reference_position.semi_major_orientation_deg, Some(90.0));
        if name == "decode_one_perceived_object" {
            let objects = parameters.perceived_object_container.as_ref().unwrap();
            assert_eq!(objects.0.len(), 1);
            let o = &objects.0[0];
            assert_eq!(o.object_id.0, 12);
            assert_eq!(o.time_of_measurement.0, 300);
            assert_eq!(o.object_age.as_ref().unwrap().0, 500);
            assert_eq!(o.object_confidence.0, 20);
            assert_eq!(
                (o.x_distance.value.0, o.x_distance.confidence.0),
                (50_000, 100)
            );
            assert_eq!(
                (o.y_distance.value.0, o.y_distance.confidence.0),
                (25_000, 50)
            );
            assert!(o.z_distance.is_none());
            assert_eq!((o.x_speed.value.0, o.x_speed.confidence.0), (15, 127));
            assert_eq!((o.y_speed.value.0, o.y_speed.confidence.0), (30, 127));
            let object = &si.objects[0];
            assert_eq!(object.x_m.unwrap().value, 500.0);
            assert_eq!(object.x_m.unwrap().confidence, Some(1.0));
            assert_eq!(object.y_m.unwrap().value, 250.0);
            assert_eq!(object.measurement_delta_ms, 300);
        }
    }
}

#[test]
fn cam_protocol_version_1_is_rejected_by_name() {
    let Some(path) = common::shared_file("real-data/vectors/bastibl-its-g5-cam_sample_cam_v1.uper")
    else {
        return;
    };
    let bytes = std::fs::read(path).unwrap();
    let err = decode(&bytes).unwrap_err();
    assert!(
        matches!(
            err,
            DecodeError::UnsupportedVersion {
                protocol_version: 1,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("EN 302 637-2 V1.3.x"), "{err}");
}

#[test]
fn gcdc_version_1_cams_and_denms_are_unsupported_versions() {
    let Some(path) = common::shared_file(
        "real-data/vectors/alexvoronov-geonetworking_CoopItsTest_cam_denm_v1.hex",
    ) else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    let mut count = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let hex = line.split_whitespace().last().unwrap();
        let err = decode(&hex::decode(hex).unwrap()).unwrap_err();
        assert_eq!(err.kind(), "unsupported_version", "{line}: {err}");
        count += 1;
    }
    assert_eq!(count, 10);
}
