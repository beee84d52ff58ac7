//! The planner's compact form of a fused road user (`docs/planner-object.schema.json`): what a
//! planner acts on, in the ego frame, at millimetre precision, in one Ethernet frame. The full
//! form (`docs/fused-object.schema.json`: generators, ENU, the readings of every source) stays
//! in NDJSON, and on the planner socket with `[outputs] planner_form = "full"`.
//!
//! Every bound is rounded outward, so the compact form keeps the guarantee: intervals go down
//! at their low end and up at their high end; the occupancy polygon is the set grown by 1 mm
//! before its vertices are rounded to the nearest millimetre (each moves at most 0.71 mm, so
//! the rounded polygon still holds the set: a convex polygon whose vertices move by at most d
//! loses at most d of its support in any direction).

use serde::Serialize;
use v2xgw_estimator::Zonotope;

use crate::pipeline::publish::{AreaRecord, Flags, FusedObject, SetRecord, SourceRecord};

/// Thousandths of the unit: millimetres, mm/s, millidegrees.
const PER_UNIT: f64 = 1000.0;

/// What the occupancy set grows by before its vertices are rounded, m: more than the 0.71 mm a
/// vertex moves when each coordinate is rounded to the nearest millimetre.
const POLYGON_MARGIN_M: f64 = 0.001;

/// At most this many vertices in the occupancy polygon: an order-reduced occupancy zonotope has
/// up to twice its generators (50 on the bundled scenario), most of them a few millimetres apart.
pub const MAX_POLYGON_VERTICES: usize = 16;

/// A fused road user as the planner receives it by default.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompactObject {
    /// Stable id of the road user.
    pub fused_id: u64,
    /// Road-user class name.
    pub class: String,
    /// Time of validity, TimestampIts ms.
    pub time_its_ms: f64,
    /// The axes of `occupancy_m` and `position_m`: `"ego"` (forward, left) or, before the ego
    /// has a pose, `"enu"` (east, north at the ENU origin).
    pub frame: &'static str,
    /// The occupancy polygon (the set the road user's body can be in), counter-clockwise, m.
    pub occupancy_m: Vec<[f64; 2]>,
    /// Bounds `[lo, hi]` on the reference point's two coordinates, m.
    pub position_m: [[f64; 2]; 2],
    /// Bounds `[lo, hi]` on the speed, m/s.
    pub speed_mps: [f64; 2],
    /// Heading interval, degrees clockwise from north (ETSI): `[centre, half-width]`, the
    /// half-width 180 when unknown.
    pub heading_deg: [f64; 2],
    /// Bounds `[lo, hi]` on the length along the heading, m.
    pub length_m: [f64; 2],
    /// Bounds `[lo, hi]` on the width across the heading, m.
    pub width_m: [f64; 2],
    /// The names of the full form's flags that are set (`inconsistent_strips` when non-zero).
    pub flags: Vec<&'static str>,
    /// The tracks fused.
    pub sources: Vec<CompactSource>,
}

/// One contributing track, in brief.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompactSource {
    /// Sending station.
    pub station_id: u32,
    /// The sender's object id; absent for the station's own report (its CAM).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object_id: Option<u16>,
    /// `"local"` (the ego's perception), `"remote"` (another gateway's, over MQTT) or `"v2x"`.
    pub kind: &'static str,
    /// Whether its set went into the published one.
    pub fused: bool,
    /// Whether its sender is suspect (present only when it is).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub suspect: bool,
    /// Time since the track's latest update, whole ms rounded up.
    pub age_ms: u64,
}

impl CompactObject {
    /// The compact form of `object`. Fails only if its sets are not 2-D/3-D zonotopes (they
    /// always are).
    pub fn of(object: &FusedObject) -> Result<Self, String> {
        let (frame, state, occupancy) = match (&object.state_ego, &object.occupancy_ego) {
            (Some(state), Some(occupancy)) => ("ego", state, occupancy),
            _ => ("enu", &object.state_enu, &object.occupancy_enu),
        };
        let [x, y, speed] = interval_hull(state)?;
        Ok(Self {
            fused_id: object.fused_id,
            class: object.class.clone(),
            time_its_ms: object.time_its_ms,
            frame,
            occupancy_m: polygon(occupancy)?,
            position_m: [x, y],
            speed_mps: speed,
            heading_deg: [
                nearest(object.heading_deg),
                // The centre moved by up to half a millidegree: the half-width covers it.
                up(object.heading_half_width_deg + 1.0 / PER_UNIT).min(180.0),
            ],
            length_m: outward(object.length_bounds_m),
            width_m: outward(object.width_bounds_m),
            flags: flag_names(&object.flags),
            sources: object.sources.iter().map(CompactSource::of).collect(),
        })
    }
}

/// The compact form of `object` as JSON text.
pub fn compact_json(object: &FusedObject) -> Result<String, String> {
    CompactObject::of(object).map(|compact| super::json_text(&compact))
}

impl CompactSource {
    fn of(source: &SourceRecord) -> Self {
        let kind = if source.local {
            "local"
        } else if source.remote {
            "remote"
        } else {
            "v2x"
        };
        Self {
            station_id: source.station_id,
            object_id: source.object_id,
            kind,
            fused: source.fused,
            suspect: source.suspect,
            age_ms: source.age_ms.max(0.0).ceil() as u64,
        }
    }
}

/// The zonotope a published set's centre and generator columns describe.
fn zonotope(centre: &[f64], generators: &[&[f64]]) -> Result<Zonotope, String> {
    Zonotope::from_columns(centre, generators).map_err(|e| e.to_string())
}

/// The interval hull of a published 3-D state set, rounded outward.
fn interval_hull(set: &SetRecord) -> Result<[[f64; 2]; 3], String> {
    let columns: Vec<&[f64]> = set.generators.iter().map(Vec::as_slice).collect();
    let hull = zonotope(&set.centre, &columns)?.interval_hull();
    if hull.lo.len() != 3 {
        return Err("a state set that is not 3-D".to_owned());
    }
    Ok(std::array::from_fn(|k| outward([hull.lo[k], hull.hi[k]])))
}

/// The vertices of `area` grown by [`POLYGON_MARGIN_M`], cut to [`MAX_POLYGON_VERTICES`] by
/// [`enclose_with_fewer_vertices`], rounded to the nearest millimetre.
fn polygon(area: &AreaRecord) -> Result<Vec<[f64; 2]>, String> {
    let columns = area
        .generators
        .iter()
        .map(Vec::as_slice)
        .chain([
            [POLYGON_MARGIN_M, 0.0].as_slice(),
            [0.0, POLYGON_MARGIN_M].as_slice(),
        ])
        .collect::<Vec<&[f64]>>();
    let grown = zonotope(&area.centre, &columns)?;
    let vertices = enclose_with_fewer_vertices(
        grown.vertices_2d().map_err(|e| e.to_string())?,
        MAX_POLYGON_VERTICES,
    );
    let mut rounded: Vec<[f64; 2]> = vertices
        .iter()
        .map(|v| [nearest(v[0]), nearest(v[1])])
        .collect();
    // Vertices closer than a millimetre can round to the same point.
    rounded.dedup();
    if rounded.len() > 1 && rounded.first() == rounded.last() {
        rounded.pop();
    }
    Ok(rounded)
}

/// A convex polygon of at most `max` (>= 4) vertices that contains the convex, counter-clockwise
/// `polygon`: edges are removed one at a time, the one whose removal adds the least area first.
/// Removing edge (a, b) extends its neighbours (p, a) and (q, b) to where they meet, x, which
/// replaces a and b: the triangle (a, x, b) is added, possible only when the turns at a and b
/// sum to less than a half turn.
fn enclose_with_fewer_vertices(mut polygon: Vec<[f64; 2]>, max: usize) -> Vec<[f64; 2]> {
    let cross = |u: [f64; 2], v: [f64; 2]| u[0] * v[1] - u[1] * v[0];
    let minus = |u: [f64; 2], v: [f64; 2]| [u[0] - v[0], u[1] - v[1]];
    while polygon.len() > max.max(4) {
        let n = polygon.len();
        let mut best: Option<(f64, usize, [f64; 2])> = None;
        for i in 0..n {
            let (p, a) = (polygon[(i + n - 1) % n], polygon[i]);
            let (b, q) = (polygon[(i + 1) % n], polygon[(i + 2) % n]);
            // x = a + t (a - p) = b + s (b - q), t, s >= 0.
            let (along_a, along_b, ab) = (minus(a, p), minus(b, q), minus(b, a));
            let denominator = cross(along_a, along_b);
            if denominator.abs() < f64::EPSILON {
                continue;
            }
            let t = cross(ab, along_b) / denominator;
            let s = cross(ab, along_a) / denominator;
            if !(t >= 0.0 && s >= 0.0 && t.is_finite() && s.is_finite()) {
                continue;
            }
            let x = [a[0] + t * along_a[0], a[1] + t * along_a[1]];
            let added = 0.5 * cross(ab, minus(x, a)).abs();
            if best.is_none_or(|(least, _, _)| added < least) {
                best = Some((added, i, x));
            }
        }
        let Some((_, i, x)) = best else {
            break;
        };
        polygon[i] = x;
        polygon.remove((i + 1) % n);
    }
    polygon
}

/// The names of the flags that are set.
fn flag_names(flags: &Flags) -> Vec<&'static str> {
    [
        ("inconsistent_strips", flags.inconsistent_strips > 0),
        ("recently_inconsistent", flags.recently_inconsistent),
        ("fallbacks", flags.fallbacks),
        ("heading_conflict", flags.heading_conflict),
        ("footprint_conflict", flags.footprint_conflict),
        ("single_input", flags.single_input),
        ("contradicted", flags.contradicted),
        ("ambiguous", flags.ambiguous),
        ("suspect_source", flags.suspect_source),
        ("pending_reading", flags.pending_reading),
        ("may_be_ego", flags.may_be_ego),
    ]
    .into_iter()
    .filter_map(|(name, set)| set.then_some(name))
    .collect()
}

/// `[lo, hi]` rounded outward to thousandths.
fn outward([lo, hi]: [f64; 2]) -> [f64; 2] {
    [down(lo), up(hi)]
}

/// The largest thousandth at most `v`.
fn down(v: f64) -> f64 {
    let k = (v * PER_UNIT).floor();
    // v * 1000 may round up to the next integer; then step back one.
    if k / PER_UNIT > v {
        (k - 1.0) / PER_UNIT
    } else {
        k / PER_UNIT
    }
}

/// The smallest thousandth at least `v`.
fn up(v: f64) -> f64 {
    -down(-v)
}

/// The thousandth nearest `v`.
fn nearest(v: f64) -> f64 {
    (v * PER_UNIT).round() / PER_UNIT
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_goes_outward_to_thousandths() {
        for v in [
            0.0,
            1.0,
            -1.0,
            0.0015,
            // Not a thousandth in binary: just below (1.001) or above (0.1 + 0.2) one.
            1.001,
            0.1 + 0.2,
            0.3f64.next_down(),
            -2.3456789,
            1e-9,
            12345.6789,
        ] {
            let (lo, hi) = (down(v), up(v));
            assert!(lo <= v && v <= hi, "{v}: [{lo}, {hi}]");
            assert!(hi - lo <= 1.0 / PER_UNIT + 1e-12, "{v}: [{lo}, {hi}]");
            for bound in [lo, hi] {
                let thousandths = bound * PER_UNIT;
                assert!((thousandths - thousandths.round()).abs() < 1e-6, "{bound}");
            }
        }
        // 1.001 as a double is below 1.001, so 1.000 is the largest thousandth at most it.
        assert_eq!(down(1.001), 1.0);
        assert_eq!(down(0.1 + 0.2), 0.3);
        assert_eq!(up(-2.3456789), -2.345);
        assert_eq!(serde_json::to_string(&up(0.1234567)).unwrap(), "0.124");
    }

    #[test]
    fn the_rounded_polygon_holds_the_set() {
        // A thin slanted parallelogram: the worst case for rounding vertices inward.
        let area = AreaRecord {
            centre: vec![10.123_456, -3.987_654],
            generators: vec![vec![2.000_4, 1.000_3], vec![0.000_7, -0.000_2]],
            area_m2: 0.0,
            vertices: Vec::new(),
        };
        let set = Zonotope::from_columns(
            &area.centre,
            &area
                .generators
                .iter()
                .map(Vec::as_slice)
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let polygon = polygon(&area).unwrap();
        assert!(polygon.len() >= 4, "{polygon:?}");
        for vertex in set.vertices_2d().unwrap() {
            assert!(inside(&polygon, vertex), "{vertex:?} outside {polygon:?}");
        }
    }

    #[test]
    fn fewer_vertices_still_enclose_the_polygon() {
        // A 48-gon close to a circle of radius 2 and a zonotope's outline with short edges.
        let circle: Vec<[f64; 2]> = (0..48)
            .map(|k| {
                let angle = std::f64::consts::TAU * k as f64 / 48.0;
                [2.0 * angle.cos(), 2.0 * angle.sin()]
            })
            .collect();
        let columns: Vec<Vec<f64>> = (0..20)
            .map(|k| {
                let angle = std::f64::consts::PI * k as f64 / 20.0;
                let length = if k % 3 == 0 { 1.0 } else { 0.002 };
                vec![length * angle.cos(), length * angle.sin()]
            })
            .collect();
        let outline = Zonotope::from_columns(
            &[5.0, -1.0],
            &columns.iter().map(Vec::as_slice).collect::<Vec<_>>(),
        )
        .unwrap()
        .vertices_2d()
        .unwrap();
        for polygon in [circle, outline] {
            let fewer = enclose_with_fewer_vertices(polygon.clone(), MAX_POLYGON_VERTICES);
            assert!(fewer.len() <= MAX_POLYGON_VERTICES, "{}", fewer.len());
            for &vertex in &polygon {
                assert!(
                    inside_within(&fewer, vertex, 1e-9),
                    "{vertex:?} outside {fewer:?}"
                );
            }
        }
    }

    /// Whether `p` is inside the counter-clockwise convex `polygon` (or on its boundary).
    fn inside(polygon: &[[f64; 2]], p: [f64; 2]) -> bool {
        inside_within(polygon, p, 0.0)
    }

    /// Whether `p` is inside `polygon` or less than `tolerance` (relative) outside an edge.
    fn inside_within(polygon: &[[f64; 2]], p: [f64; 2], tolerance: f64) -> bool {
        (0..polygon.len()).all(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= -tolerance * length
        })
    }
}
