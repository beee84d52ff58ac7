//! How a datagram (or a perceived object inside one) ends: the labels counted in the
//! accounting, the metrics and the logs.

use std::borrow::Cow;
use std::fmt;

use v2xgw_codec::link::LinkError;
use v2xgw_codec::DecodeError;
use v2xgw_frames::FramesError;
use v2xgw_its::MessageType;

use super::tracks::NotTracked;

/// What a decoded datagram carried.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decoded {
    /// A facilities message.
    Message(MessageType),
    /// A C2P NAV record (the OBU's own fix).
    Nav,
}

impl Decoded {
    /// The counter label: `cam`, `cpm_v1`, `cpm_v2`, `denm` or `nav`.
    pub fn as_str(self) -> &'static str {
        match self {
            Decoded::Message(MessageType::Cam) => "cam",
            Decoded::Message(MessageType::CpmV1) => "cpm_v1",
            Decoded::Message(MessageType::CpmV2) => "cpm_v2",
            Decoded::Message(MessageType::Denm) => "denm",
            Decoded::Nav => "nav",
        }
    }
}

/// Why a datagram was rejected: the layer that could not parse it, and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rejection {
    /// The layer's name (`gn_basic`, `btp`, `facilities`, `capture`, ...).
    pub layer: &'static str,
    /// The error's kind (`truncated`, `out_of_range`, ...).
    pub kind: &'static str,
}

impl Rejection {
    /// The counter label, `layer/kind`.
    pub fn label(&self) -> String {
        self.to_string()
    }
}

impl From<&LinkError> for Rejection {
    fn from(e: &LinkError) -> Self {
        Rejection {
            layer: e.layer().name(),
            kind: e.kind(),
        }
    }
}

impl From<&DecodeError> for Rejection {
    fn from(e: &DecodeError) -> Self {
        Rejection {
            layer: "facilities",
            kind: e.kind(),
        }
    }
}

/// Why a well-formed datagram, or a perceived object in it, was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DropReason {
    /// The UDP source is not in the input's `allow` list.
    SourceNotAllowed,
    /// The daemon's event queue was full.
    QueueFull,
    /// The sending station was over its input's `station_rate_hz`.
    StationRate,
    /// A NAV record, but the ego pose comes from elsewhere.
    NavNotPoseSource,
    /// The ego's own CAM, but the ego pose comes from elsewhere.
    EgoCamNotPoseSource,
    /// The NAV record's fix is flagged invalid.
    NavFixInvalid,
    /// No facilities PDU (a GN packet without BTP payload).
    NoFacilitiesPdu,
    /// A facilities message v2xgw does not decode, by its BTP port's name.
    NotDecoded(&'static str),
    /// Generated further in the future than the tolerance.
    Future,
    /// Generated longer ago than `stale_after_ms`.
    Stale,
    /// The same PDU from the same station, received again.
    Duplicate,
    /// No frame origin yet (it is the ego's first fix).
    NoOriginYet,
    /// The sender's reference position is unavailable.
    PositionUnavailable,
    /// The position is not a WGS84 position (or no frame can be made at it).
    PositionInvalid,
    /// An object's x or y position is unavailable.
    ObjectPositionUnavailable,
    /// An object's fields do not match its message version's frame.
    ObjectFrameMismatch,
    /// Any other frames error, by kind.
    Frames(&'static str),
    /// A perceived object without an object id.
    NoObjectId,
    /// The track table did not take the measurement, by [`NotTracked::as_str`].
    Track(&'static str),
    /// `[security] policy = "enforce"` and the signature failed or its signer is unknown,
    /// by the verdict's label.
    Signature(&'static str),
}

impl DropReason {
    /// The counter label (`stale`, `frames/out_of_range`, `not_decoded/spatem`, ...).
    pub fn label(&self) -> Cow<'static, str> {
        use DropReason::*;
        Cow::Borrowed(match self {
            SourceNotAllowed => "source_not_allowed",
            QueueFull => "queue_full",
            StationRate => "station_rate",
            NavNotPoseSource => "nav_not_pose_source",
            EgoCamNotPoseSource => "ego_cam_not_pose_source",
            NavFixInvalid => "nav_fix_invalid",
            NoFacilitiesPdu => "no_facilities_pdu",
            Future => "future",
            Stale => "stale",
            Duplicate => "duplicate",
            NoOriginYet => "no_origin_yet",
            PositionUnavailable => "position_unavailable",
            PositionInvalid => "position_invalid",
            ObjectPositionUnavailable => "object_position_unavailable",
            ObjectFrameMismatch => "object_frame_mismatch",
            NoObjectId => "no_object_id",
            NotDecoded(port) => {
                return Cow::Owned(format!("not_decoded/{}", port.to_ascii_lowercase()))
            }
            Frames(kind) => return Cow::Owned(format!("frames/{kind}")),
            Track(why) => return Cow::Owned(format!("track/{why}")),
            Signature(verdict) => return Cow::Owned(format!("signature/{verdict}")),
        })
    }

    /// The reason a frames error gives a sender's report (its own pose).
    pub fn of_sender(e: &FramesError) -> Self {
        match e {
            FramesError::PositionUnavailable { .. } => DropReason::PositionUnavailable,
            other => DropReason::Frames(other.kind()),
        }
    }

    /// The reason a frames error gives a perceived object.
    pub fn of_object(e: &FramesError) -> Self {
        match e {
            FramesError::PositionUnavailable { .. } => DropReason::ObjectPositionUnavailable,
            FramesError::FrameMismatch { .. } => DropReason::ObjectFrameMismatch,
            other => DropReason::Frames(other.kind()),
        }
    }
}

impl From<&NotTracked> for DropReason {
    fn from(e: &NotTracked) -> Self {
        DropReason::Track(e.as_str())
    }
}

impl fmt::Display for DropReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.label())
    }
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.layer, self.kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_the_counter_names() {
        assert_eq!(Decoded::Message(MessageType::CpmV2).as_str(), "cpm_v2");
        assert_eq!(Decoded::Nav.as_str(), "nav");
        assert_eq!(DropReason::Stale.label(), "stale");
        assert_eq!(
            DropReason::NotDecoded("SPATEM").label(),
            "not_decoded/spatem"
        );
        assert_eq!(
            DropReason::Frames("out_of_range").label(),
            "frames/out_of_range"
        );
        assert_eq!(
            DropReason::Track("max_objects").to_string(),
            "track/max_objects"
        );
        let r = Rejection {
            layer: "gn_basic",
            kind: "truncated",
        };
        assert_eq!(
            (r.label(), r.to_string()),
            ("gn_basic/truncated".into(), "gn_basic/truncated".into())
        );
    }

    #[test]
    fn frames_errors_keep_their_report_specific_names() {
        let unavailable = FramesError::PositionUnavailable { field: "object" };
        assert_eq!(
            DropReason::of_sender(&unavailable),
            DropReason::PositionUnavailable
        );
        assert_eq!(
            DropReason::of_object(&unavailable),
            DropReason::ObjectPositionUnavailable
        );
        let nan = FramesError::NonFinite {
            field: "object.x_m",
            value: f64::NAN,
        };
        assert_eq!(DropReason::of_object(&nan).label(), "frames/non_finite");
    }
}
