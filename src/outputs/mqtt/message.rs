//! The uplink's JSON, in its-client's envelope (`message_type`, `source_uuid`, `timestamp`,
//! `version`, `message`): one fused road user, with what a receiver needs to place it (the
//! ENU origin its sets are expressed at and the position of its occupancy centre;
//! `docs/mqtt-fused.schema.json`), or one received CAM, CPM or DENM in its-client's schemas
//! (CAM 2.4.0 as the CAM's own bytes or as JSON, CPM 2.1.1 and DENM 2.3.0 as JSON:
//! `v2xgw_codec::its_client`).

use base64::Engine;
use serde::Serialize;
use v2xgw_codec::its_client::{message_type, to_its_client, Unsupported, CAM_SCHEMA_VERSION};
use v2xgw_codec::ItsMessage;
use v2xgw_frames::geodesy::{Geodetic, LocalTangentFrame};

use crate::pipeline::clock::unix_ms_from_its_ms;
use crate::pipeline::publish::FusedObject;
use crate::pipeline::Relayed;

/// `message_type` and the topic's type level of fused road users.
pub const FUSED_MESSAGE_TYPE: &str = "fused";

/// Version of the fused envelope's format (`docs/mqtt-fused.schema.json`).
pub const FUSED_VERSION: &str = "1.0.0";

/// One fused road user as published: these fields, then `message`, the very text of the
/// object's NDJSON line (`docs/fused-object.schema.json`; [`FusedEnvelope::json`]).
#[derive(Debug, Serialize)]
pub struct FusedEnvelope<'a> {
    /// Always [`FUSED_MESSAGE_TYPE`].
    pub message_type: &'static str,
    /// The gateway's client id.
    pub source_uuid: &'a str,
    /// Time of validity of the sets, Unix ms.
    pub timestamp: i64,
    /// Always [`FUSED_VERSION`].
    pub version: &'static str,
    /// Origin of the ENU frame of `message`'s `_enu` sets.
    pub origin: Geodetic,
    /// The centre of the occupancy set, on the origin's tangent plane.
    pub position: Geodetic,
}

impl<'a> FusedEnvelope<'a> {
    /// The envelope of `object` from `source_uuid`, its sets in `frame`.
    pub fn new(object: &FusedObject, source_uuid: &'a str, frame: &LocalTangentFrame) -> Self {
        let centre = &object.occupancy_enu.centre;
        let east_north_up = nalgebra::Vector3::new(
            centre.first().copied().unwrap_or_default(),
            centre.get(1).copied().unwrap_or_default(),
            0.0,
        );
        Self {
            message_type: FUSED_MESSAGE_TYPE,
            source_uuid,
            timestamp: unix_ms_from_its_ms(object.time_its_ms),
            version: FUSED_VERSION,
            origin: frame.origin(),
            position: frame.geodetic_from_enu(&east_north_up),
        }
    }

    /// The envelope's JSON with `message_json`, the object's own JSON
    /// ([`crate::outputs::object_json`]), as its last member `message`: the object is
    /// serialised once for every output, and its text is not parsed again to be embedded.
    pub fn json(&self, message_json: &str) -> String {
        let mut json = crate::outputs::json_text(self);
        // A struct serialises as one JSON object: its closing brace ends the text.
        json.pop();
        json.push_str(",\"message\":");
        json.push_str(message_json);
        json.push('}');
        json
    }
}

/// The its-client `message_format` of a relayed CAM (`[outputs.mqtt] cam_format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CamFormat {
    /// `asn1/uper`: the CAM's own bytes, base64.
    Uper,
    /// `json/raw`: its-client's JSON of the CAM.
    Json,
}

impl CamFormat {
    /// The format a `cam_format` setting names (validated: anything but `json/raw` is UPER).
    pub fn from_setting(setting: &str) -> Self {
        if setting == "json/raw" {
            Self::Json
        } else {
            Self::Uper
        }
    }
}

/// One received CAM, CPM or DENM in its-client's envelope.
#[derive(Debug, Serialize)]
pub struct RelayEnvelope {
    /// `cam`, `cpm` or `denm`: also the topic's type level.
    pub message_type: &'static str,
    /// A CAM's `asn1/uper` or `json/raw` (its-client's CPM and DENM envelopes have no such
    /// member: their message is always JSON).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message_format: Option<&'static str>,
    /// `<client_id>_<station id>`: the gateway that relayed it and the station that sent it.
    pub source_uuid: String,
    /// Generation time (a CPM's and DENM's reference time), Unix ms.
    pub timestamp: i64,
    /// The its-client schema version the envelope follows.
    pub version: &'static str,
    /// The message.
    pub message: RelayedMessage,
}

/// An envelope's `message`.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum RelayedMessage {
    /// its-client's `asn1/uper` form.
    Uper(UperPayload),
    /// its-client's JSON.
    Json(serde_json::Value),
}

/// its-client's `asn1/uper` message: the standard's version and the bytes in base64.
#[derive(Debug, Serialize)]
pub struct UperPayload {
    /// The CAM standard the PDU's protocol version names.
    pub version: &'static str,
    /// The UPER bytes, base64 (RFC 4648, with padding).
    pub payload: String,
}

impl RelayEnvelope {
    /// The envelope of `relayed` relayed by `client_id`, a CAM in `cam_format`; an error for
    /// a message its-client has no schema for (a CPM of TR 103 562).
    pub fn new(
        relayed: &Relayed,
        client_id: &str,
        cam_format: CamFormat,
    ) -> Result<Self, Unsupported> {
        let source_uuid = format!("{client_id}_{}", relayed.station_id);
        let timestamp = unix_ms_from_its_ms(relayed.generated_its_ms);
        if cam_format == CamFormat::Uper && matches!(relayed.message, ItsMessage::Cam(_)) {
            // ItsPduHeader protocolVersion: 1 for EN 302 637-2 v1.3.x, 2 since v1.4.1.
            let version = match relayed.pdu.first() {
                Some(1) => "ETSI EN 302 637-2 v1.3.2",
                _ => "ETSI EN 302 637-2 v1.4.1",
            };
            return Ok(Self {
                message_type: message_type(&relayed.message),
                message_format: Some("asn1/uper"),
                source_uuid,
                timestamp,
                version: CAM_SCHEMA_VERSION,
                message: RelayedMessage::Uper(UperPayload {
                    version,
                    payload: base64::engine::general_purpose::STANDARD.encode(&relayed.pdu),
                }),
            });
        }
        let its_client = to_its_client(&relayed.message)?;
        Ok(Self {
            message_type: its_client.message_type,
            message_format: matches!(relayed.message, ItsMessage::Cam(_)).then_some("json/raw"),
            source_uuid,
            timestamp,
            version: its_client.version,
            message: RelayedMessage::Json(its_client.message),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fixture `name` of `fixtures/facilities/` as the pipeline relays it.
    fn relayed(name: &str) -> Relayed {
        let path = format!(
            "{}/fixtures/facilities/{name}.hex",
            env!("CARGO_MANIFEST_DIR")
        );
        let pdu = hex::decode(std::fs::read_to_string(path).expect("fixture").trim()).expect("hex");
        let message = v2xgw_codec::decode(&pdu).expect("decodes");
        Relayed {
            station_id: message.station_id(),
            generated_its_ms: 662_774_400_500.0,
            position_deg: Some((59.17, 18.06)),
            pdu,
            message,
        }
    }

    fn envelope(name: &str, format: CamFormat) -> serde_json::Value {
        let envelope = RelayEnvelope::new(&relayed(name), "truck-1001", format).expect("relayed");
        serde_json::from_str(&crate::outputs::json_text(&envelope)).expect("JSON")
    }

    #[test]
    fn each_message_gets_its_client_s_envelope_members_for_its_type() {
        let uper = envelope("cam_full", CamFormat::Uper);
        assert_eq!(uper["message_format"], "asn1/uper");
        assert_eq!(uper["version"], CAM_SCHEMA_VERSION);
        assert_eq!(uper["message"]["version"], "ETSI EN 302 637-2 v1.4.1");
        let json = envelope("cam_full", CamFormat::Json);
        assert_eq!(json["message_format"], "json/raw");
        assert_eq!(json["message"]["station_id"], 1001);
        for (name, message_type, version) in [
            ("cpm2_full", "cpm", "2.1.1"),
            ("denm_full", "denm", "2.3.0"),
        ] {
            let envelope = envelope(name, CamFormat::Uper);
            assert_eq!(envelope["message_type"], message_type, "{name}");
            assert_eq!(envelope["version"], version, "{name}");
            // its-client's CPM and DENM envelopes take no member they do not define.
            assert!(envelope.get("message_format").is_none(), "{name}");
            let station = relayed(name).station_id;
            assert_eq!(envelope["source_uuid"], format!("truck-1001_{station}"));
            assert_eq!(
                envelope["timestamp"],
                unix_ms_from_its_ms(662_774_400_500.0),
                "{name}"
            );
        }
    }

    #[test]
    fn a_cpm_of_tr_103_562_is_not_relayed() {
        let result = RelayEnvelope::new(&relayed("cpm1_full"), "truck-1001", CamFormat::Json);
        assert!(matches!(result, Err(Unsupported::CpmV1)));
    }
}
