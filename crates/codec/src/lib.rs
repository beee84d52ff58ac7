//! v2xgw-codec: ETSI ITS facilities messages in ASN.1 UPER.
//!
//! - [`asn1`]: rasn bindings generated at build time from the ETSI modules in `asn1/`.
//! - [`decode`] / [`encode`]: one facilities PDU <-> [`ItsMessage`] (CAM, CPM v1, CPM v2, DENM),
//!   dispatched on the ItsPduHeader, with typed [`DecodeError`]s.
//! - [`json`]: the stable JSON form of every message (ITU-T X.697 JER field names), which
//!   round-trips to the same bytes.
//! - [`its_client`]: Orange its-client's JSON of CAM, CPM v2 and DENM, for MQTT consumers.
//! - [`uper`]: the UPER decoder behind [`decode`] (a fast one of ours, rasn's when it is not
//!   sure).
//! - [`view`]: the message in SI units with explicit names, "unavailable" values as `None`.

pub mod asn1;
pub mod cpm_v2;
pub mod error;
pub mod header;
mod integer_range;
pub mod its_client;
pub mod json;
pub mod link;
pub mod message;
pub mod uper;
pub mod view;

pub use error::{DecodeError, EncodeError, MessageType};
pub use message::{decode, decode_prefix, decode_with_port, encode, ItsMessage};
