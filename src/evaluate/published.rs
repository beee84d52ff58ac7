//! The published road users as `v2xgw replay` and the daemon's NDJSON output write them, as far
//! as evaluating and drawing them needs (`docs/fused-object.schema.json` has every field).

use std::io::BufRead;

use anyhow::Context;
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use v2xgw_estimator::Zonotope;

/// A published set as the output writes it: centre, generators (columns) and, in 2-D, its
/// vertices.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PublishedSet {
    /// Centre.
    pub centre: Vec<f64>,
    /// Generators, one array per generator.
    pub generators: Vec<Vec<f64>>,
    /// Vertices of the (position) polygon, counter-clockwise, m: `position_vertices` of a
    /// state set, `vertices` of an occupancy set.
    #[serde(alias = "position_vertices")]
    pub vertices: Vec<[f64; 2]>,
}

impl PublishedSet {
    /// The set as a zonotope, `None` if malformed (generators of the wrong length).
    pub fn zonotope(&self) -> Option<Zonotope> {
        let n = self.centre.len();
        if self.generators.iter().any(|g| g.len() != n) {
            return None;
        }
        let g = DMatrix::from_fn(n, self.generators.len(), |i, j| self.generators[j][i]);
        Zonotope::new(DVector::from_column_slice(&self.centre), g).ok()
    }

    /// The area of its polygon, m^2 (the shoelace formula over its vertices).
    pub fn area_m2(&self) -> f64 {
        let v = &self.vertices;
        let twice: f64 = (0..v.len())
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        0.5 * twice.abs()
    }

    /// How far `p` lies outside its polygon, m (0 inside or on it).
    pub fn distance_m(&self, p: [f64; 2]) -> f64 {
        let v = &self.vertices;
        if v.is_empty() {
            return f64::INFINITY;
        }
        let inside = v.len() >= 3
            && (0..v.len()).all(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= -1e-9
            });
        if inside {
            return 0.0;
        }
        (0..v.len())
            .map(|i| segment_distance(p, v[i], v[(i + 1) % v.len()]))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Distance from `p` to the segment `a`-`b`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - t * dx).powi(2) + (p[1] - a[1] - t * dy).powi(2)).sqrt()
}

/// A source's own sets (`[outputs] per_source_sets`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PublishedSourceSets {
    /// Its track's state set.
    pub state_enu: PublishedSet,
    /// Its occupancy set.
    pub occupancy_enu: PublishedSet,
}

/// One source of a published object, as far as evaluation needs it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PublishedSource {
    /// Sending station.
    pub station_id: u32,
    /// The sender's object id; `None` for the station's own report.
    pub object_id: Option<u16>,
    /// Whether it is the ego's own perception.
    pub local: bool,
    /// Whether its set went into the published one.
    pub fused: bool,
    /// Its own sets, if the output carries them.
    #[serde(default)]
    pub sets: Option<PublishedSourceSets>,
}

/// A published road user, as far as evaluation needs it (one NDJSON line of the output).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PublishedObject {
    /// Its fused id.
    pub fused_id: u64,
    /// Publication instant, TimestampIts ms.
    pub time_its_ms: f64,
    /// State set [east, north, speed] in ENU.
    pub state_enu: PublishedSet,
    /// Occupancy set in ENU.
    pub occupancy_enu: PublishedSet,
    /// Its sources.
    pub sources: Vec<PublishedSource>,
}

/// Reads published objects, one per NDJSON line (blank lines skipped); `name` names the input
/// in errors, with the line at fault.
pub fn read_ndjson<R: BufRead>(reader: R, name: &str) -> anyhow::Result<Vec<PublishedObject>> {
    let mut published = Vec::new();
    for (index, line) in reader.lines().enumerate() {
        let line = line.with_context(|| format!("reading {name}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let object: PublishedObject = serde_json::from_str(&line)
            .with_context(|| format!("{name}:{}: not a published object", index + 1))?;
        published.push(object);
    }
    Ok(published)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(half: f64) -> PublishedSet {
        PublishedSet {
            centre: vec![0.0, 0.0],
            generators: vec![vec![half, 0.0], vec![0.0, half]],
            vertices: vec![[-half, -half], [half, -half], [half, half], [-half, half]],
        }
    }

    #[test]
    fn polygon_area_and_distance_by_plain_geometry() {
        let s = square(1.0);
        assert!((s.area_m2() - 4.0).abs() < 1e-12);
        assert_eq!(s.distance_m([0.5, -0.5]), 0.0);
        assert!((s.distance_m([3.0, 0.0]) - 2.0).abs() < 1e-12);
        assert!((s.distance_m([4.0, 5.0]) - 5.0).abs() < 1e-12);
        assert!(s
            .zonotope()
            .unwrap()
            .contains(&DVector::from_vec(vec![1.0, 1.0]))
            .unwrap());
    }
}
