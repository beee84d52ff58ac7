//! IEEE 802.11 (OCB) data and QoS data frames with LLC/SNAP for GeoNetworking, and the
//! optional 4-byte FCS (CRC-32, IEEE 802.11 clause 9.2.4.8).
//!
//! Data: frame control 0x08 0x00, 24-byte header. QoS data: 0x88 0x00, 26 bytes. Then LLC/SNAP
//! `AA AA 03 00 00 00 89 47`. Multi-byte MAC fields are little-endian.

use super::error::{check_len, Layer, LinkError};
use super::ethernet::MacAddress;

mod field {
    use core::ops::Range;
    pub const FC_TYPE: usize = 0;
    pub const FC_FLAGS: usize = 1;
    pub const DURATION: Range<usize> = 2..4;
    pub const ADDR1: Range<usize> = 4..10;
    pub const ADDR2: Range<usize> = 10..16;
    pub const ADDR3: Range<usize> = 16..22;
    pub const SEQUENCE: Range<usize> = 22..24;
    pub const QOS: Range<usize> = 24..26;
}

/// Header length of a data frame, in bytes.
pub const DATA_HEADER_LEN: usize = field::SEQUENCE.end;
/// Header length of a QoS data frame, in bytes.
pub const QOS_DATA_HEADER_LEN: usize = field::QOS.end;
/// LLC/SNAP header carrying GeoNetworking.
pub const LLC_SNAP_GEONETWORKING: [u8; 8] = [0xaa, 0xaa, 0x03, 0x00, 0x00, 0x00, 0x89, 0x47];
/// Length of the frame check sequence, in bytes.
pub const FCS_LEN: usize = 4;

/// Frame control byte 0 of a data frame (type 2, subtype 0).
pub const FC_DATA: u8 = 0x08;
/// Frame control byte 0 of a QoS data frame (type 2, subtype 8).
pub const FC_QOS_DATA: u8 = 0x88;
/// Frame control flags: to DS and from DS (a 4-address frame).
const FLAGS_TO_FROM_DS: u8 = 0x03;
/// Frame control flags: protected frame.
const FLAG_PROTECTED: u8 = 0x40;

/// Whether the frame ends in an FCS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FcsMode {
    /// The last 4 bytes are the FCS.
    Present,
    /// No FCS.
    Absent,
    /// Unknown: an FCS is taken to be there if the last 4 bytes are the CRC-32 of the rest.
    Detect,
}

buffer_view! {
    /// A read/write view of an 802.11 data or QoS data frame.
    Frame, Layer::Ieee80211, announced_after = 2
}

impl<T: AsRef<[u8]>> Frame<T> {
    /// Frame control byte 0 (protocol version, type, subtype).
    pub fn type_subtype(&self) -> u8 {
        self.buffer.as_ref()[field::FC_TYPE]
    }

    /// Frame control byte 1 (to/from DS, more fragments, retry, ..., protected, order).
    pub fn flags(&self) -> u8 {
        self.buffer.as_ref()[field::FC_FLAGS]
    }

    /// Whether this is a QoS data frame (with the 2-byte QoS control field).
    pub fn is_qos(&self) -> bool {
        self.type_subtype() == FC_QOS_DATA
    }

    /// Header length, in bytes: 26 for QoS data, else 24.
    pub fn header_len(&self) -> usize {
        if self.is_qos() {
            QOS_DATA_HEADER_LEN
        } else {
            DATA_HEADER_LEN
        }
    }

    /// Duration / ID, microseconds.
    pub fn duration_us(&self) -> u16 {
        le16(&self.buffer.as_ref()[field::DURATION])
    }

    /// Address 1 (receiver / destination).
    pub fn addr1(&self) -> MacAddress {
        MacAddress::from_slice(&self.buffer.as_ref()[field::ADDR1])
    }

    /// Address 2 (transmitter / source).
    pub fn addr2(&self) -> MacAddress {
        MacAddress::from_slice(&self.buffer.as_ref()[field::ADDR2])
    }

    /// Address 3 (BSSID; wildcard ff:ff:ff:ff:ff:ff outside a BSS).
    pub fn addr3(&self) -> MacAddress {
        MacAddress::from_slice(&self.buffer.as_ref()[field::ADDR3])
    }

    /// Sequence control (sequence number << 4 | fragment number).
    pub fn sequence_control(&self) -> u16 {
        le16(&self.buffer.as_ref()[field::SEQUENCE])
    }

    /// QoS control, for QoS data frames.
    pub fn qos_control(&self) -> Option<u16> {
        self.is_qos()
            .then(|| le16(&self.buffer.as_ref()[field::QOS]))
    }

    /// The bytes after the MAC header (LLC/SNAP, payload and possibly the FCS).
    pub fn payload(&self) -> &[u8] {
        &self.buffer.as_ref()[self.header_len()..]
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Frame<T> {
    /// Sets frame control (type/subtype byte and flags byte).
    pub fn set_frame_control(&mut self, type_subtype: u8, flags: u8) {
        self.buffer.as_mut()[field::FC_TYPE] = type_subtype;
        self.buffer.as_mut()[field::FC_FLAGS] = flags;
    }

    /// Sets duration / ID, microseconds.
    pub fn set_duration_us(&mut self, value: u16) {
        self.buffer.as_mut()[field::DURATION].copy_from_slice(&value.to_le_bytes());
    }

    /// Sets the three addresses.
    pub fn set_addresses(&mut self, addr1: MacAddress, addr2: MacAddress, addr3: MacAddress) {
        self.buffer.as_mut()[field::ADDR1].copy_from_slice(&addr1.0);
        self.buffer.as_mut()[field::ADDR2].copy_from_slice(&addr2.0);
        self.buffer.as_mut()[field::ADDR3].copy_from_slice(&addr3.0);
    }

    /// Sets sequence control.
    pub fn set_sequence_control(&mut self, value: u16) {
        self.buffer.as_mut()[field::SEQUENCE].copy_from_slice(&value.to_le_bytes());
    }

    /// Sets QoS control (the frame control must say QoS data).
    pub fn set_qos_control(&mut self, value: u16) {
        self.buffer.as_mut()[field::QOS].copy_from_slice(&value.to_le_bytes());
    }
}

/// A parsed 802.11 data frame header (with its LLC/SNAP and FCS status).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Repr {
    /// Frame control flags byte.
    pub flags: u8,
    /// Duration / ID, microseconds.
    pub duration_us: u16,
    /// Address 1: destination.
    pub destination: MacAddress,
    /// Address 2: source.
    pub source: MacAddress,
    /// Address 3: BSSID.
    pub bssid: MacAddress,
    /// Sequence control (sequence number << 4 | fragment).
    pub sequence_control: u16,
    /// QoS control; `Some` makes a QoS data frame (0x88), `None` a data frame (0x08).
    pub qos_control: Option<u16>,
    /// The frame ends in a (valid or not) 4-byte FCS.
    pub fcs: bool,
    /// The FCS matches the CRC-32 of the frame (false when there is no FCS).
    pub fcs_valid: bool,
}

impl Repr {
    /// Reads a checked frame: a data or QoS data frame, unprotected, 3 addresses, then
    /// LLC/SNAP for GeoNetworking. Returns the header and the span (offset, length) of the
    /// GeoNetworking packet, FCS excluded.
    pub fn parse<T: AsRef<[u8]>>(
        frame: &Frame<T>,
        fcs_mode: FcsMode,
    ) -> Result<(Repr, usize, usize), LinkError> {
        let bytes = frame.buffer.as_ref();
        let type_subtype = frame.type_subtype();
        if (type_subtype != FC_DATA && type_subtype != FC_QOS_DATA)
            || frame.flags() & FLAGS_TO_FROM_DS == FLAGS_TO_FROM_DS
            || frame.flags() & FLAG_PROTECTED != 0
        {
            return Err(LinkError::UnsupportedFrame {
                layer: Layer::Ieee80211,
                offset: field::FC_TYPE,
                frame_control: u16::from_be_bytes([type_subtype, frame.flags()]),
            });
        }
        let llc_at = frame.header_len();
        let llc = &bytes[llc_at..];
        check_len(Layer::LlcSnap, llc, LLC_SNAP_GEONETWORKING.len())
            .map_err(|e| e.shifted(llc_at))?;
        if llc[..8] != LLC_SNAP_GEONETWORKING {
            let is_snap = llc[..6] == LLC_SNAP_GEONETWORKING[..6];
            return Err(LinkError::NotGeoNetworking {
                layer: Layer::LlcSnap,
                offset: llc_at,
                value: if is_snap {
                    u16::from_be_bytes([llc[6], llc[7]])
                } else {
                    0xffff
                },
            });
        }
        let body_at = llc_at + LLC_SNAP_GEONETWORKING.len();
        let (fcs, fcs_valid) = match fcs_mode {
            FcsMode::Absent => (false, false),
            FcsMode::Present => {
                check_len(Layer::Ieee80211, bytes, body_at + FCS_LEN)?;
                (true, has_valid_fcs(bytes))
            }
            FcsMode::Detect => {
                let valid = bytes.len() >= body_at + FCS_LEN && has_valid_fcs(bytes);
                (valid, valid)
            }
        };
        let end = bytes.len() - if fcs { FCS_LEN } else { 0 };
        Ok((
            Repr {
                flags: frame.flags(),
                duration_us: frame.duration_us(),
                destination: frame.addr1(),
                source: frame.addr2(),
                bssid: frame.addr3(),
                sequence_control: frame.sequence_control(),
                qos_control: frame.qos_control(),
                fcs,
                fcs_valid,
            },
            body_at,
            end - body_at,
        ))
    }

    /// Length of MAC header plus LLC/SNAP, in bytes (the FCS is not counted).
    pub fn buffer_len(&self) -> usize {
        let header = if self.qos_control.is_some() {
            QOS_DATA_HEADER_LEN
        } else {
            DATA_HEADER_LEN
        };
        header + LLC_SNAP_GEONETWORKING.len()
    }

    /// The whole frame around `payload` (a GN packet): header, LLC/SNAP, payload, and the
    /// FCS (computed) when `fcs` is set.
    pub fn emit(&self, payload: &[u8]) -> Vec<u8> {
        let mut out = vec![0u8; self.buffer_len()];
        let mut frame = Frame::new_unchecked(&mut out[..]);
        let type_subtype = if self.qos_control.is_some() {
            FC_QOS_DATA
        } else {
            FC_DATA
        };
        frame.set_frame_control(
            type_subtype,
            self.flags & !(FLAGS_TO_FROM_DS | FLAG_PROTECTED),
        );
        frame.set_duration_us(self.duration_us);
        frame.set_addresses(self.destination, self.source, self.bssid);
        frame.set_sequence_control(self.sequence_control);
        if let Some(qos) = self.qos_control {
            frame.set_qos_control(qos);
        }
        let llc_at = out.len() - LLC_SNAP_GEONETWORKING.len();
        out[llc_at..].copy_from_slice(&LLC_SNAP_GEONETWORKING);
        out.extend_from_slice(payload);
        if self.fcs {
            let crc = crc32(&out);
            out.extend_from_slice(&crc.to_le_bytes());
        }
        out
    }
}

/// Whether the last 4 bytes of `frame` are the little-endian CRC-32 of the bytes before them.
pub fn has_valid_fcs(frame: &[u8]) -> bool {
    match frame.len().checked_sub(FCS_LEN) {
        Some(split) => {
            let (body, fcs) = frame.split_at(split);
            crc32(body).to_le_bytes() == fcs
        }
        None => false,
    }
}

/// The CRC-32 of IEEE 802.3 / 802.11 (reflected polynomial 0xEDB88320, initial and final
/// value 0xFFFFFFFF), byte-wise with a table built at compile time.
pub fn crc32(bytes: &[u8]) -> u32 {
    !bytes.iter().fold(!0u32, |crc, &b| {
        CRC_TABLE[usize::from((crc as u8) ^ b)] ^ (crc >> 8)
    })
}

const CRC_TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

/// Little-endian u16 of a 2-byte slice (the caller's field range guarantees the length).
fn le16(bytes: &[u8]) -> u16 {
    u16::from_le_bytes([bytes[0], bytes[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A QoS data header as a Commsignia OBU sends a CAM (broadcast, TID 0), the LLC/SNAP
    /// header and the first 4 bytes of the GN basic header of the boslx capture's frame 1.
    static FRAME_BYTES: [u8; 38] = [
        0x88, 0x00, 0x00, 0x00, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xae, 0x93, 0x1b, 0xf6, 0x5e,
        0x6b, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x10, 0x00, 0x00, 0x00, 0xaa, 0xaa, 0x03, 0x00,
        0x00, 0x00, 0x89, 0x47, 0x12, 0x00, 0x05, 0x01,
    ];

    fn repr() -> Repr {
        Repr {
            flags: 0,
            duration_us: 0,
            destination: MacAddress::BROADCAST,
            source: MacAddress([0xae, 0x93, 0x1b, 0xf6, 0x5e, 0x6b]),
            bssid: MacAddress::BROADCAST,
            sequence_control: 0x0010,
            qos_control: Some(0),
            fcs: false,
            fcs_valid: false,
        }
    }

    #[test]
    fn deconstruct() {
        let frame = Frame::new_checked(&FRAME_BYTES[..]).unwrap();
        assert!(frame.is_qos());
        assert_eq!(frame.header_len(), 26);
        assert_eq!(frame.addr1(), MacAddress::BROADCAST);
        assert_eq!(frame.addr2().to_string(), "ae:93:1b:f6:5e:6b");
        assert_eq!(frame.sequence_control() >> 4, 1);
        assert_eq!(frame.qos_control(), Some(0));
        assert_eq!(&frame.payload()[..8], &LLC_SNAP_GEONETWORKING);
    }

    #[test]
    fn construct() {
        let mut bytes = [0u8; 26];
        let mut frame = Frame::new_unchecked(&mut bytes[..]);
        frame.set_frame_control(0x88, 0);
        frame.set_duration_us(0);
        frame.set_addresses(
            MacAddress::BROADCAST,
            MacAddress([0xae, 0x93, 0x1b, 0xf6, 0x5e, 0x6b]),
            MacAddress::BROADCAST,
        );
        frame.set_sequence_control(0x0010);
        frame.set_qos_control(0);
        assert_eq!(bytes, FRAME_BYTES[..26]);
    }

    #[test]
    fn parse() {
        let frame = Frame::new_checked(&FRAME_BYTES[..]).unwrap();
        let (parsed, at, len) = Repr::parse(&frame, FcsMode::Detect).unwrap();
        assert_eq!(parsed, repr());
        assert_eq!((at, len), (34, 4));
    }

    #[test]
    fn emit() {
        assert_eq!(repr().emit(&FRAME_BYTES[34..]), FRAME_BYTES);
        let with_fcs = Repr {
            fcs: true,
            fcs_valid: true,
            ..repr()
        }
        .emit(&FRAME_BYTES[34..]);
        assert!(has_valid_fcs(&with_fcs));
        let frame = Frame::new_checked(&with_fcs[..]).unwrap();
        let (parsed, at, len) = Repr::parse(&frame, FcsMode::Detect).unwrap();
        assert!(parsed.fcs && parsed.fcs_valid);
        assert_eq!((at, len), (34, 4));
    }

    #[test]
    fn crc32_check_value() {
        // The CRC-32 check value of "123456789" (Koopman / reveng catalogue).
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
    }

    #[test]
    fn beacon_and_protected_frames_are_unsupported() {
        let mut bytes = FRAME_BYTES;
        bytes[0] = 0x80;
        let frame = Frame::new_checked(&bytes[..]).unwrap();
        let err = Repr::parse(&frame, FcsMode::Absent).unwrap_err();
        assert_eq!((err.kind(), err.offset()), ("unsupported_frame", 0));
        bytes[0] = 0x88;
        bytes[1] = 0x40;
        let frame = Frame::new_checked(&bytes[..]).unwrap();
        assert_eq!(
            Repr::parse(&frame, FcsMode::Absent).unwrap_err().kind(),
            "unsupported_frame"
        );
    }

    #[test]
    fn ipv6_snap_is_not_geonetworking() {
        let mut bytes = FRAME_BYTES;
        bytes[32] = 0x86;
        bytes[33] = 0xdd;
        let frame = Frame::new_checked(&bytes[..]).unwrap();
        let err = Repr::parse(&frame, FcsMode::Absent).unwrap_err();
        assert_eq!(err.layer(), Layer::LlcSnap);
        assert_eq!(err.offset(), 26);
    }
}
