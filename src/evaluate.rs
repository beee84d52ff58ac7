//! Published road users against a ground truth (`docs/truth-format.md`): per true actor, how
//! often it was published, whether its sets held the truth, how large and how far off they
//! were, and when the ego first had it, the numbers of the paper's Table I
//! (`v2xgw evaluate`).
//!
//! A published object is matched to the actor most of its fused sources report (the truth
//! names the road user of every CAM and CPM object; the first of equals): what its set was
//! made of. One whose sources report different actors is counted as mixed. Only objects published at a truth step's instant are evaluated (a final
//! flush between steps has no truth).

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use v2xgw_estimator::Zonotope;
use v2xgw_sim::truth::{TruthRoadUser, TruthStep};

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
    fn zonotope(&self) -> Option<Zonotope> {
        let n = self.centre.len();
        if self.generators.iter().any(|g| g.len() != n) {
            return None;
        }
        let g = DMatrix::from_fn(n, self.generators.len(), |i, j| self.generators[j][i]);
        Zonotope::new(DVector::from_column_slice(&self.centre), g).ok()
    }

    /// The area of its polygon, m^2 (the shoelace formula over its vertices).
    fn area_m2(&self) -> f64 {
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
    fn distance_m(&self, p: [f64; 2]) -> f64 {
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

/// The figures of one actor's estimates from one source (or fused).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActorReport {
    /// The actor's name in the truth.
    pub actor: String,
    /// Whose estimates: `fused`, `local` (the ego's own perception) or a sender's station id.
    pub source: String,
    /// Truth steps at which it was published (under any number of ids).
    pub steps: usize,
    /// Published objects of it (more than `steps` when it had duplicates).
    pub objects: usize,
    /// Of those, whose state set holds its true [east, north, speed].
    pub state_contained: usize,
    /// Of those, whose occupancy set holds its true footprint's four corners.
    pub occupancy_contained: usize,
    /// The largest distance of its true centre or a footprint corner outside the state
    /// set's position polygon or the occupancy polygon, m (0 without a miss).
    pub worst_miss_m: f64,
    /// The largest distance of its true speed outside the state set's speed range, m/s.
    pub worst_speed_miss_mps: f64,
    /// Root mean square distance of the state set's centre from its true centre, m.
    pub centre_rmse_m: f64,
    /// Mean occupancy area, m^2.
    pub mean_area_m2: f64,
    /// Largest occupancy area, m^2.
    pub max_area_m2: f64,
    /// Its true footprint's area, m^2.
    pub footprint_m2: f64,
    /// Mean occupancy area over the footprint's.
    pub area_ratio: f64,
    /// Steps at which it was published under more than one fused id.
    pub duplicate_steps: usize,
    /// Times its fused id changed from one published step to the next (the first id of a
    /// step counts).
    pub id_switches: usize,
    /// Time of its first publication after the first truth step, s.
    pub first_published_s: Option<f64>,
    /// Time of its first publication with a source of the ego's own perception, s.
    pub first_local_s: Option<f64>,
}

/// What an evaluation found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Per actor in the truth's order (actors never published included): its fused row,
    /// then a row per source whose sets the output carries.
    pub actors: Vec<ActorReport>,
    /// Published objects whose sources report different actors.
    pub mixed: usize,
    /// Published objects at truth instants none of whose fused sources the truth names.
    pub unmatched: usize,
}

/// Running sums for one actor's estimates from one source.
#[derive(Default)]
struct Sums {
    objects: usize,
    state_contained: usize,
    occupancy_contained: usize,
    worst_miss_m: f64,
    worst_speed_miss_mps: f64,
    squared_m2: f64,
    area_m2: f64,
    max_area_m2: f64,
    /// Fused ids per truth step index.
    ids: BTreeMap<usize, Vec<u64>>,
    first_s: Option<f64>,
    first_local_s: Option<f64>,
}

/// The sets of one estimate of an actor at a step: the fused object's, or one source's.
struct ActorEstimate<'a> {
    state: &'a PublishedSet,
    occupancy: &'a PublishedSet,
    fused_id: u64,
    local: bool,
}

impl Sums {
    /// Adds `estimate` of `user` at truth step `index`, `t_s` after the first.
    fn add(&mut self, user: &TruthRoadUser, estimate: &ActorEstimate<'_>, index: usize, t_s: f64) {
        self.objects += 1;
        let truth_state = DVector::from_vec(vec![user.east_m, user.north_m, user.speed_mps]);
        if let Some(z) = estimate.state.zonotope() {
            if z.contains(&truth_state).unwrap_or(false) {
                self.state_contained += 1;
            }
            let hull = z.interval_hull();
            if let (Some(lo), Some(hi)) = (hull.lo.get(2), hull.hi.get(2)) {
                let miss = (lo - user.speed_mps).max(user.speed_mps - hi).max(0.0);
                self.worst_speed_miss_mps = self.worst_speed_miss_mps.max(miss);
            }
        }
        let footprint = user.corners();
        let holds = |z: &Zonotope| {
            footprint
                .iter()
                .all(|p| z.contains(&DVector::from_row_slice(p)).unwrap_or(false))
        };
        if estimate.occupancy.zonotope().is_some_and(|z| holds(&z)) {
            self.occupancy_contained += 1;
        }
        let miss = footprint
            .iter()
            .map(|p| estimate.occupancy.distance_m(*p))
            .fold(
                estimate.state.distance_m([user.east_m, user.north_m]),
                f64::max,
            );
        self.worst_miss_m = self.worst_miss_m.max(miss);
        let centre = &estimate.state.centre;
        let (de, dn) = (
            centre.first().copied().unwrap_or(f64::NAN) - user.east_m,
            centre.get(1).copied().unwrap_or(f64::NAN) - user.north_m,
        );
        self.squared_m2 += de * de + dn * dn;
        let area = estimate.occupancy.area_m2();
        self.area_m2 += area;
        self.max_area_m2 = self.max_area_m2.max(area);
        self.ids.entry(index).or_default().push(estimate.fused_id);
        self.first_s.get_or_insert(t_s);
        if estimate.local {
            self.first_local_s.get_or_insert(t_s);
        }
    }
}

/// Whose estimates a row holds, in the order rows are reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Row {
    /// The published (fused) objects.
    Fused,
    /// The ego's own perception.
    Local,
    /// A sender's track, by station id.
    Station(u32),
}

impl std::fmt::Display for Row {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Row::Fused => f.write_str("fused"),
            Row::Local => f.write_str("local"),
            Row::Station(id) => write!(f, "{id}"),
        }
    }
}

/// Who each (station, object id) of a CPM is, from the truth's messages up to a step: a
/// track outlives the message that last reported its object (lost messages, slower senders).
#[derive(Default)]
struct Reported(BTreeMap<(u32, u16), String>);

impl Reported {
    /// Takes in `step`'s messages.
    fn learn(&mut self, step: &TruthStep) {
        for message in &step.messages {
            for object in &message.objects {
                self.0.insert(
                    (message.station_id, object.object_id),
                    object.road_user.clone(),
                );
            }
        }
    }

    /// The road user of `source` at `step`.
    fn road_user<'a>(
        &self,
        step: &'a TruthStep,
        source: &PublishedSource,
    ) -> Option<&'a TruthRoadUser> {
        match source.object_id {
            None => step.reported_road_user(source.station_id, None),
            Some(id) => step.road_user(self.0.get(&(source.station_id, id))?),
        }
    }
}

/// Evaluates `published` against `truth`: per actor the fused estimates and, where the
/// output carries them (`[outputs] per_source_sets`), each source's own. Objects with a fused
/// source sent by a station of `excluded` (a sender known to be faulty, say) are left out of
/// the fused rows, and those stations' own rows out of the table.
pub fn evaluate(
    truth: &[TruthStep],
    published: &[PublishedObject],
    excluded: &[u32],
) -> Evaluation {
    let step_at: BTreeMap<u64, usize> = truth
        .iter()
        .enumerate()
        .map(|(i, s)| (s.timestamp_its_ms, i))
        .collect();
    let start_ms = truth.first().map_or(0.0, |s| s.timestamp_its_ms as f64);
    // Per actor name, per row.
    let mut sums: BTreeMap<String, BTreeMap<Row, Sums>> = BTreeMap::new();
    let (mut mixed, mut unmatched) = (0, 0);
    let mut reported = Reported::default();
    let mut learned = 0;
    let mut published: Vec<&PublishedObject> = published.iter().collect();
    published.sort_by(|a, b| a.time_its_ms.total_cmp(&b.time_its_ms));
    for object in published {
        let Some(&index) = step_at.get(&(object.time_its_ms as u64)) else {
            continue;
        };
        while learned <= index {
            reported.learn(&truth[learned]);
            learned += 1;
        }
        let step = &truth[index];
        let users: Vec<Option<&TruthRoadUser>> = object
            .sources
            .iter()
            .map(|s| reported.road_user(step, s))
            .collect();
        // The actor most of its fused sources report (the first of equals): what its set was
        // made of (a source left out, say of an ambiguous pairing, may be another actor).
        let named: Vec<&TruthRoadUser> = users
            .iter()
            .zip(&object.sources)
            .filter(|(_, s)| s.fused)
            .filter_map(|(u, _)| *u)
            .collect();
        let count = |u: &TruthRoadUser| named.iter().filter(|v| v.name == u.name).count();
        let Some(user) = named
            .iter()
            .copied()
            .enumerate()
            .max_by_key(|(i, u)| (count(u), std::cmp::Reverse(*i)))
            .map(|(_, u)| u)
        else {
            unmatched += 1;
            continue;
        };
        if users.iter().any(|u| u.is_none_or(|u| u.name != user.name)) {
            mixed += 1;
        }
        let t_s = (object.time_its_ms - start_ms) / 1000.0;
        let with_excluded = object
            .sources
            .iter()
            .any(|s| s.fused && excluded.contains(&s.station_id));
        let fused = ActorEstimate {
            state: &object.state_enu,
            occupancy: &object.occupancy_enu,
            fused_id: object.fused_id,
            local: object.sources.iter().any(|s| s.local),
        };
        if !with_excluded {
            sums.entry(user.name.clone())
                .or_default()
                .entry(Row::Fused)
                .or_default()
                .add(user, &fused, index, t_s);
        }
        for (source, user) in object.sources.iter().zip(&users) {
            let (Some(sets), Some(user)) = (&source.sets, user) else {
                continue;
            };
            if excluded.contains(&source.station_id) {
                continue;
            }
            let row = if source.local {
                Row::Local
            } else {
                Row::Station(source.station_id)
            };
            let estimate = ActorEstimate {
                state: &sets.state_enu,
                occupancy: &sets.occupancy_enu,
                fused_id: object.fused_id,
                local: source.local,
            };
            sums.entry(user.name.clone())
                .or_default()
                .entry(row)
                .or_default()
                .add(user, &estimate, index, t_s);
        }
    }
    let mut actors = Vec::new();
    for user in truth
        .first()
        .map(|s| s.road_users.as_slice())
        .unwrap_or_default()
    {
        // The fused row even if never published, then the ego's own perception, then the
        // senders by station id.
        let mut rows = sums.remove(&user.name).unwrap_or_default();
        rows.entry(Row::Fused).or_default();
        actors.extend(rows.into_iter().map(|(row, sum)| report(user, row, sum)));
    }
    Evaluation {
        actors,
        mixed,
        unmatched,
    }
}

/// The figures of `user`'s `source` row from its sums.
fn report(user: &TruthRoadUser, source: Row, sum: Sums) -> ActorReport {
    let n = sum.objects.max(1) as f64;
    let footprint_m2 = user.length_m * user.width_m;
    let mut last_id = None;
    let mut id_switches = 0;
    for ids in sum.ids.values() {
        if last_id.is_some_and(|id| id != ids[0]) {
            id_switches += 1;
        }
        last_id = Some(ids[0]);
    }
    ActorReport {
        actor: user.name.clone(),
        source: source.to_string(),
        steps: sum.ids.len(),
        objects: sum.objects,
        state_contained: sum.state_contained,
        occupancy_contained: sum.occupancy_contained,
        worst_miss_m: sum.worst_miss_m,
        worst_speed_miss_mps: sum.worst_speed_miss_mps,
        centre_rmse_m: (sum.squared_m2 / n).sqrt(),
        mean_area_m2: sum.area_m2 / n,
        max_area_m2: sum.max_area_m2,
        footprint_m2,
        area_ratio: sum.area_m2 / n / footprint_m2,
        duplicate_steps: sum.ids.values().filter(|ids| ids.len() > 1).count(),
        id_switches,
        first_published_s: sum.first_s,
        first_local_s: sum.first_local_s,
    }
}

impl Evaluation {
    /// The figures as a Markdown table, one row per actor.
    pub fn table(&self) -> String {
        let mut out = String::from(
            "| actor | source | steps | state in set | footprint in occupancy | worst miss m | worst speed \
             miss m/s | centre RMSE m | mean area m^2 | max area m^2 | area / footprint | \
             duplicate steps | id switches | first published s | first local s |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        let seconds = |t: Option<f64>| t.map_or_else(|| "-".to_owned(), |t| format!("{t:.1}"));
        for a in &self.actors {
            out.push_str(&format!(
                "| {} | {} | {} | {}/{} | {}/{} | {:.2} | {:.2} | {:.2} | {:.1} | {:.1} | {:.1} | {} | {} \
                 | {} | {} |\n",
                a.actor,
                a.source,
                a.steps,
                a.state_contained,
                a.objects,
                a.occupancy_contained,
                a.objects,
                a.worst_miss_m,
                a.worst_speed_miss_mps,
                a.centre_rmse_m,
                a.mean_area_m2,
                a.max_area_m2,
                a.area_ratio,
                a.duplicate_steps,
                a.id_switches,
                seconds(a.first_published_s),
                seconds(a.first_local_s),
            ));
        }
        out.push_str(&format!(
            "\n{} mixed objects (sources reporting different actors), {} unmatched\n",
            self.mixed, self.unmatched
        ));
        out
    }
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
