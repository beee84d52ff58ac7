//! brainpoolP256r1, which the real recording does not use: frame 1's certificate and CAM,
//! re-keyed with a brainpoolP256r1 key and re-signed with it (RustCrypto's signer, RFC 6979),
//! verify; a changed CAM, or the signature presented as another curve's, does not.

mod common;

use ecdsa::signature::hazmat::PrehashSigner;
use rasn::types::FixedOctetString;
use rasn_its::ieee1609dot2::base_types::{
    EccP256CurvePoint, EcdsaP256Signature, PublicVerificationKey, Signature,
};
use rasn_its::ieee1609dot2::{
    Certificate, ExplicitCertificate, Ieee1609Dot2Content, Ieee1609Dot2Data, SequenceOfCertificate,
    SignerIdentifier, VerificationKeyIndicator,
};
use sha2::{Digest, Sha256};
use v2xgw_security::{Failure, Verdict, Verifier};

/// Frame 1 of the real recording (signed with its certificate), decoded; or `None` (said).
fn frame_1() -> Option<Ieee1609Dot2Data> {
    let envelopes = common::recording_envelopes()?;
    Some(rasn::coer::decode(&envelopes[0]).expect("Ieee1609Dot2Data"))
}

/// `data` with its certificate's key replaced by `key`'s, signed by `key`, as bytes; the
/// signature given as `as_curve` (brainpoolP256r1 unless a test says otherwise).
fn resigned(
    mut data: Ieee1609Dot2Data,
    key: &ecdsa::SigningKey<bp256::BrainpoolP256r1>,
    as_nist: bool,
) -> Vec<u8> {
    let Ieee1609Dot2Content::SignedData(signed) = &mut data.content else {
        panic!("signedData");
    };
    let SignerIdentifier::Certificate(chain) = &signed.signer else {
        panic!("signed with its certificate");
    };
    let mut base = (*chain.0[0]).clone();
    let public = key.verifying_key().to_sec1_point(true);
    let x: [u8; 32] = public.as_bytes()[1..].try_into().expect("32 bytes");
    let point = if public.as_bytes()[0] == 0x02 {
        EccP256CurvePoint::CompressedY0(FixedOctetString::from(x))
    } else {
        EccP256CurvePoint::CompressedY1(FixedOctetString::from(x))
    };
    base.to_be_signed.verify_key_indicator = VerificationKeyIndicator::VerificationKey(
        PublicVerificationKey::EcdsaBrainpoolP256r1(point),
    );
    let certificate = Certificate::from(ExplicitCertificate::new(base).expect("explicit"));
    let certificate_hash = Sha256::digest(rasn::coer::encode(&certificate).expect("COER"));
    signed.signer = SignerIdentifier::Certificate(SequenceOfCertificate(vec![certificate]));
    let tbs = rasn::coer::encode(&signed.tbs_data).expect("COER");
    let mut input = Sha256::new();
    input.update(Sha256::digest(&tbs));
    input.update(certificate_hash);
    let digest = input.finalize();
    let signature: ecdsa::Signature<bp256::BrainpoolP256r1> =
        key.sign_prehash(&digest).expect("signs");
    let (r, s) = signature.split_bytes();
    let signature = EcdsaP256Signature {
        r_sig: EccP256CurvePoint::XOnly(FixedOctetString::from(<[u8; 32]>::from(r))),
        s_sig: FixedOctetString::from(<[u8; 32]>::from(s)),
    };
    signed.signature = if as_nist {
        Signature::EcdsaNistP256(signature)
    } else {
        Signature::EcdsaBrainpoolP256r1(signature)
    };
    rasn::coer::encode(&data).expect("COER")
}

#[test]
fn a_brainpool_signed_cam_verifies_and_a_changed_one_does_not() {
    let Some(data) = frame_1() else {
        return;
    };
    let key = ecdsa::SigningKey::<bp256::BrainpoolP256r1>::from_slice(&[0x5a; 32]).expect("key");
    let envelope = resigned(data.clone(), &key, false);
    assert!(matches!(
        Verifier::new(4).verify(&envelope),
        Verdict::Verified { .. }
    ));
    // A byte of the CAM (the unsecured payload starts at byte 8).
    let mut changed = envelope.clone();
    changed[40] ^= 0x10;
    assert_eq!(
        Verifier::new(4).verify(&changed),
        Verdict::Failed(Failure::BadSignature)
    );
    let mislabelled = resigned(data, &key, true);
    assert!(matches!(
        Verifier::new(4).verify(&mislabelled),
        Verdict::Failed(Failure::Unsupported(_))
    ));
}
