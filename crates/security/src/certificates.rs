//! The certificates a verifier has seen, keyed by HashedId8, so that packets signed with only
//! a certificate's digest (most of them: TS 103 097 sends the certificate about once a
//! second) can be verified.

use std::collections::{HashMap, VecDeque};

use sha2::{Digest, Sha256};
use v2xgw_codec::link::geonet::secured::envelope::{Certificate, VerificationKey};

use crate::key::PublicKey;
use crate::verifier::Failure;

/// A certificate's HashedId8: the last 8 bytes of the SHA-256 of its COER encoding.
pub type HashedId8 = [u8; 8];

/// What verifying with a certificate needs.
#[derive(Debug, Clone)]
pub(crate) struct Signer {
    /// SHA-256 of the certificate's COER encoding (the signer's part of the signed hash).
    pub(crate) certificate_hash: [u8; 32],
    /// Its verification key.
    pub(crate) key: PublicKey,
}

impl Signer {
    /// The signer a certificate describes, and its HashedId8.
    pub(crate) fn of(certificate: &Certificate<'_>) -> Result<(HashedId8, Self), Failure> {
        let certificate_hash: [u8; 32] = Sha256::digest(certificate.bytes).into();
        let key = match &certificate.key {
            VerificationKey::Explicit { curve, point } => PublicKey::new(*curve, point)?,
            VerificationKey::Implicit => {
                return Err(Failure::Unsupported(
                    "an implicit certificate (reconstruction value)",
                ))
            }
            VerificationKey::Other => {
                return Err(Failure::Unsupported(
                    "a verification key of another curve than P-256 or brainpoolP256r1",
                ))
            }
        };
        let mut hashed_id8 = [0; 8];
        hashed_id8.copy_from_slice(&certificate_hash[24..]);
        Ok((
            hashed_id8,
            Self {
                certificate_hash,
                key,
            },
        ))
    }
}

/// The certificates learnt, at most `capacity`; the oldest learnt goes first.
#[derive(Debug, Clone)]
pub struct CertificateCache {
    capacity: usize,
    signers: HashMap<HashedId8, Signer>,
    order: VecDeque<HashedId8>,
}

impl CertificateCache {
    /// An empty cache of at most `capacity` certificates (at least one).
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(1),
            signers: HashMap::new(),
            order: VecDeque::new(),
        }
    }

    /// The signer of `hashed_id8`, if learnt.
    pub(crate) fn get(&self, hashed_id8: &HashedId8) -> Option<&Signer> {
        self.signers.get(hashed_id8)
    }

    /// Learns the certificate of a packet that verified with it.
    ///
    /// This is the seam for trust: a certificate is learnt because a packet was signed with
    /// its key, not because its chain was validated. A check of the chain (authorisation
    /// ticket -> authorisation authority -> root), of its validity and of revocation would
    /// decide here whether it is learnt, and before it, whether its packet counts as verified.
    pub(crate) fn learn(&mut self, hashed_id8: HashedId8, signer: Signer) {
        if self.signers.insert(hashed_id8, signer).is_some() {
            return;
        }
        self.order.push_back(hashed_id8);
        while self.order.len() > self.capacity {
            if let Some(oldest) = self.order.pop_front() {
                self.signers.remove(&oldest);
            }
        }
    }

    /// How many certificates are held.
    pub fn len(&self) -> usize {
        self.signers.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.signers.is_empty()
    }
}
