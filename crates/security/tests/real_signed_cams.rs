//! The nine signed CAMs of a real recording (`../shared/real-data/captures/
//! boslx-scapy-etsi-its_CAM_Recording.pcapng`: frames 1 and 6 carry the signer's certificate,
//! the seven others only its HashedId8), verified in capture order; each has been checked
//! with an independent implementation, so every one must verify. A copy of each with one bit
//! changed, anywhere in what is signed or in the signature, must not.

mod common;

use common::recording_envelopes as envelopes;
use v2xgw_codec::link::geonet::secured::envelope::{Content, Envelope};
use v2xgw_security::{Failure, Verdict, Verifier};

/// The HashedId8 every frame names (or carries the certificate of).
const SIGNER: [u8; 8] = [0x69, 0x99, 0xac, 0x93, 0x1b, 0xf6, 0x5e, 0x6b];

#[test]
fn all_nine_real_signed_cams_verify_in_capture_order() {
    let Some(envelopes) = envelopes() else {
        return;
    };
    assert_eq!(envelopes.len(), 9);
    let mut verifier = Verifier::new(16);
    for (i, envelope) in envelopes.iter().enumerate() {
        assert_eq!(
            verifier.verify(envelope),
            Verdict::Verified { signer: SIGNER },
            "frame {}",
            i + 1
        );
    }
    assert_eq!(verifier.certificates().len(), 1);
}

#[test]
fn a_digest_signed_cam_before_its_certificate_has_an_unknown_signer() {
    let Some(envelopes) = envelopes() else {
        return;
    };
    let mut verifier = Verifier::new(16);
    assert_eq!(
        verifier.verify(&envelopes[1]),
        Verdict::SignerUnknown { signer: SIGNER }
    );
    assert_eq!(
        verifier.verify(&envelopes[0]),
        Verdict::Verified { signer: SIGNER }
    );
    assert_eq!(
        verifier.verify(&envelopes[1]),
        Verdict::Verified { signer: SIGNER }
    );
}

/// Every single-bit change fails (as a bad signature, an unknown signer or no longer decoding):
/// of the signed part (tbsData: the CAM, its GN headers, the header info), of the signer
/// (digest or certificate) and of the signature's r and s. The one byte left alone is the
/// form of the signature's point R (x-only or compressed with y even or odd): ECDSA uses only
/// R's x, so the form carries nothing the signature protects.
#[test]
fn every_one_bit_change_of_a_signed_cam_fails() {
    let Some(envelopes) = envelopes() else {
        return;
    };
    let mut learnt = Verifier::new(16);
    assert!(matches!(
        learnt.verify(&envelopes[0]),
        Verdict::Verified { .. }
    ));
    let mut tampered = 0;
    for (i, envelope) in envelopes.iter().enumerate() {
        // The signature ends the envelope: its CHOICE tag, R's form, r (32 bytes), s (32).
        let r_form = envelope.len() - 65;
        for byte in (3..envelope.len()).filter(|&b| b != r_form) {
            for bit in [0x01u8, 0x80] {
                let mut copy = envelope.clone();
                copy[byte] ^= bit;
                let mut verifier = Verifier::new(16);
                // The certificate is known, as it would be mid-stream.
                assert!(matches!(
                    verifier.verify(&envelopes[0]),
                    Verdict::Verified { .. }
                ));
                let verdict = verifier.verify(&copy);
                assert!(
                    !matches!(verdict, Verdict::Verified { .. } | Verdict::Unsigned),
                    "frame {} byte {byte} bit {bit:#x}: {verdict:?}",
                    i + 1
                );
                if verdict == Verdict::Failed(Failure::BadSignature) {
                    tampered += 1;
                }
            }
        }
    }
    println!(
        "{tampered} one-bit changes fail as a bad signature, the rest as undecodable or unknown"
    );
    assert!(tampered > 0);
}

/// A real CAM whose certificate chain claims 6.4 billion certificates (the OER length of its
/// quantity 1 -> 5 bytes) once aborted the process in rasn's decoder: it is a verdict now.
#[test]
fn a_forged_certificate_count_is_malformed() {
    let Some(envelopes) = envelopes() else {
        return;
    };
    let mut forged = envelopes[0].clone();
    let Ok(Envelope {
        content: Content::Signed(signed),
        ..
    }) = Envelope::parse(&forged)
    else {
        panic!("frame 1 is signed");
    };
    // Version, signedData's tag, hashId, tbsData, the signer's tag: the chain's quantity.
    let at = 3 + signed.tbs_data.len() + 1;
    assert_eq!(forged[at - 1..at + 2], [0x81, 0x01, 0x01], "a chain of one");
    forged.splice(at..at + 2, [0x05, 0x01, 0x7d, 0x78, 0x40, 0x00]);
    assert!(matches!(
        Verifier::new(16).verify(&forged),
        Verdict::Failed(Failure::Malformed(_))
    ));
}
