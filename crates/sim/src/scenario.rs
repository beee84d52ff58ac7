//! The scenario file (TOML): time line, origin, road users and their motion, the stations
//! that send CAMs and CPMs, what each perceives, the confidences they report and the bounds
//! the daemon derives from them. Every table denies unknown keys; [`Scenario::check`] adds
//! the rules serde cannot express.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use anyhow::{bail, ensure, Context};
use serde::Deserialize;
use v2xgw_frames::{StationBounds, StationType};

use crate::writer::WriterStyle;

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// `[scenario]`: name, time line and seed.
    pub scenario: Timeline,
    /// `[origin]`: the geodetic origin of the local ENU frame the truth is given in.
    pub origin: FrameOrigin,
    /// `[noise]`: how close to its bound a drawn error may come.
    pub noise: NoiseSettings,
    /// `[station_types.<name>]`: the daemon's hard-bound settings per sender type (the same
    /// table as `station_types` in the daemon's configuration); `default` is required.
    pub station_types: BTreeMap<String, StationBounds>,
    /// `[[road_users]]`: everything that moves or stands on the road.
    pub road_users: Vec<RoadUser>,
    /// `[[stations]]`: the ITS stations that send messages.
    pub stations: Vec<Station>,
}

/// `[scenario]`: name and time line.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timeline {
    /// Name, for messages.
    pub name: String,
    /// Length of the run, s; the last step starts before it.
    pub duration_s: f64,
    /// Time between steps (truth samples and message generation), ms.
    pub step_ms: u64,
    /// Time of step 0, Unix milliseconds (UTC, no leap seconds).
    pub start_unix_ms: u64,
    /// Seed of the noise generator when `--seed` is not given.
    pub seed: u64,
}

/// `[origin]`: the ENU frame's origin.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameOrigin {
    /// WGS84 latitude, deg.
    pub latitude_deg: f64,
    /// WGS84 longitude, deg.
    pub longitude_deg: f64,
    /// Height above the WGS84 ellipsoid, m; the road surface lies in the tangent plane here.
    pub altitude_m: f64,
}

/// `[noise]`: the noise model's one knob.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSettings {
    /// Every error (after rounding to the wire unit) stays within this fraction of its hard
    /// bound (0 < f <= 1), so that rounding in the daemon's arithmetic cannot move a true
    /// state onto or past a strip's edge.
    pub bound_fraction: f64,
}

/// `[[road_users]]`: one road user and its motion.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadUser {
    /// Unique name (`ev`, `pedestrian`, ...).
    pub name: String,
    /// What it is (a frames station type name: `heavy_truck`, `passenger_car`, `pedestrian`).
    pub class: StationType,
    /// Box length along the heading, m.
    pub length_m: f64,
    /// Box width, m.
    pub width_m: f64,
    /// Box centre at step 0, m east of the origin.
    pub east_m: f64,
    /// Box centre at step 0, m north of the origin.
    pub north_m: f64,
    /// Heading at step 0, deg clockwise from north (the box points this way too).
    pub heading_deg: f64,
    /// Speed at step 0, m/s (>= 0).
    pub speed_mps: f64,
    /// `[[road_users.motion]]`: segments of constant acceleration and heading rate, in order;
    /// after the last one the road user keeps its speed and heading.
    #[serde(default)]
    pub motion: Vec<Segment>,
}

/// A motion segment: constant longitudinal acceleration and heading rate for a while.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// How long it lasts, s (a whole number of milliseconds).
    pub duration_s: f64,
    /// Longitudinal acceleration, m/s^2 (the speed stops at 0, it never turns negative).
    #[serde(default)]
    pub acceleration_mps2: f64,
    /// Rate of change of the heading, deg/s, clockwise positive like the heading.
    #[serde(default)]
    pub heading_rate_degps: f64,
}

/// Which CPM a station sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CpmVersion {
    /// TR 103 562 V2.1.1 (the paper's CPM): objects from the sender's reference point, in its
    /// body frame (vehicle) or east/north (RSU).
    V1,
    /// TS 103 324 V2.1.1: object box centres east/north of the reference position.
    V2,
}

/// A closed range `[lo, hi]` a reported 95 % confidence is drawn from, per message.
pub type ConfidenceRange = [f64; 2];

/// `[stations.confidence]`: the 95 % confidences a station reports, each drawn uniformly from
/// its range for every message (self report: once per step).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Confidences {
    /// Semi-major axis of the position confidence ellipse, m.
    pub position_semi_major_m: ConfidenceRange,
    /// Semi-minor axis, m (never above the semi-major axis drawn).
    pub position_semi_minor_m: ConfidenceRange,
    /// Orientation of the semi-major axis, deg clockwise from north.
    pub position_orientation_deg: ConfidenceRange,
    /// Heading confidence, deg (vehicles).
    pub heading_deg: Option<ConfidenceRange>,
    /// Speed confidence, m/s (vehicles).
    pub speed_mps: Option<ConfidenceRange>,
    /// Perceived-object position confidence per axis, m (CPM senders).
    pub object_distance_m: Option<ConfidenceRange>,
    /// Perceived-object velocity confidence per component, m/s (CPM senders).
    pub object_speed_mps: Option<ConfidenceRange>,
    /// Perceived-object yaw confidence, deg (CPM senders).
    pub object_yaw_deg: Option<ConfidenceRange>,
    /// Perceived-object length and width confidence, m (CPM senders).
    pub object_dimension_m: Option<ConfidenceRange>,
}

/// `[[stations]]`: an ITS station.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Station {
    /// Unique name.
    pub name: String,
    /// ETSI StationID.
    pub station_id: u32,
    /// The road user the station rides on (vehicles); its class is the station type. Absent
    /// for a road-side unit.
    pub road_user: Option<String>,
    /// Road-side unit position, m east of the origin.
    pub east_m: Option<f64>,
    /// Road-side unit position, m north of the origin.
    pub north_m: Option<f64>,
    /// The ego: its CAMs and CPMs are C2P DSRC TX records, the others' DSRC RX records carry
    /// its fix, and it may send NAV records.
    #[serde(default)]
    pub ego: bool,
    /// Send a C2P NAV record of the ego's fix every step (ego only).
    #[serde(default)]
    pub nav: bool,
    /// Send CAMs (vehicles only).
    #[serde(default)]
    pub cam: bool,
    /// CAM period, ms (a multiple of the step; default one step).
    pub cam_period_ms: Option<u64>,
    /// Send CPMs of this version.
    pub cpm: Option<CpmVersion>,
    /// CPM period, ms (a multiple of the step; default one step).
    pub cpm_period_ms: Option<u64>,
    /// Time from generation to the capture at the ego's OBU, ms.
    pub latency_ms: u64,
    /// Road users the station's sensors report (visibility is scripted, not ray-cast).
    #[serde(default)]
    pub perceives: Vec<String>,
    /// Objects further than this from the station's reference point are not reported, m.
    pub sensor_range_m: Option<f64>,
    /// `[stations.confidence]`: the confidences it reports.
    pub confidence: Confidences,
    /// `[stations.writes]`: how it fills the CPM fields implementations write differently
    /// (optional: the literal readings, objects measured at generation).
    #[serde(default)]
    pub writes: WriterStyle,
    /// A positioning error the station does not know of, m east and north: its reported
    /// reference position (CAM, CPM, GN) is off by this besides the noise, beyond its
    /// confidence when larger than it. For testing how the daemon takes a faulty sender.
    pub position_bias_m: Option<[f64; 2]>,
    /// Share of its messages lost on the air (0 <= share < 1; NAV records are never lost):
    /// a lost message is neither captured nor in the truth.
    pub loss_share: Option<f64>,
}

impl Station {
    /// Whether this is a road-side unit (no road user).
    pub fn is_rsu(&self) -> bool {
        self.road_user.is_none()
    }
}

impl Scenario {
    /// Reads, parses and checks the scenario file at `path`.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {name}"))?;
        Self::parse(&name, &text)
    }

    /// Parses a scenario file's text and checks it; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> anyhow::Result<Self> {
        let scenario: Scenario = toml::from_str(text).with_context(|| format!("parsing {file}"))?;
        scenario
            .check()
            .with_context(|| format!("checking {file}"))?;
        Ok(scenario)
    }

    /// Number of steps: `duration_s / step_ms`, rounded down.
    pub fn steps(&self) -> u64 {
        let duration_ms = (self.scenario.duration_s * 1000.0).round() as u64;
        duration_ms / self.scenario.step_ms
    }

    /// The road user called `name`.
    pub fn road_user(&self, name: &str) -> Option<&RoadUser> {
        self.road_users.iter().find(|u| u.name == name)
    }

    /// A station's type: its road user's class, or road-side unit.
    pub fn station_type(&self, station: &Station) -> StationType {
        station
            .road_user
            .as_deref()
            .and_then(|name| self.road_user(name))
            .map_or(StationType::RoadSideUnit, |u| u.class)
    }

    /// The bounds that apply to `station_type`: its own table, else `default`.
    pub fn bounds(&self, station_type: StationType) -> &StationBounds {
        self.station_types
            .get(station_type.name())
            .or_else(|| self.station_types.get("default"))
            .expect("check() requires [station_types.default]")
    }

    /// Replaces `[station_types]` (e.g. with a daemon configuration's) and checks the result.
    pub fn set_station_types(
        &mut self,
        station_types: BTreeMap<String, StationBounds>,
    ) -> anyhow::Result<()> {
        self.station_types = station_types;
        self.check()
    }

    /// Checks what serde cannot: ranges, names and references, one ego, periods.
    pub fn check(&self) -> anyhow::Result<()> {
        let t = &self.scenario;
        ensure!(
            t.step_ms > 0 && t.duration_s.is_finite() && t.duration_s > 0.0,
            "[scenario]: step_ms and duration_s must be > 0"
        );
        ensure!(
            self.steps() > 0,
            "[scenario]: duration_s is shorter than a step"
        );
        let o = &self.origin;
        ensure!(
            o.latitude_deg.abs() <= 89.0 && o.longitude_deg.abs() <= 180.0,
            "[origin]: latitude must be within 89 deg of the equator, longitude within 180"
        );
        let f = self.noise.bound_fraction;
        ensure!(
            f > 0.0 && f <= 1.0,
            "[noise]: bound_fraction {f} is not in (0, 1]"
        );
        ensure!(
            self.station_types.contains_key("default"),
            "[station_types.default] is required"
        );
        for (name, bounds) in &self.station_types {
            ensure!(
                name == "default" || StationType::from_name(name).is_some(),
                "[station_types.{name}]: not a station type"
            );
            bounds
                .validate()
                .map_err(|e| anyhow::anyhow!("[station_types.{name}]: {e}"))?;
            ensure!(
                bounds.confidence_scale >= 1.0,
                "[station_types.{name}]: confidence_scale below 1 would shrink a 95 % confidence"
            );
        }
        let mut names = BTreeSet::new();
        for user in &self.road_users {
            ensure!(
                names.insert(user.name.as_str()),
                "road user `{}` is defined twice",
                user.name
            );
            check_road_user(user)?;
        }
        let mut station_names = BTreeSet::new();
        let mut ids = BTreeSet::new();
        let mut egos = 0;
        for station in &self.stations {
            ensure!(
                station_names.insert(station.name.as_str()),
                "station `{}` is defined twice",
                station.name
            );
            ensure!(
                ids.insert(station.station_id),
                "station id {} is used twice",
                station.station_id
            );
            egos += usize::from(station.ego);
            self.check_station(station)?;
        }
        ensure!(egos <= 1, "more than one station has ego = true");
        Ok(())
    }

    fn check_station(&self, s: &Station) -> anyhow::Result<()> {
        let at = format!("station `{}`", s.name);
        match (&s.road_user, s.east_m, s.north_m) {
            (Some(user), None, None) => {
                ensure!(
                    self.road_user(user).is_some(),
                    "{at}: road user `{user}` is not defined"
                );
            }
            (None, Some(e), Some(n)) => {
                ensure!(e.is_finite() && n.is_finite(), "{at}: position not finite");
                ensure!(!s.cam, "{at}: CAMs of road-side units are not simulated");
            }
            _ => bail!("{at}: give either road_user (a vehicle) or east_m and north_m (an RSU)"),
        }
        ensure!(!s.nav || s.ego, "{at}: nav = true needs ego = true");
        for period in [s.cam_period_ms, s.cpm_period_ms].into_iter().flatten() {
            ensure!(
                period > 0 && period % self.scenario.step_ms == 0,
                "{at}: period {period} ms is not a multiple of the step"
            );
        }
        let c = &s.confidence;
        let mut ranges = vec![
            ("position_semi_major_m", Some(c.position_semi_major_m)),
            ("position_semi_minor_m", Some(c.position_semi_minor_m)),
            ("position_orientation_deg", Some(c.position_orientation_deg)),
        ];
        if !s.is_rsu() {
            ranges.push(("heading_deg", c.heading_deg));
            ranges.push(("speed_mps", c.speed_mps));
        }
        if s.cpm.is_some() {
            ranges.push(("object_distance_m", c.object_distance_m));
            ranges.push(("object_speed_mps", c.object_speed_mps));
            ranges.push(("object_yaw_deg", c.object_yaw_deg));
            ranges.push(("object_dimension_m", c.object_dimension_m));
        }
        for (key, range) in ranges {
            let [lo, hi] = range.with_context(|| format!("{at}: confidence.{key} is required"))?;
            ensure!(
                lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi,
                "{at}: confidence.{key} = [{lo}, {hi}] is not a range of numbers >= 0"
            );
        }
        ensure!(
            c.position_orientation_deg[1] < 360.0,
            "{at}: confidence.position_orientation_deg must stay below 360"
        );
        for name in &s.perceives {
            ensure!(
                self.road_user(name).is_some(),
                "{at}: perceives `{name}`, which is not a road user"
            );
            ensure!(
                s.road_user.as_deref() != Some(name.as_str()),
                "{at}: perceives itself"
            );
        }
        ensure!(
            s.perceives.is_empty() || s.cpm.is_some(),
            "{at}: perceives road users but sends no CPM"
        );
        if let Some(range) = s.sensor_range_m {
            ensure!(range > 0.0, "{at}: sensor_range_m must be > 0");
        }
        if let Some(bias) = s.position_bias_m {
            ensure!(
                bias.iter().all(|b| b.is_finite()),
                "{at}: position_bias_m is not finite"
            );
        }
        if let Some(share) = s.loss_share {
            ensure!(
                (0.0..1.0).contains(&share),
                "{at}: loss_share must be >= 0 and < 1"
            );
        }
        ensure!(
            s.writes.measured_before_ms <= 1000,
            "{at}: writes.measured_before_ms must be <= 1000"
        );
        Ok(())
    }
}

fn check_road_user(u: &RoadUser) -> anyhow::Result<()> {
    let at = format!("road user `{}`", u.name);
    for (key, value) in [
        ("length_m", u.length_m),
        ("width_m", u.width_m),
        ("east_m", u.east_m),
        ("north_m", u.north_m),
        ("heading_deg", u.heading_deg),
        ("speed_mps", u.speed_mps),
    ] {
        ensure!(value.is_finite(), "{at}: {key} is not finite");
    }
    ensure!(
        u.length_m > 0.0 && u.width_m > 0.0,
        "{at}: length_m and width_m must be > 0"
    );
    ensure!(u.speed_mps >= 0.0, "{at}: speed_mps must be >= 0");
    ensure!(
        !u.class.is_rsu(),
        "{at}: a road-side unit is a station with a position, not a road user"
    );
    for (i, segment) in u.motion.iter().enumerate() {
        let ms = segment.duration_s * 1000.0;
        ensure!(
            ms.is_finite() && ms > 0.0 && (ms - ms.round()).abs() < 1e-6,
            "{at}: motion[{i}].duration_s must be a positive whole number of ms"
        );
        ensure!(
            segment.acceleration_mps2.is_finite() && segment.heading_rate_degps.is_finite(),
            "{at}: motion[{i}] has a non-finite rate"
        );
    }
    Ok(())
}
