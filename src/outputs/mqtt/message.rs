//! The uplink's JSON, in its-client's envelope (`message_type`, `source_uuid`, `timestamp`,
//! `version`, `message`): one fused road user, with what a receiver needs to place it (the
//! ENU origin its sets are expressed at and the position of its occupancy centre;
//! `docs/mqtt-fused.schema.json`), or one received CAM in its-client's CAM schema 2.4.0, as
//! its `asn1/uper` message format (the CAM's own bytes, in base64).

use base64::Engine;
use serde::Serialize;
use serde_json::value::RawValue;
use v2xgw_frames::geodesy::{Geodetic, LocalTangentFrame};

use crate::pipeline::clock::unix_ms_from_its_ms;
use crate::pipeline::publish::FusedObject;
use crate::pipeline::RelayedCam;

/// `message_type` and the topic's type level of fused road users.
pub const FUSED_MESSAGE_TYPE: &str = "fused";

/// Version of the fused envelope's format (`docs/mqtt-fused.schema.json`).
pub const FUSED_VERSION: &str = "1.0.0";

/// One fused road user as published.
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
    /// The fused road user, the very text of its NDJSON line
    /// (`docs/fused-object.schema.json`).
    pub message: &'a RawValue,
}

impl<'a> FusedEnvelope<'a> {
    /// The envelope of `object`, whose JSON is `json`, from `source_uuid`, its sets in
    /// `frame`.
    pub fn new(
        object: &FusedObject,
        json: &'a RawValue,
        source_uuid: &'a str,
        frame: &LocalTangentFrame,
    ) -> Self {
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
            message: json,
        }
    }
}

/// `message_type` and the topic's type level of relayed CAMs.
pub const CAM_MESSAGE_TYPE: &str = "cam";

/// The its-client CAM schema version the envelope follows.
const CAM_SCHEMA_VERSION: &str = "2.4.0";

/// One received CAM in its-client's envelope.
#[derive(Debug, Serialize)]
pub struct CamEnvelope {
    /// Always [`CAM_MESSAGE_TYPE`].
    pub message_type: &'static str,
    /// Always `asn1/uper`: the CAM as it was received.
    pub message_format: &'static str,
    /// `<client_id>_<station id>`: the gateway that relayed it and the station that sent it.
    pub source_uuid: String,
    /// Generation time of the CAM, Unix ms.
    pub timestamp: i64,
    /// Always [`CAM_SCHEMA_VERSION`].
    pub version: &'static str,
    /// The PDU.
    pub message: UperPayload,
}

/// its-client's `asn1/uper` message: the standard's version and the bytes in base64.
#[derive(Debug, Serialize)]
pub struct UperPayload {
    /// The CAM standard the PDU's protocol version names.
    pub version: &'static str,
    /// The UPER bytes, base64 (RFC 4648, with padding).
    pub payload: String,
}

impl CamEnvelope {
    /// The envelope of `cam` relayed by `client_id`.
    pub fn new(cam: &RelayedCam, client_id: &str) -> Self {
        // ItsPduHeader protocolVersion: 1 for EN 302 637-2 v1.3.x, 2 since v1.4.1.
        let version = match cam.pdu.first() {
            Some(1) => "ETSI EN 302 637-2 v1.3.2",
            _ => "ETSI EN 302 637-2 v1.4.1",
        };
        Self {
            message_type: CAM_MESSAGE_TYPE,
            message_format: "asn1/uper",
            source_uuid: format!("{client_id}_{}", cam.station_id),
            timestamp: unix_ms_from_its_ms(cam.generated_its_ms),
            version: CAM_SCHEMA_VERSION,
            message: UperPayload {
                version,
                payload: base64::engine::general_purpose::STANDARD.encode(&cam.pdu),
            },
        }
    }
}
