//! BTP-A and BTP-B headers (EN 302 636-5-1 clause 7) and the well-known ports (TS 103 248).
//!
//! Both headers are 4 bytes: the destination port, then the source port (BTP-A, interactive)
//! or the destination port info (BTP-B, non-interactive; 0 unless a port says otherwise).

use super::error::Layer;

mod field {
    use core::ops::Range;
    pub const DST_PORT: Range<usize> = 0..2;
    pub const SRC_PORT_OR_INFO: Range<usize> = 2..4;
}

/// Length of a BTP-A or BTP-B header, in bytes.
pub const HEADER_LEN: usize = field::SRC_PORT_OR_INFO.end;

/// Well-known BTP destination ports (ETSI TS 103 248).
pub mod port {
    /// CAM (EN 302 637-2).
    pub const CAM: u16 = crate::header::port::CAM;
    /// DENM (EN 302 637-3).
    pub const DENM: u16 = crate::header::port::DENM;
    /// MAPEM (TS 103 301).
    pub const MAPEM: u16 = 2003;
    /// SPATEM (TS 103 301).
    pub const SPATEM: u16 = 2004;
    /// SAEM (EN 302 890-1).
    pub const SAEM: u16 = 2005;
    /// IVIM (TS 103 301).
    pub const IVIM: u16 = 2006;
    /// SREM (TS 103 301).
    pub const SREM: u16 = 2007;
    /// SSEM (TS 103 301).
    pub const SSEM: u16 = 2008;
    /// CPM (TS 103 324 / TR 103 562).
    pub const CPM: u16 = crate::header::port::CPM;
    /// RTCMEM (TS 103 301).
    pub const RTCMEM: u16 = 2013;
    /// VAM (TS 103 300-3).
    pub const VAM: u16 = 2018;
    /// IMZM (TS 103 724).
    pub const IMZM: u16 = 2019;
}

/// The message name of a well-known BTP destination port ("CAM", "MAPEM", ...), if any.
pub fn port_name(dst_port: u16) -> Option<&'static str> {
    Some(match dst_port {
        port::CAM => "CAM",
        port::DENM => "DENM",
        port::MAPEM => "MAPEM",
        port::SPATEM => "SPATEM",
        port::SAEM => "SAEM",
        port::IVIM => "IVIM",
        port::SREM => "SREM",
        port::SSEM => "SSEM",
        port::CPM => "CPM",
        port::RTCMEM => "RTCMEM",
        port::VAM => "VAM",
        port::IMZM => "IMZM",
        _ => return None,
    })
}

buffer_view! {
    /// A read/write view of a BTP header and its payload.
    Packet, Layer::Btp, len = HEADER_LEN
}

impl<T: AsRef<[u8]>> Packet<T> {
    /// The wrapped buffer.
    pub fn into_inner(self) -> T {
        self.buffer
    }

    /// Destination port (both BTP types).
    pub fn dst_port(&self) -> u16 {
        be16(&self.buffer.as_ref()[field::DST_PORT])
    }

    /// Source port (BTP-A) or destination port info (BTP-B): bytes 2-3.
    pub fn src_port_or_info(&self) -> u16 {
        be16(&self.buffer.as_ref()[field::SRC_PORT_OR_INFO])
    }

    /// The bytes after the header (the facilities PDU).
    pub fn payload(&self) -> &[u8] {
        &self.buffer.as_ref()[HEADER_LEN..]
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Packet<T> {
    /// Sets the destination port.
    pub fn set_dst_port(&mut self, value: u16) {
        self.buffer.as_mut()[field::DST_PORT].copy_from_slice(&value.to_be_bytes());
    }

    /// Sets the source port (BTP-A) or destination port info (BTP-B).
    pub fn set_src_port_or_info(&mut self, value: u16) {
        self.buffer.as_mut()[field::SRC_PORT_OR_INFO].copy_from_slice(&value.to_be_bytes());
    }

    /// The bytes after the header, writable.
    pub fn payload_mut(&mut self) -> &mut [u8] {
        &mut self.buffer.as_mut()[HEADER_LEN..]
    }
}

/// Which BTP header the GeoNetworking common header announced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BtpType {
    /// BTP-A, interactive (destination and source port).
    A,
    /// BTP-B, non-interactive (destination port and destination port info).
    B,
}

/// A parsed BTP header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "type")]
pub enum Repr {
    /// BTP-A.
    A {
        /// Destination port.
        dst_port: u16,
        /// Source port.
        src_port: u16,
    },
    /// BTP-B.
    B {
        /// Destination port.
        dst_port: u16,
        /// Destination port info.
        dst_port_info: u16,
    },
}

impl Repr {
    /// Reads the header of a checked packet as BTP-A or BTP-B.
    pub fn parse<T: AsRef<[u8]>>(packet: &Packet<T>, btp_type: BtpType) -> Repr {
        match btp_type {
            BtpType::A => Repr::A {
                dst_port: packet.dst_port(),
                src_port: packet.src_port_or_info(),
            },
            BtpType::B => Repr::B {
                dst_port: packet.dst_port(),
                dst_port_info: packet.src_port_or_info(),
            },
        }
    }

    /// Length of the header, in bytes.
    pub fn buffer_len(&self) -> usize {
        HEADER_LEN
    }

    /// The destination port (the message type hint).
    pub fn dst_port(&self) -> u16 {
        match *self {
            Repr::A { dst_port, .. } | Repr::B { dst_port, .. } => dst_port,
        }
    }

    /// The header type.
    pub fn btp_type(&self) -> BtpType {
        match self {
            Repr::A { .. } => BtpType::A,
            Repr::B { .. } => BtpType::B,
        }
    }

    /// Writes the header into a packet of at least [`HEADER_LEN`] bytes.
    pub fn emit<T: AsRef<[u8]> + AsMut<[u8]>>(&self, packet: &mut Packet<T>) {
        let (dst, second) = match *self {
            Repr::A { dst_port, src_port } => (dst_port, src_port),
            Repr::B {
                dst_port,
                dst_port_info,
            } => (dst_port, dst_port_info),
        };
        packet.set_dst_port(dst);
        packet.set_src_port_or_info(second);
    }
}

/// Big-endian u16 of a 2-byte slice (the caller's field range guarantees the length).
pub(crate) fn be16(bytes: &[u8]) -> u16 {
    u16::from_be_bytes([bytes[0], bytes[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// BTP-B of frame 3 (a CAM) of ms-van3t_sample_trace.pcapng, with the PDU's first 6 bytes.
    static PACKET_BYTES: [u8; 10] = [0x07, 0xd1, 0x00, 0x00, 0x02, 0x02, 0x00, 0x00, 0x00, 0x64];

    #[test]
    fn deconstruct() {
        let packet = Packet::new_checked(&PACKET_BYTES[..]).unwrap();
        assert_eq!(packet.dst_port(), 2001);
        assert_eq!(packet.src_port_or_info(), 0);
        assert_eq!(packet.payload(), &PACKET_BYTES[4..]);
    }

    #[test]
    fn construct() {
        let mut bytes = [0u8; 10];
        let mut packet = Packet::new_unchecked(&mut bytes[..]);
        packet.set_dst_port(2001);
        packet.set_src_port_or_info(0);
        packet.payload_mut().copy_from_slice(&PACKET_BYTES[4..]);
        assert_eq!(bytes, PACKET_BYTES);
    }

    #[test]
    fn parse() {
        let packet = Packet::new_checked(&PACKET_BYTES[..]).unwrap();
        assert_eq!(
            Repr::parse(&packet, BtpType::B),
            Repr::B {
                dst_port: 2001,
                dst_port_info: 0
            }
        );
        assert_eq!(port_name(2001), Some("CAM"));
        assert_eq!(port_name(2019), Some("IMZM"));
        assert_eq!(port_name(2010), None);
    }

    #[test]
    fn emit() {
        let repr = Repr::B {
            dst_port: 2001,
            dst_port_info: 0,
        };
        let mut bytes = [0xffu8; 4];
        repr.emit(&mut Packet::new_unchecked(&mut bytes[..]));
        assert_eq!(bytes, PACKET_BYTES[..4]);
        assert_eq!(repr.buffer_len(), 4);
    }

    #[test]
    fn three_bytes_are_truncated() {
        let err = Packet::new_checked(&PACKET_BYTES[..3]).unwrap_err();
        assert_eq!(err.layer(), Layer::Btp);
        assert_eq!(err.kind(), "truncated");
    }
}
