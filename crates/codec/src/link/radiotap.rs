//! Radiotap capture header (radiotap.org): skipped by its length field. Only the Flags field
//! is read, for its "frame includes FCS" bit.

use super::error::{check_len, Layer, LinkError};

mod field {
    use core::ops::Range;
    pub const VERSION: usize = 0;
    pub const LENGTH: Range<usize> = 2..4;
    pub const PRESENT: Range<usize> = 4..8;
}

/// Length of the fixed part of the radiotap header, in bytes.
pub const MIN_HEADER_LEN: usize = field::PRESENT.end;

/// Present bit of the TSFT field (u64, 8-byte aligned).
const PRESENT_TSFT: u32 = 1 << 0;
/// Present bit of the Flags field (u8).
const PRESENT_FLAGS: u32 = 1 << 1;
/// Present bit saying another present word follows.
const PRESENT_EXT: u32 = 1 << 31;
/// Flags bit: the frame includes the FCS.
const FLAGS_FCS: u8 = 0x10;

buffer_view! {
    /// A read view of a radiotap header.
    Header, checked_by_hand
}

impl<T: AsRef<[u8]>> Header<T> {
    /// Wraps a buffer, failing if it is shorter than 8 bytes or than the length field, or if
    /// the length field is below 8.
    pub fn new_checked(buffer: T) -> Result<Header<T>, LinkError> {
        check_len(Layer::Radiotap, buffer.as_ref(), MIN_HEADER_LEN)?;
        let header = Header { buffer };
        let len = usize::from(header.length());
        let present = header.buffer.as_ref().len();
        if len < MIN_HEADER_LEN || len > present {
            return Err(LinkError::BadLength {
                layer: Layer::Radiotap,
                offset: field::LENGTH.start,
                declared: len,
                present,
            });
        }
        Ok(header)
    }

    /// Version (0).
    pub fn version(&self) -> u8 {
        self.buffer.as_ref()[field::VERSION]
    }

    /// Length of the whole radiotap header, in bytes (little-endian).
    pub fn length(&self) -> u16 {
        let b = &self.buffer.as_ref()[field::LENGTH];
        u16::from_le_bytes([b[0], b[1]])
    }

    /// The first present word.
    pub fn present(&self) -> u32 {
        let b = &self.buffer.as_ref()[field::PRESENT];
        u32::from_le_bytes([b[0], b[1], b[2], b[3]])
    }

    /// The Flags field, if present and inside the header.
    pub fn flags(&self) -> Option<u8> {
        let bytes = &self.buffer.as_ref()[..usize::from(self.length())];
        let present = self.present();
        if present & PRESENT_FLAGS == 0 {
            return None;
        }
        // Skip the extended present words, then the 8-byte-aligned TSFT.
        let mut at = field::PRESENT.start;
        loop {
            let word = bytes.get(at..at + 4)?;
            at += 4;
            if u32::from_le_bytes([word[0], word[1], word[2], word[3]]) & PRESENT_EXT == 0 {
                break;
            }
        }
        if present & PRESENT_TSFT != 0 {
            at = at.div_ceil(8) * 8 + 8;
        }
        bytes.get(at).copied()
    }

    /// The bytes after the header (the 802.11 frame).
    pub fn payload(&self) -> &[u8] {
        &self.buffer.as_ref()[usize::from(self.length())..]
    }
}

/// A parsed radiotap header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Repr {
    /// Header length, in bytes.
    pub length: u16,
    /// The first present word.
    pub present: u32,
    /// The Flags field's FCS bit: `Some(true)` if the frame ends in an FCS, `None` if the
    /// Flags field is absent.
    pub fcs: Option<bool>,
}

impl Repr {
    /// Reads a checked header; a version other than 0 is [`LinkError::BadVersion`].
    pub fn parse<T: AsRef<[u8]>>(header: &Header<T>) -> Result<Repr, LinkError> {
        if header.version() != 0 {
            return Err(LinkError::BadVersion {
                layer: Layer::Radiotap,
                offset: field::VERSION,
                found: header.version(),
                expected: 0,
            });
        }
        Ok(Repr {
            length: header.length(),
            present: header.present(),
            fcs: header.flags().map(|flags| flags & FLAGS_FCS != 0),
        })
    }

    /// Length of the header [`Repr::emit`] writes, in bytes.
    pub fn buffer_len(&self) -> usize {
        MIN_HEADER_LEN + usize::from(self.fcs.is_some())
    }

    /// Writes a minimal header: only the Flags field, when `fcs` is known (other present
    /// bits and the length are recomputed).
    pub fn emit(&self) -> Vec<u8> {
        let len = self.buffer_len();
        let present = if self.fcs.is_some() { PRESENT_FLAGS } else { 0 };
        let mut out = vec![0u8, 0];
        out.extend_from_slice(&(len as u16).to_le_bytes());
        out.extend_from_slice(&present.to_le_bytes());
        if let Some(fcs) = self.fcs {
            out.push(if fcs { FLAGS_FCS } else { 0 });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A radiotap header as Linux mac80211 writes it (TSFT, Flags with FCS, Rate, Channel,
    /// antenna signal), then the first byte of the 802.11 frame.
    static HEADER_BYTES: [u8; 25] = [
        0x00, 0x00, 0x18, 0x00, 0x2f, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07,
        0x08, 0x10, 0x0c, 0x9c, 0x16, 0x00, 0x00, 0xc4, 0x00, 0x88,
    ];

    #[test]
    fn deconstruct() {
        let header = Header::new_checked(&HEADER_BYTES[..]).unwrap();
        assert_eq!(header.version(), 0);
        assert_eq!(header.length(), 24);
        assert_eq!(header.present(), 0x2f);
        assert_eq!(header.flags(), Some(0x10));
        assert_eq!(header.payload(), &[0x88]);
    }

    #[test]
    fn parse() {
        let header = Header::new_checked(&HEADER_BYTES[..]).unwrap();
        let repr = Repr::parse(&header).unwrap();
        assert_eq!(
            repr,
            Repr {
                length: 24,
                present: 0x2f,
                fcs: Some(true)
            }
        );
    }

    #[test]
    fn emit() {
        let repr = Repr {
            length: 9,
            present: PRESENT_FLAGS,
            fcs: Some(false),
        };
        let bytes = repr.emit();
        assert_eq!(bytes, [0, 0, 9, 0, 2, 0, 0, 0, 0]);
        let parsed = Repr::parse(&Header::new_checked(&bytes[..]).unwrap()).unwrap();
        assert_eq!(parsed, repr);
    }

    #[test]
    fn length_beyond_the_buffer_is_bad_length() {
        let err = Header::new_checked(&HEADER_BYTES[..20]).unwrap_err();
        assert_eq!(
            (err.layer(), err.kind(), err.offset()),
            (Layer::Radiotap, "bad_length", 2)
        );
    }
}
