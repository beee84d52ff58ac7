//! `ItsMessage`: one decoded facilities PDU, and the `decode`/`encode` entry points.

use crate::asn1::cdd_v2::cpm_pdu_descriptions::CollectivePerceptionMessage;
use crate::asn1::its_v2::{
    cam_pdu_descriptions::CAM, cpm_pdu_descriptions::CPM, denm_pdu_descriptions::DENM,
};
use crate::cpm_v2::CpmV2;
use crate::error::{DecodeError, EncodeError, MessageType};
use crate::header::{port_message, PduHeader};

/// One facilities message, as the generated ASN.1 types (CPM v2 with its containers decoded).
#[derive(Debug, Clone, PartialEq)]
pub enum ItsMessage {
    /// CAM, EN 302 637-2 V1.4.1 (protocolVersion 2).
    Cam(Box<CAM>),
    /// CPM, TR 103 562 V2.1.1 (protocolVersion 1, messageID 14 or the pre-standard 255).
    CpmV1(Box<CPM>),
    /// CPM, TS 103 324 V2.1.1 (protocolVersion 2, messageID 14).
    CpmV2(Box<CpmV2>),
    /// DENM, EN 302 637-3 V1.3.1 (protocolVersion 2).
    Denm(Box<DENM>),
}

impl ItsMessage {
    /// Which message this is.
    pub fn message_type(&self) -> MessageType {
        match self {
            ItsMessage::Cam(_) => MessageType::Cam,
            ItsMessage::CpmV1(_) => MessageType::CpmV1,
            ItsMessage::CpmV2(_) => MessageType::CpmV2,
            ItsMessage::Denm(_) => MessageType::Denm,
        }
    }

    /// The sender's stationID, from the ItsPduHeader.
    pub fn station_id(&self) -> u32 {
        self.pdu_header().station_id
    }

    /// The ItsPduHeader's fields.
    pub fn pdu_header(&self) -> PduHeader {
        let (protocol_version, message_id, station_id) = match self {
            ItsMessage::Cam(cam) => (
                cam.header.protocol_version,
                cam.header.message_id,
                cam.header.station_id.0,
            ),
            ItsMessage::CpmV1(cpm) => (
                cpm.header.protocol_version,
                cpm.header.message_id,
                cpm.header.station_id.0,
            ),
            ItsMessage::CpmV2(cpm) => (
                cpm.header.protocol_version.0,
                cpm.header.message_id.0,
                cpm.header.station_id.0,
            ),
            ItsMessage::Denm(denm) => (
                denm.header.protocol_version,
                denm.header.message_id,
                denm.header.station_id.0,
            ),
        };
        PduHeader {
            protocol_version,
            message_id,
            station_id,
        }
    }
}

/// Decodes one facilities PDU that fills `bytes` exactly.
///
/// Reads the ItsPduHeader first and dispatches on (protocolVersion, messageID). Bytes after the
/// PDU's final padding are an error ([`DecodeError::TrailingBytes`]).
pub fn decode(bytes: &[u8]) -> Result<ItsMessage, DecodeError> {
    decode_with_port(bytes, None)
}

/// Like [`decode`], with the BTP destination port as a hint: a port assigned to CAM, DENM or
/// CPM must agree with the header ([`DecodeError::PortMismatch`]); other ports are ignored.
pub fn decode_with_port(bytes: &[u8], btp_port: Option<u16>) -> Result<ItsMessage, DecodeError> {
    let (message, pdu_len) = decode_prefix(bytes, btp_port)?;
    if pdu_len == bytes.len() {
        Ok(message)
    } else {
        Err(DecodeError::TrailingBytes {
            message: message.message_type(),
            pdu_len,
            count: bytes.len() - pdu_len,
        })
    }
}

/// Decodes the facilities PDU at the start of `bytes` and returns it with its length in bytes,
/// for callers whose buffer holds more than the PDU (e.g. a secured packet's trailer).
pub fn decode_prefix(
    bytes: &[u8],
    btp_port: Option<u16>,
) -> Result<(ItsMessage, usize), DecodeError> {
    let header = PduHeader::peek(bytes)?;
    let message_type = header.message_type()?;
    if let Some(port) = btp_port {
        if let Some(expected) = port_message(port) {
            if !expected.contains(&message_type) {
                return Err(DecodeError::PortMismatch {
                    port,
                    port_message: expected[0],
                    message: message_type,
                });
            }
        }
    }
    let (message, rest) = match message_type {
        MessageType::Cam => uper::<CAM>(message_type, bytes)
            .map(|(cam, rest)| (ItsMessage::Cam(Box::new(cam)), rest))?,
        MessageType::CpmV1 => uper::<CPM>(message_type, bytes)
            .map(|(cpm, rest)| (ItsMessage::CpmV1(Box::new(cpm)), rest))?,
        MessageType::Denm => uper::<DENM>(message_type, bytes)
            .map(|(denm, rest)| (ItsMessage::Denm(Box::new(denm)), rest))?,
        MessageType::CpmV2 => {
            let (cpm, rest) = uper::<CollectivePerceptionMessage>(message_type, bytes)?;
            (
                ItsMessage::CpmV2(Box::new(CpmV2::from_generated(cpm)?)),
                rest,
            )
        }
    };
    crate::integer_range::check(&message)?;
    Ok((message, bytes.len() - rest))
}

/// UPER-decodes a `T` at the start of `bytes`; returns it and the number of bytes left over.
fn uper<T: rasn::Decode + PartialEq + std::fmt::Debug>(
    message: MessageType,
    bytes: &[u8],
) -> Result<(T, usize), DecodeError> {
    crate::uper::decode_with_remainder::<T>(bytes)
        .map_err(|e| DecodeError::from_rasn(message, "", &e))
}

/// Encodes a message to UPER. Fails on values outside their ASN.1 constraints, and on a
/// header that does not announce the message (its protocolVersion and messageID select
/// another edition, or none): [`decode`] would not read the bytes back as it.
pub fn encode(message: &ItsMessage) -> Result<Vec<u8>, EncodeError> {
    let message_type = message.message_type();
    let header = message.pdu_header();
    if header.message_type().ok() != Some(message_type) {
        return Err(EncodeError {
            message: message_type,
            detail: format!(
                "its header (protocolVersion {}, messageID {}) does not announce a {message_type}",
                header.protocol_version, header.message_id
            ),
        });
    }
    let encoded = match message {
        ItsMessage::Cam(cam) => rasn::uper::encode(cam.as_ref()),
        ItsMessage::CpmV1(cpm) => rasn::uper::encode(cpm.as_ref()),
        ItsMessage::Denm(denm) => rasn::uper::encode(denm.as_ref()),
        ItsMessage::CpmV2(cpm) => rasn::uper::encode(&cpm.to_generated()?),
    };
    encoded.map_err(|e| EncodeError::from_rasn(message_type, &e))
}
