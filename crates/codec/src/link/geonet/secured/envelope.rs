//! The IEEE 1609.2 `Ieee1609Dot2Data` of a secured GeoNetworking packet, read in place: each
//! part is a slice of the packet, so a verifier hashes the very bytes that came (the signed
//! `tbsData`, the signer's certificate) and the payload passed on is the one signed.
//!
//! What is read is the profile of ETSI TS 103 097 V2.1.1: `unsecuredData`, or `signedData`
//! whose payload is an embedded `unsecuredData`, signed by a certificate digest, a certificate
//! chain or `self`. Other contents (encrypted data, an external hash, certificate requests)
//! are [`LinkError::UnsupportedSecuredContent`]; the parts of headers and certificates
//! v2xgw has no use for are skipped (`schema`), by their lengths where the ASN.1 makes
//! them extensions.

use super::oer::Reader;
use super::schema;
use crate::link::error::{Layer, LinkError};

/// The 1609.2 protocol version (IEEE 1609.2 clause 6.3.2).
pub const PROTOCOL_VERSION: u8 = 3;

/// A parsed `Ieee1609Dot2Data`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Envelope<'a> {
    /// What it holds.
    pub content: Content<'a>,
    /// Length of the whole envelope, in bytes (signature included).
    pub len: usize,
}

/// The content of an envelope.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Content<'a> {
    /// `unsecuredData`: the payload, not signed.
    Unsecured(Payload<'a>),
    /// `signedData` with its payload embedded.
    Signed(SignedData<'a>),
}

impl<'a> Content<'a> {
    /// The payload carried, signed or not.
    pub fn payload(&self) -> Payload<'a> {
        match self {
            Content::Unsecured(payload) => *payload,
            Content::Signed(signed) => signed.payload,
        }
    }
}

/// The bytes an envelope carries for the next layer (the GN common header onwards).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Payload<'a> {
    /// The bytes.
    pub bytes: &'a [u8],
    /// Their offset from the envelope's first byte.
    pub offset: usize,
}

/// A `signedData`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SignedData<'a> {
    /// `hashId`: the hash of the signature.
    pub hash: HashAlgorithm,
    /// `tbsData`, as encoded: what the signature covers (with the signer's certificate).
    pub tbs_data: &'a [u8],
    /// The embedded `unsecuredData`.
    pub payload: Payload<'a>,
    /// `headerInfo.psid` (36 CA basic service, 37 DEN basic service, 639 CPM).
    pub psid: u64,
    /// `headerInfo.generationTime`: TAI microseconds since 2004-01-01T00:00:00Z, if present.
    pub generation_time_tai_us: Option<u64>,
    /// `signer`.
    pub signer: SignerIdentifier<'a>,
    /// `signature`.
    pub signature: Signature<'a>,
}

/// A hash algorithm (`HashAlgorithm`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HashAlgorithm {
    /// SHA-256.
    Sha256,
    /// SHA-384.
    Sha384,
    /// SM3.
    Sm3,
    /// A value this reader does not know.
    Other(i64),
}

impl HashAlgorithm {
    fn from_value(value: i64) -> Self {
        match value {
            0 => Self::Sha256,
            1 => Self::Sha384,
            2 => Self::Sm3,
            other => Self::Other(other),
        }
    }
}

/// Who signed (`SignerIdentifier`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SignerIdentifier<'a> {
    /// `digest`: the HashedId8 of the signing certificate.
    Digest(&'a [u8; 8]),
    /// `certificate`: the signing certificate first, then (outside TS 103 097's profile,
    /// which sends exactly one) the certificates that issued it.
    Certificate {
        /// The first certificate, if the chain is not empty.
        first: Option<Certificate<'a>>,
        /// How many certificates the chain holds.
        count: usize,
    },
    /// `self`.
    SelfSigned,
    /// An alternative added to the ASN.1 after 2022.
    Other,
}

/// A certificate (`CertificateBase`), as far as signing with it needs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Certificate<'a> {
    /// Its encoding: its hash is the signer's part of a signature, its last 8 bytes the
    /// certificate's HashedId8.
    pub bytes: &'a [u8],
    /// `issuer`.
    pub issuer: Issuer<'a>,
    /// `toBeSigned.id`.
    pub id: CertificateId<'a>,
    /// `toBeSigned.validityPeriod.start`: TAI seconds since 2004-01-01T00:00:00Z.
    pub validity_start_tai_s: u32,
    /// `toBeSigned.verifyKeyIndicator`.
    pub key: VerificationKey<'a>,
}

/// Who issued a certificate (`IssuerIdentifier`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Issuer<'a> {
    /// The HashedId8 of the issuing certificate (sha256AndDigest, sha384AndDigest,
    /// sm3AndDigest).
    Digest(&'a [u8; 8]),
    /// `self`: self-signed.
    SelfSigned,
    /// An alternative added after 2022.
    Other,
}

/// A certificate's id (`CertificateId`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CertificateId<'a> {
    /// `linkageData`.
    LinkageData,
    /// `name`.
    Name(&'a str),
    /// `binaryId`.
    BinaryId(&'a [u8]),
    /// `none` (the profile of authorization tickets).
    None,
    /// An alternative added after 2022.
    Other,
}

/// A certificate's `verifyKeyIndicator`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VerificationKey<'a> {
    /// `verificationKey` on a 256-bit curve this reader knows.
    Explicit {
        /// The curve.
        curve: Curve,
        /// The point.
        point: CurvePoint<'a>,
    },
    /// `reconstructionValue`: an implicit certificate.
    Implicit,
    /// A key on another curve (P-384, brainpoolP384r1, SM2), or a form added after 2022.
    Other,
}

/// The 256-bit curves of ECDSA in 1609.2's root alternatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curve {
    /// NIST P-256 (secp256r1).
    NistP256,
    /// brainpoolP256r1.
    BrainpoolP256r1,
}

impl Curve {
    /// The curve of alternative `tag` (0 or 1) of `PublicVerificationKey` and `Signature`,
    /// which list the two in the same order.
    fn of_tag(tag: u64) -> Self {
        if tag == 0 {
            Self::NistP256
        } else {
            Self::BrainpoolP256r1
        }
    }
}

/// A point of a 256-bit curve (`EccP256CurvePoint`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurvePoint<'a> {
    /// `x-only`.
    XOnly(&'a [u8; 32]),
    /// `fill`: no point.
    Fill,
    /// `compressed-y-0`.
    CompressedY0(&'a [u8; 32]),
    /// `compressed-y-1`.
    CompressedY1(&'a [u8; 32]),
    /// `uncompressedP256`.
    Uncompressed {
        /// x.
        x: &'a [u8; 32],
        /// y.
        y: &'a [u8; 32],
    },
}

/// A signature (`Signature`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Signature<'a> {
    /// ECDSA on a 256-bit curve.
    Ecdsa256 {
        /// The curve named.
        curve: Curve,
        /// `rSig`: R, whose x is r.
        r: CurvePoint<'a>,
        /// `sSig`.
        s: &'a [u8; 32],
    },
    /// Another algorithm (ECDSA over a 384-bit curve, SM2, or one added after 2022).
    Other,
}

impl<'a> Envelope<'a> {
    /// Reads the envelope at the start of `bytes` (bytes after it are left alone).
    ///
    /// Errors carry offsets from the envelope's first byte, in layer [`Layer::GnSecured`].
    pub fn parse(bytes: &'a [u8]) -> Result<Envelope<'a>, LinkError> {
        let mut reader = Reader::new(bytes);
        let content = match read_header(&mut reader)? {
            UNSECURED_DATA => Content::Unsecured(payload(&mut reader)?),
            SIGNED_DATA => Content::Signed(signed_data(&mut reader)?),
            ENCRYPTED_DATA => return Err(unsupported("encryptedData")),
            _ => return Err(unsupported("certificate request")),
        };
        Ok(Envelope {
            content,
            len: reader.position(),
        })
    }
}

const UNSECURED_DATA: u64 = 0;
const SIGNED_DATA: u64 = 1;
const ENCRYPTED_DATA: u64 = 2;

/// An unsupported content error.
fn unsupported(content: &'static str) -> LinkError {
    LinkError::UnsupportedSecuredContent {
        layer: Layer::GnSecured,
        offset: 0,
        content,
    }
}

/// `protocolVersion` (which must be 3) and the content's CHOICE tag.
fn read_header(reader: &mut Reader<'_>) -> Result<u64, LinkError> {
    version(reader)?;
    reader.choice_tag()
}

/// A version field of 1609.2 (of `Ieee1609Dot2Data` and of `CertificateBase`): 3.
fn version(reader: &mut Reader<'_>) -> Result<(), LinkError> {
    let at = reader.position();
    match reader.u8()? {
        PROTOCOL_VERSION => Ok(()),
        found => Err(LinkError::BadVersion {
            layer: Layer::GnSecured,
            offset: at,
            found,
            expected: PROTOCOL_VERSION,
        }),
    }
}

/// An `Opaque` (the `unsecuredData`), located.
fn payload<'a>(reader: &mut Reader<'a>) -> Result<Payload<'a>, LinkError> {
    let length = reader.length()?;
    let offset = reader.position();
    Ok(Payload {
        bytes: reader.take(length)?,
        offset,
    })
}

/// A `SignedData` (after its tag).
fn signed_data<'a>(reader: &mut Reader<'a>) -> Result<SignedData<'a>, LinkError> {
    let hash = HashAlgorithm::from_value(reader.enumerated()?);
    let tbs_start = reader.position();
    let payload = signed_data_payload(reader)?;
    let (psid, generation_time_tai_us) = header_info(reader)?;
    let tbs_data = reader.since(tbs_start);
    let signer = signer_identifier(reader)?;
    let signature = signature(reader)?;
    Ok(SignedData {
        hash,
        tbs_data,
        payload,
        psid,
        generation_time_tai_us,
        signer,
        signature,
    })
}

/// `SignedDataPayload`: the embedded data, which must be there and be `unsecuredData`.
fn signed_data_payload<'a>(reader: &mut Reader<'a>) -> Result<Payload<'a>, LinkError> {
    let mut preamble = reader.preamble(true, 2)?;
    let data = if preamble.next() {
        match read_header(reader)? {
            UNSECURED_DATA => Some(payload(reader)?),
            _ => return Err(unsupported("signedData whose data is not unsecuredData")),
        }
    } else {
        None
    };
    if preamble.next() {
        reader.skip(&schema::HASHED_DATA)?;
    }
    if preamble.extended {
        reader.skip_extensions()?;
    }
    data.ok_or_else(|| unsupported("signedData without data (external hash)"))
}

/// `HeaderInfo`: its psid and generationTime; the rest is skipped.
fn header_info(reader: &mut Reader<'_>) -> Result<(u64, Option<u64>), LinkError> {
    let mut preamble = reader.preamble(true, 6)?;
    let psid = reader.unsigned()?;
    let generation_time = if preamble.next() {
        Some(reader.u64()?)
    } else {
        None
    };
    for field in schema::HEADER_INFO_OPTIONAL {
        if preamble.next() {
            reader.skip(field)?;
        }
    }
    if preamble.extended {
        reader.skip_extensions()?;
    }
    Ok((psid, generation_time))
}

/// `SignerIdentifier`.
fn signer_identifier<'a>(reader: &mut Reader<'a>) -> Result<SignerIdentifier<'a>, LinkError> {
    Ok(match reader.choice_tag()? {
        0 => SignerIdentifier::Digest(reader.array()?),
        1 => {
            let count = reader.quantity()?;
            let mut first = None;
            for _ in 0..count {
                let certificate = certificate(reader)?;
                first.get_or_insert(certificate);
            }
            SignerIdentifier::Certificate { first, count }
        }
        2 => SignerIdentifier::SelfSigned,
        _ => {
            reader.octets()?;
            SignerIdentifier::Other
        }
    })
}

/// A `Certificate`.
fn certificate<'a>(reader: &mut Reader<'a>) -> Result<Certificate<'a>, LinkError> {
    let start = reader.position();
    // CertificateBase: signature OPTIONAL; version, type, issuer, toBeSigned.
    let mut base = reader.preamble(false, 1)?;
    version(reader)?;
    reader.enumerated()?;
    let issuer = issuer(reader)?;
    // ToBeSignedCertificate: 7 optional fields, extensible.
    let mut tbs = reader.preamble(true, 7)?;
    let id = certificate_id(reader)?;
    // cracaId (HashedId3), crlSeries (Uint16).
    reader.take(5)?;
    let validity_start_tai_s = reader.u32()?;
    reader.skip(&schema::DURATION)?;
    for field in schema::TO_BE_SIGNED_CERTIFICATE_OPTIONAL {
        if tbs.next() {
            reader.skip(field)?;
        }
    }
    let key = verification_key(reader)?;
    if tbs.extended {
        reader.skip_extensions()?;
    }
    if base.next() {
        signature(reader)?;
    }
    Ok(Certificate {
        bytes: reader.since(start),
        issuer,
        id,
        validity_start_tai_s,
        key,
    })
}

/// `IssuerIdentifier`.
fn issuer<'a>(reader: &mut Reader<'a>) -> Result<Issuer<'a>, LinkError> {
    Ok(match reader.choice_tag()? {
        0 => Issuer::Digest(reader.array()?),
        1 => {
            reader.enumerated()?;
            Issuer::SelfSigned
        }
        // sha384AndDigest, sm3AndDigest: a HashedId8 as an open type.
        2 | 3 => {
            let at = reader.position();
            let inner = reader.octets()?;
            Issuer::Digest(
                inner
                    .try_into()
                    .map_err(|_| Reader::invalid(at, "an issuer digest not of 8 bytes"))?,
            )
        }
        _ => {
            reader.octets()?;
            Issuer::Other
        }
    })
}

/// `CertificateId`.
fn certificate_id<'a>(reader: &mut Reader<'a>) -> Result<CertificateId<'a>, LinkError> {
    Ok(match reader.choice_tag()? {
        0 => {
            // LinkageData: iCert, linkage-value, group-linkage-value (jValue, value) OPTIONAL.
            let mut preamble = reader.preamble(false, 1)?;
            reader.take(2 + 9)?;
            if preamble.next() {
                reader.take(4 + 9)?;
            }
            CertificateId::LinkageData
        }
        1 => {
            let at = reader.position();
            let name = reader.octets()?;
            CertificateId::Name(
                std::str::from_utf8(name)
                    .map_err(|_| Reader::invalid(at, "a certificate name not in UTF-8"))?,
            )
        }
        2 => CertificateId::BinaryId(reader.octets()?),
        3 => CertificateId::None,
        _ => {
            reader.octets()?;
            CertificateId::Other
        }
    })
}

/// `VerificationKeyIndicator`.
fn verification_key<'a>(reader: &mut Reader<'a>) -> Result<VerificationKey<'a>, LinkError> {
    Ok(match reader.choice_tag()? {
        // verificationKey: a PublicVerificationKey.
        0 => match reader.choice_tag()? {
            tag @ (0 | 1) => VerificationKey::Explicit {
                curve: Curve::of_tag(tag),
                point: curve_point(reader)?,
            },
            _ => {
                reader.octets()?;
                VerificationKey::Other
            }
        },
        1 => {
            curve_point(reader)?;
            VerificationKey::Implicit
        }
        _ => {
            reader.octets()?;
            VerificationKey::Other
        }
    })
}

/// An `EccP256CurvePoint`.
fn curve_point<'a>(reader: &mut Reader<'a>) -> Result<CurvePoint<'a>, LinkError> {
    let at = reader.position();
    Ok(match reader.choice_tag()? {
        0 => CurvePoint::XOnly(reader.array()?),
        1 => CurvePoint::Fill,
        2 => CurvePoint::CompressedY0(reader.array()?),
        3 => CurvePoint::CompressedY1(reader.array()?),
        4 => CurvePoint::Uncompressed {
            x: reader.array()?,
            y: reader.array()?,
        },
        _ => {
            return Err(Reader::invalid(
                at,
                "an EccP256CurvePoint of no alternative",
            ))
        }
    })
}

/// A `Signature`.
fn signature<'a>(reader: &mut Reader<'a>) -> Result<Signature<'a>, LinkError> {
    Ok(match reader.choice_tag()? {
        tag @ (0 | 1) => Signature::Ecdsa256 {
            curve: Curve::of_tag(tag),
            r: curve_point(reader)?,
            s: reader.array()?,
        },
        _ => {
            reader.octets()?;
            Signature::Other
        }
    })
}
