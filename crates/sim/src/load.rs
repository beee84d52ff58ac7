//! A scenario family for load: road users driving east together in the cells of a grid, each
//! one a station that sends CAMs and, if asked, CPM v2s of the road users nearest it, at a
//! chosen total datagram rate. `v2xgw loadgen` sends what it makes.
//!
//! They drive straight at one speed, so that neighbours stay neighbours however long the load
//! lasts, and so that each state is had in closed form (a turning road user is integrated
//! from step 0 at every step, which made an hour of load take longer than an hour to make).

use anyhow::ensure;

use crate::scenario::{CpmVersion, RoadUser, Scenario, Station};
use v2xgw_frames::StationType;

/// Side of a grid cell, m: one road user starts in each.
const CELL_M: f64 = 40.0;
/// Speed of every road user, m/s.
const SPEED_MPS: f64 = 3.0;
/// Heading of every road user: east.
const HEADING_DEG: f64 = 90.0;
/// First station id of the family.
const FIRST_STATION_ID: u32 = 100_000;

/// What the load looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadShape {
    /// Road users, each a station sending CAMs (the first is the ego, with its NAV fixes).
    pub stations: usize,
    /// Objects in each station's CPMs (the nearest others); 0: CAMs only.
    pub objects: usize,
    /// CAMs and CPMs per second, all stations together (NAV records come on top).
    pub rate_hz: f64,
    /// Length, s.
    pub duration_s: f64,
    /// Start, Unix ms.
    pub start_unix_ms: u64,
}

impl LoadShape {
    /// The period of each station's messages, ms: every station sends a CAM (and a CPM) once
    /// per period, so that all of them together send `rate_hz`.
    pub fn period_ms(&self) -> u64 {
        let per_period = self.stations as f64 * if self.objects > 0 { 2.0 } else { 1.0 };
        (per_period * 1000.0 / self.rate_hz).round().max(1.0) as u64
    }
}

/// `template` (its origin, noise, station types and first station's confidences) with the
/// road users and stations of `shape`.
pub fn load_scenario(template: &Scenario, shape: &LoadShape) -> anyhow::Result<Scenario> {
    ensure!(shape.stations >= 1, "a load needs a station at least");
    ensure!(
        shape.objects < shape.stations,
        "{} objects per CPM need more than {} stations",
        shape.objects,
        shape.stations
    );
    ensure!(shape.rate_hz > 0.0, "the rate must be positive");
    let confidence = template
        .stations
        .first()
        .map(|s| s.confidence)
        .ok_or_else(|| anyhow::anyhow!("the template has no station"))?;
    let period_ms = shape.period_ms();
    let columns = (shape.stations as f64).sqrt().ceil() as usize;
    let centre = |i: usize| {
        let (row, column) = (i / columns, i % columns);
        [
            (column as f64 - columns as f64 / 2.0) * CELL_M,
            (row as f64 - columns as f64 / 2.0) * CELL_M,
        ]
    };
    let name = |i: usize| format!("load{i}");
    let road_users = (0..shape.stations)
        .map(|i| {
            let [east_m, north_m] = centre(i);
            RoadUser {
                name: name(i),
                class: StationType::PassengerCar,
                length_m: 4.5,
                width_m: 1.8,
                east_m,
                north_m,
                heading_deg: HEADING_DEG,
                speed_mps: SPEED_MPS,
                motion: Vec::new(),
            }
        })
        .collect();
    let stations = (0..shape.stations)
        .map(|i| {
            let here = centre(i);
            let mut others: Vec<usize> = (0..shape.stations).filter(|&j| j != i).collect();
            others.sort_by(|&a, &b| {
                let d = |j: usize| {
                    let c = centre(j);
                    (c[0] - here[0]).hypot(c[1] - here[1])
                };
                d(a).total_cmp(&d(b))
            });
            Station {
                name: name(i),
                station_id: FIRST_STATION_ID + i as u32,
                road_user: Some(name(i)),
                east_m: None,
                north_m: None,
                ego: i == 0,
                nav: i == 0,
                cam: true,
                cam_period_ms: Some(period_ms),
                cpm: (shape.objects > 0).then_some(CpmVersion::V2),
                cpm_period_ms: Some(period_ms),
                // Spread the stations over the period, as a channel would.
                latency_ms: (i as u64 * period_ms / shape.stations as u64).min(period_ms - 1),
                perceives: others.into_iter().take(shape.objects).map(name).collect(),
                sensor_range_m: None,
                confidence,
                writes: Default::default(),
                position_bias_m: None,
                loss_share: None,
            }
        })
        .collect();
    let mut scenario = template.clone();
    scenario.scenario.name = format!(
        "load_{}_stations_{}_objects_{}_hz",
        shape.stations, shape.objects, shape.rate_hz
    );
    scenario.scenario.duration_s = shape.duration_s;
    scenario.scenario.step_ms = period_ms;
    scenario.scenario.start_unix_ms = shape.start_unix_ms;
    scenario.road_users = road_users;
    scenario.stations = stations;
    scenario.check()?;
    Ok(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn template() -> Scenario {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../config/scenarios/bench_10_objects.toml"
        );
        Scenario::read(std::path::Path::new(path)).expect("template")
    }

    #[test]
    fn the_load_sends_its_rate_from_every_station() {
        let shape = LoadShape {
            stations: 20,
            objects: 5,
            rate_hz: 400.0,
            duration_s: 2.0,
            start_unix_ms: 1_781_517_600_000,
        };
        // 20 CAMs and 20 CPMs per period: 100 ms for 400 a second.
        assert_eq!(shape.period_ms(), 100);
        let scenario = load_scenario(&template(), &shape).expect("scenario");
        let simulation = crate::simulate(&scenario, 1).expect("runs");
        // 20 steps of 40 messages, and the ego's NAV record at each step.
        assert_eq!(simulation.frames.len(), 20 * (40 + 1));
        assert!(scenario.stations.iter().all(|s| s.perceives.len() == 5));
    }
}
