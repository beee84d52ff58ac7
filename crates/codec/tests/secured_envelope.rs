//! v2xgw's canonical-OER reader of the IEEE 1609.2 `Ieee1609Dot2Data` envelope
//! (`link::geonet::secured::envelope`) checked against an implementation that is not ours:
//! rasn-its' IEEE 1609.2 types with rasn's COER decoder (on valid input) and encoder.
//!
//! - The nine signed CAMs of `real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng`:
//!   every part the reader returns must be what rasn decodes (skips when `../shared` is absent).
//! - Envelopes rasn encodes from frame 1 of that capture (skipped too without it), mutated to carry every part the reader skips (regions, permissions,
//!   encryption keys, extension additions, ...) or reads in another form (ids, issuers, keys,
//!   signers, signatures): rasn's encoder decides where each part ends, the reader must agree.
//! - Errors: a forged SEQUENCE OF quantity, every cut of every envelope, encrypted content;
//!   each a typed [`LinkError`], never a panic.
//!
//! One comparison ([`assert_agrees`]) serves the captured and the built envelopes: it
//! translates rasn's value into the view the reader should return, part by part.

mod common;

use rasn::types::{FixedBitString, FixedOctetString, Integer, OctetString};
use rasn_its::ieee1609dot2::base_types::{
    BasePublicEncryptionKey, BitmapSsp, BitmapSspRange, CircularRegion, CountryAndRegions,
    CountryAndSubregions, CrlSeries, EccP256CurvePoint, EccP256CurvePointUncompressedP256,
    EccP384CurvePoint, EcdsaP256Signature, EcdsaP384Signature, Elevation, EncryptionKey,
    GeographicRegion, GroupLinkageValue, HashAlgorithm, HashedId3, HashedId8, Hostname, IValue,
    IdentifiedRegion, Latitude, LinkageValue, Longitude, NinetyDegreeInt, OneEightyDegreeInt,
    Opaque, PolygonalRegion, Psid, PsidSsp, PsidSspRange, PublicEncryptionKey,
    PublicVerificationKey, RectangularRegion, RegionAndSubregions, SequenceOfHashedId3,
    SequenceOfIdentifiedRegion, SequenceOfPsidSsp, SequenceOfPsidSspRange,
    SequenceOfRectangularRegion, SequenceOfRegionAndSubregions, SequenceOfUint16, SequenceOfUint8,
    ServiceSpecificPermissions, Signature, SspRange, SubjectAssurance, SymmAlgorithm,
    SymmetricEncryptionKey, ThreeDLocation, Time64, TwoDLocation, UnCountryId,
};
use rasn_its::ieee1609dot2::{
    Certificate, CertificateBase, CertificateId, CertificateType, EncryptedData, EndEntityType,
    ExplicitCertificate, HeaderInfo, Ieee1609Dot2Content, Ieee1609Dot2Data, ImplicitCertificate,
    IssuerIdentifier, LinkageData, MissingCrlIdentifier, One28BitCcmCiphertext, PduFunctionalType,
    PreSharedKeyRecipientInfo, PsidGroupPermissions, RecipientInfo, SequenceOfPsidGroupPermissions,
    SequenceOfRecipientInfo, SignedData, SignerIdentifier, SubjectPermissions, SymmetricCiphertext,
    ToBeSignedCertificate, VerificationKeyIndicator,
};
use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT};
use v2xgw_codec::link::error::LinkError;
use v2xgw_codec::link::geonet::secured::envelope::{self as ours, Envelope};
use v2xgw_codec::link::Framing;

// ---------------------------------------------------------------------------------------------
// The comparison
// ---------------------------------------------------------------------------------------------

/// rasn's COER encoding of `value` (which rasn can always encode here).
fn encode<T: rasn::Encode>(value: &T) -> Vec<u8> {
    rasn::coer::encode(value).expect("rasn encodes the value")
}

/// Asserts that our reader's view of `bytes` is, part by part, what rasn decodes from them;
/// `case` names the envelope in failures.
fn assert_agrees(case: &str, bytes: &[u8]) {
    let theirs: Ieee1609Dot2Data = rasn::coer::decode(bytes)
        .unwrap_or_else(|e| panic!("{case}: rasn does not decode the envelope: {e}"));
    let envelope = Envelope::parse(bytes).unwrap_or_else(|e| {
        panic!(
            "{case}: our reader refuses what rasn decodes: {e}\n{}",
            hex::encode(bytes)
        )
    });
    assert_eq!(envelope.len, bytes.len(), "{case}: envelope length");
    match (&envelope.content, &theirs.content) {
        (ours::Content::Unsecured(payload), Ieee1609Dot2Content::UnsecuredData(data)) => {
            assert_eq!(payload.bytes, &data.0[..], "{case}: unsecuredData");
            // The envelope is the version, the tag, the length, then the payload.
            assert_eq!(payload.offset, bytes.len() - data.0.len(), "{case}: offset");
        }
        (ours::Content::Signed(signed), Ieee1609Dot2Content::SignedData(reference)) => {
            assert_signed_agrees(case, signed, reference);
        }
        (view, theirs) => panic!("{case}: our content {view:?}, rasn's {theirs:?}"),
    }
}

/// [`assert_agrees`] for a signedData.
fn assert_signed_agrees(case: &str, view: &ours::SignedData<'_>, theirs: &SignedData) {
    assert_eq!(view.hash, hash_algorithm(theirs.hash_id), "{case}: hashId");
    assert_eq!(
        view.tbs_data,
        &encode(&theirs.tbs_data)[..],
        "{case}: tbsData"
    );
    let inner = theirs
        .tbs_data
        .payload
        .data
        .as_ref()
        .unwrap_or_else(|| panic!("{case}: rasn finds no embedded data"));
    let Ieee1609Dot2Content::UnsecuredData(data) = &inner.content else {
        panic!("{case}: rasn's embedded data is not unsecuredData");
    };
    assert_eq!(view.payload.bytes, &data.0[..], "{case}: payload");
    // Version, signedData tag, hashId and SignedDataPayload's preamble, then the embedded
    // Ieee1609Dot2Data, whose payload comes after its own version, tag and length.
    let inner_header = encode(inner).len() - data.0.len();
    assert_eq!(
        view.payload.offset,
        4 + inner_header,
        "{case}: payload offset"
    );
    let header = &theirs.tbs_data.header_info;
    assert_eq!(
        Some(view.psid),
        u64::try_from(&header.psid.0).ok(),
        "{case}: psid"
    );
    assert_eq!(
        view.generation_time_tai_us,
        header.generation_time.as_ref().map(|time| time.0),
        "{case}: generationTime"
    );
    assert_signer_agrees(case, &view.signer, &theirs.signer);
    assert_eq!(
        view.signature,
        signature(&theirs.signature),
        "{case}: signature"
    );
}

/// [`assert_agrees`] for a signer: the digest, or the chain's length and its first
/// certificate, or `self`.
fn assert_signer_agrees(case: &str, view: &ours::SignerIdentifier<'_>, theirs: &SignerIdentifier) {
    match (view, theirs) {
        (ours::SignerIdentifier::Digest(digest), SignerIdentifier::Digest(theirs)) => {
            assert_eq!(*digest, &*theirs.0, "{case}: signer digest");
        }
        (
            ours::SignerIdentifier::Certificate { first, count },
            SignerIdentifier::Certificate(chain),
        ) => {
            assert_eq!(*count, chain.0.len(), "{case}: certificates in the chain");
            match (first, chain.0.first()) {
                (Some(view), Some(theirs)) => assert_certificate_agrees(case, view, theirs),
                (None, None) => {}
                (view, theirs) => panic!("{case}: first certificate {view:?}, rasn's {theirs:?}"),
            }
        }
        (ours::SignerIdentifier::SelfSigned, SignerIdentifier::SelfSigned(())) => {}
        (view, theirs) => panic!("{case}: our signer {view:?}, rasn's {theirs:?}"),
    }
}

/// [`assert_agrees`] for a certificate: its encoding, issuer, id, validity start and key.
fn assert_certificate_agrees(case: &str, view: &ours::Certificate<'_>, theirs: &Certificate) {
    assert_eq!(view.bytes, &encode(theirs)[..], "{case}: certificate bytes");
    assert_eq!(view.issuer, issuer(&theirs.issuer), "{case}: issuer");
    let tbs = &theirs.to_be_signed;
    assert_eq!(view.id, certificate_id(&tbs.id), "{case}: certificate id");
    assert_eq!(
        view.validity_start_tai_s, tbs.validity_period.start.0,
        "{case}: validity start"
    );
    assert_eq!(
        view.key,
        verification_key(&tbs.verify_key_indicator),
        "{case}: verification key"
    );
}

/// Our name for rasn's hash algorithm.
fn hash_algorithm(theirs: HashAlgorithm) -> ours::HashAlgorithm {
    match theirs {
        HashAlgorithm::Sha256 => ours::HashAlgorithm::Sha256,
        HashAlgorithm::Sha384 => ours::HashAlgorithm::Sha384,
        HashAlgorithm::Sm3 => ours::HashAlgorithm::Sm3,
        other => panic!("a hash algorithm rasn-its 0.30 does not have: {other:?}"),
    }
}

/// The view our reader should give of rasn's issuer.
fn issuer(theirs: &IssuerIdentifier) -> ours::Issuer<'_> {
    match theirs {
        IssuerIdentifier::Sha256AndDigest(digest)
        | IssuerIdentifier::Sha384AndDigest(digest)
        | IssuerIdentifier::Sm3AndDigest(digest) => ours::Issuer::Digest(&digest.0),
        IssuerIdentifier::VSelf(_) => ours::Issuer::SelfSigned,
        _ => ours::Issuer::Other,
    }
}

/// The view our reader should give of rasn's certificate id.
fn certificate_id(theirs: &CertificateId) -> ours::CertificateId<'_> {
    match theirs {
        CertificateId::LinkageData(_) => ours::CertificateId::LinkageData,
        CertificateId::Name(name) => ours::CertificateId::Name(&name.0),
        CertificateId::BinaryId(id) => ours::CertificateId::BinaryId(id),
        CertificateId::None(()) => ours::CertificateId::None,
        _ => ours::CertificateId::Other,
    }
}

/// The view our reader should give of rasn's verifyKeyIndicator.
fn verification_key(theirs: &VerificationKeyIndicator) -> ours::VerificationKey<'_> {
    match theirs {
        VerificationKeyIndicator::VerificationKey(PublicVerificationKey::EcdsaNistP256(point)) => {
            ours::VerificationKey::Explicit {
                curve: ours::Curve::NistP256,
                point: curve_point(point),
            }
        }
        VerificationKeyIndicator::VerificationKey(PublicVerificationKey::EcdsaBrainpoolP256r1(
            point,
        )) => ours::VerificationKey::Explicit {
            curve: ours::Curve::BrainpoolP256r1,
            point: curve_point(point),
        },
        VerificationKeyIndicator::ReconstructionValue(_) => ours::VerificationKey::Implicit,
        _ => ours::VerificationKey::Other,
    }
}

/// The view our reader should give of rasn's signature.
fn signature(theirs: &Signature) -> ours::Signature<'_> {
    let (curve, signature) = match theirs {
        Signature::EcdsaNistP256(signature) => (ours::Curve::NistP256, signature),
        Signature::EcdsaBrainpoolP256r1(signature) => (ours::Curve::BrainpoolP256r1, signature),
        _ => return ours::Signature::Other,
    };
    ours::Signature::Ecdsa256 {
        curve,
        r: curve_point(&signature.r_sig),
        s: &signature.s_sig,
    }
}

/// The view our reader should give of rasn's 256-bit curve point.
fn curve_point(theirs: &EccP256CurvePoint) -> ours::CurvePoint<'_> {
    match theirs {
        EccP256CurvePoint::XOnly(x) => ours::CurvePoint::XOnly(x),
        EccP256CurvePoint::Fill(()) => ours::CurvePoint::Fill,
        EccP256CurvePoint::CompressedY0(x) => ours::CurvePoint::CompressedY0(x),
        EccP256CurvePoint::CompressedY1(x) => ours::CurvePoint::CompressedY1(x),
        EccP256CurvePoint::Uncompressed(point) => ours::CurvePoint::Uncompressed {
            x: &point.x,
            y: &point.y,
        },
    }
}

/// The proper prefixes of `bytes` (the empty one included) that our reader does not refuse
/// as "truncated", each described.
fn cuts_not_truncated(bytes: &[u8]) -> Vec<String> {
    (0..bytes.len())
        .filter_map(|cut| match Envelope::parse(&bytes[..cut]) {
            Err(e) if e.kind() == "truncated" => None,
            Err(e) => Some(format!("cut at {cut}: {} ({e})", e.kind())),
            Ok(_) => Some(format!("cut at {cut}: parsed")),
        })
        .collect()
}

/// Asserts that every proper prefix of `bytes` is refused as "truncated", naming each cut
/// that is not.
fn assert_every_cut_truncated(case: &str, bytes: &[u8]) {
    let wrong = cuts_not_truncated(bytes);
    assert!(
        wrong.is_empty(),
        "{case}: {} of {} cuts not \"truncated\":\n{}\nenvelope: {}",
        wrong.len(),
        bytes.len(),
        wrong.join("\n"),
        hex::encode(bytes)
    );
}

// ---------------------------------------------------------------------------------------------
// Building envelopes from frame 1
// ---------------------------------------------------------------------------------------------

/// Frame 1's envelope (410 bytes: signedData, sha256, an unsecuredData of 174 bytes,
/// headerInfo with PSID 36 and generationTime, signed by a certificate chain of one with
/// appPermissions of two bitmapSsps and a compressed NIST P-256 key), from the capture. The
/// tests that build on it call [`have_frame_one`] first.
fn frame_one_bytes() -> Vec<u8> {
    FRAME_ONE
        .get_or_init(|| captured_envelopes().map(|envelopes| envelopes[0].1.clone()))
        .clone()
        .expect("checked by have_frame_one")
}

/// Frame 1 of the capture, read once.
static FRAME_ONE: std::sync::OnceLock<Option<Vec<u8>>> = std::sync::OnceLock::new();

/// Whether the capture (in `../shared`) is there to build on; says why not otherwise.
fn have_frame_one() -> bool {
    FRAME_ONE
        .get_or_init(|| captured_envelopes().map(|envelopes| envelopes[0].1.clone()))
        .is_some()
}

/// The signedData of frame 1, as rasn decodes it.
fn frame_one_signed() -> SignedData {
    let data: Ieee1609Dot2Data = rasn::coer::decode(&frame_one_bytes()).expect("rasn decodes");
    match data.content {
        Ieee1609Dot2Content::SignedData(signed) => *signed,
        other => panic!("frame 1 is not signedData: {other:?}"),
    }
}

/// Asserts that rasn decodes `bytes` as an `Ieee1609Dot2Data` holding `content` (so the part
/// a case adds is in the bytes, where rasn puts it).
fn assert_rasn_reads(bytes: &[u8], content: &Ieee1609Dot2Content) {
    let back: Ieee1609Dot2Data = rasn::coer::decode(bytes)
        .unwrap_or_else(|e| panic!("rasn does not decode what was built: {e}"));
    assert_eq!(&back.content, content, "rasn reads back what was built");
}

/// `content` in an `Ieee1609Dot2Data`, encoded by rasn (and decoded back by rasn).
fn envelope_of(content: Ieee1609Dot2Content) -> Vec<u8> {
    let bytes = encode(&Ieee1609Dot2Data::builder().content(content.clone()).build());
    assert_rasn_reads(&bytes, &content);
    bytes
}

/// Frame 1's envelope with `edit` applied to its signedData, encoded by rasn.
fn with_signed(edit: impl FnOnce(&mut SignedData)) -> Vec<u8> {
    let mut signed = frame_one_signed();
    edit(&mut signed);
    envelope_of(Ieee1609Dot2Content::SignedData(Box::new(signed)))
}

/// Frame 1's envelope with `edit` applied to its headerInfo.
fn with_header(edit: impl FnOnce(&mut HeaderInfo)) -> Vec<u8> {
    with_signed(|signed| edit(&mut signed.tbs_data.header_info))
}

/// The certificates of a signer that is a chain.
fn chain(signed: &mut SignedData) -> &mut Vec<Certificate> {
    match &mut signed.signer {
        SignerIdentifier::Certificate(chain) => &mut chain.0,
        other => panic!("the signer is not a certificate chain: {other:?}"),
    }
}

/// Frame 1's certificate, as rasn decodes it.
fn frame_one_certificate() -> Certificate {
    chain(&mut frame_one_signed())[0].clone()
}

/// The fields of frame 1's certificate, to edit.
fn frame_one_certificate_base() -> CertificateBase {
    CertificateBase::clone(&frame_one_certificate())
}

/// `base` as an explicit certificate (rasn checks it has a verification key and a signature).
fn explicit(base: CertificateBase) -> Certificate {
    ExplicitCertificate::new(base)
        .expect("an explicit certificate")
        .into()
}

/// Frame 1's certificate with `edit` applied to its toBeSigned.
fn edited_certificate(edit: impl FnOnce(&mut ToBeSignedCertificate)) -> Certificate {
    let mut base = frame_one_certificate_base();
    edit(&mut base.to_be_signed);
    explicit(base)
}

/// Frame 1's envelope with `certificate` in place of its signer's.
fn with_certificate(certificate: Certificate) -> Vec<u8> {
    with_signed(|signed| chain(signed)[0] = certificate)
}

/// Frame 1's envelope with `edit` applied to its certificate's toBeSigned.
fn with_tbs_certificate(edit: impl FnOnce(&mut ToBeSignedCertificate)) -> Vec<u8> {
    with_certificate(edited_certificate(edit))
}

/// Frame 1's envelope with its certificate limited to `region`.
fn with_region(region: GeographicRegion) -> Vec<u8> {
    with_tbs_certificate(|tbs| tbs.region = Some(region))
}

/// Frame 1's envelope with its certificate's verifyKeyIndicator a `key`.
fn with_verification_key(key: PublicVerificationKey) -> Vec<u8> {
    with_tbs_certificate(|tbs| {
        tbs.verify_key_indicator = VerificationKeyIndicator::VerificationKey(key);
    })
}

/// Frame 1's envelope with its certificate's id `id`.
fn with_certificate_id(id: CertificateId) -> Vec<u8> {
    with_tbs_certificate(|tbs| tbs.id = id)
}

/// Frame 1's envelope with its certificate's issuer `issuer`.
fn with_issuer(issuer: IssuerIdentifier) -> Vec<u8> {
    let mut base = frame_one_certificate_base();
    base.issuer = issuer;
    with_certificate(explicit(base))
}

/// Frame 1's envelope with `signature` in place of its own.
fn with_signature(signature: Signature) -> Vec<u8> {
    with_signed(|signed| signed.signature = signature)
}

/// Frame 1's signature (ECDSA P-256), to edit.
fn frame_one_signature() -> EcdsaP256Signature {
    match frame_one_signed().signature {
        Signature::EcdsaNistP256(signature) => signature,
        other => panic!("frame 1's signature is {other:?}"),
    }
}

/// The generation time of frame 1.
fn frame_one_generation_time() -> u64 {
    frame_one_signed()
        .tbs_data
        .header_info
        .generation_time
        .expect("frame 1 has a generation time")
        .0
}

/// A PSID.
fn psid(value: u64) -> Psid {
    Psid(Integer::from(value))
}

/// A variable-size OCTET STRING.
fn octets(bytes: &[u8]) -> OctetString {
    OctetString::from(bytes)
}

/// A HashedId3.
fn hashed_id3(bytes: [u8; 3]) -> HashedId3 {
    HashedId3(FixedOctetString::from(bytes))
}

/// A point given by its x only (compressed, y even), all of whose bytes are `byte`.
fn compressed_point(byte: u8) -> EccP256CurvePoint {
    EccP256CurvePoint::CompressedY0(FixedOctetString::from([byte; 32]))
}

/// An uncompressed point of coordinates `x` and `y` (each all of one byte).
fn uncompressed_point(x: u8, y: u8) -> EccP256CurvePoint {
    EccP256CurvePoint::Uncompressed(EccP256CurvePointUncompressedP256 {
        x: FixedOctetString::from([x; 32]),
        y: FixedOctetString::from([y; 32]),
    })
}

/// A latitude, in tenths of a microdegree.
fn latitude(tenth_microdegrees: i32) -> Latitude {
    Latitude(NinetyDegreeInt::new(tenth_microdegrees).expect("a latitude"))
}

/// A longitude, in tenths of a microdegree.
fn longitude(tenth_microdegrees: i32) -> Longitude {
    Longitude(OneEightyDegreeInt::new(tenth_microdegrees).expect("a longitude"))
}

/// A 2D location, in tenths of a microdegree.
fn location(lat: i32, lon: i32) -> TwoDLocation {
    TwoDLocation {
        latitude: latitude(lat),
        longitude: longitude(lon),
    }
}

/// A public encryption key for AES-128-CCM.
fn public_encryption_key(key: BasePublicEncryptionKey) -> PublicEncryptionKey {
    PublicEncryptionKey {
        supported_symm_alg: SymmAlgorithm::Aes128Ccm,
        public_key: key,
    }
}

/// A MissingCrlIdentifier.
fn missing_crl(craca_id: [u8; 3], crl_series: u16) -> MissingCrlIdentifier {
    MissingCrlIdentifier::builder()
        .craca_id(hashed_id3(craca_id))
        .crl_series(CrlSeries(crl_series))
        .build()
}

/// An 8-bit BIT STRING of first byte `bits` (rasn-its types `flags` and `EndEntityType` as
/// an 8-byte array whose first byte holds the bits).
fn eight_bits(bits: u8) -> FixedBitString<8> {
    let mut bytes = [0; 8];
    bytes[0] = bits;
    FixedBitString::new(bytes)
}

/// PsidGroupPermissions with `subject` and the DEFAULT minChainLength, chainLengthRange and
/// eeType.
fn group_permissions(subject: SubjectPermissions) -> PsidGroupPermissions {
    PsidGroupPermissions::builder()
        .subject_permissions(subject)
        .build()
}

/// Explicit subject permissions: an opaque range, `all`, a bitmapSspRange (an extension
/// alternative) and a PSID without a range.
fn explicit_subject_permissions() -> SubjectPermissions {
    let range = |psid_value, ssp_range| PsidSspRange {
        psid: psid(psid_value),
        ssp_range,
    };
    SubjectPermissions::Explicit(SequenceOfPsidSspRange(vec![
        range(
            36,
            Some(SspRange::Opaque(vec![octets(&[1]), octets(&[2, 3])])),
        ),
        range(37, Some(SspRange::All(()))),
        range(
            639,
            Some(SspRange::BitmapSspRange(BitmapSspRange {
                ssp_value: octets(&[0x01, 0xff, 0xfc]),
                ssp_bitmask: octets(&[0xff, 0x00, 0x03]),
            })),
        ),
        range(0x20_4091, None),
    ]))
}

// ---------------------------------------------------------------------------------------------
// 1. The captured CAMs
// ---------------------------------------------------------------------------------------------

/// The secured envelopes of the nine frames of the boslx capture, with their frame numbers, or
/// `None` after printing why the caller skips.
fn captured_envelopes() -> Option<Vec<(usize, Vec<u8>)>> {
    let capture =
        common::shared_bytes("real-data/captures/boslx-scapy-etsi-its_CAM_Recording.pcapng")?;
    let frames = read_capture(&capture).unwrap();
    assert_eq!(frames.len(), 9);
    let envelopes = frames
        .iter()
        .map(|frame| {
            let datagram =
                frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::Auto)
                    .unwrap_or_else(|e| panic!("frame {}: {e}", frame.number))
                    .expect("a GN frame");
            let envelope = datagram.secured_envelope.expect("a secured envelope");
            (frame.number, envelope.to_vec())
        })
        .collect();
    Some(envelopes)
}

#[test]
fn real_signed_cams_agree_with_rasn() {
    let Some(envelopes) = captured_envelopes() else {
        return;
    };
    let mut by_certificate = 0;
    for (number, envelope) in &envelopes {
        assert_agrees(&format!("frame {number}"), envelope);
        let theirs: Ieee1609Dot2Data = rasn::coer::decode(envelope).unwrap();
        if let Ieee1609Dot2Content::SignedData(signed) = &theirs.content {
            by_certificate +=
                usize::from(matches!(signed.signer, SignerIdentifier::Certificate(_)));
        }
    }
    assert_eq!(by_certificate, 2, "frames signed with their certificate");
}

#[test]
fn real_signed_cams_every_cut_is_truncated() {
    let Some(envelopes) = captured_envelopes() else {
        return;
    };
    let wrong: Vec<String> = envelopes
        .iter()
        .flat_map(|(number, envelope)| {
            cuts_not_truncated(envelope)
                .into_iter()
                .map(move |cut| format!("frame {number}, {cut}"))
        })
        .collect();
    assert!(
        wrong.is_empty(),
        "cuts not \"truncated\":\n{}",
        wrong.join("\n")
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Envelopes built by rasn
// ---------------------------------------------------------------------------------------------

/// Declares a test `agrees_with_rasn::CASE` ([`assert_agrees`]) and a test
/// `every_cut_is_truncated::CASE` ([`assert_every_cut_truncated`]) for each envelope
/// `built::CASE()`.
macro_rules! cases {
    ($($case:ident,)*) => {
        /// Each built envelope: our reader's view is what rasn decodes.
        mod agrees_with_rasn {
            $(
                #[test]
                fn $case() {
                    if super::have_frame_one() {
                        super::assert_agrees(stringify!($case), &super::built::$case());
                    }
                }
            )*
        }

        /// Each built envelope, cut at every length: "truncated" every time.
        mod every_cut_is_truncated {
            $(
                #[test]
                fn $case() {
                    if super::have_frame_one() {
                        super::assert_every_cut_truncated(
                            stringify!($case),
                            &super::built::$case(),
                        );
                    }
                }
            )*
        }
    };
}

cases! {
    frame_one,
    certificate_region_circular,
    certificate_region_two_rectangles,
    certificate_region_polygonal,
    certificate_region_identified,
    certificate_assurance_level,
    certificate_app_permissions_opaque_and_bitmap_ssp,
    certificate_issue_permissions_explicit,
    certificate_issue_permissions_all,
    certificate_request_permissions,
    certificate_can_request_rollover,
    certificate_encryption_key,
    certificate_encryption_key_of_an_extension_alternative,
    certificate_flags_extension_addition,
    certificate_every_optional_field_at_once,
    certificate_id_name,
    certificate_id_binary,
    certificate_id_linkage_data_with_group_linkage_value,
    certificate_id_linkage_data_without_group_linkage_value,
    certificate_issuer_self,
    certificate_issuer_sha384_and_digest,
    certificate_key_brainpool_uncompressed,
    certificate_key_nist_p384_is_other,
    certificate_implicit_without_signature,
    certificate_chain_of_two,
    certificate_chain_empty,
    header_expiry_time,
    header_without_generation_time,
    header_generation_location,
    header_p2pcd_learning_request,
    header_missing_crl_identifier,
    header_encryption_key_public,
    header_encryption_key_symmetric,
    header_inline_p2pcd_request_extension_addition,
    header_pdu_functional_type_extension_addition,
    header_every_field_at_once,
    signer_self,
    signer_digest,
    signature_brainpool,
    signature_with_uncompressed_r,
    signature_nist_p384_is_other,
    unsecured_data_empty,
    unsecured_data_of_127_bytes,
    unsecured_data_of_300_bytes,
}

/// The envelopes of the cases, each built by rasn from frame 1 (or from nothing, for
/// unsecuredData).
mod built {
    use super::*;

    /// Frame 1 as captured.
    pub(super) fn frame_one() -> Vec<u8> {
        frame_one_bytes()
    }

    /// Certificate region: a circle.
    pub(super) fn certificate_region_circular() -> Vec<u8> {
        with_region(GeographicRegion::CircularRegion(CircularRegion {
            center: location(488_566_000, 23_522_000),
            radius: 5_000,
        }))
    }

    /// Certificate region: two rectangles.
    pub(super) fn certificate_region_two_rectangles() -> Vec<u8> {
        with_region(GeographicRegion::RectangularRegion(
            SequenceOfRectangularRegion(vec![
                RectangularRegion {
                    north_west: location(489_000_000, 22_000_000),
                    south_east: location(488_000_000, 25_000_000),
                },
                RectangularRegion {
                    north_west: location(-338_000_000, 1_511_000_000),
                    south_east: location(-339_000_000, 1_513_000_000),
                },
            ]),
        ))
    }

    /// Certificate region: a polygon of four points.
    pub(super) fn certificate_region_polygonal() -> Vec<u8> {
        with_region(GeographicRegion::PolygonalRegion(PolygonalRegion(vec![
            location(480_000_000, 110_000_000),
            location(481_000_000, 111_000_000),
            location(480_500_000, 112_000_000),
            location(479_000_000, 110_500_000),
        ])))
    }

    /// Certificate region: identified, as a country, a country and regions, and a country
    /// and regions with subregions.
    pub(super) fn certificate_region_identified() -> Vec<u8> {
        with_region(GeographicRegion::IdentifiedRegion(
            SequenceOfIdentifiedRegion(vec![
                IdentifiedRegion::CountryOnly(UnCountryId(276)),
                IdentifiedRegion::CountryAndRegions(CountryAndRegions {
                    country_only: UnCountryId(250),
                    regions: SequenceOfUint8(vec![11, 24, 84]),
                }),
                IdentifiedRegion::CountryAndSubregions(CountryAndSubregions {
                    country_only: UnCountryId(380),
                    region_and_subregions: SequenceOfRegionAndSubregions(vec![
                        RegionAndSubregions {
                            region: 3,
                            subregions: SequenceOfUint16(vec![15, 300, 0xffff]),
                        },
                        RegionAndSubregions {
                            region: 9,
                            subregions: SequenceOfUint16(vec![48]),
                        },
                    ]),
                }),
            ]),
        ))
    }

    /// Certificate assuranceLevel.
    pub(super) fn certificate_assurance_level() -> Vec<u8> {
        with_tbs_certificate(|tbs| {
            tbs.assurance_level = Some(SubjectAssurance(FixedOctetString::from([0xe0])));
        })
    }

    /// Certificate appPermissions: an opaque SSP, a bitmapSsp (an extension alternative) and
    /// a three-byte PSID without SSP.
    pub(super) fn certificate_app_permissions_opaque_and_bitmap_ssp() -> Vec<u8> {
        let permissions = SequenceOfPsidSsp(vec![
            PsidSsp {
                psid: psid(36),
                ssp: Some(ServiceSpecificPermissions::Opaque(octets(&[1, 0, 0]))),
            },
            PsidSsp {
                psid: psid(37),
                ssp: Some(ServiceSpecificPermissions::BitmapSsp(BitmapSsp(octets(&[
                    0x01, 0x90, 0x1a, 0x25,
                ])))),
            },
            PsidSsp {
                psid: psid(0x20_4091),
                ssp: None,
            },
        ]);
        with_tbs_certificate(|tbs| tbs.app_permissions = Some(permissions))
    }

    /// Certificate certIssuePermissions: explicit PsidSspRanges, with minChainLength 2,
    /// chainLengthRange -1 and eeType app and enrol (none the DEFAULT).
    pub(super) fn certificate_issue_permissions_explicit() -> Vec<u8> {
        let mut permissions = group_permissions(explicit_subject_permissions());
        permissions.min_chain_length = Integer::from(2);
        permissions.chain_length_range = Integer::from(-1);
        permissions.ee_type = EndEntityType(eight_bits(EndEntityType::BOTH));
        let permissions = SequenceOfPsidGroupPermissions(vec![permissions]);
        with_tbs_certificate(|tbs| tbs.cert_issue_permissions = Some(permissions))
    }

    /// Certificate certIssuePermissions: `all` twice, with chainLengthRange 300 then with
    /// every DEFAULT.
    pub(super) fn certificate_issue_permissions_all() -> Vec<u8> {
        let mut ranged = group_permissions(SubjectPermissions::All(()));
        ranged.chain_length_range = Integer::from(300);
        let permissions = SequenceOfPsidGroupPermissions(vec![
            ranged,
            group_permissions(SubjectPermissions::All(())),
        ]);
        with_tbs_certificate(|tbs| tbs.cert_issue_permissions = Some(permissions))
    }

    /// Certificate certRequestPermissions: explicit, eeType enrol.
    pub(super) fn certificate_request_permissions() -> Vec<u8> {
        let mut permissions = group_permissions(explicit_subject_permissions());
        permissions.ee_type = EndEntityType(eight_bits(EndEntityType::ENROLL));
        let permissions = SequenceOfPsidGroupPermissions(vec![permissions]);
        with_tbs_certificate(|tbs| tbs.cert_request_permissions = Some(permissions))
    }

    /// Certificate canRequestRollover.
    pub(super) fn certificate_can_request_rollover() -> Vec<u8> {
        with_tbs_certificate(|tbs| tbs.can_request_rollover = Some(()))
    }

    /// Certificate encryptionKey: ECIES on NIST P-256.
    pub(super) fn certificate_encryption_key() -> Vec<u8> {
        let key = public_encryption_key(BasePublicEncryptionKey::EciesNistP256(compressed_point(
            0x5a,
        )));
        with_tbs_certificate(|tbs| tbs.encryption_key = Some(key))
    }

    /// Certificate encryptionKey: ecencSm2, an extension alternative.
    pub(super) fn certificate_encryption_key_of_an_extension_alternative() -> Vec<u8> {
        let key = public_encryption_key(BasePublicEncryptionKey::EcencSm2(compressed_point(0x5b)));
        with_tbs_certificate(|tbs| tbs.encryption_key = Some(key))
    }

    /// Certificate `flags` (usesCubk), an extension addition.
    pub(super) fn certificate_flags_extension_addition() -> Vec<u8> {
        with_tbs_certificate(|tbs| tbs.flags = Some(eight_bits(0x80)))
    }

    /// Every optional field of the certificate's toBeSigned at once, and `flags`.
    pub(super) fn certificate_every_optional_field_at_once() -> Vec<u8> {
        with_tbs_certificate(|tbs| {
            tbs.region = Some(GeographicRegion::CircularRegion(CircularRegion {
                center: location(10, -20),
                radius: 1,
            }));
            tbs.assurance_level = Some(SubjectAssurance(FixedOctetString::from([0x20])));
            tbs.cert_issue_permissions =
                Some(SequenceOfPsidGroupPermissions(vec![group_permissions(
                    SubjectPermissions::All(()),
                )]));
            tbs.cert_request_permissions =
                Some(SequenceOfPsidGroupPermissions(vec![group_permissions(
                    explicit_subject_permissions(),
                )]));
            tbs.can_request_rollover = Some(());
            tbs.encryption_key = Some(public_encryption_key(
                BasePublicEncryptionKey::EciesBrainpoolP256r1(compressed_point(0x33)),
            ));
            tbs.flags = Some(eight_bits(0x80));
        })
    }

    /// Certificate id: a name.
    pub(super) fn certificate_id_name() -> Vec<u8> {
        with_certificate_id(CertificateId::Name(Hostname(
            "rsu-17.example.org".to_owned(),
        )))
    }

    /// Certificate id: a binaryId.
    pub(super) fn certificate_id_binary() -> Vec<u8> {
        with_certificate_id(CertificateId::BinaryId(octets(&[
            0xde, 0xad, 0xbe, 0xef, 0x01,
        ])))
    }

    /// Certificate id: linkageData with a group linkage value.
    pub(super) fn certificate_id_linkage_data_with_group_linkage_value() -> Vec<u8> {
        with_certificate_id(CertificateId::LinkageData(LinkageData {
            i_cert: IValue(0x0102),
            linkage_value: LinkageValue(FixedOctetString::from([0x11; 9])),
            group_linkage_value: Some(GroupLinkageValue {
                j_value: FixedOctetString::from([0x22; 4]),
                value: FixedOctetString::from([0x33; 9]),
            }),
        }))
    }

    /// Certificate id: linkageData without one.
    pub(super) fn certificate_id_linkage_data_without_group_linkage_value() -> Vec<u8> {
        with_certificate_id(CertificateId::LinkageData(LinkageData {
            i_cert: IValue(7),
            linkage_value: LinkageValue(FixedOctetString::from([0x44; 9])),
            group_linkage_value: None,
        }))
    }

    /// Certificate issuer: `self`.
    pub(super) fn certificate_issuer_self() -> Vec<u8> {
        with_issuer(IssuerIdentifier::VSelf(HashAlgorithm::Sha256))
    }

    /// Certificate issuer: sha384AndDigest, an extension alternative.
    pub(super) fn certificate_issuer_sha384_and_digest() -> Vec<u8> {
        with_issuer(IssuerIdentifier::Sha384AndDigest(HashedId8(
            FixedOctetString::from([0x38; 8]),
        )))
    }

    /// Certificate key: brainpoolP256r1, an uncompressed point.
    pub(super) fn certificate_key_brainpool_uncompressed() -> Vec<u8> {
        with_verification_key(PublicVerificationKey::EcdsaBrainpoolP256r1(
            uncompressed_point(0x0b, 0x0c),
        ))
    }

    /// Certificate key: NIST P-384, an extension alternative (our view: `Other`).
    pub(super) fn certificate_key_nist_p384_is_other() -> Vec<u8> {
        with_verification_key(PublicVerificationKey::EcdsaNistP384(
            EccP384CurvePoint::CompressedY1(FixedOctetString::from([0x38; 48])),
        ))
    }

    /// An implicit certificate: a reconstruction value, no signature.
    pub(super) fn certificate_implicit_without_signature() -> Vec<u8> {
        let mut base = frame_one_certificate_base();
        base.r#type = CertificateType::Implicit;
        base.to_be_signed.verify_key_indicator =
            VerificationKeyIndicator::ReconstructionValue(compressed_point(0x77));
        base.signature = None;
        let certificate = ImplicitCertificate::new(base)
            .expect("an implicit certificate")
            .into();
        with_certificate(certificate)
    }

    /// A chain of two: frame 1's certificate, then another (a different name and start, so
    /// that the first is seen to be the one returned).
    pub(super) fn certificate_chain_of_two() -> Vec<u8> {
        let issuer = edited_certificate(|tbs| {
            tbs.id = CertificateId::Name(Hostname("aa.example".to_owned()));
            tbs.validity_period.start.0 -= 86_400;
        });
        with_signed(|signed| chain(signed).push(issuer))
    }

    /// An empty chain (no certificate: nothing to verify with, but well-formed).
    pub(super) fn certificate_chain_empty() -> Vec<u8> {
        with_signed(|signed| chain(signed).clear())
    }

    /// headerInfo expiryTime.
    pub(super) fn header_expiry_time() -> Vec<u8> {
        let expiry = Time64(frame_one_generation_time() + 2_000_000);
        with_header(|header| header.expiry_time = Some(expiry))
    }

    /// headerInfo without generationTime.
    pub(super) fn header_without_generation_time() -> Vec<u8> {
        with_header(|header| header.generation_time = None)
    }

    /// headerInfo generationLocation.
    pub(super) fn header_generation_location() -> Vec<u8> {
        let location = ThreeDLocation {
            latitude: latitude(488_566_000),
            longitude: longitude(-23_522_000),
            elevation: Elevation(0xf001),
        };
        with_header(|header| header.generation_location = Some(location))
    }

    /// headerInfo p2pcdLearningRequest.
    pub(super) fn header_p2pcd_learning_request() -> Vec<u8> {
        with_header(|header| header.p2pcd_learning_request = Some(hashed_id3([1, 2, 3])))
    }

    /// headerInfo missingCrlIdentifier.
    pub(super) fn header_missing_crl_identifier() -> Vec<u8> {
        with_header(|header| header.missing_crl_identifier = Some(missing_crl([4, 5, 6], 0x0102)))
    }

    /// headerInfo encryptionKey: public (ECIES on brainpoolP256r1).
    pub(super) fn header_encryption_key_public() -> Vec<u8> {
        let key = EncryptionKey::Public(public_encryption_key(
            BasePublicEncryptionKey::EciesBrainpoolP256r1(compressed_point(0x42)),
        ));
        with_header(|header| header.encryption_key = Some(key))
    }

    /// headerInfo encryptionKey: symmetric (AES-128-CCM).
    pub(super) fn header_encryption_key_symmetric() -> Vec<u8> {
        let key = EncryptionKey::Symmetric(SymmetricEncryptionKey::Aes128Ccm(
            FixedOctetString::from([0xae; 16]),
        ));
        with_header(|header| header.encryption_key = Some(key))
    }

    /// headerInfo inlineP2pcdRequest, an extension addition.
    pub(super) fn header_inline_p2pcd_request_extension_addition() -> Vec<u8> {
        let request = SequenceOfHashedId3(vec![hashed_id3([7, 8, 9]), hashed_id3([10, 11, 12])]);
        with_header(|header| header.inline_p2pcd_request = Some(request))
    }

    /// headerInfo pduFunctionalType, an extension addition (the third).
    pub(super) fn header_pdu_functional_type_extension_addition() -> Vec<u8> {
        with_header(|header| header.pdu_functional_type = Some(PduFunctionalType(1)))
    }

    /// Every optional field of headerInfo at once, two of its extension additions, and a
    /// three-byte PSID.
    pub(super) fn header_every_field_at_once() -> Vec<u8> {
        let expiry = Time64(frame_one_generation_time() + 1);
        with_header(|header| {
            header.psid = psid(0x20_4091);
            header.expiry_time = Some(expiry);
            header.generation_location = Some(ThreeDLocation {
                latitude: latitude(-1),
                longitude: longitude(1),
                elevation: Elevation(0),
            });
            header.p2pcd_learning_request = Some(hashed_id3([0xff; 3]));
            header.missing_crl_identifier = Some(missing_crl([0; 3], 1));
            header.encryption_key = Some(EncryptionKey::Symmetric(
                SymmetricEncryptionKey::Aes128Ccm(FixedOctetString::from([1; 16])),
            ));
            header.inline_p2pcd_request = Some(SequenceOfHashedId3(vec![hashed_id3([3; 3])]));
            header.pdu_functional_type = Some(PduFunctionalType(2));
        })
    }

    /// Signer: `self`.
    pub(super) fn signer_self() -> Vec<u8> {
        with_signed(|signed| signed.signer = SignerIdentifier::SelfSigned(()))
    }

    /// Signer: a digest.
    pub(super) fn signer_digest() -> Vec<u8> {
        let digest = HashedId8(FixedOctetString::from([
            0x69, 0x99, 0xac, 0x93, 0x1b, 0xf6, 0x5e, 0x6b,
        ]));
        with_signed(|signed| signed.signer = SignerIdentifier::Digest(digest))
    }

    /// Signature: frame 1's, as brainpoolP256r1.
    pub(super) fn signature_brainpool() -> Vec<u8> {
        with_signature(Signature::EcdsaBrainpoolP256r1(frame_one_signature()))
    }

    /// Signature: frame 1's with R an uncompressed point.
    pub(super) fn signature_with_uncompressed_r() -> Vec<u8> {
        let mut signature = frame_one_signature();
        signature.r_sig = uncompressed_point(0x52, 0x59);
        with_signature(Signature::EcdsaNistP256(signature))
    }

    /// Signature: NIST P-384, an extension alternative (our view: `Other`).
    pub(super) fn signature_nist_p384_is_other() -> Vec<u8> {
        with_signature(Signature::EcdsaNistP384(EcdsaP384Signature {
            r_sig: EccP384CurvePoint::XOnly(FixedOctetString::from([0x72; 48])),
            s_sig: FixedOctetString::from([0x73; 48]),
        }))
    }

    /// unsecuredData of `len` bytes.
    fn unsecured(len: usize) -> Vec<u8> {
        let payload: Vec<u8> = (0..len).map(|i| i as u8).collect();
        envelope_of(Ieee1609Dot2Content::UnsecuredData(Opaque(octets(&payload))))
    }

    /// unsecuredData, empty.
    pub(super) fn unsecured_data_empty() -> Vec<u8> {
        unsecured(0)
    }

    /// unsecuredData of the longest length of one byte.
    pub(super) fn unsecured_data_of_127_bytes() -> Vec<u8> {
        unsecured(127)
    }

    /// unsecuredData of a length of three bytes (0x82 0x01 0x2c).
    pub(super) fn unsecured_data_of_300_bytes() -> Vec<u8> {
        unsecured(300)
    }
}

/// Frame 1's envelope with headerInfo's requestedCertificate (an extension addition) set to
/// frame 1's certificate, and its tbsData.
///
/// rasn 0.30's encoder garbles this addition (it writes the start of the certificate over the
/// start of the header), so the header is put together here as X.696 has it from rasn's
/// encodings of its parts (extension bit set, a presence bitmap, the certificate as an open
/// type), and rasn's decoder must read the envelope back as frame 1 with that addition.
fn envelope_with_requested_certificate() -> (Vec<u8>, Vec<u8>) {
    let mut signed = frame_one_signed();
    let certificate = frame_one_certificate();
    let mut header = encode(&signed.tbs_data.header_info);
    // The extension bit, first of the preamble.
    header[0] |= 0x80;
    // The presence bitmap of the four additions (4 unused bits): the second present.
    header.extend([0x02, 0x04, 0b0100_0000]);
    // An open type is a length determinant and the encoding, as an OCTET STRING is.
    header.extend(encode(&octets(&encode(&certificate))));
    // SignedData and ToBeSignedData have no preamble: their fields' encodings, in order.
    let tbs_data = [encode(&signed.tbs_data.payload), header].concat();
    let envelope = [
        &[Ieee1609Dot2Data::VERSION, 0x81][..],
        &encode(&signed.hash_id),
        &tbs_data,
        &encode(&signed.signer),
        &encode(&signed.signature),
    ]
    .concat();
    signed.tbs_data.header_info.requested_certificate = Some(certificate);
    assert_rasn_reads(
        &envelope,
        &Ieee1609Dot2Content::SignedData(Box::new(signed)),
    );
    (envelope, tbs_data)
}

/// The signedData our reader finds in `bytes`, which must be one.
fn signed_view(bytes: &[u8]) -> ours::SignedData<'_> {
    match Envelope::parse(bytes) {
        Ok(Envelope {
            content: ours::Content::Signed(signed),
            len,
        }) if len == bytes.len() => signed,
        other => panic!("not a signedData of {} bytes: {other:?}", bytes.len()),
    }
}

/// With [`assert_agrees`] out of reach (it encodes rasn's tbsData with rasn's encoder), the
/// view of the envelope with a requestedCertificate is checked against the view of frame 1
/// (which [`assert_agrees`] checks): the same but for tbsData, which must be the one built.
#[test]
fn header_requested_certificate_extension_addition() {
    if !have_frame_one() {
        return;
    }
    let (envelope, tbs_data) = envelope_with_requested_certificate();
    let frame_one = frame_one_bytes();
    let reference = signed_view(&frame_one);
    let view = signed_view(&envelope);
    assert_eq!(view.tbs_data, &tbs_data[..], "tbsData");
    assert_eq!(
        ours::SignedData {
            tbs_data: reference.tbs_data,
            ..view
        },
        reference
    );
}

#[test]
fn header_requested_certificate_every_cut_is_truncated() {
    if !have_frame_one() {
        return;
    }
    let (envelope, _) = envelope_with_requested_certificate();
    assert_every_cut_truncated("requestedCertificate", &envelope);
}

// ---------------------------------------------------------------------------------------------
// 3. Errors
// ---------------------------------------------------------------------------------------------

/// The error our reader gives for `bytes`, which must be refused.
fn refusal(bytes: &[u8]) -> LinkError {
    match Envelope::parse(bytes) {
        Ok(envelope) => panic!("accepted: {envelope:?}"),
        Err(e) => e,
    }
}

#[test]
fn forged_certificate_quantity_is_refused_as_truncated() {
    // Frame 1 with its certificate chain's quantity forged from 1 to 6,400,000,000. rasn 0.30's
    // OER decoder aborted the whole process on this input (it reserves room for the announced
    // number of certificates before reading any); our reader must refuse it with a typed error:
    // truncated, as 6.4 billion certificates need at least as many bytes.
    if !have_frame_one() {
        return;
    }
    let mut bytes = frame_one_bytes();
    let tbs_len = encode(&frame_one_signed().tbs_data).len();
    // Version, signedData tag, hashId, tbsData, then the signer's CHOICE tag (certificate).
    let at = 3 + tbs_len + 1;
    assert_eq!(bytes[at - 1], 0x81, "the signer is a certificate chain");
    assert_eq!(
        &bytes[at..at + 2],
        &[0x01, 0x01],
        "a quantity of 1, in 1 byte"
    );
    bytes.splice(at..at + 2, [0x05, 0x01, 0x7d, 0x78, 0x40, 0x00]);
    match refusal(&bytes) {
        LinkError::Truncated {
            needed, present, ..
        } => {
            assert!(needed > 6_400_000_000, "{needed}");
            assert_eq!(present, bytes.len());
        }
        other => panic!("not truncated: {other}"),
    }
}

#[test]
fn encrypted_data_is_unsupported() {
    let encrypted = EncryptedData {
        recipients: SequenceOfRecipientInfo(vec![RecipientInfo::PskRecipInfo(
            PreSharedKeyRecipientInfo(HashedId8(FixedOctetString::from([0x0e; 8]))),
        )]),
        ciphertext: SymmetricCiphertext::Aes128ccm(One28BitCcmCiphertext {
            nonce: FixedOctetString::from([0x0c; 12]),
            ccm_ciphertext: Opaque(octets(&[0xc1; 40])),
        }),
    };
    let envelope = envelope_of(Ieee1609Dot2Content::EncryptedData(encrypted));
    assert_eq!(refusal(&envelope).kind(), "unsupported_secured_content");
}
