//! Bad input: every kind of malformed PDU gives its own typed error, never a panic.

mod common;

use proptest::prelude::*;
use v2xgw_codec::header::port;
use v2xgw_codec::{decode, decode_with_port, DecodeError, MessageType};

/// Reads `width` bits at bit `offset` (MSB first).
fn get_bits(bytes: &[u8], offset: usize, width: usize) -> u64 {
    (offset..offset + width).fold(0, |acc, bit| {
        (acc << 1) | u64::from(bytes[bit / 8] >> (7 - bit % 8) & 1)
    })
}

/// Writes `value` into `width` bits at bit `offset` (MSB first).
fn set_bits(bytes: &mut [u8], offset: usize, width: usize, value: u64) {
    for i in 0..width {
        let bit = offset + i;
        let mask = 1u8 << (7 - bit % 8);
        if value >> (width - 1 - i) & 1 == 1 {
            bytes[bit / 8] |= mask;
        } else {
            bytes[bit / 8] &= !mask;
        }
    }
}

/// Our fixtures (every message type and optional container), by name.
fn fixtures() -> Vec<(String, Vec<u8>)> {
    let dir =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/facilities");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "hex"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let bytes = hex::decode(std::fs::read_to_string(&p).unwrap().trim()).unwrap();
            (p.file_stem().unwrap().to_string_lossy().into_owned(), bytes)
        })
        .collect()
}

#[test]
fn every_truncation_of_every_fixture_is_a_truncation_error() {
    let mut messages = fixtures();
    for name in ["cam", "cpm1", "cpm2"] {
        messages.extend(common::bench_message(name).map(|bytes| (format!("bench {name}"), bytes)));
    }
    assert!(messages.len() >= 11);
    for (name, bytes) in &messages {
        assert!(decode(bytes).is_ok(), "{name}");
        for len in 0..bytes.len() {
            let err = decode(&bytes[..len]).expect_err("a truncated PDU must not decode");
            assert_eq!(err.kind(), "truncated", "{name} cut at {len}: {err}");
        }
    }
}

#[test]
fn a_cut_inside_the_header_names_the_header() {
    assert_eq!(
        decode(&[2, 2, 0]),
        Err(DecodeError::HeaderTruncated { present: 3 })
    );
}

#[test]
fn truncation_names_the_field_where_data_ran_out() {
    let Some(bytes) = common::bench_message("cam") else {
        return;
    };
    let err = decode(&bytes[..12]).unwrap_err();
    let DecodeError::Truncated { message, field, .. } = &err else {
        panic!("{err:?}");
    };
    assert_eq!(*message, MessageType::Cam);
    assert!(field.starts_with("cam.camParameters"), "{field}");
}

#[test]
fn trailing_garbage_is_its_own_error() {
    let Some(mut bytes) = common::bench_message("cam") else {
        return;
    };
    let len = bytes.len();
    bytes.extend_from_slice(&[0xde, 0xad]);
    assert_eq!(
        decode(&bytes),
        Err(DecodeError::TrailingBytes {
            message: MessageType::Cam,
            pdu_len: len,
            count: 2
        })
    );
}

#[test]
fn wrong_versions_and_unknown_messages_are_named() {
    let Some(mut bytes) = common::bench_message("cam") else {
        return;
    };
    bytes[0] = 3;
    assert!(matches!(
        decode(&bytes),
        Err(DecodeError::UnsupportedVersion {
            message: MessageType::Cam,
            protocol_version: 3,
            ..
        })
    ));
    bytes[0] = 2;
    bytes[1] = 4; // SPATEM
    assert_eq!(
        decode(&bytes),
        Err(DecodeError::UnknownMessage {
            protocol_version: 2,
            message_id: 4
        })
    );
}

#[test]
fn a_btp_port_that_disagrees_with_the_header_is_a_port_mismatch() {
    let Some(bytes) = common::bench_message("cam") else {
        return;
    };
    assert_eq!(
        decode_with_port(&bytes, Some(port::CPM)),
        Err(DecodeError::PortMismatch {
            port: port::CPM,
            port_message: MessageType::CpmV1,
            message: MessageType::Cam
        })
    );
    // A port this codec does not assign (e.g. a private one) is no hint at all.
    assert!(decode_with_port(&bytes, Some(40_000)).is_ok());
}

#[test]
fn an_out_of_range_value_names_its_field() {
    let Some(mut bytes) = common::bench_message("cam") else {
        return;
    };
    // UPER layout of the CAM up to semiMajorOrientation (HeadingValue 0..3601, 12 bits):
    // ItsPduHeader 48 bits, generationDeltaTime 16, CamParameters extension bit and two
    // presence bits 3, BasicContainer extension bit 1, stationType 8, latitude 31,
    // longitude 32, semiMajorConfidence 12, semiMinorConfidence 12 -> offset 163.
    const ORIENTATION_BIT: usize = 163;
    assert_eq!(
        get_bits(&bytes, ORIENTATION_BIT, 12),
        900,
        "the bench CAM's value"
    );
    set_bits(&mut bytes, ORIENTATION_BIT, 12, 4000);
    let err = decode(&bytes).unwrap_err();
    let DecodeError::OutOfRange { message, field, .. } = &err else {
        panic!("{err:?}");
    };
    assert_eq!(*message, MessageType::Cam);
    assert_eq!(
        field,
        "cam.camParameters.basicContainer.referencePosition.positionConfidenceEllipse.semiMajorOrientation"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Arbitrary bytes never panic the decoder.
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = decode(&bytes);
    }

    /// Arbitrary bytes behind a valid header of each message never panic the decoder.
    #[test]
    fn random_bodies_behind_valid_headers_never_panic(
        header in prop_oneof![Just([2u8, 2]), Just([2, 1]), Just([1, 14]), Just([2, 14])],
        body in proptest::collection::vec(any::<u8>(), 0..400),
    ) {
        let mut bytes = vec![header[0], header[1], 0, 0, 0, 7];
        bytes.extend_from_slice(&body);
        let _ = decode(&bytes);
    }
}

/// Inputs cargo-fuzz found (`tests/data/fuzz-regressions/`): DENM traces whose extensible
/// pathDeltaTime carries an extension value of hundreds of bits. They decoded, but no JSON
/// (JER) can hold such an integer; they are now out of range, naming the field.
#[test]
fn fuzz_regressions_are_typed_errors() {
    let dir =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz-regressions");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "hex") {
            continue;
        }
        let bytes = hex::decode(std::fs::read_to_string(&path).unwrap().trim()).unwrap();
        let err = decode(&bytes).unwrap_err();
        let DecodeError::OutOfRange { message, field, .. } = &err else {
            panic!("{}: {err:?}", path.display());
        };
        assert_eq!(*message, MessageType::Denm);
        assert!(field.ends_with("pathDeltaTime"), "{field}");
        count += 1;
    }
    assert_eq!(count, 2);
}

/// A message whose header announces another edition (or none) is not encoded: `decode` would
/// not read the bytes back as it (found by the `json_encode` fuzz target: a CAM of
/// protocolVersion 4 encoded, and its bytes did not decode).
#[test]
fn a_header_that_announces_another_message_is_not_encoded() {
    let decoded: Vec<_> = fixtures()
        .into_iter()
        .map(|(name, bytes)| (name, decode(&bytes).expect("a fixture decodes")))
        .collect();
    for (name, message) in &decoded {
        let mut relabelled = message.clone();
        match &mut relabelled {
            v2xgw_codec::ItsMessage::Cam(cam) => cam.header.protocol_version = 4,
            v2xgw_codec::ItsMessage::Denm(denm) => denm.header.protocol_version = 1,
            v2xgw_codec::ItsMessage::CpmV1(cpm) => cpm.header.protocol_version = 2,
            v2xgw_codec::ItsMessage::CpmV2(cpm) => cpm.header.protocol_version.0 = 1,
        }
        let error = v2xgw_codec::encode(&relabelled).expect_err(name);
        assert_eq!(error.message, message.message_type(), "{name}");
        assert!(
            error.detail.contains("does not announce"),
            "{name}: {error}"
        );
        // The message as decoded still encodes to bytes that decode to it.
        let bytes = v2xgw_codec::encode(message).expect(name);
        assert_eq!(&decode(&bytes).expect(name), message, "{name}");
    }
    assert!(decoded.len() >= 4);
}
