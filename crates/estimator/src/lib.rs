//! Set-membership estimation with zonotopes: the core of the v2xgw fusion (issue 5).
//!
//! The crate knows nothing of V2X. It takes measurement strips |h_i^T x - y_i| <= r_i,
//! headings, time steps and boxes, and keeps for each road user a zonotope <c, G> that
//! contains the true state x = [p_east (m), p_north (m), speed (m/s)] (Narri et al., "Shared
//! Situational Awareness with V2X Communication and Set-membership Estimation", 2023).
//!
//! The pieces, in the order a measurement meets them:
//! - [`zonotope`]: <c, G> and its operations (Minkowski sum, linear map, projection, interval
//!   hull, support function, F-radius); area, volume, vertices, containment and Girard
//!   reduction are further `impl Zonotope` blocks in private modules.
//! - [`predict`](mod@predict): F(theta) and a process noise that is sound for bounded acceleration, turn
//!   rate and a heading interval ([`heading`]).
//! - [`strip`]: measurement strips and the all-at-once correction, with inconsistency
//!   detection.
//! - [`track`]: the per-(source, object) filter and time alignment.
//! - [`intersect`]: the intersection test (pre-checks, exact 2-D/3-D test, dual simplex,
//!   clarabel as its fallback).
//! - [`associate`]: grouping estimates of one road user, with stable fused ids.
//! - [`fusion`]: matrix- or scalar-weighted fusion, never larger than the best input.
//! - [`occupancy`](mod@occupancy): position set plus footprint, the set the planner needs.

#![warn(missing_docs)]

pub mod associate;
pub mod candidates;
mod contains;
pub mod error;
mod facets;
pub mod fusion;
mod geometry;
pub mod heading;
pub mod intersect;
mod lp;
pub mod occupancy;
pub mod predict;
mod reduce;
mod simplex;
pub mod strip;
pub mod track;
pub mod zonotope;

pub use associate::{Association, Associator, Estimate, Group};
pub use error::{EstimatorError, Result};
pub use fusion::{
    fuse, position_area, FusedFrom, Fusion, FusionOptions, FusionWeights, POSITION_COORDS,
};
pub use heading::{wrap_angle, HeadingInterval};
pub use intersect::{all_intersect, intersection_margin, intersects, Decision, Intersection};
pub use lp::MARGIN_TOLERANCE;
pub use occupancy::{occupancy, Footprint, LengthInterval};
pub use predict::{predict, process_noise, transition, MotionBounds, STATE_DIM};
pub use strip::{correct, correct_with, Correction, Gain, Inconsistency, Strip};
pub use track::{align, latest_time, Measurement, Track, TrackConfig, TrackKey, UpdateReport};
pub use zonotope::{IntervalHull, Zonotope};
