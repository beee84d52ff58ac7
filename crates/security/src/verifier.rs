//! One verdict per secured packet.

use rasn_its::ieee1609dot2::base_types::HashAlgorithm;
use rasn_its::ieee1609dot2::{Ieee1609Dot2Content, Ieee1609Dot2Data, SignedData, SignerIdentifier};
use sha2::{Digest, Sha256};

use crate::certificates::{CertificateCache, HashedId8, Signer};

/// Where `tbsData` starts in a signed envelope: protocolVersion, the content's CHOICE tag and
/// `hashId` take a byte each.
const TBS_DATA_OFFSET: usize = 3;

/// What a secured packet's signature says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// `unsecuredData`: nothing is signed.
    Unsigned,
    /// The signature verifies with the key of the certificate `signer` names.
    Verified {
        /// The signing certificate's HashedId8.
        signer: HashedId8,
    },
    /// Signed with only a digest of a certificate not (yet) seen, or self-signed with no
    /// certificate at all: nothing to verify with.
    SignerUnknown {
        /// The digest the packet names (zeros for a self-signed packet).
        signer: HashedId8,
    },
    /// The packet does not verify.
    Failed(Failure),
}

impl Verdict {
    /// The verdict's name in metrics and logs: `unsigned`, `verified`, `signer_unknown`, or
    /// the failure's.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Unsigned => "unsigned",
            Self::Verified { .. } => "verified",
            Self::SignerUnknown { .. } => "signer_unknown",
            Self::Failed(failure) => failure.label(),
        }
    }
}

/// Why a signed packet does not verify.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Failure {
    /// The signature does not verify with the signer's key (the packet or the signature was
    /// changed, or it was signed with another key), or its scalars are out of range.
    #[error("the signature does not verify")]
    BadSignature,
    /// The signer's key is not a point of its curve (or x-only).
    #[error("the signer's key is not a point of its curve")]
    BadKey,
    /// An algorithm or form this verifier does not implement.
    #[error("unsupported: {0}")]
    Unsupported(&'static str),
    /// The envelope does not decode, or not canonically.
    #[error("malformed: {0}")]
    Malformed(String),
}

impl Failure {
    /// The failure's name in metrics and logs.
    pub fn label(&self) -> &'static str {
        match self {
            Self::BadSignature => "bad_signature",
            Self::BadKey => "bad_key",
            Self::Unsupported(_) => "unsupported",
            Self::Malformed(_) => "malformed",
        }
    }
}

/// Verifies secured packets, learning the certificates they carry.
#[derive(Debug, Clone)]
pub struct Verifier {
    certificates: CertificateCache,
}

impl Verifier {
    /// A verifier that remembers at most `certificates` certificates.
    pub fn new(certificates: usize) -> Self {
        Self {
            certificates: CertificateCache::new(certificates),
        }
    }

    /// The certificates learnt so far.
    pub fn certificates(&self) -> &CertificateCache {
        &self.certificates
    }

    /// The verdict on the secured envelope `envelope` (an `Ieee1609Dot2Data`, COER, from its
    /// first byte; bytes after it are ignored).
    pub fn verify(&mut self, envelope: &[u8]) -> Verdict {
        let data = match rasn::coer::decode_with_remainder::<Ieee1609Dot2Data>(envelope) {
            Ok((data, _)) => data,
            Err(e) => return Verdict::Failed(Failure::Malformed(format!("Ieee1609Dot2Data: {e}"))),
        };
        match &data.content {
            Ieee1609Dot2Content::UnsecuredData(_) => Verdict::Unsigned,
            Ieee1609Dot2Content::SignedData(signed) => match self.verify_signed(envelope, signed) {
                Ok(verdict) => verdict,
                Err(failure) => Verdict::Failed(failure),
            },
            _ => Verdict::Failed(Failure::Unsupported(
                "content other than signedData or unsecuredData",
            )),
        }
    }

    fn verify_signed(&mut self, envelope: &[u8], signed: &SignedData) -> Result<Verdict, Failure> {
        if signed.hash_id != HashAlgorithm::Sha256 {
            return Err(Failure::Unsupported("a hash other than SHA-256"));
        }
        let tbs_data = rasn::coer::encode(&signed.tbs_data)
            .map_err(|e| Failure::Malformed(format!("tbsData: {e}")))?;
        // What is signed is the COER encoding of tbsData; its decoded value, re-encoded, must be
        // the bytes that came, or what was verified would not be what is passed on.
        if envelope.get(TBS_DATA_OFFSET..TBS_DATA_OFFSET + tbs_data.len()) != Some(&tbs_data[..]) {
            return Err(Failure::Malformed(
                "tbsData is not in canonical OER".to_owned(),
            ));
        }
        // IEEE 1609.2 5.3.1.2.2: the signed digest is Hash(Hash(tbsData) || Hash(signer)),
        // where Hash(signer) is that of the signing certificate's COER encoding.
        let tbs_hash = Sha256::digest(&tbs_data);
        let check = |signer: &Signer| {
            let mut input = Sha256::new();
            input.update(tbs_hash);
            input.update(signer.certificate_hash);
            let digest: [u8; 32] = input.finalize().into();
            signer.key.verify(&digest, &signed.signature)
        };
        match &signed.signer {
            SignerIdentifier::Digest(digest) => {
                let hashed_id8: HashedId8 = *digest.0;
                let Some(signer) = self.certificates.get(&hashed_id8) else {
                    return Ok(Verdict::SignerUnknown { signer: hashed_id8 });
                };
                check(signer)?;
                Ok(Verdict::Verified { signer: hashed_id8 })
            }
            SignerIdentifier::Certificate(chain) => {
                let certificate = chain
                    .0
                    .first()
                    .ok_or_else(|| Failure::Malformed("an empty certificate chain".to_owned()))?;
                let (hashed_id8, signer) = Signer::of(certificate)?;
                check(&signer)?;
                self.certificates.learn(hashed_id8, signer);
                Ok(Verdict::Verified { signer: hashed_id8 })
            }
            _ => Ok(Verdict::SignerUnknown { signer: [0; 8] }),
        }
    }
}
