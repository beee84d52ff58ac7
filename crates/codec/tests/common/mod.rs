//! Helpers shared by the codec's integration tests.
#![allow(dead_code)]

mod shared;
pub use shared::*;

/// One row of a `*.extracted-uper.tsv` file.
pub struct TsvRow {
    /// 1-based frame number in the capture.
    pub frame: u32,
    /// "CAM" or "CPM".
    pub message: String,
    /// protocolVersion as the extractor saw it.
    pub protocol_version: u8,
    /// UPER bytes from the ItsPduHeader to the end of the frame.
    pub bytes: Vec<u8>,
}

/// The rows of a `*.extracted-uper.tsv` file under `real-data/vectors/`.
pub fn tsv_rows(name: &str) -> Option<Vec<TsvRow>> {
    let path = shared_file(&format!("real-data/vectors/{name}"))?;
    let text = std::fs::read_to_string(path).expect("readable TSV");
    Some(
        text.lines()
            .filter(|line| !line.starts_with('#') && !line.trim().is_empty())
            .map(|line| {
                let fields: Vec<&str> = line.split('\t').collect();
                TsvRow {
                    frame: fields[0].parse().expect("frame number"),
                    message: fields[1].to_owned(),
                    protocol_version: fields[2].parse().expect("protocolVersion"),
                    bytes: hex::decode(fields[5]).expect("hex PDU"),
                }
            })
            .collect(),
    )
}

/// Decodes `bytes` as `T` with the fast UPER decoder and with rasn's, and panics when the fast
/// one answers something rasn does not (a different value or remainder, or a value where
/// rasn fails). Returns whether the fast decoder decided.
pub fn fast_agrees_as<T: rasn::Decode + PartialEq + std::fmt::Debug>(bytes: &[u8]) -> bool {
    let reference = rasn::uper::decode_with_remainder::<T>(bytes).map(|(v, rest)| (v, rest.len()));
    match v2xgw_codec::uper::decode_fast::<T>(bytes) {
        Ok(fast) => {
            match reference {
                Ok(reference) => assert_eq!(
                    fast,
                    reference,
                    "fast and rasn disagree on {}",
                    hex::encode(bytes)
                ),
                Err(e) => panic!(
                    "fast decoded what rasn rejects ({e}): {}",
                    hex::encode(bytes)
                ),
            }
            true
        }
        Err(_) => false,
    }
}

/// [`fast_agrees_as`] for a facilities PDU, typed by its ItsPduHeader, and for the containers of
/// a CPM v2 (their open types, typed by containerId). Returns whether the fast decoder
/// decided everything; false also for input whose header does not name a message.
pub fn fast_agrees(bytes: &[u8]) -> bool {
    use v2xgw_codec::asn1::cdd_v2::{
        cpm_originating_station_containers as osc, cpm_pdu_descriptions as pdu,
        cpm_perceived_object_container as poc, cpm_perception_region_container as prc,
        cpm_sensor_information_container as sic,
    };
    use v2xgw_codec::asn1::its_v2::{
        cam_pdu_descriptions, cpm_pdu_descriptions, denm_pdu_descriptions,
    };
    use v2xgw_codec::header::PduHeader;
    use v2xgw_codec::MessageType;

    let Ok(message) = PduHeader::peek(bytes).and_then(|h| h.message_type()) else {
        return false;
    };
    match message {
        MessageType::Cam => fast_agrees_as::<cam_pdu_descriptions::CAM>(bytes),
        MessageType::CpmV1 => fast_agrees_as::<cpm_pdu_descriptions::CPM>(bytes),
        MessageType::Denm => fast_agrees_as::<denm_pdu_descriptions::DENM>(bytes),
        MessageType::CpmV2 => {
            if !fast_agrees_as::<pdu::CollectivePerceptionMessage>(bytes) {
                return false;
            }
            let (cpm, _) =
                rasn::uper::decode_with_remainder::<pdu::CollectivePerceptionMessage>(bytes)
                    .unwrap();
            cpm.payload.cpm_containers.0 .0.iter().all(|wrapped| {
                let data = wrapped.container_data.as_bytes();
                match wrapped.container_id.0 {
                    1 => fast_agrees_as::<osc::OriginatingVehicleContainer>(data),
                    2 => fast_agrees_as::<osc::OriginatingRsuContainer>(data),
                    3 => fast_agrees_as::<sic::SensorInformationContainer>(data),
                    4 => fast_agrees_as::<prc::PerceptionRegionContainer>(data),
                    5 => fast_agrees_as::<poc::PerceivedObjectContainer>(data),
                    _ => true,
                }
            })
        }
    }
}
