//! Typed errors of the facilities codec.
//!
//! Every error names the layer (always the facilities layer here, with the message type it was
//! decoding), the field path where rasn stopped, and what was wrong. Each failure class is its
//! own variant so callers can count them by kind.

use rasn::error::{DecodeErrorKind, EncodeError as RasnEncodeError};

pub use v2xgw_its::MessageType;

/// Why a facilities PDU could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// Fewer bytes than the 6-byte ItsPduHeader.
    #[error("facilities: truncated ItsPduHeader: {present} of 6 bytes present")]
    HeaderTruncated {
        /// Bytes present.
        present: usize,
    },
    /// The input ended before the PDU did.
    #[error("facilities/{message}: truncated at field `{field}`: {detail}")]
    Truncated {
        /// Message being decoded.
        message: MessageType,
        /// Dotted field path (ASN.1 identifiers) where the data ran out.
        field: String,
        /// rasn's description.
        detail: String,
    },
    /// The PDU decoded, but bytes were left over after it (and its final padding).
    #[error("facilities/{message}: {count} trailing byte(s) after the PDU, which ends at byte {pdu_len}")]
    TrailingBytes {
        /// Message that was decoded.
        message: MessageType,
        /// Length of the PDU proper, in bytes.
        pdu_len: usize,
        /// Number of bytes after it.
        count: usize,
    },
    /// A header value names a message this codec knows, in a version it does not support.
    #[error("facilities: unsupported {message} protocolVersion {protocol_version} ({standard}); supported: {supported}")]
    UnsupportedVersion {
        /// Message type named by messageID.
        message: MessageType,
        /// protocolVersion found in the header.
        protocol_version: u8,
        /// The standard that uses this version.
        standard: &'static str,
        /// The versions this codec decodes.
        supported: &'static str,
    },
    /// The messageID is not a CAM, CPM or DENM.
    #[error("facilities: messageID {message_id} (protocolVersion {protocol_version}) is not a message this codec decodes")]
    UnknownMessage {
        /// protocolVersion found in the header.
        protocol_version: u8,
        /// messageID found in the header.
        message_id: u8,
    },
    /// The BTP destination port and the header name different messages.
    #[error(
        "facilities: BTP port {port} carries {port_message}, but the ItsPduHeader says {message}"
    )]
    PortMismatch {
        /// BTP destination port.
        port: u16,
        /// Message type the port is assigned to (TS 103 248).
        port_message: MessageType,
        /// Message type the header names.
        message: MessageType,
    },
    /// A value lies outside the range, size or set of alternatives the ASN.1 allows.
    #[error("facilities/{message}: out of range at field `{field}`: {detail}")]
    OutOfRange {
        /// Message being decoded.
        message: MessageType,
        /// Dotted field path (ASN.1 identifiers).
        field: String,
        /// What was found and what is allowed.
        detail: String,
    },
    /// Any other violation of the encoding.
    #[error("facilities/{message}: malformed at field `{field}`: {detail}")]
    Malformed {
        /// Message being decoded.
        message: MessageType,
        /// Dotted field path (ASN.1 identifiers).
        field: String,
        /// rasn's description.
        detail: String,
    },
}

impl DecodeError {
    /// A stable, short name of the error's kind, for metrics and summaries.
    pub fn kind(&self) -> &'static str {
        match self {
            DecodeError::HeaderTruncated { .. } | DecodeError::Truncated { .. } => "truncated",
            DecodeError::TrailingBytes { .. } => "trailing_bytes",
            DecodeError::UnsupportedVersion { .. } => "unsupported_version",
            DecodeError::UnknownMessage { .. } => "unknown_message",
            DecodeError::PortMismatch { .. } => "port_mismatch",
            DecodeError::OutOfRange { .. } => "out_of_range",
            DecodeError::Malformed { .. } => "malformed",
        }
    }

    /// Classifies a rasn UPER error, prefixing `outer` (e.g. `payload.cpmContainers[1]`) to its
    /// field path.
    pub(crate) fn from_rasn(
        message: MessageType,
        outer: &str,
        error: &rasn::error::DecodeError,
    ) -> Self {
        let mut path: Vec<String> = Vec::new();
        if !outer.is_empty() {
            path.push(outer.to_owned());
        }
        let mut kind = &*error.kind;
        loop {
            match kind {
                DecodeErrorKind::FieldError { name, nested } => {
                    path.push(asn1_identifier(name));
                    kind = &nested.kind;
                }
                // rasn reports a CHOICE index cut short as this, wrapping the real cause.
                DecodeErrorKind::ChoiceIndexExceedsPlatformWidth { present, .. } => {
                    kind = &present.kind;
                }
                _ => break,
            }
        }
        let field = if path.is_empty() {
            "(top level)".to_owned()
        } else {
            path.join(".")
        };
        let detail = kind.to_string();
        match kind {
            DecodeErrorKind::Incomplete { .. } | DecodeErrorKind::Eof => DecodeError::Truncated {
                message,
                field,
                detail,
            },
            DecodeErrorKind::ValueConstraintNotSatisfied { .. }
            | DecodeErrorKind::SizeConstraintNotSatisfied { .. }
            | DecodeErrorKind::EnumerationIndexNotFound { .. }
            | DecodeErrorKind::ChoiceIndexNotFound { .. }
            | DecodeErrorKind::PermittedAlphabetError { .. }
            | DecodeErrorKind::InnerSubtypeConstraintNotSatisfied { .. }
            | DecodeErrorKind::IntegerOverflow { .. }
            | DecodeErrorKind::IntegerTypeConversionFailed { .. }
            | DecodeErrorKind::ExceedsMaxLength { .. } => DecodeError::OutOfRange {
                message,
                field,
                detail,
            },
            _ => DecodeError::Malformed {
                message,
                field,
                detail,
            },
        }
    }
}

/// The ASN.1 identifier of a field rasn names `Type.rust_field`: the Rust name back in
/// lowerCamelCase (`CamParameters.basic_container` -> `basicContainer`). Identifiers with
/// acronyms come back in camel case (`stationID` -> `stationId`).
fn asn1_identifier(rasn_name: &str) -> String {
    let field = rasn_name.rsplit('.').next().unwrap_or(rasn_name);
    let field = field.strip_prefix("r_").unwrap_or(field);
    let mut out = String::with_capacity(field.len());
    let mut upper = false;
    for c in field.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// Why a message could not be encoded (a value outside its ASN.1 constraints, or a header
/// that announces another message).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("facilities/{message}: cannot encode: {detail}")]
pub struct EncodeError {
    /// Message being encoded.
    pub message: MessageType,
    /// rasn's description naming the constraint, or the header found.
    pub detail: String,
}

impl EncodeError {
    pub(crate) fn from_rasn(message: MessageType, error: &RasnEncodeError) -> Self {
        EncodeError {
            message,
            detail: error.to_string(),
        }
    }
}
