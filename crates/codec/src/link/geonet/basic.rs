//! GeoNetworking basic header (EN 302 636-4-1 clause 9.6), 4 bytes:
//! version << 4 | next header, reserved, lifetime (multiplier << 2 | base), remaining hop limit.

use crate::link::error::{Layer, LinkError};

mod field {
    pub const VERSION_NH: usize = 0;
    pub const RESERVED: usize = 1;
    pub const LIFETIME: usize = 2;
    pub const RHL: usize = 3;
}

/// Length of the basic header, in bytes.
pub const HEADER_LEN: usize = 4;

/// The GeoNetworking protocol version this parser reads (EN 302 636-4-1 V1.3.1 onwards).
pub const VERSION: u8 = 1;

buffer_view! {
    /// A read/write view of a basic header.
    Packet, Layer::GnBasic, len = HEADER_LEN
}

impl<T: AsRef<[u8]>> Packet<T> {
    /// Version (high nibble of byte 0).
    pub fn version(&self) -> u8 {
        self.buffer.as_ref()[field::VERSION_NH] >> 4
    }

    /// Next header (low nibble of byte 0): 1 common header, 2 secured packet.
    pub fn next_header(&self) -> u8 {
        self.buffer.as_ref()[field::VERSION_NH] & 0x0f
    }

    /// Lifetime multiplier (6 bits).
    pub fn lifetime_multiplier(&self) -> u8 {
        self.buffer.as_ref()[field::LIFETIME] >> 2
    }

    /// Lifetime base code (2 bits): 0 = 50 ms, 1 = 1 s, 2 = 10 s, 3 = 100 s.
    pub fn lifetime_base(&self) -> u8 {
        self.buffer.as_ref()[field::LIFETIME] & 0x03
    }

    /// Remaining hop limit.
    pub fn remaining_hop_limit(&self) -> u8 {
        self.buffer.as_ref()[field::RHL]
    }

    /// The bytes after the header.
    pub fn payload(&self) -> &[u8] {
        &self.buffer.as_ref()[HEADER_LEN..]
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Packet<T> {
    /// Sets version and next header (each a nibble).
    pub fn set_version_next_header(&mut self, version: u8, next_header: u8) {
        self.buffer.as_mut()[field::VERSION_NH] = (version << 4) | (next_header & 0x0f);
        self.buffer.as_mut()[field::RESERVED] = 0;
    }

    /// Sets the lifetime from multiplier (6 bits) and base code (2 bits).
    pub fn set_lifetime(&mut self, multiplier: u8, base: u8) {
        self.buffer.as_mut()[field::LIFETIME] = (multiplier << 2) | (base & 0x03);
    }

    /// Sets the remaining hop limit.
    pub fn set_remaining_hop_limit(&mut self, value: u8) {
        self.buffer.as_mut()[field::RHL] = value;
    }
}

/// What follows the basic header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NextHeader {
    /// 1: the common header.
    Common,
    /// 2: an IEEE 1609.2 / TS 103 097 secured packet.
    Secured,
}

/// The lifetime base (2 bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LifetimeBase {
    /// 0: 50 ms.
    #[serde(rename = "50ms")]
    Ms50,
    /// 1: 1 s.
    #[serde(rename = "1s")]
    S1,
    /// 2: 10 s.
    #[serde(rename = "10s")]
    S10,
    /// 3: 100 s.
    #[serde(rename = "100s")]
    S100,
}

impl LifetimeBase {
    /// The base in seconds.
    pub fn seconds(self) -> f64 {
        match self {
            LifetimeBase::Ms50 => 0.05,
            LifetimeBase::S1 => 1.0,
            LifetimeBase::S10 => 10.0,
            LifetimeBase::S100 => 100.0,
        }
    }

    fn from_code(code: u8) -> LifetimeBase {
        match code & 0x03 {
            0 => LifetimeBase::Ms50,
            1 => LifetimeBase::S1,
            2 => LifetimeBase::S10,
            _ => LifetimeBase::S100,
        }
    }

    fn code(self) -> u8 {
        match self {
            LifetimeBase::Ms50 => 0,
            LifetimeBase::S1 => 1,
            LifetimeBase::S10 => 2,
            LifetimeBase::S100 => 3,
        }
    }
}

/// A parsed basic header.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Repr {
    /// What follows.
    pub next_header: NextHeader,
    /// Lifetime multiplier (0..63).
    pub lifetime_multiplier: u8,
    /// Lifetime base.
    pub lifetime_base: LifetimeBase,
    /// Packet lifetime, seconds (multiplier x base; derived, ignored by `emit`).
    pub lifetime_s: f64,
    /// Remaining hop limit.
    pub remaining_hop_limit: u8,
}

impl Repr {
    /// Checks version and next header and reads the header.
    pub fn parse<T: AsRef<[u8]>>(packet: &Packet<T>) -> Result<Repr, LinkError> {
        if packet.version() != VERSION {
            return Err(LinkError::BadVersion {
                layer: Layer::GnBasic,
                offset: field::VERSION_NH,
                found: packet.version(),
                expected: VERSION,
            });
        }
        let next_header = match packet.next_header() {
            1 => NextHeader::Common,
            2 => NextHeader::Secured,
            value => {
                return Err(LinkError::UnknownNextHeader {
                    layer: Layer::GnBasic,
                    offset: field::VERSION_NH,
                    value,
                })
            }
        };
        let lifetime_base = LifetimeBase::from_code(packet.lifetime_base());
        Ok(Repr {
            next_header,
            lifetime_multiplier: packet.lifetime_multiplier(),
            lifetime_base,
            lifetime_s: f64::from(packet.lifetime_multiplier()) * lifetime_base.seconds(),
            remaining_hop_limit: packet.remaining_hop_limit(),
        })
    }

    /// A header with the given next header, lifetime and hop limit (lifetime_s filled in).
    pub fn new(
        next_header: NextHeader,
        lifetime_multiplier: u8,
        lifetime_base: LifetimeBase,
        remaining_hop_limit: u8,
    ) -> Repr {
        let lifetime_multiplier = lifetime_multiplier.min(63);
        Repr {
            next_header,
            lifetime_multiplier,
            lifetime_base,
            lifetime_s: f64::from(lifetime_multiplier) * lifetime_base.seconds(),
            remaining_hop_limit,
        }
    }

    /// Length of the header, in bytes.
    pub fn buffer_len(&self) -> usize {
        HEADER_LEN
    }

    /// Writes the header (version 1) into a packet of at least [`HEADER_LEN`] bytes.
    pub fn emit<T: AsRef<[u8]> + AsMut<[u8]>>(&self, packet: &mut Packet<T>) {
        let next_header = match self.next_header {
            NextHeader::Common => 1,
            NextHeader::Secured => 2,
        };
        packet.set_version_next_header(VERSION, next_header);
        packet.set_lifetime(self.lifetime_multiplier.min(63), self.lifetime_base.code());
        packet.set_remaining_hop_limit(self.remaining_hop_limit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Basic header of frame 1 of ms-van3t_sample_trace.pcapng (lifetime 20 x 50 ms, RHL 1).
    static PACKET_BYTES: [u8; 4] = [0x11, 0x00, 0x50, 0x01];

    #[test]
    fn deconstruct() {
        let packet = Packet::new_checked(&PACKET_BYTES[..]).unwrap();
        assert_eq!(packet.version(), 1);
        assert_eq!(packet.next_header(), 1);
        assert_eq!(packet.lifetime_multiplier(), 20);
        assert_eq!(packet.lifetime_base(), 0);
        assert_eq!(packet.remaining_hop_limit(), 1);
        assert!(packet.payload().is_empty());
    }

    #[test]
    fn construct() {
        let mut bytes = [0xffu8; 4];
        let mut packet = Packet::new_unchecked(&mut bytes[..]);
        packet.set_version_next_header(1, 1);
        packet.set_lifetime(20, 0);
        packet.set_remaining_hop_limit(1);
        assert_eq!(bytes, PACKET_BYTES);
    }

    #[test]
    fn parse() {
        let repr = Repr::parse(&Packet::new_checked(&PACKET_BYTES[..]).unwrap()).unwrap();
        assert_eq!(
            repr,
            Repr::new(NextHeader::Common, 20, LifetimeBase::Ms50, 1)
        );
        assert!((repr.lifetime_s - 1.0).abs() < 1e-12);
    }

    #[test]
    fn emit() {
        let mut bytes = [0xffu8; 4];
        Repr::new(NextHeader::Common, 20, LifetimeBase::Ms50, 1)
            .emit(&mut Packet::new_unchecked(&mut bytes[..]));
        assert_eq!(bytes, PACKET_BYTES);
    }

    #[test]
    fn version_0_and_next_header_3_are_rejected() {
        let err = Repr::parse(&Packet::new_unchecked(&[0x01, 0, 0, 0][..])).unwrap_err();
        assert_eq!(
            (err.layer(), err.kind(), err.offset()),
            (Layer::GnBasic, "bad_version", 0)
        );
        let err = Repr::parse(&Packet::new_unchecked(&[0x13, 0, 0, 0][..])).unwrap_err();
        assert_eq!(err.kind(), "unknown_next_header");
    }
}
