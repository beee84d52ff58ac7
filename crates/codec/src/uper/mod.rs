//! UPER decoding of the generated bindings: a fast decoder of our own first, rasn's decoder
//! when the fast one is not sure.
//!
//! rasn's UPER decoder spends most of its time on integers (bit-by-bit reads through bitvec
//! and a generic conversion per field); the fast decoder reads each field with one shift of an
//! 8-octet load. It implements rasn's `Decoder` trait, so the generated bindings drive it
//! unchanged. It covers what the ETSI modules use and refuses anything else (fragmented
//! lengths, known-multiplier strings, extension bitmaps over 64 bits, ...): a refusal is not
//! an answer, rasn then decodes the input and its result, value or error, is the one returned.

mod bits;
mod decoder;

use rasn::error::DecodeError;
use rasn::Decode;

use decoder::FastDecoder;

/// UPER-decodes a `T` at the start of `bytes`, consuming its final padding; returns it with
/// the number of whole octets left over. Same results and errors as
/// `rasn::uper::decode_with_remainder`: the fast decoder's answer is taken only when it
/// succeeds, and every failure is decided (and described) by rasn.
///
/// Builds with debug assertions (tests, fuzzing) also run rasn on every input the fast
/// decoder answers and panic if the answers differ.
pub fn decode_with_remainder<T>(bytes: &[u8]) -> Result<(T, usize), DecodeError>
where
    T: Decode + PartialEq + core::fmt::Debug,
{
    match decode_fast(bytes) {
        Ok(fast) => {
            #[cfg(debug_assertions)]
            assert_rasn_agrees(bytes, &fast);
            Ok(fast)
        }
        Err(_) => rasn_decode(bytes),
    }
}

/// rasn's own decode, with the remainder as a count.
fn rasn_decode<T: Decode>(bytes: &[u8]) -> Result<(T, usize), DecodeError> {
    rasn::uper::decode_with_remainder::<T>(bytes).map(|(value, rest)| (value, rest.len()))
}

/// Panics unless rasn decodes `bytes` to exactly `fast`.
#[cfg(debug_assertions)]
fn assert_rasn_agrees<T>(bytes: &[u8], fast: &(T, usize))
where
    T: Decode + PartialEq + core::fmt::Debug,
{
    let reference = rasn_decode::<T>(bytes);
    assert!(
        reference.as_ref().is_ok_and(|r| r == fast),
        "the fast UPER decoder disagrees with rasn on {}: {fast:?} against {reference:?}",
        hex::encode(bytes)
    );
}

/// The fast decoder alone, as [`decode_with_remainder`] runs it first. `Ok` must equal
/// rasn's answer (the differential tests hold it to that); an error only means "not decided
/// here", its text is not a diagnosis.
pub fn decode_fast<T: Decode>(bytes: &[u8]) -> Result<(T, usize), DecodeError> {
    let mut fast = FastDecoder::new(bytes);
    let value = T::decode(&mut fast)?;
    Ok((value, fast.finish_with_remainder()?))
}
