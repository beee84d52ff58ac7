//! Orange its-client's (IoT3) `json/raw` form of decoded messages: CAM (its-client schema
//! 2.4.0), CPM TS 103 324 (2.1.1) and DENM (2.3.0), the JSON that its-client's SDKs exchange
//! over MQTT.
//!
//! its-client publishes schemas and SDK models, not a converter from UPER, so the rules below
//! are read off the schemas and the SDKs' models:
//! - field names are the ASN.1 identifiers in snake_case; a `{xValue, xConfidence}` pair is
//!   `{value, confidence}`; the ItsPduHeader becomes `protocol_version` and `station_id` beside
//!   the message's own fields (messageId is dropped: `message_type` names the message);
//! - a CHOICE is an object with one member, named after the alternative; SEQUENCE OF is an
//!   array; ENUMERATED values are their declared numbers; every number stays in ETSI's raw
//!   units (0.1 degree, cm, 0.01 m/s, ...), as in the PDU;
//! - a BIT STRING is an object with one boolean per named bit (CAM, CPM) or, in DENM 2.3.0, the
//!   integer whose bit n is ASN.1 bit n.
//!
//! Where a schema cannot hold a message as sent, the message's module says what v2xgw emits.

mod cam;
mod cpm;
mod denm;
mod its_v2;
mod json_object;

use serde_json::Value;

use crate::message::ItsMessage;

/// The its-client CAM schema version [`to_its_client`] follows (its `asn1/uper` form too).
pub const CAM_SCHEMA_VERSION: &str = "2.4.0";
/// The its-client CPM schema version [`to_its_client`] follows.
pub const CPM_SCHEMA_VERSION: &str = "2.1.1";
/// The its-client DENM schema version [`to_its_client`] follows.
pub const DENM_SCHEMA_VERSION: &str = "2.3.0";

/// A message in its-client's form: the envelope's `message_type` and `version`, and `message`.
#[derive(Debug, Clone, PartialEq)]
pub struct ItsClientMessage {
    /// `cam`, `cpm` or `denm`: the envelope's `message_type` and the topic's type level.
    pub message_type: &'static str,
    /// The its-client schema version `message` follows.
    pub version: &'static str,
    /// The envelope's `message` member.
    pub message: Value,
}

/// Why a message has no its-client form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Unsupported {
    /// its-client's CPM schema is TS 103 324's; TR 103 562's CPM (v1) has none.
    #[error("its-client has no schema for the CPM of TR 103 562 (CPM v1)")]
    CpmV1,
}

/// The its-client `message_type` of `message` (`cam`, `cpm`, `denm`): its envelope's member
/// and its topic's type level, whatever its form.
pub fn message_type(message: &ItsMessage) -> &'static str {
    match message {
        ItsMessage::Cam(_) => "cam",
        ItsMessage::CpmV1(_) | ItsMessage::CpmV2(_) => "cpm",
        ItsMessage::Denm(_) => "denm",
    }
}

/// The its-client `json/raw` form of `message`.
pub fn to_its_client(message: &ItsMessage) -> Result<ItsClientMessage, Unsupported> {
    let (version, json) = match message {
        ItsMessage::CpmV2(cpm) => (CPM_SCHEMA_VERSION, cpm::message(cpm)),
        ItsMessage::Denm(denm) => (DENM_SCHEMA_VERSION, denm::message(denm)),
        ItsMessage::Cam(cam) => (CAM_SCHEMA_VERSION, cam::message(cam)),
        ItsMessage::CpmV1(_) => return Err(Unsupported::CpmV1),
    };
    Ok(ItsClientMessage {
        message_type: message_type(message),
        version,
        message: json,
    })
}
