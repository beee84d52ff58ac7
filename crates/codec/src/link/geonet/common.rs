//! GeoNetworking common header (EN 302 636-4-1 clause 9.7), 8 bytes: next header << 4,
//! header type << 4 | subtype, traffic class, flags, payload length, max hop limit, reserved.

use crate::link::btp::be16;
use crate::link::error::{Layer, LinkError};

mod field {
    use core::ops::Range;
    pub const NH: usize = 0;
    pub const HT_HST: usize = 1;
    pub const TC: usize = 2;
    pub const FLAGS: usize = 3;
    pub const PL: Range<usize> = 4..6;
    pub const MHL: usize = 6;
    pub const RESERVED: usize = 7;
}

/// Length of the common header, in bytes.
pub const HEADER_LEN: usize = 8;

/// Byte offset of the payload length field inside the common header.
pub const PAYLOAD_LENGTH_OFFSET: usize = field::PL.start;

/// The flags bit saying the station is mobile.
pub const FLAG_MOBILE: u8 = 0x80;

buffer_view! {
    /// A read/write view of a common header.
    Packet, Layer::GnCommon, len = HEADER_LEN
}

impl<T: AsRef<[u8]>> Packet<T> {
    /// Next header (high nibble of byte 0): 0 any, 1 BTP-A, 2 BTP-B, 3 IPv6.
    pub fn next_header(&self) -> u8 {
        self.buffer.as_ref()[field::NH] >> 4
    }

    /// Header type (high nibble of byte 1).
    pub fn header_type(&self) -> u8 {
        self.buffer.as_ref()[field::HT_HST] >> 4
    }

    /// Header subtype (low nibble of byte 1).
    pub fn header_subtype(&self) -> u8 {
        self.buffer.as_ref()[field::HT_HST] & 0x0f
    }

    /// Traffic class (SCF, channel offload, TC ID).
    pub fn traffic_class(&self) -> u8 {
        self.buffer.as_ref()[field::TC]
    }

    /// Flags (bit 7: mobile).
    pub fn flags(&self) -> u8 {
        self.buffer.as_ref()[field::FLAGS]
    }

    /// Payload length, in bytes after the extended header.
    pub fn payload_len(&self) -> u16 {
        be16(&self.buffer.as_ref()[field::PL])
    }

    /// Maximum hop limit.
    pub fn max_hop_limit(&self) -> u8 {
        self.buffer.as_ref()[field::MHL]
    }

    /// The bytes after the header (extended header and payload).
    pub fn payload(&self) -> &[u8] {
        &self.buffer.as_ref()[HEADER_LEN..]
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Packet<T> {
    /// Sets the next header nibble (and clears the reserved nibble).
    pub fn set_next_header(&mut self, value: u8) {
        self.buffer.as_mut()[field::NH] = value << 4;
    }

    /// Sets header type and subtype.
    pub fn set_header_type(&mut self, header_type: u8, subtype: u8) {
        self.buffer.as_mut()[field::HT_HST] = (header_type << 4) | (subtype & 0x0f);
    }

    /// Sets the traffic class.
    pub fn set_traffic_class(&mut self, value: u8) {
        self.buffer.as_mut()[field::TC] = value;
    }

    /// Sets the flags.
    pub fn set_flags(&mut self, value: u8) {
        self.buffer.as_mut()[field::FLAGS] = value;
    }

    /// Sets the payload length, in bytes.
    pub fn set_payload_len(&mut self, value: u16) {
        self.buffer.as_mut()[field::PL].copy_from_slice(&value.to_be_bytes());
    }

    /// Sets the maximum hop limit (and clears the reserved byte).
    pub fn set_max_hop_limit(&mut self, value: u8) {
        self.buffer.as_mut()[field::MHL] = value;
        self.buffer.as_mut()[field::RESERVED] = 0;
    }
}

/// What follows the extended header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NextHeader {
    /// 0: unspecified (beacons, location service).
    Any,
    /// 1: BTP-A.
    BtpA,
    /// 2: BTP-B.
    BtpB,
    /// 3: IPv6 (GN6ASL).
    Ipv6,
}

impl NextHeader {
    fn code(self) -> u8 {
        match self {
            NextHeader::Any => 0,
            NextHeader::BtpA => 1,
            NextHeader::BtpB => 2,
            NextHeader::Ipv6 => 3,
        }
    }
}

/// The GeoNetworking packet type (header type and subtype).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeaderType {
    /// 0x10 beacon.
    Beacon,
    /// 0x20 geo-unicast.
    GeoUnicast,
    /// 0x30 geo-anycast, circular area.
    GeoAnycastCircle,
    /// 0x31 geo-anycast, rectangular area.
    GeoAnycastRectangle,
    /// 0x32 geo-anycast, elliptical area.
    GeoAnycastEllipse,
    /// 0x40 geo-broadcast, circular area.
    GeoBroadcastCircle,
    /// 0x41 geo-broadcast, rectangular area.
    GeoBroadcastRectangle,
    /// 0x42 geo-broadcast, elliptical area.
    GeoBroadcastEllipse,
    /// 0x50 single-hop broadcast.
    SingleHopBroadcast,
    /// 0x51 multi-hop topologically-scoped broadcast.
    TopoScopedBroadcast,
    /// 0x60 location service request.
    LsRequest,
    /// 0x61 location service reply.
    LsReply,
}

impl HeaderType {
    /// The type for a (header type, subtype) pair, if EN 302 636-4-1 defines it.
    pub fn from_codes(header_type: u8, subtype: u8) -> Option<HeaderType> {
        Some(match (header_type, subtype) {
            (1, 0) => HeaderType::Beacon,
            (2, 0) => HeaderType::GeoUnicast,
            (3, 0) => HeaderType::GeoAnycastCircle,
            (3, 1) => HeaderType::GeoAnycastRectangle,
            (3, 2) => HeaderType::GeoAnycastEllipse,
            (4, 0) => HeaderType::GeoBroadcastCircle,
            (4, 1) => HeaderType::GeoBroadcastRectangle,
            (4, 2) => HeaderType::GeoBroadcastEllipse,
            (5, 0) => HeaderType::SingleHopBroadcast,
            (5, 1) => HeaderType::TopoScopedBroadcast,
            (6, 0) => HeaderType::LsRequest,
            (6, 1) => HeaderType::LsReply,
            _ => return None,
        })
    }

    /// The (header type, subtype) pair.
    pub fn codes(self) -> (u8, u8) {
        match self {
            HeaderType::Beacon => (1, 0),
            HeaderType::GeoUnicast => (2, 0),
            HeaderType::GeoAnycastCircle => (3, 0),
            HeaderType::GeoAnycastRectangle => (3, 1),
            HeaderType::GeoAnycastEllipse => (3, 2),
            HeaderType::GeoBroadcastCircle => (4, 0),
            HeaderType::GeoBroadcastRectangle => (4, 1),
            HeaderType::GeoBroadcastEllipse => (4, 2),
            HeaderType::SingleHopBroadcast => (5, 0),
            HeaderType::TopoScopedBroadcast => (5, 1),
            HeaderType::LsRequest => (6, 0),
            HeaderType::LsReply => (6, 1),
        }
    }
}

/// A parsed common header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Repr {
    /// What follows the extended header.
    pub next_header: NextHeader,
    /// Packet type.
    pub header_type: HeaderType,
    /// Traffic class byte (SCF bit 7, channel offload bit 6, TC ID bits 5-0).
    pub traffic_class: u8,
    /// Flags byte.
    pub flags: u8,
    /// The station is mobile (flags bit 7; derived, ignored by `emit`).
    pub mobile: bool,
    /// Payload length, bytes after the extended header.
    pub payload_len: u16,
    /// Maximum hop limit.
    pub max_hop_limit: u8,
}

impl Repr {
    /// Checks next header and header type and reads the header.
    pub fn parse<T: AsRef<[u8]>>(packet: &Packet<T>) -> Result<Repr, LinkError> {
        let next_header = match packet.next_header() {
            0 => NextHeader::Any,
            1 => NextHeader::BtpA,
            2 => NextHeader::BtpB,
            3 => NextHeader::Ipv6,
            value => {
                return Err(LinkError::UnknownNextHeader {
                    layer: Layer::GnCommon,
                    offset: field::NH,
                    value,
                })
            }
        };
        let header_type = HeaderType::from_codes(packet.header_type(), packet.header_subtype())
            .ok_or(LinkError::UnknownHeaderType {
                layer: Layer::GnCommon,
                offset: field::HT_HST,
                header_type: packet.header_type(),
                subtype: packet.header_subtype(),
            })?;
        Ok(Repr {
            next_header,
            header_type,
            traffic_class: packet.traffic_class(),
            flags: packet.flags(),
            mobile: packet.flags() & FLAG_MOBILE != 0,
            payload_len: packet.payload_len(),
            max_hop_limit: packet.max_hop_limit(),
        })
    }

    /// Length of the header, in bytes.
    pub fn buffer_len(&self) -> usize {
        HEADER_LEN
    }

    /// Writes the header into a packet of at least [`HEADER_LEN`] bytes.
    pub fn emit<T: AsRef<[u8]> + AsMut<[u8]>>(&self, packet: &mut Packet<T>) {
        let (header_type, subtype) = self.header_type.codes();
        packet.set_next_header(self.next_header.code());
        packet.set_header_type(header_type, subtype);
        packet.set_traffic_class(self.traffic_class);
        packet.set_flags(self.flags);
        packet.set_payload_len(self.payload_len);
        packet.set_max_hop_limit(self.max_hop_limit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Common header of frame 1 of ms-van3t_sample_trace.pcapng: BTP-B, SHB, TC 2, mobile,
    /// 70 payload bytes, MHL 1.
    static PACKET_BYTES: [u8; 8] = [0x20, 0x50, 0x02, 0x80, 0x00, 0x46, 0x01, 0x00];

    fn repr() -> Repr {
        Repr {
            next_header: NextHeader::BtpB,
            header_type: HeaderType::SingleHopBroadcast,
            traffic_class: 2,
            flags: 0x80,
            mobile: true,
            payload_len: 70,
            max_hop_limit: 1,
        }
    }

    #[test]
    fn deconstruct() {
        let packet = Packet::new_checked(&PACKET_BYTES[..]).unwrap();
        assert_eq!(packet.next_header(), 2);
        assert_eq!((packet.header_type(), packet.header_subtype()), (5, 0));
        assert_eq!(packet.traffic_class(), 2);
        assert_eq!(packet.flags(), 0x80);
        assert_eq!(packet.payload_len(), 70);
        assert_eq!(packet.max_hop_limit(), 1);
    }

    #[test]
    fn construct() {
        let mut bytes = [0xffu8; 8];
        let mut packet = Packet::new_unchecked(&mut bytes[..]);
        packet.set_next_header(2);
        packet.set_header_type(5, 0);
        packet.set_traffic_class(2);
        packet.set_flags(0x80);
        packet.set_payload_len(70);
        packet.set_max_hop_limit(1);
        assert_eq!(bytes, PACKET_BYTES);
    }

    #[test]
    fn parse() {
        let packet = Packet::new_checked(&PACKET_BYTES[..]).unwrap();
        assert_eq!(Repr::parse(&packet).unwrap(), repr());
    }

    #[test]
    fn emit() {
        let mut bytes = [0xffu8; 8];
        repr().emit(&mut Packet::new_unchecked(&mut bytes[..]));
        assert_eq!(bytes, PACKET_BYTES);
    }

    #[test]
    fn every_defined_header_type_round_trips_and_others_are_rejected() {
        for byte in 0..=255u8 {
            match HeaderType::from_codes(byte >> 4, byte & 0x0f) {
                Some(ht) => assert_eq!(ht.codes(), (byte >> 4, byte & 0x0f)),
                None => {
                    let mut bytes = PACKET_BYTES;
                    bytes[1] = byte;
                    let err = Repr::parse(&Packet::new_unchecked(&bytes[..])).unwrap_err();
                    assert_eq!((err.kind(), err.offset()), ("unknown_header_type", 1));
                }
            }
        }
        let err = Repr::parse(&Packet::new_unchecked(&[0x40, 0x50, 0, 0, 0, 0, 0, 0][..]));
        assert_eq!(err.unwrap_err().kind(), "unknown_next_header");
    }
}
