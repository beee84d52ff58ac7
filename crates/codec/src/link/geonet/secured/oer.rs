//! A cursor over canonical OER (ITU-T X.696, the COER of IEEE 1609.2), and the walk that
//! skips a value of a described type.
//!
//! Every length and every SEQUENCE OF quantity read is checked against the bytes left before
//! it is used, so no input makes the reader allocate (it never does), or loop, beyond its own
//! length. Forms that canonical OER forbids (a long length form for a short length, leading
//! zero bytes, a preamble's unused bits set, an empty extension bitmap) are errors: what is
//! signed is the encoding, so there must be only one.

use crate::link::error::{Layer, LinkError};

/// The type of a value the reader can skip: as much of the ASN.1 as is needed to find where
/// the value ends. Tags are automatic (`[0]`, `[1]`, ... in order), as in IEEE 1609.2.
#[derive(Debug)]
pub(crate) enum Ty {
    /// A fixed number of bytes: a fixed-size INTEGER, OCTET STRING or BIT STRING.
    Fixed(usize),
    /// A length determinant and that many bytes: a variable-size OCTET STRING or UTF8String,
    /// or an INTEGER without a fixed-size range.
    Octets,
    /// NULL: no bytes.
    Null,
    /// ENUMERATED.
    Enumerated,
    /// A SEQUENCE: its preamble (the extension bit if `extensible`, a presence bit per
    /// optional field), its fields, then its extension additions (open types).
    Sequence {
        /// Whether the type has an extension marker.
        extensible: bool,
        /// The root fields, in order.
        fields: &'static [Field],
    },
    /// A SEQUENCE OF: a quantity, then that many elements.
    SequenceOf(&'static Ty),
    /// A CHOICE: a tag, then the root alternative it names, or an extension alternative as an
    /// open type.
    Choice {
        /// Whether the type has an extension marker.
        extensible: bool,
        /// The root alternatives, in tag order.
        alternatives: &'static [&'static Ty],
    },
}

/// A root field of a [`Ty::Sequence`].
#[derive(Debug)]
pub(crate) struct Field {
    /// Its type.
    pub(crate) ty: &'static Ty,
    /// OPTIONAL or DEFAULT: it has a presence bit in the preamble.
    pub(crate) optional: bool,
}

impl Field {
    /// A field that is always there.
    pub(crate) const fn required(ty: &'static Ty) -> Field {
        Field {
            ty,
            optional: false,
        }
    }

    /// An OPTIONAL (or DEFAULT) field.
    pub(crate) const fn optional(ty: &'static Ty) -> Field {
        Field { ty, optional: true }
    }
}

/// The presence bits of a SEQUENCE's preamble, read in order.
#[derive(Debug)]
pub(crate) struct Preamble {
    /// Whether the extension bit is set (extension additions follow the root fields).
    pub(crate) extended: bool,
    bits: u64,
    left: u32,
}

impl Preamble {
    /// Whether the next optional field is present.
    pub(crate) fn next(&mut self) -> bool {
        debug_assert!(self.left > 0, "more optional fields read than declared");
        self.left = self.left.saturating_sub(1);
        self.bits & (1 << self.left) != 0
    }
}

/// A position in an OER encoding.
#[derive(Debug, Clone)]
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `bytes`.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    /// Bytes read so far.
    pub(crate) fn position(&self) -> usize {
        self.at
    }

    /// Bytes not yet read.
    pub(crate) fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }

    /// The bytes from `start` to the current position.
    pub(crate) fn since(&self, start: usize) -> &'a [u8] {
        &self.bytes[start..self.at]
    }

    /// A decode error at byte `offset`.
    pub(crate) fn invalid(offset: usize, what: &str) -> LinkError {
        LinkError::SecuredDecode {
            layer: Layer::GnSecured,
            offset,
            detail: what.to_owned(),
        }
    }

    /// The error of an encoding that needs `n` bytes more than the current position: the
    /// envelope is cut (offsets count from its start).
    fn truncated(&self, n: usize) -> LinkError {
        LinkError::Truncated {
            layer: Layer::GnSecured,
            offset: 0,
            needed: self.at.saturating_add(n),
            present: self.bytes.len(),
        }
    }

    /// The next `n` bytes.
    pub(crate) fn take(&mut self, n: usize) -> Result<&'a [u8], LinkError> {
        if n > self.remaining() {
            return Err(self.truncated(n));
        }
        let taken = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(taken)
    }

    /// The next `N` bytes, as an array.
    pub(crate) fn array<const N: usize>(&mut self) -> Result<&'a [u8; N], LinkError> {
        Ok(self.take(N)?.try_into().expect("N bytes taken"))
    }

    /// A one-byte unsigned integer (Uint8).
    pub(crate) fn u8(&mut self) -> Result<u8, LinkError> {
        Ok(self.array::<1>()?[0])
    }

    /// A four-byte unsigned integer (Uint32).
    pub(crate) fn u32(&mut self) -> Result<u32, LinkError> {
        Ok(u32::from_be_bytes(*self.array()?))
    }

    /// An eight-byte unsigned integer (Uint64).
    pub(crate) fn u64(&mut self) -> Result<u64, LinkError> {
        Ok(u64::from_be_bytes(*self.array()?))
    }

    /// A length determinant (X.696 8.6), at most the bytes left after it.
    pub(crate) fn length(&mut self) -> Result<usize, LinkError> {
        let length = self.length_value()?;
        if length > self.remaining() {
            return Err(self.truncated(length));
        }
        Ok(length)
    }

    /// A length determinant's value, unchecked against the bytes left.
    fn length_value(&mut self) -> Result<usize, LinkError> {
        let start = self.at;
        let first = self.u8()?;
        if first & 0x80 == 0 {
            return Ok(usize::from(first));
        }
        let count = usize::from(first & 0x7f);
        let value = self.unsigned_bytes(start, count)?;
        if value < 0x80 {
            return Err(Self::invalid(start, "a long-form length below 128"));
        }
        usize::try_from(value)
            .map_err(|_| Self::invalid(start, "a length beyond the address space"))
    }

    /// `count` bytes read as a big-endian unsigned number with no leading zero byte (its
    /// encoding starting at `start`); at most eight.
    fn unsigned_bytes(&mut self, start: usize, count: usize) -> Result<u64, LinkError> {
        if count == 0 || count > 8 {
            return Err(Self::invalid(start, "a number of 0 or more than 8 bytes"));
        }
        let bytes = self.take(count)?;
        if bytes[0] == 0 && count > 1 {
            return Err(Self::invalid(start, "a number with a leading zero byte"));
        }
        Ok(bytes.iter().fold(0, |value, b| value << 8 | u64::from(*b)))
    }

    /// A length determinant and the bytes it counts (variable-size OCTET STRING, open type).
    pub(crate) fn octets(&mut self) -> Result<&'a [u8], LinkError> {
        let length = self.length()?;
        self.take(length)
    }

    /// A non-negative INTEGER without an upper bound (a PSID): its length, then its bytes.
    pub(crate) fn unsigned(&mut self) -> Result<u64, LinkError> {
        let start = self.at;
        let length = self.length()?;
        self.unsigned_bytes(start, length)
    }

    /// The quantity of a SEQUENCE OF, at most the bytes left: every element here takes a byte
    /// at least, so a larger quantity is a cut (or forged) encoding, truncated.
    pub(crate) fn quantity(&mut self) -> Result<usize, LinkError> {
        let quantity = self.unsigned()?;
        match usize::try_from(quantity) {
            Ok(quantity) if quantity <= self.remaining() => Ok(quantity),
            _ => Err(LinkError::Truncated {
                layer: Layer::GnSecured,
                offset: 0,
                needed: usize::try_from(quantity).map_or(usize::MAX, |q| self.at.saturating_add(q)),
                present: self.bytes.len(),
            }),
        }
    }

    /// An ENUMERATED value: one byte below 128, else a length and a two's-complement number.
    pub(crate) fn enumerated(&mut self) -> Result<i64, LinkError> {
        let start = self.at;
        let first = self.u8()?;
        if first & 0x80 == 0 {
            return Ok(i64::from(first));
        }
        let count = usize::from(first & 0x7f);
        if count == 0 || count > 8 {
            return Err(Self::invalid(
                start,
                "an enumeration of 0 or more than 8 bytes",
            ));
        }
        let bytes = self.take(count)?;
        let value = bytes
            .iter()
            .fold(if bytes[0] & 0x80 != 0 { -1 } else { 0 }, |value, b| {
                value << 8 | i64::from(*b)
            });
        if (0..0x80).contains(&value) {
            return Err(Self::invalid(start, "a long-form enumeration below 128"));
        }
        Ok(value)
    }

    /// A CHOICE's tag: the number of a context-specific tag (automatic tagging).
    pub(crate) fn choice_tag(&mut self) -> Result<u64, LinkError> {
        let start = self.at;
        let first = self.u8()?;
        if first & 0xc0 != 0x80 {
            return Err(Self::invalid(
                start,
                "a CHOICE tag not of the context class",
            ));
        }
        let number = first & 0x3f;
        if number < 0x3f {
            return Ok(u64::from(number));
        }
        let mut value: u64 = 0;
        loop {
            let byte = self.u8()?;
            if value == 0 && byte == 0x80 {
                return Err(Self::invalid(
                    start,
                    "a CHOICE tag with a leading zero group",
                ));
            }
            if value > u64::MAX >> 7 {
                return Err(Self::invalid(start, "a CHOICE tag beyond 64 bits"));
            }
            value = value << 7 | u64::from(byte & 0x7f);
            if byte & 0x80 == 0 {
                break;
            }
        }
        if value < 0x3f {
            return Err(Self::invalid(start, "a long-form CHOICE tag below 63"));
        }
        Ok(value)
    }

    /// A SEQUENCE's preamble: the extension bit if `extensible`, then `optional` presence
    /// bits, in as many bytes as they need; the bits left over must be zero.
    pub(crate) fn preamble(
        &mut self,
        extensible: bool,
        optional: u32,
    ) -> Result<Preamble, LinkError> {
        let start = self.at;
        let count = optional + u32::from(extensible);
        let bytes = self.take(count.div_ceil(8) as usize)?;
        let mut all = bytes
            .iter()
            .fold(0u64, |value, b| value << 8 | u64::from(*b));
        let unused = bytes.len() as u32 * 8 - count;
        if all & ((1 << unused) - 1) != 0 {
            return Err(Self::invalid(start, "a preamble with unused bits set"));
        }
        all >>= unused;
        let extended = extensible && all & (1 << optional) != 0;
        Ok(Preamble {
            extended,
            bits: all & ((1 << optional) - 1),
            left: optional,
        })
    }

    /// A SEQUENCE's extension additions (after its root fields, when its extension bit is
    /// set): the presence bitmap, then each present addition as an open type, skipped.
    pub(crate) fn skip_extensions(&mut self) -> Result<(), LinkError> {
        let start = self.at;
        let bitmap = self.octets()?;
        let Some((&unused, bits)) = bitmap.split_first() else {
            return Err(Self::invalid(start, "an empty extension bitmap"));
        };
        match bits.last() {
            Some(last) if unused <= 7 && last & ((1u8 << unused) - 1) == 0 => {}
            _ => return Err(Self::invalid(start, "a malformed extension bitmap")),
        }
        let present: u32 = bits.iter().map(|b| b.count_ones()).sum();
        if present == 0 {
            return Err(Self::invalid(
                start,
                "an extension bit set with no extension",
            ));
        }
        for _ in 0..present {
            self.octets()?;
        }
        Ok(())
    }

    /// Skips a value of type `ty`.
    pub(crate) fn skip(&mut self, ty: &Ty) -> Result<(), LinkError> {
        match ty {
            Ty::Fixed(n) => self.take(*n).map(drop),
            Ty::Octets => self.octets().map(drop),
            Ty::Null => Ok(()),
            Ty::Enumerated => self.enumerated().map(drop),
            Ty::Sequence { extensible, fields } => {
                let optional = fields.iter().filter(|f| f.optional).count() as u32;
                let mut preamble = self.preamble(*extensible, optional)?;
                for field in *fields {
                    if !field.optional || preamble.next() {
                        self.skip(field.ty)?;
                    }
                }
                if preamble.extended {
                    self.skip_extensions()?;
                }
                Ok(())
            }
            Ty::SequenceOf(element) => {
                for _ in 0..self.quantity()? {
                    self.skip(element)?;
                }
                Ok(())
            }
            Ty::Choice {
                extensible,
                alternatives,
            } => {
                let start = self.at;
                let tag = self.choice_tag()?;
                match usize::try_from(tag).ok().and_then(|t| alternatives.get(t)) {
                    Some(alternative) => self.skip(alternative),
                    None if *extensible => self.octets().map(drop),
                    None => Err(Self::invalid(start, "a CHOICE tag of no alternative")),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_are_canonical_and_bounded() {
        assert_eq!(
            Reader::new(&[0x05, 1, 2, 3, 4, 5]).octets().unwrap(),
            &[1, 2, 3, 4, 5]
        );
        let mut long = vec![0x81, 0x80];
        long.extend([7; 128]);
        assert_eq!(Reader::new(&long).octets().unwrap().len(), 128);
        let kind = |bytes: &[u8]| Reader::new(bytes).octets().unwrap_err().kind();
        // 5 bytes announced, 4 present; a long form for 5; a leading zero; a 2^40 length.
        assert_eq!(kind(&[0x05, 1, 2, 3, 4]), "truncated");
        assert_eq!(kind(&[0x81, 0x05, 1, 2, 3, 4, 5]), "secured_decode");
        assert_eq!(kind(&[0x82, 0x00, 0x80]), "secured_decode");
        assert_eq!(kind(&[0x85, 0x01, 0, 0, 0, 0]), "truncated");
        assert_eq!(kind(&[0x80]), "secured_decode");
    }

    #[test]
    fn a_quantity_beyond_the_bytes_left_is_refused() {
        // 6.4 billion elements announced in five bytes, three bytes left.
        let mut reader = Reader::new(&[0x05, 0x01, 0x7d, 0x78, 0x40, 0x00, 1, 2, 3]);
        assert_eq!(
            reader.quantity().unwrap_err(),
            LinkError::Truncated {
                layer: Layer::GnSecured,
                offset: 0,
                needed: 6 + 6_400_000_000,
                present: 9
            }
        );
        assert_eq!(Reader::new(&[0x01, 0x03, 1, 2, 3]).quantity().unwrap(), 3);
        let kind = |bytes: &[u8]| Reader::new(bytes).quantity().unwrap_err().kind();
        assert_eq!(kind(&[0x01, 0x04, 1, 2, 3]), "truncated");
    }

    #[test]
    fn tags_enumerations_and_preambles() {
        assert_eq!(Reader::new(&[0x82]).choice_tag().unwrap(), 2);
        assert_eq!(Reader::new(&[0xbf, 0x40]).choice_tag().unwrap(), 64);
        assert!(Reader::new(&[0xbf, 0x3e]).choice_tag().is_err());
        assert!(Reader::new(&[0x42]).choice_tag().is_err());
        assert_eq!(Reader::new(&[0x01]).enumerated().unwrap(), 1);
        assert_eq!(Reader::new(&[0x81, 0x80]).enumerated().unwrap(), -128);
        assert_eq!(Reader::new(&[0x82, 0x00, 0x80]).enumerated().unwrap(), 128);
        assert!(Reader::new(&[0x81, 0x05]).enumerated().is_err());
        // Extensible, three optional fields: extension bit clear, fields 1 and 3 present.
        let mut preamble = Reader::new(&[0b0101_0000]).preamble(true, 3).unwrap();
        assert!(!preamble.extended);
        assert_eq!(
            [preamble.next(), preamble.next(), preamble.next()],
            [true, false, true]
        );
        assert!(Reader::new(&[0b0101_0001]).preamble(true, 3).is_err());
    }

    #[test]
    fn skips_a_described_value_and_its_extensions() {
        static POINT: Ty = Ty::Fixed(2);
        static SHAPE: Ty = Ty::Sequence {
            extensible: true,
            fields: &[
                Field::required(&POINT),
                Field::optional(&Ty::SequenceOf(&POINT)),
            ],
        };
        // Preamble: extended, list present; one point; a list of two; one extension of 3
        // bytes (bitmap: 7 unused bits, one set bit).
        let bytes = [
            0b1100_0000,
            1,
            2,
            0x01,
            0x02,
            3,
            4,
            5,
            6,
            0x02,
            0x07,
            0x80,
            0x03,
            9,
            9,
            9,
            0xee,
        ];
        let mut reader = Reader::new(&bytes);
        reader.skip(&SHAPE).unwrap();
        assert_eq!(reader.remaining(), 1);
        // An unknown alternative of an extensible CHOICE is skipped by its length.
        static EITHER: Ty = Ty::Choice {
            extensible: true,
            alternatives: &[&POINT],
        };
        let mut reader = Reader::new(&[0x85, 0x02, 1, 2, 0xee]);
        reader.skip(&EITHER).unwrap();
        assert_eq!(reader.remaining(), 1);
    }
}
