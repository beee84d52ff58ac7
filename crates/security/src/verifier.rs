//! One verdict per secured packet.

use sha2::{Digest, Sha256};
use v2xgw_codec::link::geonet::secured::envelope::{
    Content, Envelope, HashAlgorithm, SignedData, SignerIdentifier,
};
use v2xgw_codec::link::LinkError;

use crate::certificates::{CertificateCache, HashedId8, Signer};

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
        match Envelope::parse(envelope) {
            Ok(Envelope {
                content: Content::Unsecured(_),
                ..
            }) => Verdict::Unsigned,
            Ok(Envelope {
                content: Content::Signed(signed),
                ..
            }) => self.verify_signed(&signed).unwrap_or_else(Verdict::Failed),
            Err(LinkError::UnsupportedSecuredContent { content, .. }) => {
                Verdict::Failed(Failure::Unsupported(content))
            }
            Err(e) => Verdict::Failed(Failure::Malformed(e.to_string())),
        }
    }

    fn verify_signed(&mut self, signed: &SignedData<'_>) -> Result<Verdict, Failure> {
        if signed.hash != HashAlgorithm::Sha256 {
            return Err(Failure::Unsupported("a hash other than SHA-256"));
        }
        // IEEE 1609.2 5.3.1.2.2: the signed digest is Hash(Hash(tbsData) || Hash(signer)),
        // where Hash(signer) is that of the signing certificate's COER encoding.
        let tbs_hash = Sha256::digest(signed.tbs_data);
        let check = |signer: &Signer| {
            let mut input = Sha256::new();
            input.update(tbs_hash);
            input.update(signer.certificate_hash);
            let digest: [u8; 32] = input.finalize().into();
            signer.key.verify(&digest, &signed.signature)
        };
        match &signed.signer {
            SignerIdentifier::Digest(digest) => {
                let hashed_id8: HashedId8 = **digest;
                let Some(signer) = self.certificates.get(&hashed_id8) else {
                    return Ok(Verdict::SignerUnknown { signer: hashed_id8 });
                };
                check(signer)?;
                Ok(Verdict::Verified { signer: hashed_id8 })
            }
            SignerIdentifier::Certificate { first, .. } => {
                let certificate = first
                    .as_ref()
                    .ok_or_else(|| Failure::Malformed("an empty certificate chain".to_owned()))?;
                let (hashed_id8, signer) = Signer::of(certificate)?;
                check(&signer)?;
                self.certificates.learn(hashed_id8, signer);
                Ok(Verdict::Verified { signer: hashed_id8 })
            }
            SignerIdentifier::SelfSigned | SignerIdentifier::Other => {
                Ok(Verdict::SignerUnknown { signer: [0; 8] })
            }
        }
    }
}
