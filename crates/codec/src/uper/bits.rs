//! A bit cursor over octets: reads fields of up to 64 bits, most significant bit first, with
//! one unaligned 8-octet load per field.

use std::borrow::Cow;

/// The reader's bits run out before the field does (the caller turns this into a rasn error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct OutOfBits;

/// Position `pos` (in bits) inside `bytes`, limited to `end` bits (an open type's extent, or
/// the whole input).
#[derive(Debug, Clone, Copy)]
pub(super) struct BitReader<'a> {
    bytes: &'a [u8],
    pos: usize,
    end: usize,
}

impl<'a> BitReader<'a> {
    /// A reader over all of `bytes`.
    pub(super) fn new(bytes: &'a [u8]) -> Self {
        Self {
            bytes,
            pos: 0,
            end: bytes.len() * 8,
        }
    }

    /// The current position in bits from the start of the input.
    pub(super) fn position(&self) -> usize {
        self.pos
    }

    /// Bits left before the limit.
    #[inline(always)]
    pub(super) fn remaining(&self) -> usize {
        self.end - self.pos
    }

    /// The limit in bits from the start of the input.
    pub(super) fn end(&self) -> usize {
        self.end
    }

    /// Moves the limit to `end` (an open type's last bit); `end` must not pass the input.
    pub(super) fn set_end(&mut self, end: usize) {
        debug_assert!(end <= self.bytes.len() * 8);
        self.end = end;
    }

    /// Skips `count` bits.
    pub(super) fn skip(&mut self, count: usize) -> Result<(), OutOfBits> {
        if count > self.remaining() {
            return Err(OutOfBits);
        }
        self.pos += count;
        Ok(())
    }

    /// Reads one bit.
    #[inline(always)]
    pub(super) fn bit(&mut self) -> Result<bool, OutOfBits> {
        if self.pos >= self.end {
            return Err(OutOfBits);
        }
        let value = self.bytes[self.pos >> 3] >> (7 - (self.pos & 7)) & 1;
        self.pos += 1;
        Ok(value == 1)
    }

    /// Reads `count` (at most 64) bits as an unsigned number.
    #[inline(always)]
    pub(super) fn bits(&mut self, count: u32) -> Result<u64, OutOfBits> {
        debug_assert!(count <= 64);
        if count as usize > self.remaining() {
            return Err(OutOfBits);
        }
        let value = match count {
            0..=57 => self.peek_57(count),
            _ => {
                let high = self.peek_57(32);
                self.pos += 32;
                let low = self.peek_57(count - 32);
                self.pos -= 32;
                high << (count - 32) | low
            }
        };
        self.pos += count as usize;
        Ok(value)
    }

    /// The next `count` (0..=57) bits without moving; bits past the input read as zero (the
    /// caller has checked `count` against the limit).
    #[inline(always)]
    fn peek_57(&self, count: u32) -> u64 {
        let byte = self.pos >> 3;
        let word = match self.bytes.get(byte..byte + 8) {
            Some(eight) => u64::from_be_bytes(eight.try_into().expect("eight octets")),
            None => {
                let mut padded = [0u8; 8];
                let tail = &self.bytes[byte.min(self.bytes.len())..];
                padded[..tail.len()].copy_from_slice(tail);
                u64::from_be_bytes(padded)
            }
        };
        // Two shifts keep count = 0 defined (a shift by 64 is not).
        (word << (self.pos & 7)) >> 1 >> (63 - count)
    }

    /// The next `count` octets (`count * 8` bits), borrowed when the position is on an octet
    /// boundary, otherwise shifted into a new vector.
    pub(super) fn octets(&mut self, count: usize) -> Result<Cow<'a, [u8]>, OutOfBits> {
        let bits = count.checked_mul(8).ok_or(OutOfBits)?;
        if bits > self.remaining() {
            return Err(OutOfBits);
        }
        if self.pos & 7 == 0 {
            let start = self.pos >> 3;
            self.pos += bits;
            return Ok(Cow::Borrowed(&self.bytes[start..start + count]));
        }
        let mut copy = Vec::with_capacity(count);
        for _ in 0..count {
            copy.push(self.bits(8)? as u8);
        }
        Ok(Cow::Owned(copy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_cross_octet_boundaries() {
        let bytes = [0b1011_0011, 0b0101_1100, 0xff, 0x00];
        let mut r = BitReader::new(&bytes);
        assert_eq!(r.bits(3), Ok(0b101));
        assert_eq!(r.bit(), Ok(true));
        assert_eq!(r.bits(7), Ok(0b001_1010));
        assert_eq!(r.bits(13), Ok(0b1_1100_1111_1111));
        assert_eq!(r.remaining(), 8);
        assert_eq!(r.bits(9), Err(OutOfBits));
        assert_eq!(r.bits(8), Ok(0));
        assert_eq!(r.bit(), Err(OutOfBits));
    }

    #[test]
    fn wide_fields_are_read_in_two_parts() {
        let bytes: Vec<u8> = (1..=10).collect();
        let mut r = BitReader::new(&bytes);
        r.skip(4).unwrap();
        let expected = (u128::from_be_bytes({
            let mut b = [0u8; 16];
            b[..10].copy_from_slice(&bytes);
            b
        }) >> (128 - 4 - 64)) as u64;
        assert_eq!(r.bits(64), Ok(expected));
        assert_eq!(r.position(), 68);
    }

    #[test]
    fn octets_borrow_when_aligned_and_copy_otherwise() {
        let bytes = [0x12, 0x34, 0x56];
        let mut r = BitReader::new(&bytes);
        assert!(matches!(r.octets(1), Ok(Cow::Borrowed(&[0x12]))));
        r.skip(4).unwrap();
        assert_eq!(r.octets(1), Ok(Cow::Owned(vec![0x45])));
        let mut r = BitReader::new(&bytes);
        r.set_end(12);
        assert_eq!(r.octets(2), Err(OutOfBits));
    }
}
