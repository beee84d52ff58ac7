//! The IEEE 1609.2 types (2022 edition, as ETSI TS 103 097 V2.1.1 profiles them) that a
//! secured packet may carry and v2xgw does not read, described just far enough to be skipped.
//! The names are the ASN.1's.

use super::oer::{Field, Ty};

/// `EccP256CurvePoint`: x-only, fill, compressed-y-0, compressed-y-1, uncompressedP256.
static ECC_P256_CURVE_POINT: Ty = Ty::Choice {
    extensible: false,
    alternatives: &[
        &Ty::Fixed(32),
        &Ty::Null,
        &Ty::Fixed(32),
        &Ty::Fixed(32),
        &Ty::Fixed(64),
    ],
};

/// `PublicEncryptionKey`: supportedSymmAlg, publicKey (eciesNistP256, eciesBrainpoolP256r1, ...).
static PUBLIC_ENCRYPTION_KEY: Ty = Ty::Sequence {
    extensible: false,
    fields: &[
        Field::required(&Ty::Enumerated),
        Field::required(&Ty::Choice {
            extensible: true,
            alternatives: &[&ECC_P256_CURVE_POINT, &ECC_P256_CURVE_POINT],
        }),
    ],
};

/// `EncryptionKey`: public, or symmetric (aes128Ccm, ...).
static ENCRYPTION_KEY: Ty = Ty::Choice {
    extensible: false,
    alternatives: &[
        &PUBLIC_ENCRYPTION_KEY,
        &Ty::Choice {
            extensible: true,
            alternatives: &[&Ty::Fixed(16)],
        },
    ],
};

/// `MissingCrlIdentifier`: cracaId, crlSeries, ...
static MISSING_CRL_IDENTIFIER: Ty = Ty::Sequence {
    extensible: true,
    fields: &[
        Field::required(&Ty::Fixed(3)),
        Field::required(&Ty::Fixed(2)),
    ],
};

/// `Duration`: a Uint16 in one of seven units.
pub(super) static DURATION: Ty = Ty::Choice {
    extensible: false,
    alternatives: &[&Ty::Fixed(2); 7],
};

/// `IdentifiedRegion`: countryOnly, countryAndRegions, countryAndSubregions, ...
static IDENTIFIED_REGION: Ty = Ty::Choice {
    extensible: true,
    alternatives: &[
        &Ty::Fixed(2),
        &Ty::Sequence {
            extensible: false,
            fields: &[
                Field::required(&Ty::Fixed(2)),
                Field::required(&Ty::SequenceOf(&Ty::Fixed(1))),
            ],
        },
        &Ty::Sequence {
            extensible: false,
            fields: &[
                Field::required(&Ty::Fixed(2)),
                // RegionAndSubregions: region, subregions.
                Field::required(&Ty::SequenceOf(&Ty::Sequence {
                    extensible: false,
                    fields: &[
                        Field::required(&Ty::Fixed(1)),
                        Field::required(&Ty::SequenceOf(&Ty::Fixed(2))),
                    ],
                })),
            ],
        },
    ],
};

/// `GeographicRegion`: circularRegion (centre and radius), rectangularRegion (corner pairs),
/// polygonalRegion (TwoDLocations), identifiedRegion, ...
static GEOGRAPHIC_REGION: Ty = Ty::Choice {
    extensible: true,
    alternatives: &[
        &Ty::Fixed(10),
        &Ty::SequenceOf(&Ty::Fixed(16)),
        &Ty::SequenceOf(&Ty::Fixed(8)),
        &Ty::SequenceOf(&IDENTIFIED_REGION),
    ],
};

/// `SequenceOfPsidSsp`: psid, ssp (opaque, ... bitmapSsp) OPTIONAL.
static SEQUENCE_OF_PSID_SSP: Ty = Ty::SequenceOf(&Ty::Sequence {
    extensible: false,
    fields: &[
        Field::required(&Ty::Octets),
        Field::optional(&Ty::Choice {
            extensible: true,
            alternatives: &[&Ty::Octets],
        }),
    ],
});

/// `SequenceOfPsidGroupPermissions`: subjectPermissions (explicit PsidSspRanges, all, ...),
/// then minChainLength, chainLengthRange (INTEGERs) and eeType (8 bits), each DEFAULT.
static SEQUENCE_OF_PSID_GROUP_PERMISSIONS: Ty = Ty::SequenceOf(&Ty::Sequence {
    extensible: false,
    fields: &[
        Field::required(&Ty::Choice {
            extensible: true,
            alternatives: &[
                // PsidSspRange: psid, sspRange (opaque, all, ... bitmapSspRange) OPTIONAL.
                &Ty::SequenceOf(&Ty::Sequence {
                    extensible: false,
                    fields: &[
                        Field::required(&Ty::Octets),
                        Field::optional(&Ty::Choice {
                            extensible: true,
                            alternatives: &[&Ty::SequenceOf(&Ty::Octets), &Ty::Null],
                        }),
                    ],
                }),
                &Ty::Null,
            ],
        }),
        Field::optional(&Ty::Octets),
        Field::optional(&Ty::Octets),
        Field::optional(&Ty::Fixed(1)),
    ],
});

/// `HashedData`: sha256HashedData, ...
pub(super) static HASHED_DATA: Ty = Ty::Choice {
    extensible: true,
    alternatives: &[&Ty::Fixed(32)],
};

/// The optional fields of `HeaderInfo` after generationTime, in order: expiryTime,
/// generationLocation (ThreeDLocation), p2pcdLearningRequest (HashedId3),
/// missingCrlIdentifier, encryptionKey.
pub(super) static HEADER_INFO_OPTIONAL: [&Ty; 5] = [
    &Ty::Fixed(8),
    &Ty::Fixed(10),
    &Ty::Fixed(3),
    &MISSING_CRL_IDENTIFIER,
    &ENCRYPTION_KEY,
];

/// The optional fields of `ToBeSignedCertificate` between validityPeriod and
/// verifyKeyIndicator, in order: region, assuranceLevel (SubjectAssurance), appPermissions,
/// certIssuePermissions, certRequestPermissions, canRequestRollover, encryptionKey.
pub(super) static TO_BE_SIGNED_CERTIFICATE_OPTIONAL: [&Ty; 7] = [
    &GEOGRAPHIC_REGION,
    &Ty::Fixed(1),
    &SEQUENCE_OF_PSID_SSP,
    &SEQUENCE_OF_PSID_GROUP_PERMISSIONS,
    &SEQUENCE_OF_PSID_GROUP_PERMISSIONS,
    &Ty::Null,
    &PUBLIC_ENCRYPTION_KEY,
];
