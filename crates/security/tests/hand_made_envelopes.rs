//! The envelopes of `fixtures/secured`, signed by a Python script with hashlib and integer
//! arithmetic (private key 1, nonce 1: see its `make_envelopes.py`), not by RustCrypto: both
//! curves verify from the certificate carried and, once it was seen, from its digest alone; a
//! digest nobody introduced is an unknown signer; a changed payload and a signature on the wrong
//! curve fail.

use v2xgw_security::{Failure, Verdict, Verifier};

/// The bytes of `fixtures/secured/NAME.hex`.
fn envelope(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/../../fixtures/secured/{name}.hex",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{path}: {error}"));
    let text = text.trim();
    (0..text.len())
        .step_by(2)
        .map(|at| u8::from_str_radix(&text[at..at + 2], 16).expect("hex"))
        .collect()
}

/// The HashedId8 of the certificate in `NAME_certificate.hex`: what `NAME_digest.hex` names.
fn signer_of(curve: &str) -> [u8; 8] {
    match Verifier::new(4).verify(&envelope(&format!("{curve}_certificate"))) {
        Verdict::Verified { signer } => signer,
        other => panic!("{curve}_certificate: {other:?}"),
    }
}

#[test]
fn both_curves_verify_with_the_certificate_then_by_digest() {
    for curve in ["p256", "brainpool"] {
        let signer = signer_of(curve);
        let mut verifier = Verifier::new(4);
        let digest_signed = envelope(&format!("{curve}_digest"));
        assert_eq!(
            verifier.verify(&digest_signed),
            Verdict::SignerUnknown { signer },
            "{curve}: a digest no packet introduced"
        );
        assert_eq!(
            verifier.verify(&envelope(&format!("{curve}_certificate"))),
            Verdict::Verified { signer },
            "{curve}: with its certificate"
        );
        assert_eq!(
            verifier.verify(&digest_signed),
            Verdict::Verified { signer },
            "{curve}: by digest, the certificate learnt"
        );
    }
    assert_ne!(signer_of("p256"), signer_of("brainpool"));
}

#[test]
fn a_changed_payload_fails_on_both_curves() {
    for curve in ["p256", "brainpool"] {
        let mut changed = envelope(&format!("{curve}_certificate"));
        // Byte 10 is inside the CAM the envelope carries, which starts at byte 7 (after the
        // version, signedData and hashId, the payload's preamble, and the inner data's version,
        // unsecuredData and length).
        changed[10] ^= 0x01;
        assert_eq!(
            Verifier::new(4).verify(&changed),
            Verdict::Failed(Failure::BadSignature),
            "{curve}"
        );
    }
}

#[test]
fn a_signature_on_another_curve_than_the_key_fails_and_unsecured_is_unsigned() {
    assert!(matches!(
        Verifier::new(4).verify(&envelope("curve_mismatch")),
        Verdict::Failed(Failure::Unsupported(_))
    ));
    assert_eq!(
        Verifier::new(4).verify(&envelope("unsecured")),
        Verdict::Unsigned
    );
}
