//! SVG pictures of a replay against its ground truth (`v2xgw render`): scene maps like the
//! reference paper's figures (true boxes, the ego, sensor ranges, each source's occupancy
//! set) and, per actor, its occupancy area and centre error over time per source. Drawn with
//! `plotters`' SVG backend; every source keeps one colour across all pictures.

mod legend;
mod palette;
mod plots;
mod scene;

use std::collections::BTreeMap;

use v2xgw_sim::scenario::Scenario;
use v2xgw_sim::truth::{Record, TruthStep};

use crate::evaluate::{match_published, PublishedObject};
pub use palette::Palette;
pub use scene::{SensorField, Window};

/// What to draw.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Scene maps at these times after the first truth step, s (each at the nearest step).
    pub at_s: Vec<f64>,
    /// And a scene map every this many seconds, from the first step.
    pub every_s: Option<f64>,
    /// The map's extent; by default every road user's box over the run and every road-side
    /// unit, with a margin.
    pub window: Option<Window>,
    /// Stations whose fused objects and own sets are left out of the plots (as
    /// `v2xgw evaluate --exclude-station`).
    pub excluded: Vec<u32>,
}

/// One picture: its file name and its SVG text.
#[derive(Debug, Clone, PartialEq)]
pub struct Picture {
    /// File name, e.g. `scene_004.5s.svg` or `actor_pedestrian.svg`.
    pub file_name: String,
    /// The SVG document.
    pub svg: String,
}

/// Draws the scene maps `options` asks for and every published actor's plots of `published`
/// against `truth`. `scenario`, when given, adds the stations' names and sensor ranges.
pub fn render(
    truth: &[TruthStep],
    published: &[PublishedObject],
    scenario: Option<&Scenario>,
    options: &Options,
) -> anyhow::Result<Vec<Picture>> {
    let palette = Palette::new(published, scenario);
    let window = options
        .window
        .unwrap_or_else(|| Window::around(truth, scenario));
    let mut by_instant: BTreeMap<u64, Vec<&PublishedObject>> = BTreeMap::new();
    for object in published {
        by_instant
            .entry(object.time_its_ms as u64)
            .or_default()
            .push(object);
    }
    let ego = ego_station(truth);
    let title = scenario.map_or("scene", |s| s.scenario.name.as_str());
    let units: Vec<(u32, [f64; 2])> = scenario
        .into_iter()
        .flat_map(|s| &s.stations)
        .filter_map(|s| Some((s.station_id, [s.east_m?, s.north_m?])))
        .collect();
    let mut pictures = Vec::new();
    for index in scene_steps(truth, options) {
        let step = &truth[index];
        let t_s = seconds_since_start(truth, step);
        let scene = scene::Scene {
            title: &format!("{title} at t = {t_s:.1} s"),
            step,
            ego,
            objects: by_instant
                .get(&step.timestamp_its_ms)
                .map(Vec::as_slice)
                .unwrap_or_default(),
            fields: &scenario.map_or_else(Vec::new, |s| SensorField::of(s, step)),
            units: &units,
            window,
            palette: &palette,
        };
        pictures.push(Picture {
            file_name: format!("scene_{t_s:05.1}s.svg"),
            svg: scene.svg()?,
        });
    }
    let matched = match_published(truth, published, &options.excluded);
    let actors = truth
        .first()
        .map(|s| s.road_users.as_slice())
        .unwrap_or_default();
    for actor in actors {
        let samples: Vec<_> = matched
            .samples
            .iter()
            .filter(|s| s.actor.name == actor.name)
            .collect();
        if samples.is_empty() {
            continue;
        }
        pictures.push(Picture {
            file_name: format!("actor_{}.svg", actor.name),
            svg: plots::actor_svg(&actor.name, &samples, &palette)?,
        });
    }
    Ok(pictures)
}

/// A plotters error as an error of ours (its type borrows the backend).
fn drawing<E: std::fmt::Display>(error: E) -> anyhow::Error {
    anyhow::anyhow!("drawing the SVG: {error}")
}

/// The station id of the ego: the sender of the truth's C2P DSRC TX records.
fn ego_station(truth: &[TruthStep]) -> Option<u32> {
    truth
        .iter()
        .flat_map(|s| &s.messages)
        .find(|m| m.record == Record::DsrcTx)
        .map(|m| m.station_id)
}

/// Time of `step` after the first truth step, s.
fn seconds_since_start(truth: &[TruthStep], step: &TruthStep) -> f64 {
    let start = truth.first().map_or(0, |s| s.timestamp_its_ms);
    step.timestamp_its_ms.saturating_sub(start) as f64 / 1000.0
}

/// The truth steps to draw a scene map at, in order, each once.
fn scene_steps(truth: &[TruthStep], options: &Options) -> Vec<usize> {
    let Some(last) = truth.last() else {
        return Vec::new();
    };
    let nearest = |t_s: f64| {
        (0..truth.len()).min_by(|&a, &b| {
            let off = |i: usize| (seconds_since_start(truth, &truth[i]) - t_s).abs();
            off(a).total_cmp(&off(b))
        })
    };
    let mut times = options.at_s.clone();
    if let Some(every) = options.every_s.filter(|e| *e > 0.0) {
        let end = seconds_since_start(truth, last);
        times.extend(
            (0..)
                .map(|i| i as f64 * every)
                .take_while(|t| *t <= end + 1e-9),
        );
    }
    let mut steps: Vec<usize> = times.into_iter().filter_map(nearest).collect();
    steps.sort_unstable();
    steps.dedup();
    steps
}
