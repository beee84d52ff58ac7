//! Station poses and perceived objects into the local ENU and ego frames, with hard bounds.
//!
//! `v2xgw-frames` takes the SI view of messages (`v2xgw-its`, no ASN.1 types) and turns what
//! stations report into [`Observation`]s the set-membership estimator can use without losing
//! the guarantee: strips `|h_i x - y_i| <= r_i` on the state `x = [east_m, north_m,
//! speed_mps]`, a heading interval and a footprint, all of them the estimator's types.
//!
//! Pipeline for one CPM:
//! 1. [`LocalTangentFrame::new`] once, at the configured or first-fix origin.
//! 2. [`SenderFrame::resolve`] the sender's [`StationPose`] ([`StationPose::from_view`]) with
//!    its type's [`StationBounds`] (from [`BoundsConfig::for_station`]).
//! 3. [`measure_object`] for each perceived object (the codec's [`ObjectView`], CPM v1 or v2);
//!    [`station_observation`] for the sender itself (its box centre, from its CAM).
//! 4. [`Observation::measurement_at`] for the estimator's track; [`EgoPose::to_ego`] to
//!    express estimated sets in the ego frame (x forward, y left,
//!    origin at the ego box centre).
//!
//! Conventions (each checked against the ASN.1 comments, quoted in the module that uses it):
//! - ENU: east x, north y, up z, metres, at the frame origin; yaw counter-clockwise from east;
//!   ETSI headings clockwise from north, `psi = pi/2 - heading` ([`heading`]).
//! - Strip rows `h` are unit vectors in the east/north plane (the reporting frame's axes), so
//!   `y` and `r` are metres along them; the speed strip has `h = [0, 0, 1]`.
//! - ETSI confidences are 95 % values; [`StationBounds::confidence_scale`] turns them into
//!   hard bounds; unavailable values use the `fallback_*`/`max_*` bounds and set a flag in
//!   [`Fallbacks`]. NaN/infinite inputs are [`FramesError`]s.

pub mod config;
pub mod convention;
pub mod cpm_v1;
pub mod cpm_v2;
pub mod ego;
pub mod error;
pub mod geodesy;
pub mod heading;
mod object;
pub mod pose;
mod relative;
pub mod rotation;
pub mod sender;
pub mod station_state;
pub mod strip;
pub mod trial;

pub use config::{BoundsConfig, StationBounds};
pub use convention::{
    ConventionOverrides, CpmConventions, DimensionOrder, MeasurementTimeSign, Reading,
    ReferencePointPolicy, SenderConventions, SenderReadings, VelocityConvention, YawConvention,
};
pub use cpm_v1::offset_signs;
pub use ego::EgoPose;
pub use error::FramesError;
pub use geodesy::{Geodetic, LocalTangentFrame};
pub use heading::{heading_deg_from_yaw_rad, wrap_360, yaw_rad_from_heading_deg};
pub use object::{measure_object, measure_object_along, read_object, ReadObject};
pub use pose::{PositionConfidence, StationPose};
pub use sender::SenderFrame;
pub use station_state::station_observation;
pub use strip::{Fallbacks, Observation, StripAxes};
pub use trial::{ConventionTrial, CpmCandidates, ReadingSet};
pub use v2xgw_estimator::{Footprint, HeadingInterval, LengthInterval, Strip};
pub use v2xgw_its::{MessageView, ObjectRefPoint, ObjectView, StationType};
