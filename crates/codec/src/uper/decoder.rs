//! [`FastDecoder`]: an unaligned PER (X.691) implementation of rasn's `Decoder` trait for the
//! generated bindings, with fixed-width bit reads instead of rasn's bit-slice machinery.
//!
//! It covers what the ETSI modules use (constrained, extensible and unconstrained integers,
//! enumerations, sequences with optional fields and extension additions, extension groups,
//! choices, sequence-of, octet and bit strings, UTF8String, IA5String, open types). Anything else, and
//! any encoding it is not sure of (fragmented lengths, extension bitmaps over 64 bits,
//! normally-small numbers of 64 or more, other known-multiplier strings and permitted
//! alphabets), ends in an error; [`super::decode_with_remainder`] then asks rasn's own decoder,
//! which has the last word on every error. The decoder therefore never needs to be lenient:
//! where it succeeds, it must give what rasn gives (tested in `tests/fast_decoder.rs`).

use rasn::de::Error as _;
use rasn::error::DecodeError;
use rasn::types::constraints::{Bounded, Extensible, Size};
use rasn::types::fields::Fields;
use rasn::types::{
    self, Constraints, Constructed, DecodeChoice, Enumerated, IntegerType, Tag, TagTree,
};
use rasn::{Codec, Decode};

use super::bits::{BitReader, OutOfBits};

type DecodeResult<T> = core::result::Result<T, DecodeError>;

/// Nesting allowed before the decoder gives up (rasn's own limit is 128, so rasn decides
/// anything deeper).
const MAX_DEPTH: u32 = 64;

/// Lengths below this are a single constrained field or a one- or two-octet determinant;
/// X.691 fragments (16K items and more) are left to rasn.
const SIXTEEN_K: usize = 16 * 1024;

/// Largest size-constraint upper bound that makes a length a constrained whole number
/// (X.691 §11.9.3.3).
const SIXTY_FOUR_K: usize = 64 * 1024;

/// The error for "not decided here": rasn decides.
fn unsure(what: &str) -> DecodeError {
    DecodeError::custom(format_args!("fast decoder: {what}"), Codec::Uper)
}

impl From<OutOfBits> for DecodeError {
    fn from(_: OutOfBits) -> Self {
        unsure("input ends early")
    }
}

/// Presence bits of the innermost SEQUENCE: its root OPTIONAL/DEFAULT fields, and its
/// extension additions once their bitmap has been read.
#[derive(Debug, Clone, Copy, Default)]
struct SequenceState {
    /// Root presence bits not yet consumed, left-aligned (first field in the top bit).
    root: u64,
    /// How many of them are left.
    root_left: u32,
    /// The extension bit was set: extension additions follow the root.
    extended: bool,
    /// Known extension additions (the type's list), at most 64.
    known: u32,
    /// Known additions that are not OPTIONAL/DEFAULT, left-aligned.
    required: u64,
    /// The additions bitmap, once read.
    additions: Option<Additions>,
}

/// The extension additions bitmap of a sequence (X.691 §19.7-19.9).
#[derive(Debug, Clone, Copy)]
struct Additions {
    /// Presence bits, left-aligned.
    present: u64,
    /// Bits in the bitmap.
    count: u32,
    /// Known additions consumed so far.
    cursor: u32,
}

/// Bits needed for a constrained whole number of `range` values (X.691 §11.5.7.1).
fn bits_for_range(range: u128) -> u32 {
    if range <= 1 {
        0
    } else {
        u128::BITS - (range - 1).leading_zeros()
    }
}

/// Unaligned PER decoder over one input (see the module documentation).
pub(super) struct FastDecoder<'a> {
    reader: BitReader<'a>,
    depth: u32,
    sequence: SequenceState,
}

impl<'a> FastDecoder<'a> {
    /// A decoder at the start of `bytes`.
    pub(super) fn new(bytes: &'a [u8]) -> Self {
        Self {
            reader: BitReader::new(bytes),
            depth: 0,
            sequence: SequenceState::default(),
        }
    }

    /// After a complete value at the start of the input: consumes the final padding to the
    /// octet boundary (X.691 §11.1; an empty value is one zero octet) and returns the number
    /// of whole octets left.
    pub(super) fn finish_with_remainder(mut self) -> DecodeResult<usize> {
        self.padding_from(0)?;
        Ok(self.reader.remaining() / 8)
    }

    /// Consumes the padding of a complete encoding that started at bit `start_bit` (an octet
    /// boundary of the input).
    fn padding_from(&mut self, start_bit: usize) -> DecodeResult<()> {
        let consumed = self.reader.position() - start_bit;
        if consumed == 0 {
            if self.reader.bits(8)? != 0 {
                return Err(unsure("nonzero octet for an empty value"));
            }
            return Ok(());
        }
        self.reader.skip((8 - consumed % 8) % 8)?;
        Ok(())
    }

    /// One level deeper (sequence, sequence-of, choice), refused past [`MAX_DEPTH`].
    fn enter(&mut self) -> DecodeResult<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(unsure("nesting too deep"));
        }
        Ok(())
    }

    /// Back out of one level.
    fn leave(&mut self) {
        self.depth -= 1;
    }

    /// The extension bit, when the constraints make the type extensible.
    #[inline(always)]
    fn extension_bit(&mut self, constraints: &Constraints) -> DecodeResult<bool> {
        Ok(constraints.extensible() && self.reader.bit()?)
    }

    /// A normally small non-negative whole number (X.691 §11.6); the large form is left to
    /// rasn.
    fn normally_small(&mut self) -> DecodeResult<usize> {
        if self.reader.bit()? {
            return Err(unsure("normally small number of 64 or more"));
        }
        Ok(self.reader.bits(6)? as usize)
    }

    /// An unconstrained length determinant (X.691 §11.9.3.6-11.9.3.7) below 16K.
    fn unconstrained_length(&mut self) -> DecodeResult<usize> {
        if !self.reader.bit()? {
            return Ok(self.reader.bits(7)? as usize);
        }
        if !self.reader.bit()? {
            return Ok(self.reader.bits(14)? as usize);
        }
        Err(unsure("fragmented length"))
    }

    /// The length of a SEQUENCE OF, SET OF, string or open type under an optional size
    /// constraint (X.691 §11.9), after the extension bit; checked against the constraint.
    fn length(&mut self, size: Option<&Extensible<Size>>) -> DecodeResult<usize> {
        let Some(size) = size else {
            return self.unconstrained_length();
        };
        let length = match size.constraint.start_and_end() {
            (Some(&lower), Some(&upper)) if upper < SIXTY_FOUR_K => {
                let range = size.constraint.range().unwrap_or_default();
                match range {
                    0 => return Err(unsure("empty size range")),
                    1 => lower,
                    _ => {
                        let offset = self.reader.bits(bits_for_range(range as u128))? as usize;
                        lower
                            .checked_add(offset)
                            .ok_or_else(|| unsure("length overflows"))?
                    }
                }
            }
            _ => self.unconstrained_length()?,
        };
        if !size.constraint.contains(&length) {
            return Err(unsure("length outside its size constraint"));
        }
        Ok(length)
    }

    /// The extension bit and the length of a size-constrained container.
    fn container_length(&mut self, constraints: &Constraints) -> DecodeResult<usize> {
        let extended = self.extension_bit(constraints)?;
        let size = constraints.size().filter(|_| !extended);
        self.length(size)
    }

    /// Decodes `decode` inside the open type that follows (length in octets, X.691 §11.2),
    /// which must fill it exactly up to its final padding. The sequence state of the
    /// enclosing type is kept aside meanwhile.
    fn open_type<T>(
        &mut self,
        decode: impl FnOnce(&mut Self) -> DecodeResult<T>,
    ) -> DecodeResult<T> {
        let length = self.unconstrained_length()?;
        let start = self.reader.position();
        let end = start + length * 8;
        if end > self.reader.end() {
            return Err(unsure("open type longer than its input"));
        }
        let outer_end = self.reader.end();
        let outer = std::mem::take(&mut self.sequence);
        self.reader.set_end(end);
        let value = decode(self).and_then(|value| {
            self.padding_from(start)?;
            if self.reader.remaining() != 0 {
                return Err(unsure("open type not filled"));
            }
            Ok(value)
        });
        self.reader.set_end(outer_end);
        self.sequence = outer;
        value
    }

    /// The presence bit of the next root OPTIONAL/DEFAULT field.
    fn next_root_present(&mut self) -> DecodeResult<bool> {
        let state = &mut self.sequence;
        if state.root_left == 0 {
            return Err(unsure("optional field outside a sequence"));
        }
        let present = state.root >> 63 == 1;
        state.root <<= 1;
        state.root_left -= 1;
        Ok(present)
    }

    /// Reads the extension additions bitmap if this sequence has additions and it was not
    /// read yet; false when the sequence has no additions.
    fn additions_header(&mut self) -> DecodeResult<bool> {
        if !self.sequence.extended {
            return Ok(false);
        }
        if self.sequence.additions.is_some() {
            return Ok(true);
        }
        let count = self.normally_small()? as u32 + 1;
        let present = self.reader.bits(count)? << (64 - count);
        let state = &mut self.sequence;
        // A known addition that is not OPTIONAL must be present when the bitmap covers it.
        let covered = if count >= 64 {
            u64::MAX
        } else {
            !(u64::MAX >> count)
        };
        if state.required & covered & !present != 0 {
            return Err(unsure("required extension addition absent"));
        }
        state.additions = Some(Additions {
            present,
            count,
            cursor: 0,
        });
        Ok(true)
    }

    /// Whether the next known extension addition is present (the bitmap has been read).
    fn next_addition_present(&mut self) -> bool {
        let state = &mut self.sequence;
        let Some(additions) = state.additions.as_mut() else {
            return false;
        };
        if additions.cursor >= additions.count.min(state.known) {
            return false;
        }
        let present = additions.present << additions.cursor >> 63 == 1;
        additions.cursor += 1;
        present
    }

    /// Steps over the additions present but not decoded: those later than the type knows.
    fn skip_remaining_additions(&mut self) -> DecodeResult<()> {
        if !self.additions_header()? {
            return Ok(());
        }
        let Some(additions) = self.sequence.additions else {
            return Ok(());
        };
        let unread = if additions.cursor >= 64 {
            0
        } else {
            (additions.present << additions.cursor).count_ones()
        };
        for _ in 0..unread {
            let length = self.unconstrained_length()?;
            self.reader.skip(length * 8)?;
        }
        Ok(())
    }

    /// The value of an integer of type `I` under `constraints` (X.691 §13), checked against
    /// the value constraint, as i128 before the conversion to `I`.
    #[inline(always)]
    fn integer_i128<I: IntegerType>(&mut self, constraints: &Constraints) -> DecodeResult<i128> {
        let extended = self.extension_bit(constraints)?;
        let bounds = match constraints.value() {
            Some(value) if !extended => *value.constraint,
            // Outside the root, or no value constraint: a two's complement number.
            _ => Bounded::None,
        };
        // rasn converts the lower bound to `I` first: a bound `I` cannot hold is an error
        // even when the value fits (a non-negative bound fits whenever the value does).
        if let Some(&lower) = bounds.as_start() {
            if lower < 0 && I::try_from(lower).is_err() {
                return Err(unsure("lower bound does not fit the type"));
            }
        }
        let value = match bounds {
            Bounded::Single(value) => value,
            Bounded::Range {
                start: Some(lower),
                end: Some(upper),
            } => {
                let range = upper.wrapping_sub(lower).saturating_add(1);
                if range <= 0 {
                    return Err(unsure("empty value range"));
                }
                let bits = bits_for_range(range as u128);
                if bits > 64 {
                    return Err(unsure("constrained integer wider than 64 bits"));
                }
                let value = lower + i128::from(self.reader.bits(bits)?);
                if value > upper {
                    return Err(unsure("integer outside its value constraint"));
                }
                value
            }
            Bounded::Range {
                start: Some(lower),
                end: None,
            } => {
                let length = self.unconstrained_length()?;
                lower
                    .checked_add(self.unsigned(length)?)
                    .ok_or_else(|| unsure("integer overflows"))?
            }
            Bounded::Range { start: None, end } => {
                let length = self.unconstrained_length()?;
                let value = self.twos_complement(length)?;
                if end.is_some_and(|upper| value > upper) {
                    return Err(unsure("integer outside its value constraint"));
                }
                value
            }
            Bounded::None => {
                let length = self.unconstrained_length()?;
                self.twos_complement(length)?
            }
        };
        Ok(value)
    }

    /// `length` octets as a two's complement number (at most 8 octets here).
    fn twos_complement(&mut self, length: usize) -> DecodeResult<i128> {
        if length == 0 || length > 8 {
            return Err(unsure("integer length"));
        }
        let bits = length as u32 * 8;
        let raw = self.reader.bits(bits)?;
        let shift = 64 - bits;
        Ok(i128::from(((raw << shift) as i64) >> shift))
    }

    /// `length` octets as an unsigned number (at most 8 octets here).
    fn unsigned(&mut self, length: usize) -> DecodeResult<i128> {
        if length == 0 || length > 8 {
            return Err(unsure("integer length"));
        }
        Ok(i128::from(self.reader.bits(length as u32 * 8)?))
    }

    /// The octets of an OCTET STRING, UTF8String or open type under `constraints`.
    fn octet_container(
        &mut self,
        constraints: &Constraints,
    ) -> DecodeResult<std::borrow::Cow<'a, [u8]>> {
        let length = self.container_length(constraints)?;
        if length >= SIXTEEN_K {
            return Err(unsure("fragmented octets"));
        }
        Ok(self.reader.octets(length)?)
    }

    /// The characters of a known-multiplier string without a permitted-alphabet constraint
    /// (those are left to rasn): the extension bit and length under the size constraint, then
    /// `width`-bit codes, each mapped to its character by `character`.
    fn characters(
        &mut self,
        constraints: &Constraints,
        width: u32,
        character: impl Fn(u8) -> Option<u8>,
    ) -> DecodeResult<Vec<u8>> {
        if constraints.permitted_alphabet().is_some() {
            return Err(unsure("string with a permitted alphabet"));
        }
        let length = self.container_length(constraints)?;
        if length >= SIXTEEN_K {
            return Err(unsure("fragmented characters"));
        }
        (0..length)
            .map(|_| {
                let code = self.reader.bits(width)? as u8;
                character(code).ok_or_else(|| unsure("character outside the alphabet"))
            })
            .collect()
    }

    /// Presence bits and extension layout of a sequence of type `D` (X.691 §19.2-19.6).
    fn sequence_state<const RC: usize, const EC: usize>(
        &mut self,
        is_extensible: bool,
        fields: &Fields<RC>,
        extended_fields: Option<&Fields<EC>>,
    ) -> DecodeResult<SequenceState> {
        let extended = is_extensible && self.reader.bit()?;
        let optional = fields.number_of_optional_and_default_fields();
        if optional > 64 {
            return Err(unsure("more than 64 optional fields"));
        }
        let root_left = optional as u32;
        let root = if root_left == 0 {
            0
        } else {
            self.reader.bits(root_left)? << (64 - root_left)
        };
        let mut state = SequenceState {
            root,
            root_left,
            extended,
            ..SequenceState::default()
        };
        if let Some(extension) = extended_fields {
            if extension.len() > 64 {
                return Err(unsure("more than 64 extension additions"));
            }
            state.known = extension.len() as u32;
            for (i, field) in extension.iter().enumerate() {
                if field.is_not_optional_or_default() {
                    state.required |= 1 << (63 - i);
                }
            }
        }
        Ok(state)
    }

    /// The alternative's tag at `index` among `variants` (all leaves: nested untagged
    /// choices are left to rasn by [`rasn::Decoder::decode_choice`]).
    fn alternative(variants: &[TagTree], index: usize) -> DecodeResult<Tag> {
        match variants.get(index) {
            Some(TagTree::Leaf(tag)) => Ok(*tag),
            _ => Err(unsure("choice index")),
        }
    }

    /// `D` decoded as an optional field: its presence bit, then `decode`.
    fn optional<D>(
        &mut self,
        decode: impl FnOnce(&mut Self) -> DecodeResult<D>,
    ) -> DecodeResult<Option<D>> {
        if self.next_root_present()? {
            decode(self).map(Some)
        } else {
            Ok(None)
        }
    }

    /// `D` decoded as an extension addition: its bit in the additions bitmap, then `decode`
    /// inside its open type.
    fn addition<D>(
        &mut self,
        decode: impl FnOnce(&mut Self) -> DecodeResult<D>,
    ) -> DecodeResult<Option<D>> {
        if !self.additions_header()? || !self.next_addition_present() {
            return Ok(None);
        }
        self.open_type(decode).map(Some)
    }
}

/// Decoder methods for string types the fast decoder refuses (rasn decodes them), each
/// named by its type.
macro_rules! refuse_strings {
    ($($method:ident => $string:ident,)*) => {
        $(
            fn $method(&mut self, _: Tag, _: &Constraints) -> DecodeResult<types::$string> {
                Err(unsure(stringify!($string)))
            }
        )*
    };
}

impl<'a> rasn::Decoder for FastDecoder<'a> {
    type Ok = ();
    type Error = DecodeError;
    type AnyDecoder<const R: usize, const E: usize> = FastDecoder<'a>;

    fn codec(&self) -> Codec {
        Codec::Uper
    }

    fn decode_any(&mut self, _: Tag) -> DecodeResult<types::Any> {
        let octets = self.octet_container(&Constraints::default())?;
        Ok(types::Any::new(octets.into_owned()))
    }

    fn decode_bit_string(
        &mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<types::BitString> {
        let length = self.container_length(constraints)?;
        if length >= SIXTEEN_K {
            return Err(unsure("fragmented bits"));
        }
        let mut bits = types::BitString::with_capacity(length);
        let mut left = length;
        while left > 0 {
            let take = left.min(57) as u32;
            let chunk = self.reader.bits(take)?;
            for i in (0..take).rev() {
                bits.push(chunk >> i & 1 == 1);
            }
            left -= take as usize;
        }
        Ok(bits)
    }

    fn decode_bool(&mut self, _: Tag) -> DecodeResult<bool> {
        Ok(self.reader.bit()?)
    }

    fn decode_enumerated<E: Enumerated>(&mut self, _: Tag) -> DecodeResult<E> {
        let extended = E::EXTENDED_VARIANTS.is_some() && self.reader.bit()?;
        if extended {
            let index = self.normally_small()?;
            return E::from_extended_enumeration_index(index)
                .ok_or_else(|| unsure("extended enumeration index"));
        }
        let index = self.reader.bits(bits_for_range(E::variance() as u128))? as usize;
        E::from_enumeration_index(index).ok_or_else(|| unsure("enumeration index"))
    }

    fn decode_integer<I: IntegerType>(
        &mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<I> {
        let value = self.integer_i128::<I>(constraints)?;
        I::try_from(value).map_err(|_| unsure("integer does not fit its type"))
    }

    fn decode_real<R: types::RealType>(&mut self, _: Tag, _: &Constraints) -> DecodeResult<R> {
        Err(unsure("REAL"))
    }

    fn decode_null(&mut self, _: Tag) -> DecodeResult<()> {
        Ok(())
    }

    fn decode_object_identifier(&mut self, _: Tag) -> DecodeResult<types::ObjectIdentifier> {
        Err(unsure("OBJECT IDENTIFIER"))
    }

    fn decode_sequence<const RC: usize, const EC: usize, D, DF, F>(
        &mut self,
        _: Tag,
        _: Option<DF>,
        decode_fn: F,
    ) -> DecodeResult<D>
    where
        D: Constructed<RC, EC>,
        DF: FnOnce() -> D,
        F: FnOnce(&mut Self::AnyDecoder<RC, EC>) -> DecodeResult<D>,
    {
        self.enter()?;
        let state =
            self.sequence_state(D::IS_EXTENSIBLE, &D::FIELDS, D::EXTENDED_FIELDS.as_ref())?;
        let outer = std::mem::replace(&mut self.sequence, state);
        let value = decode_fn(self).and_then(|value| {
            if self.sequence.extended {
                self.skip_remaining_additions()?;
            }
            Ok(value)
        });
        self.sequence = outer;
        self.leave();
        value
    }

    fn decode_sequence_of<D: Decode>(
        &mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<Vec<D>> {
        self.enter()?;
        let length = self.container_length(constraints)?;
        if length >= SIXTEEN_K {
            return Err(unsure("fragmented sequence of"));
        }
        let mut items = Vec::with_capacity(length.min(self.reader.remaining()));
        let outer = std::mem::take(&mut self.sequence);
        let result = (0..length).try_for_each(|_| {
            items.push(D::decode(self)?);
            Ok(())
        });
        self.sequence = outer;
        self.leave();
        result.map(|()| items)
    }

    fn decode_set_of<D: Decode + Eq + core::hash::Hash>(
        &mut self,
        _: Tag,
        _: &Constraints,
    ) -> DecodeResult<types::SetOf<D>> {
        Err(unsure("SET OF"))
    }

    fn decode_octet_string<'b, T>(
        &'b mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<T>
    where
        T: From<&'b [u8]> + From<Vec<u8>>,
    {
        Ok(match self.octet_container(constraints)? {
            std::borrow::Cow::Borrowed(octets) => T::from(octets),
            std::borrow::Cow::Owned(octets) => T::from(octets),
        })
    }

    fn decode_utf8_string(&mut self, _: Tag, _: &Constraints) -> DecodeResult<types::Utf8String> {
        // X.691 §30.6: no constraint on a UTF8String is PER-visible.
        let octets = self.octet_container(&Constraints::default())?;
        String::from_utf8(octets.into_owned()).map_err(|_| unsure("UTF8String not UTF-8"))
    }

    fn decode_ia5_string(
        &mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<types::Ia5String> {
        // X.691 §30.5.4: all 128 characters fit 7 bits, so each is sent as its own value.
        let characters = self.characters(constraints, 7, Some)?;
        types::Ia5String::from_iso646_bytes(&characters).map_err(|_| unsure("IA5 character"))
    }

    fn decode_numeric_string(
        &mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<types::NumericString> {
        // X.691 §30.5.4: "9" (57) does not fit the 4 bits that 11 characters need, so each
        // character is sent as its index in " 0123456789".
        let characters = self.characters(constraints, 4, |index| match index {
            0 => Some(b' '),
            1..=10 => Some(b'0' + index - 1),
            _ => None,
        })?;
        types::NumericString::from_bytes(&characters).map_err(|_| unsure("numeric character"))
    }

    // Strings no ETSI module the codec reads uses: rasn decides them.
    refuse_strings! {
        decode_visible_string => VisibleString,
        decode_general_string => GeneralString,
        decode_graphic_string => GraphicString,
        decode_printable_string => PrintableString,
        decode_teletex_string => TeletexString,
        decode_bmp_string => BmpString,
    }

    fn decode_explicit_prefix<D: Decode>(&mut self, tag: Tag) -> DecodeResult<D> {
        if D::IS_CHOICE {
            D::decode(self)
        } else {
            D::decode_with_tag(self, tag)
        }
    }

    fn decode_optional_with_explicit_prefix<D: Decode>(
        &mut self,
        tag: Tag,
    ) -> DecodeResult<Option<D>> {
        self.optional(|d| D::decode_with_tag(d, tag))
    }

    fn decode_utc_time(&mut self, _: Tag) -> DecodeResult<types::UtcTime> {
        Err(unsure("UTCTime"))
    }

    fn decode_generalized_time(&mut self, _: Tag) -> DecodeResult<types::GeneralizedTime> {
        Err(unsure("GeneralizedTime"))
    }

    fn decode_date(&mut self, _: Tag) -> DecodeResult<types::Date> {
        Err(unsure("DATE"))
    }

    fn decode_set<const RC: usize, const EC: usize, FIELDS, SET, D, F>(
        &mut self,
        _: Tag,
        _: D,
        _: F,
    ) -> DecodeResult<SET>
    where
        SET: Decode + Constructed<RC, EC>,
        FIELDS: Decode,
        D: Fn(&mut Self::AnyDecoder<RC, EC>, usize, Tag) -> DecodeResult<FIELDS>,
        F: FnOnce(Vec<FIELDS>) -> DecodeResult<SET>,
    {
        Err(unsure("SET"))
    }

    fn decode_choice<D: DecodeChoice>(&mut self, constraints: &Constraints) -> DecodeResult<D> {
        if D::VARIANTS
            .iter()
            .chain(D::EXTENDED_VARIANTS.unwrap_or(&[]))
            .any(|v| matches!(v, TagTree::Choice(_)))
        {
            return Err(unsure("untagged choice alternative"));
        }
        self.enter()?;
        let result = (|| {
            let extended = self.extension_bit(constraints)?;
            if extended {
                let index = self.normally_small()?;
                let tag = Self::alternative(D::EXTENDED_VARIANTS.unwrap_or(&[]), index)?;
                return self.open_type(|d| D::from_tag(d, tag));
            }
            let index = if D::VARIANTS.len() == 1 {
                0
            } else {
                self.decode_integer::<usize>(Tag::INTEGER, &D::VARIANCE_CONSTRAINT)?
            };
            let tag = Self::alternative(D::VARIANTS, index)?;
            D::from_tag(self, tag)
        })();
        self.leave();
        result
    }

    fn decode_optional<D: Decode>(&mut self) -> DecodeResult<Option<D>> {
        self.optional(|d| D::decode(d))
    }

    fn decode_optional_with_tag<D: Decode>(&mut self, tag: Tag) -> DecodeResult<Option<D>> {
        self.optional(|d| D::decode_with_tag(d, tag))
    }

    fn decode_optional_with_constraints<D: Decode>(
        &mut self,
        constraints: &Constraints,
    ) -> DecodeResult<Option<D>> {
        self.optional(|d| D::decode_with_constraints(d, constraints))
    }

    fn decode_optional_with_tag_and_constraints<D: Decode>(
        &mut self,
        tag: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<Option<D>> {
        self.optional(|d| D::decode_with_tag_and_constraints(d, tag, constraints))
    }

    fn decode_extension_addition_with_explicit_tag_and_constraints<D: Decode>(
        &mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<Option<D>> {
        self.addition(|d| D::decode_with_constraints(d, constraints))
    }

    fn decode_extension_addition_with_tag_and_constraints<D: Decode>(
        &mut self,
        _: Tag,
        constraints: &Constraints,
    ) -> DecodeResult<Option<D>> {
        self.addition(|d| D::decode_with_constraints(d, constraints))
    }

    fn decode_extension_addition_group<
        const RC: usize,
        const EC: usize,
        D: Decode + Constructed<RC, EC>,
    >(
        &mut self,
    ) -> DecodeResult<Option<D>> {
        self.addition(|d| D::decode(d))
    }
}
