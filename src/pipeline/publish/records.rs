//! The published road user, as the planner and the NDJSON output receive it
//! (`docs/fused-object.schema.json`).

use serde::Serialize;
use v2xgw_estimator::{Zonotope, POSITION_COORDS};

/// A state set as published: centre and generators (columns), in the axes its parent names,
/// with the area and vertices of its position projection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetRecord {
    /// Centre.
    pub centre: Vec<f64>,
    /// Generators, one array per generator (column).
    pub generators: Vec<Vec<f64>>,
    /// Exact area of the projection onto the first two (position) coordinates, m^2.
    pub position_area_m2: f64,
    /// Vertices of that projection in counter-clockwise order, m.
    pub position_vertices: Vec<[f64; 2]>,
}

/// A 2-D set with its area and vertices.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AreaRecord {
    /// Centre, m.
    pub centre: Vec<f64>,
    /// Generators, m.
    pub generators: Vec<Vec<f64>>,
    /// Exact area, m^2.
    pub area_m2: f64,
    /// Vertices in counter-clockwise order, m.
    pub vertices: Vec<[f64; 2]>,
}

/// One contributing track.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SourceRecord {
    /// Sending station.
    pub station_id: u32,
    /// The sender's object id; `None` for the station's own report (its CAM).
    pub object_id: Option<u16>,
    /// The sender's station type.
    pub station_type: String,
    /// Whether the source is the ego's own perception.
    pub local: bool,
    /// Whether the source is another gateway's road user from the MQTT downlink.
    pub remote: bool,
    /// Whether its sender is suspect (its sets contradict its own tracks or other sources).
    pub suspect: bool,
    /// The readings its set is measured under, per CPM v1 field (empty for a CAM or CPM v2
    /// source): the one declared or decided, or every one still possible (`auto`).
    pub readings: std::collections::BTreeMap<&'static str, Vec<&'static str>>,
    /// The CPM v1 fields its sender's readings are still undecided in (`auto`): its set covers
    /// every reading of them left.
    pub pending_readings: Vec<&'static str>,
    /// Whether its set went into the published one (false: it contradicted the others).
    pub fused: bool,
    /// Time since the track's latest update, ms.
    pub age_ms: f64,
    /// Its own sets at the step (`[outputs] per_source_sets`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sets: Option<SourceSets>,
}

/// A source's own sets at a publication step, in ENU.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SourceSets {
    /// Its track's state set predicted to the step.
    pub state_enu: SetRecord,
    /// That set's occupancy with the track's footprint and heading.
    pub occupancy_enu: AreaRecord,
}

/// Consistency flags of a fused object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Flags {
    /// Strips rejected as inconsistent over the contributing tracks' lives.
    pub inconsistent_strips: u64,
    /// Some contributing track's latest update rejected a strip or its heading.
    pub recently_inconsistent: bool,
    /// Some contributing measurement used a configured fallback bound.
    pub fallbacks: bool,
    /// The sources' heading intervals did not intersect (the widest was used).
    pub heading_conflict: bool,
    /// The sources' size bounds did not intersect (the widest were used).
    pub footprint_conflict: bool,
    /// The published set is one input's, not the combination (which was no smaller).
    pub single_input: bool,
    /// The members' sets meet pairwise but share no point: the one whose absence lets the
    /// others agree was left out of the fusion (`sources[].fused`), or, when no single one
    /// settles it, the published set is the box around them all.
    pub contradicted: bool,
    /// Some source's pairing with the others was ambiguous (its set meets another road
    /// user's from another member's sender): it was left out of the fusion
    /// (`sources[].fused`), so that a wrong pairing cannot shrink the set off the truth.
    pub ambiguous: bool,
    /// Some source's sender is suspect.
    pub suspect_source: bool,
    /// Some source's set covers more than one reading of its sender's CPM fields
    /// (`sources[].pending_readings`).
    pub pending_reading: bool,
    /// Another station's view of the ego itself, possibly: the fused set meets the ego's own
    /// state set and every source's size and heading bounds meet the ego's (no source is the
    /// ego's own perception). Kept, not dropped: a road user right beside the ego can look the
    /// same.
    pub may_be_ego: bool,
}

/// A fused road user, the unit of output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FusedObject {
    /// Stable id of the road user.
    pub fused_id: u64,
    /// Road-user class name.
    pub class: String,
    /// Time of validity, TimestampIts ms.
    pub time_its_ms: f64,
    /// State set, axes `[east_m, north_m, speed_mps]` at the ENU origin.
    pub state_enu: SetRecord,
    /// State set in the ego frame, axes `[forward_m, left_m, speed_mps]`; `None` without an
    /// ego pose.
    pub state_ego: Option<SetRecord>,
    /// Occupancy set (position set plus footprint), `[east_m, north_m]`.
    pub occupancy_enu: AreaRecord,
    /// Occupancy set in the ego frame, `[forward_m, left_m]`.
    pub occupancy_ego: Option<AreaRecord>,
    /// Heading interval: centre, degrees clockwise from north (ETSI).
    pub heading_deg: f64,
    /// Heading interval half-width, degrees (180: unknown).
    pub heading_half_width_deg: f64,
    /// Bounds `[lo, hi]` on the length along the heading, m: the members' common interval.
    pub length_bounds_m: [f64; 2],
    /// Bounds `[lo, hi]` on the width across the heading, m.
    pub width_bounds_m: [f64; 2],
    /// The tracks fused.
    pub sources: Vec<SourceRecord>,
    /// Consistency flags.
    pub flags: Flags,
}

/// Centre and generator columns of `z`.
fn columns(z: &Zonotope) -> (Vec<f64>, Vec<Vec<f64>>) {
    (
        z.center().iter().copied().collect(),
        z.generators()
            .column_iter()
            .map(|g| g.iter().copied().collect())
            .collect(),
    )
}

/// The published form of a state set.
pub fn set_record(z: &Zonotope) -> Result<SetRecord, String> {
    let (centre, generators) = columns(z);
    let position = z.project(&POSITION_COORDS).map_err(|e| e.to_string())?;
    Ok(SetRecord {
        centre,
        generators,
        position_area_m2: position.area().map_err(|e| e.to_string())?,
        position_vertices: position.vertices_2d().map_err(|e| e.to_string())?,
    })
}

/// The published form of a 2-D (occupancy) set.
pub fn area_record(z: &Zonotope) -> Result<AreaRecord, String> {
    let (centre, generators) = columns(z);
    Ok(AreaRecord {
        centre,
        generators,
        area_m2: z.area().map_err(|e| e.to_string())?,
        vertices: z.vertices_2d().map_err(|e| e.to_string())?,
    })
}
