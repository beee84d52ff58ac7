//! v2xgw-security: the ECDSA signatures of secured GeoNetworking packets (IEEE 1609.2 /
//! ETSI TS 103 097 `Ieee1609Dot2Data` with `signedData`), checked.
//!
//! [`Verifier::verify`] takes the secured envelope's bytes and answers one [`Verdict`] per
//! packet: verified, failed (and why), signer unknown, or unsigned. Signatures over NIST P-256
//! and brainpoolP256r1 with SHA-256 are verified; other algorithms are a failure of their own
//! kind. A packet signed with its certificate teaches the verifier that certificate, keyed by
//! its HashedId8, so that later packets signed with only the digest verify too
//! ([`certificates::CertificateCache`]).
//!
//! What is checked is that the packet was signed with the key of the certificate it names.
//! Whether that certificate deserves trust (its chain to a root and authorisation authority,
//! validity period and region, permissions for the PSID, revocation lists) is not checked:
//! [`certificates::CertificateCache::learn`] is where such a check would decide what is
//! learnt.

#![warn(missing_docs)]

pub mod certificates;
mod key;
mod verifier;

pub use verifier::{Failure, Verdict, Verifier};
