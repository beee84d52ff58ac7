//! The keys and signatures IEEE 1609.2 carries (curve points in its own encoding), and ECDSA
//! verification of a SHA-256 digest with them.

use ecdsa::elliptic_curve::sec1::{FromSec1Point, ModulusSize, ToSec1Point};
use ecdsa::elliptic_curve::{AffinePoint, CurveArithmetic, FieldBytes, FieldBytesSize};
use ecdsa::signature::hazmat::PrehashVerifier;
use ecdsa::EcdsaCurve;
use v2xgw_codec::link::geonet::secured::envelope::{Curve, CurvePoint, Signature};

use crate::verifier::Failure;

/// A certificate's verification key, decoded (point on its curve checked) once.
#[derive(Debug, Clone)]
pub(crate) enum PublicKey {
    /// NIST P-256 (secp256r1).
    NistP256(ecdsa::VerifyingKey<p256::NistP256>),
    /// brainpoolP256r1.
    BrainpoolP256r1(ecdsa::VerifyingKey<bp256::BrainpoolP256r1>),
}

impl PublicKey {
    /// The key of a certificate's `verificationKey`: `point` on `curve`.
    pub(crate) fn new(curve: Curve, point: &CurvePoint<'_>) -> Result<Self, Failure> {
        match curve {
            Curve::NistP256 => Ok(Self::NistP256(key_of(point)?)),
            Curve::BrainpoolP256r1 => Ok(Self::BrainpoolP256r1(key_of(point)?)),
        }
    }

    /// Checks `signature` on the 32-byte `digest` with this key.
    pub(crate) fn verify(
        &self,
        digest: &[u8; 32],
        signature: &Signature<'_>,
    ) -> Result<(), Failure> {
        let Signature::Ecdsa256 { curve, r, s } = signature else {
            return Err(Failure::Unsupported(
                "a signature of another algorithm than ECDSA over P-256 or brainpoolP256r1",
            ));
        };
        match (self, curve) {
            (Self::NistP256(key), Curve::NistP256) => verify_ecdsa(key, digest, r, s),
            (Self::BrainpoolP256r1(key), Curve::BrainpoolP256r1) => verify_ecdsa(key, digest, r, s),
            _ => Err(Failure::Unsupported(
                "a signature on another curve than its key's",
            )),
        }
    }
}

/// The key a point is, on curve `C`: compressed (SEC1 `02`/`03` and x) or uncompressed (`04`,
/// x, y). An x-only point, or one off the curve, is no key.
fn key_of<C>(point: &CurvePoint<'_>) -> Result<ecdsa::VerifyingKey<C>, Failure>
where
    C: EcdsaCurve + CurveArithmetic,
    AffinePoint<C>: FromSec1Point<C> + ToSec1Point<C>,
    FieldBytesSize<C>: ModulusSize,
{
    let sec1 = |tag: u8, x: &[u8], y: &[u8]| [&[tag][..], x, y].concat();
    let bytes = match point {
        CurvePoint::CompressedY0(x) => sec1(0x02, *x, &[]),
        CurvePoint::CompressedY1(x) => sec1(0x03, *x, &[]),
        CurvePoint::Uncompressed { x, y } => sec1(0x04, *x, *y),
        CurvePoint::XOnly(_) | CurvePoint::Fill => return Err(Failure::BadKey),
    };
    ecdsa::VerifyingKey::<C>::from_sec1_bytes(&bytes).map_err(|_| Failure::BadKey)
}

/// The x coordinate of a signature's R, which is r: 1609.2 sends R x-only or as a point.
fn r_of<'a>(point: &CurvePoint<'a>) -> Option<&'a [u8; 32]> {
    match *point {
        CurvePoint::XOnly(x)
        | CurvePoint::CompressedY0(x)
        | CurvePoint::CompressedY1(x)
        | CurvePoint::Uncompressed { x, .. } => Some(x),
        CurvePoint::Fill => None,
    }
}

/// ECDSA verification over curve `C` of `digest` with `key`: the signature (`r`'s x, `s`).
fn verify_ecdsa<C>(
    key: &ecdsa::VerifyingKey<C>,
    digest: &[u8; 32],
    r: &CurvePoint<'_>,
    s: &[u8; 32],
) -> Result<(), Failure>
where
    C: EcdsaCurve + CurveArithmetic,
    [u8; 32]: Into<FieldBytes<C>>,
{
    let r = r_of(r).ok_or(Failure::BadSignature)?;
    let signature =
        ecdsa::Signature::<C>::from_scalars(*r, *s).map_err(|_| Failure::BadSignature)?;
    key.verify_prehash(digest, &signature)
        .map_err(|_| Failure::BadSignature)
}
