//! A deterministic scenario simulator for the v2xgw gateway: it moves a scenario's road users,
//! lets every station report itself (CAM) and what it perceives (CPM v1 or v2) with noise
//! inside the hard bounds the daemon derives, and writes the C2P capture an OBU would stream
//! (pcap) plus the ground truth (NDJSON, see [`truth`] and `docs/truth-format.md`). The same
//! scenario and seed give byte-identical outputs.
//!
//! From the command line (the `v2xgw` binary wraps [`run`]):
//!
//! ```sh
//! v2xgw simulate config/scenarios/occluded_crossing.toml \
//!     --pcap OUT.pcap --truth OUT.truth.ndjson [--seed N] [--config config/v2xgw.toml]
//! ```
//!
//! From Rust:
//!
//! ```no_run
//! let scenario = v2xgw_sim::Scenario::read("config/scenarios/occluded_crossing.toml".as_ref())?;
//! let summary = v2xgw_sim::run(
//!     &scenario,
//!     &v2xgw_sim::Options {
//!         pcap: "out.pcap".into(),
//!         truth: "out.truth.ndjson".into(),
//!         seed: None,
//!     },
//! )?;
//! println!("{} steps, {} frames", summary.steps, summary.frames);
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! The scenario file is described in `config/scenarios/README.md`. Its `[station_types]` must be
//! the bounds the daemon replays the capture with; [`Scenario::set_station_types`] takes them
//! from elsewhere (the binary's `--config` reads them from a daemon configuration).
//!
//! Modules: [`scenario`]: the TOML file; `motion`: road-user kinematics; `geometry`: exact
//! measurements (the inverse of `v2xgw-frames`' conventions); `noise` and `report`: bounded
//! noise in raw ETSI units; `messages`: CAM and CPM PDUs; `capture`: C2P records and the pcap;
//! [`truth`]: the ground truth and its NDJSON form.
//!
//! Errors are `anyhow` chains naming the step, station, object or scenario key at fault: they
//! are for a person to read. The truth reader, which other tools use, has a typed error.
#![warn(missing_docs)]

mod capture;
mod geometry;
pub mod load;
mod messages;
mod motion;
mod noise;
mod report;
pub mod scenario;
pub mod truth;
mod writer;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use nalgebra::Vector2;
use v2xgw_codec::header::port;
use v2xgw_codec::{encode, ItsMessage};
use v2xgw_frames::{Geodetic, LocalTangentFrame, ObjectRefPoint, StationBounds, StationType};

use capture::Envelope;
use geometry::{observe, ReportFrame, StationGeometry};
use motion::{state_at, MotionState};
use noise::Noise;
use report::{object_report, self_report, ObjectReport, ObjectSize, ObjectTruth, OwnSize};
use scenario::{CpmVersion, Station};
use truth::{micro, Record, TruthMessage, TruthObject, TruthRoadUser, TruthStep};
use writer::ObjectIds;

pub use scenario::Scenario;

/// What the seed is XORed with for the losses' stream.
const LOSS_STREAM: u64 = 0x6c6f_7373; // "loss"

/// Where [`run`] writes and with which seed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Options {
    /// The capture (pcap, Ethernet/IPv4/UDP to port 7943, C2P records).
    pub pcap: PathBuf,
    /// The ground truth (NDJSON, one line per step).
    pub truth: PathBuf,
    /// Seed of the noise; `None`: the scenario's `seed`.
    pub seed: Option<u64>,
}

/// What [`run`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// The noise seed used.
    pub seed: u64,
    /// Steps simulated (truth lines written).
    pub steps: usize,
    /// Frames written to the capture.
    pub frames: usize,
}

/// Runs `scenario`, then writes its capture and its truth (neither file is created when the
/// simulation fails).
pub fn run(scenario: &Scenario, options: &Options) -> anyhow::Result<Summary> {
    let seed = options.seed.unwrap_or(scenario.scenario.seed);
    let output = simulate(scenario, seed)?;
    let pcap = std::fs::File::create(&options.pcap)
        .with_context(|| format!("creating {}", options.pcap.display()))?;
    let mut pcap = capture::write_capture(std::io::BufWriter::new(pcap), &output.frames)?;
    pcap.flush()
        .with_context(|| format!("writing {}", options.pcap.display()))?;
    let truth = std::fs::File::create(&options.truth)
        .with_context(|| format!("creating {}", options.truth.display()))?;
    truth::write_ndjson(std::io::BufWriter::new(truth), &output.steps)
        .and_then(|mut truth| truth.flush())
        .with_context(|| format!("writing {}", options.truth.display()))?;
    Ok(Summary {
        scenario: scenario.scenario.name.clone(),
        seed,
        steps: output.steps.len(),
        frames: output.frames.len(),
    })
}

/// What a run produces.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Capture frames in time order: (Unix ns, Ethernet frame).
    pub frames: Vec<(u128, Vec<u8>)>,
    /// One truth line per step.
    pub steps: Vec<TruthStep>,
}

/// Unix ms of 2004-01-01T00:00:00Z, the ETSI epoch.
const ETSI_EPOCH_UNIX_MS: u64 = 1_072_915_200_000;
/// Leap seconds between 2004 and now (2005, 2008, 2012, 2015, 2016), ms.
const LEAP_SECONDS_MS: u64 = 5_000;
/// Unix ms of 2017-01-01T00:00:00Z, after the last leap second.
const LAST_LEAP_UNIX_MS: u64 = 1_483_228_800_000;

/// TimestampIts of a Unix time after 2016 (ms since 2004 with the leap seconds).
fn timestamp_its_ms(unix_ms: u64) -> anyhow::Result<u64> {
    anyhow::ensure!(
        unix_ms >= LAST_LEAP_UNIX_MS,
        "start_unix_ms must be in 2017 or later (the leap-second count is fixed at 5)"
    );
    Ok(unix_ms - ETSI_EPOCH_UNIX_MS + LEAP_SECONDS_MS)
}

/// A message kind a station sends and the bounds the daemon applies to it.
fn message_bounds<'s>(
    scenario: &'s Scenario,
    station: &Station,
    cpm: Option<CpmVersion>,
) -> Vec<&'s StationBounds> {
    let own = scenario.bounds(scenario.station_type(station));
    match cpm {
        // A CPM v2 names no station type; only its originating RSU container tells an RSU.
        // Whether the daemon then uses `unknown` or the type from the station's CAMs, noise
        // within the tighter of the two bounds is within either.
        Some(CpmVersion::V2) if !station.is_rsu() => {
            vec![own, scenario.bounds(StationType::Unknown)]
        }
        _ => vec![own],
    }
}

/// Per station: the bounds its self report must respect (every message it appears in).
fn self_bounds<'s>(scenario: &'s Scenario, station: &Station) -> Vec<&'s StationBounds> {
    let mut all = message_bounds(scenario, station, None);
    if station.cpm.is_some() {
        all.extend(message_bounds(scenario, station, station.cpm));
    }
    all
}

fn min_scale(bounds: &[&StationBounds]) -> f64 {
    bounds
        .iter()
        .map(|b| b.confidence_scale)
        .fold(f64::INFINITY, f64::min)
}

/// Whether a message with period `period_ms` (default one step) is due at `t_ms`.
fn due(period_ms: Option<u64>, step_ms: u64, t_ms: u64) -> bool {
    t_ms % period_ms.unwrap_or(step_ms) == 0
}

/// A station's true pose at a step.
fn station_geometry(
    scenario: &Scenario,
    frame: &LocalTangentFrame,
    station: &Station,
    states: &BTreeMap<&str, MotionState>,
) -> anyhow::Result<StationGeometry> {
    match &station.road_user {
        Some(name) => {
            let user = scenario.road_user(name).context("checked road user")?;
            StationGeometry::vehicle(frame, user.class, user.length_m, &states[name.as_str()])
        }
        None => StationGeometry::at(
            frame,
            Vector2::new(
                station.east_m.unwrap_or_default(),
                station.north_m.unwrap_or_default(),
            ),
        ),
    }
}

/// Runs `scenario` with noise seed `seed`.
pub fn simulate(scenario: &Scenario, seed: u64) -> anyhow::Result<Simulation> {
    let o = &scenario.origin;
    let frame = LocalTangentFrame::new(Geodetic::new(
        o.latitude_deg,
        o.longitude_deg,
        o.altitude_m,
    )?)?;
    let mut noise = Noise::new(seed, scenario.noise.bound_fraction);
    // Losses draw from a stream of their own, so that a station's loss leaves every other
    // draw, and so the noise, as without it.
    let mut losses = Noise::new(seed ^ LOSS_STREAM, 1.0);
    let step_ms = scenario.scenario.step_ms;
    let ego_index = scenario.stations.iter().position(|s| s.ego);
    // Per station: object ids by road user (assigned at first report) and 802.11 sequence.
    let mut object_ids: Vec<BTreeMap<String, u16>> = vec![BTreeMap::new(); scenario.stations.len()];
    let mut sequence = vec![0u16; scenario.stations.len()];
    let mut frames: Vec<(u128, Vec<u8>)> = Vec::new();
    let mut steps = Vec::new();

    for step in 0..scenario.steps() {
        let t_ms = step * step_ms;
        let unix_ms = scenario.scenario.start_unix_ms + t_ms;
        let its_ms = timestamp_its_ms(unix_ms)?;
        let states: BTreeMap<&str, MotionState> = scenario
            .road_users
            .iter()
            .map(|u| (u.name.as_str(), state_at(u, t_ms)))
            .collect();
        let geometries = scenario
            .stations
            .iter()
            .map(|s| station_geometry(scenario, &frame, s, &states))
            .collect::<anyhow::Result<Vec<_>>>()?;
        // Every station reports itself once per step, whether it sends or not, so that the
        // draws of one station do not depend on the periods of another.
        let mut reports = Vec::with_capacity(scenario.stations.len());
        for (station, geometry) in scenario.stations.iter().zip(&geometries) {
            let bounds = self_bounds(scenario, station);
            let size = station.road_user.as_ref().and_then(|name| {
                scenario.road_user(name).map(|u| OwnSize {
                    length_m: u.length_m,
                    width_m: u.width_m,
                    size_error_m: bounds
                        .iter()
                        .map(|b| b.size_error_m)
                        .fold(f64::INFINITY, f64::min),
                })
            });
            // A biased receiver reports around where it believes it is.
            let believed = match station.position_bias_m {
                Some([east_m, north_m]) => StationGeometry {
                    reference_enu_m: geometry.reference_enu_m + Vector2::new(east_m, north_m),
                    ..*geometry
                },
                None => *geometry,
            };
            reports.push(
                self_report(
                    &mut noise,
                    &frame,
                    &believed,
                    &station.confidence,
                    size,
                    min_scale(&bounds),
                )
                .with_context(|| format!("step {step}: station `{}`", station.name))?,
            );
        }
        let ego_report = ego_index.map(|i| &reports[i]);

        let mut truth_messages = Vec::new();
        let mut nav_capture_unix_ns = None;
        if let Some(i) = ego_index.filter(|&i| scenario.stations[i].nav) {
            frames.push((
                u128::from(unix_ms) * 1_000_000,
                capture::nav_frame(unix_ms, &reports[i])?,
            ));
            nav_capture_unix_ns = Some(unix_ms * 1_000_000);
        }
        for (index, station) in scenario.stations.iter().enumerate() {
            let geometry = &geometries[index];
            let station_type = scenario.station_type(station);
            let mut messages: Vec<(ItsMessage, u16, Vec<TruthObject>)> = Vec::new();
            let origin = messages::Originator {
                station_id: station.station_id,
                station_type,
                timestamp_its_ms: its_ms,
            };
            if station.cam && due(station.cam_period_ms, step_ms, t_ms) {
                let user = station
                    .road_user
                    .as_deref()
                    .context("checked: CAM senders are vehicles")?;
                messages.push((
                    messages::cam(&origin, &reports[index], &states[user])?,
                    port::CAM,
                    Vec::new(),
                ));
            }
            if let Some(version) = station
                .cpm
                .filter(|_| due(station.cpm_period_ms, step_ms, t_ms))
            {
                let scale = min_scale(&message_bounds(scenario, station, Some(version)));
                let report_frame = match version {
                    CpmVersion::V1 if !station.is_rsu() => ReportFrame::Body,
                    _ => ReportFrame::EastNorth,
                };
                // Objects are measured a while before generation (never before step 0), from
                // where the station is at generation.
                let writes = &station.writes;
                let age_ms = writes.measured_before_ms.min(t_ms);
                let measurement_delta_ms = writes.measurement_delta_ms(age_ms)?;
                let mut objects: Vec<ObjectReport> = Vec::new();
                let mut truth_objects = Vec::new();
                for name in &station.perceives {
                    let user = scenario
                        .road_user(name)
                        .context("checked perceived road user")?;
                    let state = &state_at(user, t_ms - age_ms);
                    let distance_m = (Vector2::new(state.east_m, state.north_m)
                        - geometry.reference_enu_m)
                        .norm();
                    if station
                        .sensor_range_m
                        .is_some_and(|range| distance_m > range)
                    {
                        continue;
                    }
                    let ids = &mut object_ids[index];
                    let next = u16::try_from(ids.len() + 1)?;
                    let own_id = match writes.object_ids {
                        ObjectIds::Sequential => None,
                        ObjectIds::StationIds => scenario
                            .stations
                            .iter()
                            .find(|s| s.road_user.as_deref() == Some(name.as_str()))
                            .map(|s| u16::try_from(s.station_id))
                            .transpose()
                            .context("a station id as an object id (at most 65535)")?,
                    };
                    let object_id = *ids.entry(name.clone()).or_insert(own_id.unwrap_or(next));
                    let literal = observe(geometry, report_frame, state);
                    let (exact, reference_point) = match version {
                        CpmVersion::V1 => writes.write_v1(
                            &literal,
                            geometry,
                            report_frame == ReportFrame::Body,
                            user.length_m,
                        ),
                        CpmVersion::V2 => (literal, ObjectRefPoint::Mid),
                    };
                    let truth = ObjectTruth {
                        object_id,
                        class: user.class,
                        exact,
                        reference_point,
                        measurement_delta_ms,
                        size: ObjectSize {
                            length_m: user.length_m,
                            width_m: user.width_m,
                        },
                    };
                    objects.push(
                        object_report(&mut noise, &station.confidence, version, scale, &truth)
                            .with_context(|| {
                                format!("step {step}: station `{}` object `{name}`", station.name)
                            })?,
                    );
                    truth_objects.push(TruthObject {
                        object_id,
                        road_user: name.clone(),
                    });
                }
                let message = match version {
                    CpmVersion::V1 => {
                        messages::cpm_v1(&origin, &reports[index], &objects, writes.dimensions)?
                    }
                    CpmVersion::V2 => messages::cpm_v2(&origin, &reports[index], &objects)?,
                };
                messages.push((message, port::CPM, truth_objects));
            }
            let record = if station.ego {
                Record::DsrcTx
            } else {
                Record::DsrcRx
            };
            let rssi_dbm = match ego_index {
                Some(e) => {
                    let d = (geometries[e].reference_enu_m - geometry.reference_enu_m).norm();
                    (-45.0 - (0.5 * d).round()).clamp(-95.0, -30.0) as i8
                }
                None => -60,
            };
            for (offset_ms, (message, btp_port, objects)) in (0u64..).zip(messages) {
                if station
                    .loss_share
                    .is_some_and(|share| losses.unit() < share)
                {
                    sequence[index] = (sequence[index] + 1) % 4096;
                    continue;
                }
                let capture_unix_ms = unix_ms + station.latency_ms + offset_ms;
                let pdu = encode(&message)
                    .with_context(|| format!("step {step}: encoding {}'s message", station.name))?;
                let envelope = Envelope {
                    record,
                    capture_unix_ms,
                    station_id: station.station_id,
                    station_type,
                    timestamp_its_ms: its_ms,
                    sender: &reports[index],
                    ego: ego_report,
                    rssi_dbm,
                    sequence_number: sequence[index],
                    btp_port,
                };
                sequence[index] = (sequence[index] + 1) % 4096;
                frames.push((
                    u128::from(capture_unix_ms) * 1_000_000,
                    capture::message_frame(&envelope, &pdu)?,
                ));
                truth_messages.push(TruthMessage {
                    station_id: station.station_id,
                    message: message.message_type(),
                    record,
                    capture_unix_ns: capture_unix_ms * 1_000_000,
                    objects,
                });
            }
        }
        truth_messages.sort_by_key(|m| m.capture_unix_ns);
        steps.push(TruthStep {
            step,
            time_unix_ns: unix_ms * 1_000_000,
            timestamp_its_ms: its_ms,
            nav_capture_unix_ns,
            road_users: scenario
                .road_users
                .iter()
                .map(|u| {
                    let s = &states[u.name.as_str()];
                    TruthRoadUser {
                        name: u.name.clone(),
                        station_id: scenario
                            .stations
                            .iter()
                            .find(|st| st.road_user.as_deref() == Some(u.name.as_str()))
                            .map(|st| st.station_id),
                        class: u.class,
                        east_m: micro(s.east_m),
                        north_m: micro(s.north_m),
                        speed_mps: micro(s.speed_mps),
                        heading_deg: micro(s.heading_deg),
                        length_m: u.length_m,
                        width_m: u.width_m,
                    }
                })
                .collect(),
            messages: truth_messages,
        });
    }
    // Stable: frames of one instant keep the order they were made in.
    frames.sort_by_key(|(time_ns, _)| *time_ns);
    Ok(Simulation { frames, steps })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamp_its_adds_five_leap_seconds_to_the_2004_epoch() {
        // 2026-06-15T10:00:00Z.
        assert_eq!(
            timestamp_its_ms(1_781_517_600_000).unwrap(),
            708_602_405_000
        );
        // The standard's example is before 2017 and so refused here.
        assert!(timestamp_its_ms(1_167_609_600_000).is_err());
    }

    #[test]
    fn periods_are_counted_from_step_zero() {
        assert!(due(None, 100, 300));
        assert!(due(Some(1000), 100, 2000));
        assert!(!due(Some(1000), 100, 2100));
    }
}
