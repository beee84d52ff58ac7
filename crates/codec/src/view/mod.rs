//! The messages in SI units, with explicit names, for the rest of the system.
//!
//! ETSI's raw integer units stay inside the codec: everything the view gives is metres,
//! metres per second, degrees and milliseconds, and every "unavailable" (or "out of range")
//! value is `None`, never a number. The types are the shared vocabulary of `v2xgw-its`,
//! re-exported here.

mod cam;
mod cpm_v1;
mod cpm_v2;
mod denm;
mod units;

pub use v2xgw_its::{
    ClassKind, GenerationTime, GeoPosition, Measured, MessageView, ObjectClass, ObjectFrame,
    ObjectRefPoint, ObjectVelocity, ObjectView, StationType,
};

use crate::message::ItsMessage;

/// The SI view of a message.
pub fn view(message: &ItsMessage) -> MessageView {
    match message {
        ItsMessage::Cam(cam) => cam::view(cam),
        ItsMessage::CpmV1(cpm) => cpm_v1::view(cpm),
        ItsMessage::CpmV2(cpm) => cpm_v2::view(cpm),
        ItsMessage::Denm(denm) => denm::view(denm),
    }
}

/// A position from its raw ETSI fields (the same in every container version).
#[allow(clippy::too_many_arguments)]
pub(super) fn geo_position(
    latitude: i32,
    longitude: i32,
    altitude: i32,
    altitude_confidence_index: u8,
    semi_major: u16,
    semi_minor: u16,
    semi_major_orientation: u16,
) -> GeoPosition {
    GeoPosition {
        latitude_deg: units::latitude_deg(latitude),
        longitude_deg: units::longitude_deg(longitude),
        altitude_m: units::altitude_m(altitude),
        altitude_confidence_m: units::altitude_confidence_m(altitude_confidence_index),
        semi_major_m: units::semi_axis_m(semi_major),
        semi_minor_m: units::semi_axis_m(semi_minor),
        semi_major_orientation_deg: units::wgs84_angle_deg(semi_major_orientation),
    }
}
