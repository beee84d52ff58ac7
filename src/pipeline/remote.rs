//! Fused road users of other gateways (the MQTT downlink, `docs/mqtt-fused.schema.json`):
//! checked, moved from the sender's ENU frame into this one, and fed to the tracks as one
//! more source, keyed (the client's configured station id, the remote fused id).
//!
//! A remote road user's state set is a zonotope in the sender's tangent plane. The affine map
//! between the two frames is exact; the set's distance off the sender's plane (at most the
//! station type's `vertical_offset_m`) adds one generator through the tilt between the planes.
//! The observation keeps the tightest parallelogram of the moved position set's facet slabs,
//! its speed interval, its heading interval (turned by the frames' relative rotation) and its
//! footprint bounds, each containing what the remote set contains.

use nalgebra::{DVector, Matrix2, Vector2, Vector3};
use serde::Deserialize;
use v2xgw_estimator::TrackKey;
use v2xgw_frames::{
    yaw_rad_from_heading_deg, Fallbacks, Footprint, Geodetic, HeadingInterval, LengthInterval,
    LocalTangentFrame, Observation, Strip,
};

use tracing::warn;

use super::clock::its_ms_from_unix_ns;
use super::tracks::Report;
use super::Pipeline;
use crate::outputs::mqtt::message::FUSED_MESSAGE_TYPE;

/// Most generators a remote state set may have.
const MAX_GENERATORS: usize = 256;

/// Added to every strip's bound (m, or m/s for speed): a corner of the remote set lies on
/// its strips' edges, where the rounding of the frame change must not put it outside.
const ROUNDING_MARGIN: f64 = 1e-6;

/// Why a downlink message was not used.
#[derive(Debug, Clone, PartialEq)]
pub enum DownlinkRejection {
    /// Not JSON.
    Malformed,
    /// JSON, but not the fused envelope (a missing or mistyped field, a set of the wrong
    /// shape, a number out of range).
    Schema(String),
    /// This gateway's own message, read back.
    Own,
    /// From a client id the configuration does not list.
    UnlistedClient,
    /// Built (at least partly) from another gateway's downlink: only first-hand perception
    /// travels, so that gateways reading each other do not keep each other's road users
    /// alive.
    SecondHand,
    /// Older than `stale_after_ms` by this gateway's clock.
    Stale,
    /// Later than `future_tolerance_ms` ahead of this gateway's clock.
    Future,
    /// No ENU origin or no clock yet.
    NotReady,
    /// The track refused it (out of order, table full, estimator error).
    Track(&'static str),
    /// The daemon's queue was full.
    QueueFull,
}

impl DownlinkRejection {
    /// The counter label.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Malformed => "malformed",
            Self::Schema(_) => "schema",
            Self::Own => "own",
            Self::UnlistedClient => "unlisted_client",
            Self::SecondHand => "second_hand",
            Self::Stale => "stale",
            Self::Future => "future",
            Self::NotReady => "not_ready",
            Self::Track(reason) => reason,
            Self::QueueFull => "queue_full",
        }
    }
}

/// The envelope, as far as it is read.
#[derive(Debug, Deserialize)]
struct Envelope {
    message_type: String,
    source_uuid: String,
    origin: Geodetic,
    message: RemoteObject,
}

/// A remote fused road user, as far as it is read.
#[derive(Debug, Deserialize)]
struct RemoteObject {
    fused_id: u64,
    class: String,
    time_its_ms: f64,
    state_enu: RemoteSet,
    heading_deg: f64,
    heading_half_width_deg: f64,
    length_bounds_m: [f64; 2],
    width_bounds_m: [f64; 2],
    sources: Vec<RemoteSource>,
}

#[derive(Debug, Deserialize)]
struct RemoteSet {
    centre: Vec<f64>,
    generators: Vec<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct RemoteSource {
    #[serde(default)]
    remote: bool,
}

fn schema(what: impl Into<String>) -> DownlinkRejection {
    DownlinkRejection::Schema(what.into())
}

impl RemoteObject {
    /// The shape and range checks serde cannot make.
    fn check(&self) -> Result<(), DownlinkRejection> {
        let set = &self.state_enu;
        if set.centre.len() != 3 || set.generators.iter().any(|g| g.len() != 3) {
            return Err(schema("state_enu is not a set of [east, north, speed]"));
        }
        if set.generators.len() > MAX_GENERATORS {
            return Err(schema("state_enu has too many generators"));
        }
        let numbers = set
            .centre
            .iter()
            .chain(set.generators.iter().flatten())
            .chain(&self.length_bounds_m)
            .chain(&self.width_bounds_m)
            .chain([
                &self.time_its_ms,
                &self.heading_deg,
                &self.heading_half_width_deg,
            ]);
        if numbers.clone().any(|v| !v.is_finite()) {
            return Err(schema("a number is not finite"));
        }
        let bounds_ok = |[lo, hi]: [f64; 2]| lo >= 0.0 && lo <= hi;
        if !bounds_ok(self.length_bounds_m) || !bounds_ok(self.width_bounds_m) {
            return Err(schema("length or width bounds are not 0 <= lo <= hi"));
        }
        if !(0.0..360.0).contains(&self.heading_deg)
            || !(0.0..=180.0).contains(&self.heading_half_width_deg)
        {
            return Err(schema("heading out of range"));
        }
        if self.sources.is_empty() {
            return Err(schema("no sources"));
        }
        Ok(())
    }
}

/// The affine map `x_to = m x_from + b` between two local ENU frames.
struct FrameMap {
    m: nalgebra::Matrix3<f64>,
    b: Vector3<f64>,
}

impl FrameMap {
    fn between(from: &LocalTangentFrame, to: &LocalTangentFrame) -> Self {
        let image = |x: Vector3<f64>| to.enu_from_ecef(&from.ecef_from_enu(&x));
        let b = image(Vector3::zeros());
        let m = nalgebra::Matrix3::from_columns(&[
            image(Vector3::x()) - b,
            image(Vector3::y()) - b,
            image(Vector3::z()) - b,
        ]);
        Self { m, b }
    }
}

/// The bound `r` of the position strip `|n . (p - c)| <= r` along the unit normal `n` that
/// holds the set of `generators`.
fn strip_radius(n: &Vector2<f64>, generators: &[Vector2<f64>]) -> f64 {
    generators.iter().map(|g| n.dot(g).abs()).sum::<f64>() + ROUNDING_MARGIN
}

/// The observation of `object` (in `from`'s frame) in `to`'s frame.
fn observation(
    object: &RemoteObject,
    from: &LocalTangentFrame,
    to: &LocalTangentFrame,
    vertical_offset_m: f64,
) -> Result<Observation, DownlinkRejection> {
    let map = FrameMap::between(from, to);
    let m2: Matrix2<f64> = map.m.fixed_view::<2, 2>(0, 0).into();
    let set = &object.state_enu;
    let centre = m2 * Vector2::new(set.centre[0], set.centre[1]) + map.b.xy();
    // The moved generators and the height off the sender's plane, through the tilt between
    // the planes; a zero one (no tilt between frames of one origin) has no facet.
    let generators: Vec<Vector2<f64>> = set
        .generators
        .iter()
        .map(|g| m2 * Vector2::new(g[0], g[1]))
        .chain([map.m.fixed_view::<2, 1>(0, 2) * vertical_offset_m])
        .filter(|g| g.norm() > 0.0)
        .collect();
    // Candidate directions: the facet normals of the moved set, and the axes.
    let mut normals: Vec<Vector2<f64>> = generators
        .iter()
        .map(|g| Vector2::new(-g.y, g.x).normalize())
        .collect();
    normals.extend([Vector2::x(), Vector2::y()]);
    let radii: Vec<f64> = normals
        .iter()
        .map(|n| strip_radius(n, &generators))
        .collect();
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..normals.len() {
        for j in i + 1..normals.len() {
            let sin = normals[i].perp(&normals[j]).abs();
            if sin < 1e-3 {
                continue;
            }
            let area = radii[i] * radii[j] / sin;
            if best.is_none_or(|(a, _, _)| area < a) {
                best = Some((area, i, j));
            }
        }
    }
    let (_, i, j) = best.ok_or_else(|| schema("degenerate state set"))?;
    let strip = |k: usize| {
        let n = normals[k];
        Strip::new(
            DVector::from_column_slice(&[n.x, n.y, 0.0]),
            n.dot(&centre),
            radii[k],
        )
    };
    let speed_radius: f64 = set.generators.iter().map(|g| g[2].abs()).sum();
    let speed = Strip::new(
        DVector::from_column_slice(&[0.0, 0.0, 1.0]),
        set.centre[2],
        speed_radius + ROUNDING_MARGIN,
    );
    let invalid = |e: v2xgw_estimator::EstimatorError| schema(e.to_string());
    let strips = [
        strip(i).map_err(invalid)?,
        strip(j).map_err(invalid)?,
        speed.map_err(invalid)?,
    ];
    let heading = if object.heading_half_width_deg >= 180.0 {
        HeadingInterval::unknown()
    } else {
        // The sender's east and north axes as this frame sees them; their angles bound the
        // rotation of any direction (the map is a rotation up to a skew of ~1e-9).
        let east = m2.column(0);
        let north = m2.column(1);
        let turn = east.y.atan2(east.x);
        let skew = (north.y.atan2(north.x) - turn - std::f64::consts::FRAC_PI_2).abs();
        HeadingInterval::new(
            yaw_rad_from_heading_deg(object.heading_deg) + turn,
            object.heading_half_width_deg.to_radians() + skew + 1e-9,
        )
        .map_err(invalid)?
    };
    let interval = |[lo_m, hi_m]: [f64; 2]| LengthInterval { lo_m, hi_m };
    Ok(Observation {
        strips,
        heading,
        footprint: Footprint {
            length: interval(object.length_bounds_m),
            width: interval(object.width_bounds_m),
        },
        time_offset_s: 0.0,
        fallbacks: Fallbacks::default(),
    })
}

impl Pipeline {
    /// Takes one downlink message: its road user updates the track (client, fused id), or
    /// the reason it did not is returned, and logged at WARN (at most once per reason
    /// every 10 s of the clock) unless it is the gateway's own message.
    pub fn ingest_remote(&mut self, payload: &[u8]) -> Result<(), DownlinkRejection> {
        let outcome = self.track_remote(payload);
        if let Err(rejection) = &outcome {
            let now_ms = self.clock_unix_ns.map_or(0.0, its_ms_from_unix_ns);
            let reason = format!("downlink/{}", rejection.label());
            let logged = *rejection != DownlinkRejection::Own;
            if let Some(since) = self.rejection_log.allow(&reason, now_ms).filter(|_| logged) {
                warn!(
                    reason = reason.as_str(),
                    detail = ?rejection,
                    since_last_line = since,
                    "downlink message not used"
                );
            }
        }
        outcome
    }

    fn track_remote(&mut self, payload: &[u8]) -> Result<(), DownlinkRejection> {
        let Some(downlink) = &self.settings.downlink else {
            return Err(DownlinkRejection::NotReady);
        };
        let envelope: Envelope = serde_json::from_slice(payload).map_err(|e| {
            if e.is_data() {
                schema(e.to_string())
            } else {
                DownlinkRejection::Malformed
            }
        })?;
        if envelope.message_type != FUSED_MESSAGE_TYPE {
            return Err(schema(format!("message_type `{}`", envelope.message_type)));
        }
        if envelope.source_uuid == downlink.own_client_id {
            return Err(DownlinkRejection::Own);
        }
        let station_id = *downlink
            .clients
            .get(&envelope.source_uuid)
            .ok_or(DownlinkRejection::UnlistedClient)?;
        let object = envelope.message;
        object.check()?;
        if object.sources.iter().any(|s| s.remote) {
            return Err(DownlinkRejection::SecondHand);
        }
        let origin = Geodetic::new(
            envelope.origin.lat_deg,
            envelope.origin.lon_deg,
            envelope.origin.alt_m,
        )
        .and_then(LocalTangentFrame::new)
        .map_err(|e| schema(format!("origin: {e}")))?;
        let (Some(frame), Some(clock)) = (self.frame, self.clock_unix_ns) else {
            return Err(DownlinkRejection::NotReady);
        };
        let now_ms = its_ms_from_unix_ns(clock);
        if object.time_its_ms > now_ms + self.settings.future_tolerance_ms as f64 {
            return Err(DownlinkRejection::Future);
        }
        if now_ms - object.time_its_ms > self.settings.stale_after_ms {
            return Err(DownlinkRejection::Stale);
        }
        let observation = observation(&object, &origin, &frame, downlink.vertical_offset_m)?;
        let report = Report {
            config: self.settings.track_config(&object.class),
            class: object.class,
            sender_type: downlink.station_type,
            observation: &observation,
            time_s: object.time_its_ms / 1000.0,
            received_ms: now_ms,
        };
        let key = TrackKey {
            source: u64::from(station_id),
            object: object.fused_id,
        };
        self.tracks
            .update(key, report, self.settings.max_objects)
            .map_err(|e| DownlinkRejection::Track(e.as_str()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(lat: f64, lon: f64, alt: f64) -> LocalTangentFrame {
        LocalTangentFrame::new(Geodetic::new(lat, lon, alt).unwrap()).unwrap()
    }

    fn object(generators: Vec<Vec<f64>>) -> RemoteObject {
        RemoteObject {
            fused_id: 3,
            class: "pedestrian".into(),
            time_its_ms: 1000.0,
            state_enu: RemoteSet {
                centre: vec![120.0, -40.0, 1.5],
                generators,
            },
            heading_deg: 350.0,
            heading_half_width_deg: 15.0,
            length_bounds_m: [0.2, 0.8],
            width_bounds_m: [0.2, 0.9],
            sources: vec![RemoteSource { remote: false }],
        }
    }

    /// Every corner of the remote set, at any height within the bound off the sender's
    /// plane, lies in the observation once moved into the other frame; and the heading and
    /// footprint carry over.
    #[test]
    fn the_moved_observation_contains_the_remote_set() {
        let from = frame(59.17, 17.63, 30.0);
        let to = frame(59.19, 17.60, 12.0); // about 2.8 km away
        let generators = vec![
            vec![2.0, 0.5, 0.1],
            vec![-0.4, 1.5, 0.0],
            vec![0.7, -0.7, 0.3],
            vec![0.0, 0.0, 0.5],
        ];
        let remote = object(generators.clone());
        let vertical_m = 10.0;
        let observed = observation(&remote, &from, &to, vertical_m).unwrap();
        let mut corners = 0;
        for signs in 0..(1 << generators.len()) {
            let mut x = Vector3::new(120.0, -40.0, 1.5);
            for (k, g) in generators.iter().enumerate() {
                let s = if signs >> k & 1 == 1 { 1.0 } else { -1.0 };
                x += s * Vector3::new(g[0], g[1], g[2]);
            }
            for up in [-vertical_m, 0.0, vertical_m] {
                let moved = to.enu_from_ecef(&from.ecef_from_enu(&Vector3::new(x.x, x.y, up)));
                let state = Vector3::new(moved.x, moved.y, x.z);
                assert!(
                    observed.contains(&state),
                    "corner {signs} at {up} m: {state}"
                );
                corners += 1;
            }
        }
        assert_eq!(corners, 48);
        // The parallelogram is no looser than twice the set's bounding box.
        let box_area = 4.0 * (2.0 + 0.4 + 0.7) * (0.5 + 1.5 + 0.7);
        let [a, b, _] = &observed.strips;
        let (ha, hb) = (a.h(), b.h());
        let sin = (ha[0] * hb[1] - ha[1] * hb[0]).abs();
        assert!(4.0 * a.r() * b.r() / sin <= 2.0 * box_area);
        let yaw_to = observed.heading.theta();
        let expected = yaw_rad_from_heading_deg(350.0);
        assert!((yaw_to - expected).abs() < 1e-3, "{yaw_to} vs {expected}");
        assert_eq!(observed.footprint.width.hi_m, 0.9);
    }

    /// A pipeline of the example configuration that reads `gateway-a`'s downlink, fed the
    /// crossing's first two seconds, and the JSON of one of its own road users as
    /// `gateway-a` would publish it.
    fn reader_and_message() -> (Pipeline, serde_json::Value) {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/v2xgw.toml"),
        )
        .unwrap()
            + "\n[outputs.mqtt]\nbroker = \"mqtt://127.0.0.1:1883\"\nclient_id = \"gateway-b\"\n\
               [outputs.mqtt.downlink]\ntopic = \"v2xgw/#\"\n\
               [outputs.mqtt.downlink.clients]\ngateway-a = 5000001\n";
        let config = crate::config::load("test.toml", &text).expect("valid");
        let mut pipeline = Pipeline::new(&config).unwrap();
        let capture = std::fs::read(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("fixtures/scenario/occluded_crossing.pcap"),
        )
        .unwrap();
        let frames = v2xgw_codec::link::capture::read_capture(&capture).unwrap();
        let mut last = None;
        for frame in &frames[..140] {
            if let Some(ingested) = pipeline.ingest_frame(frame) {
                last = ingested.publications.into_iter().last().or(last);
            }
        }
        let object = last.expect("a publication").objects.remove(0);
        let frame = *pipeline.frame().unwrap();
        let envelope =
            crate::outputs::mqtt::message::FusedEnvelope::new(&object, "gateway-a", &frame);
        let json = envelope.json(&crate::outputs::object_json(&object));
        (pipeline, serde_json::from_str(&json).unwrap())
    }

    #[test]
    fn every_bad_downlink_message_is_rejected_by_reason_and_never_reaches_a_track() {
        let (mut pipeline, good) = reader_and_message();
        let tracks = pipeline.track_count();
        let edited = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut message = good.clone();
            edit(&mut message);
            message.to_string().into_bytes()
        };
        let time = good["message"]["time_its_ms"].as_f64().unwrap();
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (b"{\"message_type\": \"fus".to_vec(), "malformed"),
            (b"[1, 2]".to_vec(), "schema"),
            (
                edited(&|m| m["message"]["state_enu"]["centre"] = serde_json::json!([1.0, 2.0])),
                "schema",
            ),
            (edited(&|m| m["message_type"] = "cam".into()), "schema"),
            (edited(&|m| m["origin"]["lat_deg"] = 91.0.into()), "schema"),
            (
                edited(&|m| m["message"]["length_bounds_m"] = serde_json::json!([5.0, 4.0])),
                "schema",
            ),
            (
                edited(&|m| m["source_uuid"] = "gateway-z".into()),
                "unlisted_client",
            ),
            (edited(&|m| m["source_uuid"] = "gateway-b".into()), "own"),
            (
                edited(&|m| m["message"]["sources"][0]["remote"] = true.into()),
                "second_hand",
            ),
            (
                edited(&|m| m["message"]["time_its_ms"] = (time - 1000.0).into()),
                "stale",
            ),
            (
                edited(&|m| m["message"]["time_its_ms"] = (time + 1000.0).into()),
                "future",
            ),
        ];
        for (payload, reason) in cases {
            let rejection = pipeline.ingest_remote(&payload).unwrap_err();
            assert_eq!(rejection.label(), reason, "{rejection:?}");
            assert_eq!(pipeline.track_count(), tracks);
        }
        assert_eq!(pipeline.ingest_remote(good.to_string().as_bytes()), Ok(()));
        assert_eq!(
            pipeline.track_count(),
            tracks + 1,
            "the good one is a new track"
        );
        // Its next message, older than the track: out of order.
        let older = edited(&|m| m["message"]["time_its_ms"] = (time - 100.0).into());
        assert_eq!(
            pipeline.ingest_remote(&older).unwrap_err().label(),
            "out_of_order"
        );
    }

    /// With a vertical offset of 0 the height generator is zero and has no facet: the
    /// observation still holds the set (here a segment, bounded by its facet and an axis).
    #[test]
    fn a_zero_height_bound_adds_no_degenerate_facet() {
        let from = frame(59.17, 17.63, 30.0);
        let to = frame(59.171, 17.631, 30.0);
        let remote = object(vec![vec![2.0, 0.5, 0.1]]);
        let observed = observation(&remote, &from, &to, 0.0).unwrap();
        let end = Vector3::new(122.0, -39.5, 0.0);
        let moved = to.enu_from_ecef(&from.ecef_from_enu(&end));
        assert!(
            observed.contains(&Vector3::new(moved.x, moved.y, 1.6)),
            "an end of the set"
        );
        for strip in &observed.strips[..2] {
            assert!(strip.r().is_finite() && strip.h().iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn shapes_and_ranges_the_schema_forbids_are_rejected() {
        let mut flat = object(vec![vec![1.0, 0.0]]);
        assert!(matches!(flat.check(), Err(DownlinkRejection::Schema(_))));
        flat = object(vec![vec![1.0, 0.0, f64::NAN]]);
        assert!(matches!(flat.check(), Err(DownlinkRejection::Schema(_))));
        let mut bad = object(vec![vec![1.0, 0.0, 0.0]]);
        bad.length_bounds_m = [2.0, 1.0];
        assert!(matches!(bad.check(), Err(DownlinkRejection::Schema(_))));
        assert_eq!(object(vec![vec![1.0, 0.0, 0.0]]).check(), Ok(()));
    }
}
