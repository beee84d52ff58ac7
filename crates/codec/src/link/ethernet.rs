//! Ethernet II header (14 bytes) as Vanetza's UDP link and GN-over-Ethernet captures carry it,
//! and the 48-bit MAC address shared by Ethernet, 802.11 and GeoNetworking addresses.

use std::fmt;
use std::str::FromStr;

use super::btp::be16;
use super::error::{Layer, LinkError};

mod field {
    use core::ops::Range;
    pub const DESTINATION: Range<usize> = 0..6;
    pub const SOURCE: Range<usize> = 6..12;
    pub const ETHER_TYPE: Range<usize> = 12..14;
}

/// Length of the Ethernet II header, in bytes.
pub const HEADER_LEN: usize = field::ETHER_TYPE.end;

/// The EtherType of GeoNetworking (EN 302 636-4-1 Annex), also its LLC/SNAP protocol id.
pub const ETHER_TYPE_GEONETWORKING: u16 = 0x8947;

/// A 48-bit MAC address; JSON form `"aa:bb:cc:dd:ee:ff"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct MacAddress(pub [u8; 6]);

impl MacAddress {
    /// The broadcast address ff:ff:ff:ff:ff:ff.
    pub const BROADCAST: MacAddress = MacAddress([0xff; 6]);

    /// The address in the first 6 bytes of `bytes` (the caller guarantees the length).
    pub(crate) fn from_slice(bytes: &[u8]) -> MacAddress {
        let mut mac = [0u8; 6];
        mac.copy_from_slice(&bytes[..6]);
        MacAddress(mac)
    }
}

impl fmt::Display for MacAddress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = self.0;
        write!(
            f,
            "{:02x}:{:02x}:{:02x}:{:02x}:{:02x}:{:02x}",
            m[0], m[1], m[2], m[3], m[4], m[5]
        )
    }
}

impl FromStr for MacAddress {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut mac = [0u8; 6];
        let mut parts = s.split(':');
        for byte in &mut mac {
            let part = parts
                .next()
                .ok_or_else(|| format!("MAC `{s}`: too few bytes"))?;
            *byte = u8::from_str_radix(part, 16).map_err(|e| format!("MAC `{s}`: {e}"))?;
        }
        if parts.next().is_some() {
            return Err(format!("MAC `{s}`: too many bytes"));
        }
        Ok(MacAddress(mac))
    }
}

impl serde::Serialize for MacAddress {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for MacAddress {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

buffer_view! {
    /// A read/write view of an Ethernet II frame.
    Frame, Layer::Ethernet, len = HEADER_LEN
}

impl<T: AsRef<[u8]>> Frame<T> {
    /// Destination address.
    pub fn destination(&self) -> MacAddress {
        MacAddress::from_slice(&self.buffer.as_ref()[field::DESTINATION])
    }

    /// Source address.
    pub fn source(&self) -> MacAddress {
        MacAddress::from_slice(&self.buffer.as_ref()[field::SOURCE])
    }

    /// EtherType.
    pub fn ether_type(&self) -> u16 {
        be16(&self.buffer.as_ref()[field::ETHER_TYPE])
    }

    /// The bytes after the header.
    pub fn payload(&self) -> &[u8] {
        &self.buffer.as_ref()[HEADER_LEN..]
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Frame<T> {
    /// Sets the destination address.
    pub fn set_destination(&mut self, value: MacAddress) {
        self.buffer.as_mut()[field::DESTINATION].copy_from_slice(&value.0);
    }

    /// Sets the source address.
    pub fn set_source(&mut self, value: MacAddress) {
        self.buffer.as_mut()[field::SOURCE].copy_from_slice(&value.0);
    }

    /// Sets the EtherType.
    pub fn set_ether_type(&mut self, value: u16) {
        self.buffer.as_mut()[field::ETHER_TYPE].copy_from_slice(&value.to_be_bytes());
    }
}

/// A parsed Ethernet II header carrying GeoNetworking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Repr {
    /// Destination address.
    pub destination: MacAddress,
    /// Source address.
    pub source: MacAddress,
}

impl Repr {
    /// Reads the header; an EtherType other than 0x8947 is [`LinkError::NotGeoNetworking`].
    pub fn parse<T: AsRef<[u8]>>(frame: &Frame<T>) -> Result<Repr, LinkError> {
        if frame.ether_type() != ETHER_TYPE_GEONETWORKING {
            return Err(LinkError::NotGeoNetworking {
                layer: Layer::Ethernet,
                offset: field::ETHER_TYPE.start,
                value: frame.ether_type(),
            });
        }
        Ok(Repr {
            destination: frame.destination(),
            source: frame.source(),
        })
    }

    /// Length of the header, in bytes.
    pub fn buffer_len(&self) -> usize {
        HEADER_LEN
    }

    /// Writes the header (EtherType 0x8947) into a frame of at least [`HEADER_LEN`] bytes.
    pub fn emit<T: AsRef<[u8]> + AsMut<[u8]>>(&self, frame: &mut Frame<T>) {
        frame.set_destination(self.destination);
        frame.set_source(self.source);
        frame.set_ether_type(ETHER_TYPE_GEONETWORKING);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Ethernet header of frame 1 of boslx-scapy-etsi-its_CAM_Recording.pcapng, + 2 bytes.
    static FRAME_BYTES: [u8; 16] = [
        0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xae, 0x93, 0x1b, 0xf6, 0x5e, 0x6b, 0x89, 0x47, 0x12,
        0x00,
    ];

    #[test]
    fn deconstruct() {
        let frame = Frame::new_checked(&FRAME_BYTES[..]).unwrap();
        assert_eq!(frame.destination(), MacAddress::BROADCAST);
        assert_eq!(frame.source().to_string(), "ae:93:1b:f6:5e:6b");
        assert_eq!(frame.ether_type(), 0x8947);
        assert_eq!(frame.payload(), &[0x12, 0x00]);
    }

    #[test]
    fn construct() {
        let mut bytes = [0u8; 16];
        let mut frame = Frame::new_unchecked(&mut bytes[..]);
        frame.set_destination(MacAddress::BROADCAST);
        frame.set_source("ae:93:1b:f6:5e:6b".parse().unwrap());
        frame.set_ether_type(0x8947);
        bytes[14..].copy_from_slice(&[0x12, 0x00]);
        assert_eq!(bytes, FRAME_BYTES);
    }

    #[test]
    fn parse() {
        let repr = Repr::parse(&Frame::new_checked(&FRAME_BYTES[..]).unwrap()).unwrap();
        assert_eq!(
            repr.source,
            MacAddress([0xae, 0x93, 0x1b, 0xf6, 0x5e, 0x6b])
        );
        assert_eq!(repr.destination, MacAddress::BROADCAST);
    }

    #[test]
    fn emit() {
        let repr = Repr::parse(&Frame::new_checked(&FRAME_BYTES[..]).unwrap()).unwrap();
        let mut bytes = [0u8; 14];
        repr.emit(&mut Frame::new_unchecked(&mut bytes[..]));
        assert_eq!(bytes, FRAME_BYTES[..14]);
    }

    #[test]
    fn ipv4_ether_type_is_not_geonetworking() {
        let mut bytes = FRAME_BYTES;
        bytes[12] = 0x08;
        bytes[13] = 0x00;
        let err = Repr::parse(&Frame::new_checked(&bytes[..]).unwrap()).unwrap_err();
        assert_eq!((err.kind(), err.offset()), ("not_geonetworking", 12));
    }

    #[test]
    fn mac_round_trips_through_json() {
        let mac: MacAddress = "00:0e:04:c6:88:dc".parse().unwrap();
        let json = serde_json::to_string(&mac).unwrap();
        assert_eq!(json, "\"00:0e:04:c6:88:dc\"");
        assert_eq!(serde_json::from_str::<MacAddress>(&json).unwrap(), mac);
        assert!("00:0e".parse::<MacAddress>().is_err());
    }
}
