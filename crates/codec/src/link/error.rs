//! Typed errors of the link layers: every variant names the layer and the byte offset (from the
//! start of the datagram or captured frame) where the problem was found.

v2xgw_its::named_enum! {
    /// One protocol layer between the UDP datagram (or captured frame) and the facilities PDU.
    pub enum Layer {
        /// Commsignia Capture Protocol record header.
        C2p = "c2p",
        /// Radiotap capture header.
        Radiotap = "radiotap",
        /// IEEE 802.11 MAC header (and FCS).
        Ieee80211 = "ieee80211",
        /// LLC/SNAP header after the 802.11 MAC header.
        LlcSnap = "llc_snap",
        /// Ethernet II header.
        Ethernet = "ethernet",
        /// GeoNetworking basic header.
        GnBasic = "gn_basic",
        /// IEEE 1609.2 / TS 103 097 secured packet envelope.
        GnSecured = "gn_secured",
        /// GeoNetworking common header.
        GnCommon = "gn_common",
        /// GeoNetworking extended header (SHB, TSB, GBC, ...).
        GnExtended = "gn_extended",
        /// BTP-A or BTP-B header.
        Btp = "btp",
        /// Capture link layers (Linux cooked, IP, UDP) read with etherparse.
        Capture = "capture",
    }
}

/// Why a datagram (or one of its layers) could not be parsed.
///
/// `offset` is in bytes from the start of the buffer given to the entry point
/// ([`crate::link::parse_datagram`]); for truncation it is the start of the cut header.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LinkError {
    /// Fewer bytes than the header (or the length field) needs.
    #[error(
        "{layer}: truncated header at byte {offset}: {needed} bytes needed, {present} present"
    )]
    Truncated {
        /// Layer whose header is cut.
        layer: Layer,
        /// Byte offset of the header's start.
        offset: usize,
        /// Bytes the header needs, in bytes from its start.
        needed: usize,
        /// Bytes present from its start.
        present: usize,
    },
    /// A version field holds a value this parser does not know.
    #[error("{layer}: byte {offset}: version {found}, expected {expected}")]
    BadVersion {
        /// Layer of the version field.
        layer: Layer,
        /// Byte offset of the version field.
        offset: usize,
        /// Version found.
        found: u8,
        /// Version supported.
        expected: u8,
    },
    /// A next-header (or record type) value that names no known protocol.
    #[error("{layer}: byte {offset}: unknown next header / type value {value}")]
    UnknownNextHeader {
        /// Layer of the field.
        layer: Layer,
        /// Byte offset of the field.
        offset: usize,
        /// Value found.
        value: u8,
    },
    /// A GeoNetworking header type / subtype pair that EN 302 636-4-1 does not define.
    #[error("{layer}: byte {offset}: unknown header type {header_type} subtype {subtype}")]
    UnknownHeaderType {
        /// Layer of the field (always the GN common header).
        layer: Layer,
        /// Byte offset of the field.
        offset: usize,
        /// Header type (high nibble).
        header_type: u8,
        /// Header subtype (low nibble).
        subtype: u8,
    },
    /// A length field promises more bytes than the buffer holds (or is impossible).
    #[error("{layer}: byte {offset}: length field says {declared} bytes, {present} present")]
    BadLength {
        /// Layer of the length field.
        layer: Layer,
        /// Byte offset of the length field.
        offset: usize,
        /// Length declared by the field, in bytes.
        declared: usize,
        /// Bytes present after (or including, for radiotap) the header.
        present: usize,
    },
    /// An 802.11 frame that is not a plain or QoS data frame this gateway carries.
    #[error("{layer}: byte {offset}: frame control {frame_control:#06x} is not an unprotected data / QoS data frame without address 4")]
    UnsupportedFrame {
        /// Layer (always 802.11).
        layer: Layer,
        /// Byte offset of the frame control field.
        offset: usize,
        /// Frame control, first byte in the high half.
        frame_control: u16,
    },
    /// An LLC/SNAP header or EtherType that does not announce GeoNetworking (0x8947).
    #[error("{layer}: byte {offset}: protocol {value:#06x} is not GeoNetworking (0x8947)")]
    NotGeoNetworking {
        /// Layer (LLC/SNAP or Ethernet).
        layer: Layer,
        /// Byte offset of the LLC or EtherType field.
        offset: usize,
        /// EtherType found (or 0xffff for a non-SNAP LLC header).
        value: u16,
    },
    /// The 1609.2 envelope is not canonical OER, or not of the 1609.2 types.
    #[error("{layer}: byte {offset}: {detail}")]
    SecuredDecode {
        /// Layer (always the secured envelope).
        layer: Layer,
        /// Byte offset of the value found wrong.
        offset: usize,
        /// What was wrong.
        detail: String,
    },
    /// The 1609.2 content is of a kind with no readable payload here (encrypted, external hash).
    #[error("{layer}: byte {offset}: secured content `{content}` carries no readable payload")]
    UnsupportedSecuredContent {
        /// Layer (always the secured envelope).
        layer: Layer,
        /// Byte offset of the envelope's start.
        offset: usize,
        /// The content kind found.
        content: &'static str,
    },
    /// The capture's IP/UDP layers, read by etherparse, are malformed.
    #[error("{layer}: byte {offset}: {detail}")]
    Capture {
        /// Layer (always capture).
        layer: Layer,
        /// Byte offset of the frame's start.
        offset: usize,
        /// etherparse's description.
        detail: String,
    },
}

/// `$body` with `$field` bound to that field (`layer` or `offset`, which every variant has) of
/// whichever variant `$error` is.
macro_rules! with_field {
    ($error:expr, $field:ident => $body:expr) => {
        match $error {
            LinkError::Truncated { $field, .. }
            | LinkError::BadVersion { $field, .. }
            | LinkError::UnknownNextHeader { $field, .. }
            | LinkError::UnknownHeaderType { $field, .. }
            | LinkError::BadLength { $field, .. }
            | LinkError::UnsupportedFrame { $field, .. }
            | LinkError::NotGeoNetworking { $field, .. }
            | LinkError::SecuredDecode { $field, .. }
            | LinkError::UnsupportedSecuredContent { $field, .. }
            | LinkError::Capture { $field, .. } => $body,
        }
    };
}

impl LinkError {
    /// The layer the error names.
    pub fn layer(&self) -> Layer {
        with_field!(self, layer => *layer)
    }

    /// The byte offset the error names, from the start of the parsed buffer.
    pub fn offset(&self) -> usize {
        with_field!(self, offset => *offset)
    }

    /// A stable, short name of the error's kind, for metrics and summaries.
    pub fn kind(&self) -> &'static str {
        match self {
            LinkError::Truncated { .. } => "truncated",
            LinkError::BadVersion { .. } => "bad_version",
            LinkError::UnknownNextHeader { .. } => "unknown_next_header",
            LinkError::UnknownHeaderType { .. } => "unknown_header_type",
            LinkError::BadLength { .. } => "bad_length",
            LinkError::UnsupportedFrame { .. } => "unsupported_frame",
            LinkError::NotGeoNetworking { .. } => "not_geonetworking",
            LinkError::SecuredDecode { .. } => "secured_decode",
            LinkError::UnsupportedSecuredContent { .. } => "unsupported_secured_content",
            LinkError::Capture { .. } => "capture",
        }
    }

    /// The same error with its offset moved by `base` bytes (a header parsed inside a payload).
    pub fn shifted(mut self, base: usize) -> Self {
        *self.offset_mut() += base;
        self
    }

    fn offset_mut(&mut self) -> &mut usize {
        with_field!(self, offset => offset)
    }
}

/// `Ok` if `buffer` holds at least `needed` bytes, else [`LinkError::Truncated`] at offset 0.
pub(crate) fn check_len(layer: Layer, buffer: &[u8], needed: usize) -> Result<(), LinkError> {
    if buffer.len() < needed {
        Err(LinkError::Truncated {
            layer,
            offset: 0,
            needed,
            present: buffer.len(),
        })
    } else {
        Ok(())
    }
}
