//! The keys and signatures IEEE 1609.2 carries (curve points in its own encoding), and ECDSA
//! verification of a SHA-256 digest with them.

use ecdsa::elliptic_curve::sec1::{FromSec1Point, ModulusSize, ToSec1Point};
use ecdsa::elliptic_curve::{AffinePoint, CurveArithmetic, FieldBytes, FieldBytesSize};
use ecdsa::signature::hazmat::PrehashVerifier;
use ecdsa::EcdsaCurve;
use rasn_its::ieee1609dot2::base_types::{
    EccP256CurvePoint, EcdsaP256Signature, PublicVerificationKey, Signature,
};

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
    /// The key of a certificate's `verificationKey`.
    pub(crate) fn from_verification_key(key: &PublicVerificationKey) -> Result<Self, Failure> {
        match key {
            PublicVerificationKey::EcdsaNistP256(point) => Ok(Self::NistP256(key_of(point)?)),
            PublicVerificationKey::EcdsaBrainpoolP256r1(point) => {
                Ok(Self::BrainpoolP256r1(key_of(point)?))
            }
            _ => Err(Failure::Unsupported(
                "a verification key of another curve than P-256 or brainpoolP256r1",
            )),
        }
    }

    /// Checks `signature` on the 32-byte `digest` with this key.
    pub(crate) fn verify(&self, digest: &[u8; 32], signature: &Signature) -> Result<(), Failure> {
        match (self, signature) {
            (Self::NistP256(key), Signature::EcdsaNistP256(signature)) => {
                verify_ecdsa::<p256::NistP256>(key, digest, signature)
            }
            (Self::BrainpoolP256r1(key), Signature::EcdsaBrainpoolP256r1(signature)) => {
                verify_ecdsa::<bp256::BrainpoolP256r1>(key, digest, signature)
            }
            (_, Signature::EcdsaNistP256(_) | Signature::EcdsaBrainpoolP256r1(_)) => Err(
                Failure::Unsupported("a signature on another curve than its key's"),
            ),
            _ => Err(Failure::Unsupported(
                "a signature of another algorithm than ECDSA over P-256 or brainpoolP256r1",
            )),
        }
    }
}

/// The key a point is, on curve `C`: compressed (SEC1 `02`/`03` and x) or uncompressed (`04`,
/// x, y). An x-only point, or one off the curve, is no key.
fn key_of<C>(point: &EccP256CurvePoint) -> Result<ecdsa::VerifyingKey<C>, Failure>
where
    C: EcdsaCurve + CurveArithmetic,
    AffinePoint<C>: FromSec1Point<C> + ToSec1Point<C>,
    FieldBytesSize<C>: ModulusSize,
{
    let sec1 = |tag: u8, x: &[u8], y: &[u8]| [&[tag][..], x, y].concat();
    let bytes = match point {
        EccP256CurvePoint::CompressedY0(x) => sec1(0x02, x.as_ref(), &[]),
        EccP256CurvePoint::CompressedY1(x) => sec1(0x03, x.as_ref(), &[]),
        EccP256CurvePoint::Uncompressed(point) => sec1(0x04, point.x.as_ref(), point.y.as_ref()),
        _ => return Err(Failure::BadKey),
    };
    ecdsa::VerifyingKey::<C>::from_sec1_bytes(&bytes).map_err(|_| Failure::BadKey)
}

/// The x coordinate of a signature's R, which is r: 1609.2 sends R x-only or as a point.
fn r_of(point: &EccP256CurvePoint) -> Option<[u8; 32]> {
    let x = match point {
        EccP256CurvePoint::XOnly(x)
        | EccP256CurvePoint::CompressedY0(x)
        | EccP256CurvePoint::CompressedY1(x) => x,
        EccP256CurvePoint::Uncompressed(point) => &point.x,
        _ => return None,
    };
    Some(**x)
}

/// ECDSA verification over curve `C` of `digest` with `key`.
fn verify_ecdsa<C>(
    key: &ecdsa::VerifyingKey<C>,
    digest: &[u8; 32],
    signature: &EcdsaP256Signature,
) -> Result<(), Failure>
where
    C: EcdsaCurve + CurveArithmetic,
    [u8; 32]: Into<FieldBytes<C>>,
{
    let r = r_of(&signature.r_sig).ok_or(Failure::BadSignature)?;
    let signature = ecdsa::Signature::<C>::from_scalars(r, *signature.s_sig)
        .map_err(|_| Failure::BadSignature)?;
    key.verify_prehash(digest, &signature)
        .map_err(|_| Failure::BadSignature)
}
