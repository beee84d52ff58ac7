//! The ITS vocabulary the v2xgw crates share, in SI units and without ASN.1 types.
//!
//! `v2xgw-codec` produces these types from decoded messages ([`MessageView`], its
//! `view::view`), `v2xgw-frames` turns them into measurements, and the gateway configures its
//! bounds by [`StationType`] name. Each word is defined once, here:
//! - [`StationType`]: TS 102 894-2 station types (CDD v2 `TrafficParticipantType` codes);
//! - [`MessageType`]: which facilities message (CAM, CPM v1, CPM v2, DENM);
//! - [`MessageView`]: a message's sender, time, reference position and perceived objects;
//! - [`ObjectView`] with [`ObjectFrame`], [`ObjectRefPoint`], [`ObjectVelocity`],
//!   [`Measured`] and [`ObjectClass`]: one perceived object, CPM v1 and v2 alike;
//! - [`named_enum!`]: the shape of an enum whose variants have configuration names.
//!
//! Every "unavailable" (or out-of-range) value is `None`, never a number; names carry their
//! units (`_m`, `_mps`, `_deg`, `_ms`).

#![warn(missing_docs)]

mod message;
mod named_enum;
pub use named_enum::Named;
mod object;
mod station;

pub use message::{GenerationTime, GeoPosition, MessageType, MessageView};
pub use object::{
    ClassKind, Measured, ObjectClass, ObjectFrame, ObjectRefPoint, ObjectVelocity, ObjectView,
};
pub use station::StationType;
