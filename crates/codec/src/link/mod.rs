//! Everything between a UDP datagram (or a captured frame) and the facilities PDU: the OBU
//! framings of `docs/obu-link.md`, C2P, radiotap, IEEE 802.11 + LLC/SNAP, Ethernet,
//! GeoNetworking (plain and secured) and BTP, plus building the same layers and reading /
//! writing pcap captures.
//!
//! Each wire format is a view over a byte buffer (`Packet::new_checked` fails with a typed
//! [`LinkError`] before any accessor could panic) and a `Repr` with `parse` / `buffer_len` /
//! `emit`. [`parse_datagram`] chains them; the facilities PDU is a slice of the input.

#![warn(missing_docs)]

#[macro_use]
mod view;

pub mod btp;
pub mod build;
pub mod c2p;
pub mod capture;
pub mod error;
pub mod ethernet;
pub mod geonet;
pub mod ieee80211;
pub mod radiotap;

use std::str::FromStr;

pub use build::{build, BuildError};
pub use error::{Layer, LinkError};

v2xgw_its::named_enum! {
    /// How the bytes of one datagram (or captured frame) are framed.
    pub enum Framing {
        /// C2P record, then 802.11 + LLC/SNAP, GN, BTP, PDU (Commsignia, UDP 7943).
        C2p = "c2p",
        /// Ethernet II (EtherType 0x8947), GN, BTP, PDU (Vanetza's UDP link).
        Ethernet = "ethernet",
        /// GN, BTP, PDU.
        Gn = "gn",
        /// BTP-B header, PDU (ROS etsi_its_messages).
        Btp = "btp",
        /// The facilities PDU alone.
        Facilities = "facilities",
        /// Detected per datagram by [`detect_framing`].
        Auto = "auto",
        /// An 802.11 data frame + LLC/SNAP (capture link type 105), FCS detected.
        Ieee80211 = "ieee80211",
        /// Radiotap, then an 802.11 frame (capture link type 127).
        Radiotap = "radiotap",
    }
}

impl Framing {
    /// The framings a UDP datagram from an OBU or a V2X stack comes in (`docs/obu-link.md`),
    /// and `Auto` to detect them: what a daemon input may be configured with. Bare 802.11 and
    /// radiotap frames come only from captures, whose link type names them.
    pub const OVER_UDP: &'static [Framing] = &[
        Framing::C2p,
        Framing::Ethernet,
        Framing::Gn,
        Framing::Btp,
        Framing::Facilities,
        Framing::Auto,
    ];
}

impl FromStr for Framing {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Framing::ALL
            .iter()
            .copied()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Framing::ALL.iter().map(|f| f.name()).collect();
                format!(
                    "unknown framing `{s}`; expected one of {}",
                    names.join(", ")
                )
            })
    }
}

/// The parsed headers of every layer present in a datagram.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Layers {
    /// C2P record header.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c2p: Option<c2p::Repr>,
    /// Radiotap header.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radiotap: Option<radiotap::Repr>,
    /// 802.11 MAC header (with LLC/SNAP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ieee80211: Option<ieee80211::Repr>,
    /// Ethernet header.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ethernet: Option<ethernet::Repr>,
    /// GeoNetworking headers (basic, secured, common, extended).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geonet: Option<geonet::Repr>,
    /// BTP header.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub btp: Option<btp::Repr>,
}

/// One parsed datagram: every layer's header and the facilities PDU as a slice of the input.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Datagram<'a> {
    /// The framing it was parsed with (never `Auto`: the detected one).
    pub framing: Framing,
    /// The headers.
    #[serde(flatten)]
    pub layers: Layers,
    /// The facilities PDU (BTP payload), if the datagram carries one (NAV records, beacons
    /// and GN packets with IPv6 or no next header do not).
    #[serde(serialize_with = "serialize_hex")]
    pub pdu: Option<&'a [u8]>,
    /// Byte offset of the PDU in the input.
    pub pdu_offset: Option<usize>,
    /// The secured GeoNetworking envelope (IEEE 1609.2 `Ieee1609Dot2Data`, its signature
    /// included) as a slice of the input, for a signature check.
    #[serde(skip)]
    pub secured_envelope: Option<&'a [u8]>,
}

impl Datagram<'_> {
    /// The BTP destination port, the message type hint for [`crate::decode_with_port`].
    pub fn btp_port(&self) -> Option<u16> {
        self.layers.btp.map(|btp| btp.dst_port())
    }

    /// The message name of the BTP port, if well known ("CAM", "MAPEM", ...).
    pub fn btp_port_name(&self) -> Option<&'static str> {
        self.btp_port().and_then(btp::port_name)
    }
}

fn serialize_hex<S: serde::Serializer>(pdu: &Option<&[u8]>, s: S) -> Result<S::Ok, S::Error> {
    match pdu {
        Some(bytes) => s.serialize_str(&hex::encode(bytes)),
        None => s.serialize_none(),
    }
}

/// Guesses the framing of a datagram, in this order:
/// - C2P: byte 0 a v0/v1 record type and, for DSRC records, an 802.11 data frame with the GN
///   LLC/SNAP header right after the C2P header; NAV records by their exact length;
/// - Ethernet: EtherType 0x8947 at bytes 12-13;
/// - GN: version nibble 1, basic next header 1 or 2, reserved byte 0;
/// - BTP: a well-known destination port;
/// - else facilities.
pub fn detect_framing(bytes: &[u8]) -> Framing {
    let first = bytes.first().copied().unwrap_or(0);
    // An 802.11 data / QoS data frame with the GN LLC/SNAP header starts at `at`.
    let data_frame_at = |at: usize| {
        let llc_at = match bytes.get(at) {
            Some(&ieee80211::FC_QOS_DATA) => at + ieee80211::QOS_DATA_HEADER_LEN,
            Some(&ieee80211::FC_DATA) => at + ieee80211::DATA_HEADER_LEN,
            _ => return false,
        };
        bytes.get(llc_at..llc_at + 8) == Some(&ieee80211::LLC_SNAP_GEONETWORKING[..])
    };
    let c2p = match first {
        0x11 => data_frame_at(c2p::DSRC_RX_HEADER_LEN),
        0x12 => data_frame_at(c2p::DSRC_TX_HEADER_LEN),
        0x13 => bytes.len() == c2p::NAV_LEN,
        0x01 | 0x02 => data_frame_at(c2p::DSRC_RX_HEADER_LEN),
        _ => false,
    };
    if c2p {
        Framing::C2p
    } else if bytes.get(12..14) == Some(&ethernet::ETHER_TYPE_GEONETWORKING.to_be_bytes()) {
        Framing::Ethernet
    } else if matches!(first, 0x11 | 0x12) && bytes.get(1) == Some(&0) {
        Framing::Gn
    } else if bytes.len() >= btp::HEADER_LEN
        && btp::port_name(u16::from_be_bytes([bytes[0], bytes[1]])).is_some()
    {
        Framing::Btp
    } else {
        Framing::Facilities
    }
}

/// Parses one datagram framed as `framing` down to the facilities PDU.
///
/// Every error names its layer and the byte offset from `bytes[0]`. No payload is copied.
pub fn parse_datagram(framing: Framing, bytes: &[u8]) -> Result<Datagram<'_>, LinkError> {
    let framing = match framing {
        Framing::Auto => detect_framing(bytes),
        other => other,
    };
    let mut datagram = Datagram {
        framing,
        layers: Layers::default(),
        pdu: None,
        pdu_offset: None,
        secured_envelope: None,
    };
    match framing {
        Framing::C2p => parse_c2p(bytes, &mut datagram)?,
        Framing::Radiotap => parse_radiotap(bytes, 0, &mut datagram)?,
        Framing::Ieee80211 => parse_ieee80211(bytes, 0, ieee80211::FcsMode::Detect, &mut datagram)?,
        Framing::Ethernet => parse_ethernet(bytes, &mut datagram)?,
        Framing::Gn => parse_geonet(bytes, 0, &mut datagram).map(|_| ())?,
        Framing::Btp => parse_btp(bytes, 0, btp::BtpType::B, &mut datagram)?,
        Framing::Facilities | Framing::Auto => {
            datagram.pdu = Some(bytes);
            datagram.pdu_offset = Some(0);
        }
    }
    Ok(datagram)
}

fn parse_c2p<'a>(bytes: &'a [u8], datagram: &mut Datagram<'a>) -> Result<(), LinkError> {
    let packet = c2p::Packet::new_checked(bytes)?;
    let repr = c2p::Repr::parse(&packet)?;
    datagram.layers.c2p = Some(repr);
    match repr {
        c2p::Repr::Nav { .. } => Ok(()),
        c2p::Repr::DsrcRx { .. } | c2p::Repr::DsrcTx { .. } => {
            let at = repr.buffer_len();
            parse_ieee80211(&bytes[at..], at, ieee80211::FcsMode::Detect, datagram)
        }
    }
}

fn parse_radiotap<'a>(
    bytes: &'a [u8],
    base: usize,
    datagram: &mut Datagram<'a>,
) -> Result<(), LinkError> {
    let header = radiotap::Header::new_checked(bytes).map_err(|e| e.shifted(base))?;
    let repr = radiotap::Repr::parse(&header).map_err(|e| e.shifted(base))?;
    datagram.layers.radiotap = Some(repr);
    let fcs = match repr.fcs {
        Some(true) => ieee80211::FcsMode::Present,
        Some(false) => ieee80211::FcsMode::Absent,
        None => ieee80211::FcsMode::Detect,
    };
    let at = usize::from(repr.length);
    parse_ieee80211(&bytes[at..], base + at, fcs, datagram)
}

fn parse_ieee80211<'a>(
    bytes: &'a [u8],
    base: usize,
    fcs: ieee80211::FcsMode,
    datagram: &mut Datagram<'a>,
) -> Result<(), LinkError> {
    let frame = ieee80211::Frame::new_checked(bytes).map_err(|e| e.shifted(base))?;
    // FCS detection costs a CRC over the frame: only done when bytes trail the GN packet.
    let first_pass = match fcs {
        ieee80211::FcsMode::Detect => ieee80211::FcsMode::Absent,
        known => known,
    };
    let (mut repr, at, len) =
        ieee80211::Repr::parse(&frame, first_pass).map_err(|e| e.shifted(base))?;
    let body = &bytes[at..at + len];
    let span = parse_geonet(body, base + at, datagram)?;
    if fcs == ieee80211::FcsMode::Detect
        && len.saturating_sub(span.packet_len) >= ieee80211::FCS_LEN
        && ieee80211::has_valid_fcs(bytes)
    {
        repr.fcs = true;
        repr.fcs_valid = true;
    }
    datagram.layers.ieee80211 = Some(repr);
    Ok(())
}

fn parse_ethernet<'a>(bytes: &'a [u8], datagram: &mut Datagram<'a>) -> Result<(), LinkError> {
    let frame = ethernet::Frame::new_checked(bytes)?;
    datagram.layers.ethernet = Some(ethernet::Repr::parse(&frame)?);
    parse_geonet(
        &bytes[ethernet::HEADER_LEN..],
        ethernet::HEADER_LEN,
        datagram,
    )?;
    Ok(())
}

/// Parses a GN packet and what it carries; returns where its payload lies in `bytes`.
fn parse_geonet<'a>(
    bytes: &'a [u8],
    base: usize,
    datagram: &mut Datagram<'a>,
) -> Result<geonet::PayloadSpan, LinkError> {
    let (repr, span) = geonet::Repr::parse(bytes).map_err(|e| e.shifted(base))?;
    let next = repr.common.next_header;
    if let Some(envelope) = &repr.secured {
        let at = geonet::basic::HEADER_LEN;
        datagram.secured_envelope = Some(&bytes[at..at + envelope.envelope_len]);
    }
    datagram.layers.geonet = Some(repr);
    let payload = &bytes[span.offset..span.offset + span.len];
    match next {
        geonet::common::NextHeader::BtpA => {
            parse_btp(payload, base + span.offset, btp::BtpType::A, datagram)?
        }
        geonet::common::NextHeader::BtpB => {
            parse_btp(payload, base + span.offset, btp::BtpType::B, datagram)?
        }
        geonet::common::NextHeader::Any | geonet::common::NextHeader::Ipv6 => {}
    }
    Ok(span)
}

fn parse_btp<'a>(
    bytes: &'a [u8],
    base: usize,
    btp_type: btp::BtpType,
    datagram: &mut Datagram<'a>,
) -> Result<(), LinkError> {
    let packet = btp::Packet::new_checked(bytes).map_err(|e| e.shifted(base))?;
    datagram.layers.btp = Some(btp::Repr::parse(&packet, btp_type));
    datagram.pdu = Some(&bytes[btp::HEADER_LEN..]);
    datagram.pdu_offset = Some(base + btp::HEADER_LEN);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_framing_is_listed_once_and_its_serde_name_is_its_name() {
        for (i, framing) in Framing::ALL.iter().enumerate() {
            assert!(!Framing::ALL[..i].contains(framing), "{framing} twice");
            let json = serde_json::to_value(framing).unwrap();
            assert_eq!(json, framing.name());
            assert_eq!(serde_json::from_value::<Framing>(json).unwrap(), *framing);
            assert_eq!(framing.name().parse::<Framing>(), Ok(*framing));
        }
        assert!(Framing::OVER_UDP.iter().all(|f| Framing::ALL.contains(f)));
    }
}
