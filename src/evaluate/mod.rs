//! Published road users against a ground truth (`docs/truth-format.md`): per true actor, how
//! often it was published, whether its sets held the truth, how large and how far off they
//! were, and when the ego first had it, the numbers of the paper's Table I
//! (`v2xgw evaluate`). Published objects are matched to actors as [`samples`] says.

mod published;
mod samples;

pub use published::{
    read_ndjson, PublishedObject, PublishedSet, PublishedSource, PublishedSourceSets,
};
pub use samples::{match_published, Matched, Row, Sample, Verdict};

use std::collections::BTreeMap;

use serde::Serialize;
use v2xgw_sim::truth::{TruthRoadUser, TruthStep};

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

impl Sums {
    /// Adds `sample`.
    fn add(&mut self, sample: &Sample<'_>) {
        let verdict = sample.verdict();
        self.objects += 1;
        self.state_contained += usize::from(verdict.state_contained);
        self.occupancy_contained += usize::from(verdict.occupancy_contained);
        self.worst_miss_m = self.worst_miss_m.max(verdict.miss_m);
        self.worst_speed_miss_mps = self.worst_speed_miss_mps.max(verdict.speed_miss_mps);
        self.squared_m2 += verdict.centre_error_m.powi(2);
        self.area_m2 += verdict.area_m2;
        self.max_area_m2 = self.max_area_m2.max(verdict.area_m2);
        self.ids
            .entry(sample.step)
            .or_default()
            .push(sample.fused_id);
        self.first_s.get_or_insert(sample.t_s);
        if sample.local {
            self.first_local_s.get_or_insert(sample.t_s);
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
    let matched = match_published(truth, published, excluded);
    // Per actor name, per row.
    let mut sums: BTreeMap<&str, BTreeMap<Row, Sums>> = BTreeMap::new();
    for sample in &matched.samples {
        sums.entry(sample.actor.name.as_str())
            .or_default()
            .entry(sample.row)
            .or_default()
            .add(sample);
    }
    let mut actors = Vec::new();
    for user in truth
        .first()
        .map(|s| s.road_users.as_slice())
        .unwrap_or_default()
    {
        // The fused row even if never published, then the ego's own perception, then the
        // senders by station id.
        let mut rows = sums.remove(user.name.as_str()).unwrap_or_default();
        rows.entry(Row::Fused).or_default();
        actors.extend(rows.into_iter().map(|(row, sum)| report(user, row, sum)));
    }
    Evaluation {
        actors,
        mixed: matched.mixed,
        unmatched: matched.unmatched,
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
