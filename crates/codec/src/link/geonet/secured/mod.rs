//! Secured GeoNetworking (basic header next header 2): the IEEE 1609.2 / ETSI TS 103 097
//! `Ieee1609Dot2Data` envelope, read in place by a canonical-OER reader of v2xgw's own
//! ([`envelope`]), which bounds every length and quantity by the bytes present. [`Repr`]
//! summarises it for the layer stack; its payload (common header onwards) stays in the
//! caller's buffer. Signatures are checked by v2xgw-security, on the [`Envelope`].

pub mod envelope;
mod oer;
mod schema;

pub use envelope::{Envelope, PROTOCOL_VERSION};

use envelope::{CertificateId, Content, Issuer, SignerIdentifier};

use crate::link::error::LinkError;

/// Who signed a secured packet (IEEE 1609.2 SignerIdentifier), or that it was not signed.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Signer {
    /// The content was `unsecuredData`: no signature.
    Unsigned,
    /// `digest`: HashedId8 of the signing certificate, hex.
    Digest {
        /// HashedId8 (8 bytes), lowercase hex.
        hashed_id8: String,
    },
    /// `certificate`: the signing certificate travels in the packet.
    Certificate {
        /// Issuer of the (first) certificate: HashedId8 hex of the issuing CA, or "self".
        issuer: String,
        /// The certificate's id: `none` (the ETSI profile), `name:HOSTNAME`, `binary:HEX`
        /// or `linkage_data`.
        certificate_id: String,
        /// Start of the certificate's validity: TAI seconds since 2004-01-01T00:00:00Z.
        validity_start_tai_s: u32,
        /// Number of certificates in the chain carried.
        count: usize,
    },
    /// `self`: self-signed.
    SelfSigned,
}

/// What the envelope says about the packet (metadata only; nothing is verified).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Repr {
    /// The signer.
    pub signer: Signer,
    /// headerInfo.psid (36 = CA basic service, 37 = DEN basic service, 639 = CPM), if signed.
    pub psid: Option<u64>,
    /// headerInfo.generationTime: TAI microseconds since 2004-01-01T00:00:00Z, if present.
    pub generation_time_tai_us: Option<u64>,
    /// Length of the whole envelope, in bytes (signature included).
    pub envelope_len: usize,
    /// Byte offset of the payload (the GN common header) from the envelope's start.
    pub payload_offset: usize,
    /// Length of the payload, in bytes.
    pub payload_len: usize,
}

impl Repr {
    /// The envelope [`crate::link::build()`] writes: unsigned (`unsecuredData`); the lengths are
    /// filled in when a packet is parsed.
    pub fn unsigned() -> Repr {
        Repr {
            signer: Signer::Unsigned,
            psid: None,
            generation_time_tai_us: None,
            envelope_len: 0,
            payload_offset: 0,
            payload_len: 0,
        }
    }

    /// Reads the envelope at the start of `bytes` and locates its payload.
    ///
    /// Errors carry offsets from the envelope's start, in layer
    /// [`crate::link::error::Layer::GnSecured`].
    pub fn parse(bytes: &[u8]) -> Result<Repr, LinkError> {
        let envelope = Envelope::parse(bytes)?;
        let payload = envelope.content.payload();
        let (signer, psid, generation_time_tai_us) = match &envelope.content {
            Content::Unsecured(_) => (Signer::Unsigned, None, None),
            Content::Signed(signed) => (
                Signer::of(&signed.signer),
                Some(signed.psid),
                signed.generation_time_tai_us,
            ),
        };
        Ok(Repr {
            signer,
            psid,
            generation_time_tai_us,
            envelope_len: envelope.len,
            payload_offset: payload.offset,
            payload_len: payload.bytes.len(),
        })
    }
}

impl Signer {
    /// The summary of a signedData's signer.
    fn of(signer: &SignerIdentifier<'_>) -> Signer {
        match signer {
            SignerIdentifier::Digest(digest) => Signer::Digest {
                hashed_id8: hex::encode(digest),
            },
            SignerIdentifier::Certificate { first, count } => match first {
                Some(certificate) => Signer::Certificate {
                    issuer: match certificate.issuer {
                        Issuer::Digest(id) => hex::encode(id),
                        Issuer::SelfSigned => "self".to_owned(),
                        Issuer::Other => "unknown".to_owned(),
                    },
                    certificate_id: match certificate.id {
                        CertificateId::Name(name) => format!("name:{name}"),
                        CertificateId::BinaryId(id) => format!("binary:{}", hex::encode(id)),
                        CertificateId::LinkageData => "linkage_data".to_owned(),
                        CertificateId::None | CertificateId::Other => "none".to_owned(),
                    },
                    validity_start_tai_s: certificate.validity_start_tai_s,
                    count: *count,
                },
                // SequenceOfCertificate may be empty on the wire; there is then no certificate.
                None => Signer::Certificate {
                    issuer: String::new(),
                    certificate_id: String::new(),
                    validity_start_tai_s: 0,
                    count: 0,
                },
            },
            SignerIdentifier::SelfSigned | SignerIdentifier::Other => Signer::SelfSigned,
        }
    }
}

/// Wraps `payload` (common header onwards) in an unsigned envelope (`unsecuredData`), the only
/// 1609.2 form that can be built without keys.
pub fn emit_unsecured(payload: &[u8]) -> Vec<u8> {
    let mut out = vec![PROTOCOL_VERSION, 0x80];
    let len = payload.len();
    if len < 128 {
        out.push(len as u8);
    } else {
        let be = (len as u64).to_be_bytes();
        let skip = be.iter().take_while(|b| **b == 0).count();
        out.push(0x80 | (be.len() - skip) as u8);
        out.extend_from_slice(&be[skip..]);
    }
    out.extend_from_slice(payload);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::error::Layer;

    /// A digest-signed envelope of the TS 103 097 profile, written out by hand: version 3,
    /// signedData, sha256, data present, version 3, unsecuredData of 5 bytes, headerInfo
    /// (generationTime present; PSID 36, generationTime), signer digest, ECDSA NIST P-256
    /// signature with an x-only R (r and s made up: nothing is verified here).
    fn envelope() -> Vec<u8> {
        let mut bytes = vec![0x03, 0x81, 0x00, 0x40, 0x03, 0x80, 0x05];
        bytes.extend([0x20, 0x50, 0x02, 0x80, 0x00]);
        bytes.extend([0x40, 0x01, 0x24]);
        bytes.extend(0x0002_4ea5_26e9_61a3u64.to_be_bytes());
        bytes.push(0x80);
        bytes.extend([0x69, 0x99, 0xac, 0x93, 0x1b, 0xf6, 0x5e, 0x6b]);
        bytes.extend([0x80, 0x80]);
        bytes.extend([0x11; 32]);
        bytes.extend([0x22; 32]);
        bytes
    }

    #[test]
    fn parse() {
        let envelope = envelope();
        let repr = Repr::parse(&envelope).unwrap();
        assert_eq!(
            repr,
            Repr {
                signer: Signer::Digest {
                    hashed_id8: "6999ac931bf65e6b".to_owned()
                },
                psid: Some(36),
                generation_time_tai_us: Some(0x0002_4ea5_26e9_61a3),
                envelope_len: envelope.len(),
                payload_offset: 7,
                payload_len: 5,
            }
        );
        assert_eq!(envelope.len(), 7 + 5 + 3 + 8 + 9 + 2 + 64);
        // The payload starts with the common header: BTP-B, SHB.
        assert_eq!(&envelope[7..9], &[0x20, 0x50]);
    }

    #[test]
    fn unsecured_envelope_round_trips_and_is_located() {
        for len in [0usize, 5, 127, 128, 300] {
            let payload: Vec<u8> = (0..len).map(|i| i as u8).collect();
            let envelope = emit_unsecured(&payload);
            let repr = Repr::parse(&envelope).unwrap();
            assert_eq!(repr.signer, Signer::Unsigned);
            assert_eq!(repr.envelope_len, envelope.len());
            assert_eq!(
                &envelope[repr.payload_offset..repr.payload_offset + repr.payload_len],
                &payload[..]
            );
        }
    }

    #[test]
    fn cut_signed_envelope_is_a_typed_error() {
        let envelope = envelope();
        for cut in 1..envelope.len() {
            let err = Repr::parse(&envelope[..cut]).unwrap_err();
            assert_eq!(
                (err.layer(), err.kind(), err.offset()),
                (Layer::GnSecured, "truncated", 0),
                "cut at {cut}"
            );
        }
    }

    #[test]
    fn version_2_is_rejected() {
        let err = Repr::parse(&[0x02, 0x80, 0x00]).unwrap_err();
        assert_eq!(err.kind(), "bad_version");
        assert_eq!(Repr::parse(&[]).unwrap_err().kind(), "truncated");
    }
}
