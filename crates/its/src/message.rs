//! What a message says about its sender: type, time and reference position.

use serde::{Deserialize, Serialize};

use crate::object::ObjectView;
use crate::station::StationType;

/// The facilities message a view (or a decoder error) is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MessageType {
    /// Cooperative Awareness Message, EN 302 637-2 V1.4.1.
    Cam,
    /// Collective Perception Message, TR 103 562 V2.1.1 (pre-standard, "v1").
    CpmV1,
    /// Collective Perception Message, TS 103 324 V2.1.1 ("v2").
    CpmV2,
    /// Decentralized Environmental Notification Message, EN 302 637-3 V1.3.1.
    Denm,
}

impl MessageType {
    /// The short name used in logs, metrics and JSON ("CAM", "CPMv1", ...).
    pub fn name(self) -> &'static str {
        match self {
            MessageType::Cam => "CAM",
            MessageType::CpmV1 => "CPMv1",
            MessageType::CpmV2 => "CPMv2",
            MessageType::Denm => "DENM",
        }
    }
}

impl std::fmt::Display for MessageType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A facilities message as the frames and estimator stages need it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MessageView {
    /// Which message this came from.
    pub message: MessageType,
    /// Sender's stationID.
    pub station_id: u32,
    /// Sender's station type (TS 102 894-2 StationType / TrafficParticipantType code).
    pub station_type: StationType,
    /// When the message (CAM, CPM v1) or its reference state (CPM v2, DENM) was generated.
    pub time: GenerationTime,
    /// The sender's reference position and its confidence.
    pub reference_position: GeoPosition,
    /// Sender's heading, degrees clockwise from north (CPM v2: the orientation angle).
    pub heading_deg: Option<f64>,
    /// Confidence of `heading_deg`, degrees.
    pub heading_confidence_deg: Option<f64>,
    /// Sender's speed, m/s.
    pub speed_mps: Option<f64>,
    /// Confidence of `speed_mps`, m/s.
    pub speed_confidence_mps: Option<f64>,
    /// Sender's vehicle length, m.
    pub vehicle_length_m: Option<f64>,
    /// Sender's vehicle width, m.
    pub vehicle_width_m: Option<f64>,
    /// Perceived objects (CPM only; empty otherwise).
    pub objects: Vec<ObjectView>,
}

impl MessageView {
    /// The view of a message whose sender said nothing but who and where it is: heading,
    /// speed and size unavailable, no objects.
    pub fn new(
        message: MessageType,
        station_id: u32,
        station_type: StationType,
        time: GenerationTime,
        reference_position: GeoPosition,
    ) -> Self {
        MessageView {
            message,
            station_id,
            station_type,
            time,
            reference_position,
            heading_deg: None,
            heading_confidence_deg: None,
            speed_mps: None,
            speed_confidence_mps: None,
            vehicle_length_m: None,
            vehicle_width_m: None,
            objects: Vec::new(),
        }
    }
}

/// The time a message refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GenerationTime {
    /// generationDeltaTime: TimestampIts mod 65536, ms (CAM, CPM v1); the receiver resolves it.
    DeltaMs(u16),
    /// A full TimestampIts: ms since 2004-01-01T00:00:00 UTC, leap seconds included.
    TimestampItsMs(u64),
}

/// A WGS84 reference position with its confidence (95 % by the standards).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeoPosition {
    /// Latitude, degrees north.
    pub latitude_deg: Option<f64>,
    /// Longitude, degrees east.
    pub longitude_deg: Option<f64>,
    /// Altitude above the WGS84 ellipsoid, m.
    pub altitude_m: Option<f64>,
    /// Altitude confidence, m.
    pub altitude_confidence_m: Option<f64>,
    /// Semi-major axis of the horizontal confidence ellipse, m.
    pub semi_major_m: Option<f64>,
    /// Semi-minor axis of the horizontal confidence ellipse, m.
    pub semi_minor_m: Option<f64>,
    /// Orientation of the semi-major axis, degrees clockwise from north.
    pub semi_major_orientation_deg: Option<f64>,
}
