//! The ground truth of a run: one [`TruthStep`] per step, as NDJSON (one JSON object per line,
//! in step order). `docs/truth-format.md` describes the format; [`write_ndjson`] writes it and
//! [`read_ndjson`] reads it back, so that other tools can produce or evaluate against it.
//!
//! Positions are in the local ENU frame of the scenario's `[origin]` (m east and north, on its
//! tangent plane), headings ETSI-style in that frame (deg clockwise from north), times Unix ns
//! (UTC, no leap seconds) or TimestampIts ms (since 2004-01-01T00:00:00Z, leap seconds
//! counted). Member names and their order are part of the format: serde writes the fields in
//! the order they are declared here.

use std::io::{BufRead, Write};

use serde::{Deserialize, Serialize};
use v2xgw_codec::MessageType;
use v2xgw_frames::StationType;

/// How a message reached the capture: the C2P record type that carries it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Record {
    /// Received over the air (C2P DSRC RX): `"dsrc_rx"`.
    DsrcRx,
    /// Sent by the ego's own OBU (C2P DSRC TX): `"dsrc_tx"`.
    DsrcTx,
}

/// One road user's true state at a step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthRoadUser {
    /// Its name in the scenario (`[[road_users]] name`), unique within a step.
    pub name: String,
    /// StationID of the station it carries; `null` if it carries none.
    pub station_id: Option<u32>,
    /// What it is: a frames station type name (`heavy_truck`, `passenger_car`, `pedestrian`, ...).
    pub class: StationType,
    /// Box centre, m east of the origin (ENU), rounded to 1e-6 m.
    pub east_m: f64,
    /// Box centre, m north of the origin (ENU), rounded to 1e-6 m.
    pub north_m: f64,
    /// Speed along the heading, m/s (>= 0), rounded to 1e-6 m/s.
    pub speed_mps: f64,
    /// Heading of travel and of the box's length axis, deg clockwise from north in the origin's
    /// ENU frame, in [0, 360), rounded to 1e-6 deg.
    pub heading_deg: f64,
    /// Box length along the heading, m.
    pub length_m: f64,
    /// Box width across the heading, m.
    pub width_m: f64,
}

impl TruthRoadUser {
    /// The four corners of its box, [east_m, north_m]: front left, front right, rear right,
    /// rear left.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let (s, c) = v2xgw_frames::yaw_rad_from_heading_deg(self.heading_deg).sin_cos();
        let (l, w) = (self.length_m / 2.0, self.width_m / 2.0);
        [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)].map(|(a, b)| {
            [
                self.east_m + a * l * c - b * w * s,
                self.north_m + a * l * s + b * w * c,
            ]
        })
    }

    /// The centre of its box's front, m east and north: a vehicle station's reference point.
    pub fn front_m(&self) -> [f64; 2] {
        let (s, c) = v2xgw_frames::yaw_rad_from_heading_deg(self.heading_deg).sin_cos();
        let half = self.length_m / 2.0;
        [self.east_m + half * c, self.north_m + half * s]
    }
}

/// Which road user a CPM's perceived object is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TruthObject {
    /// The object id the sender gives it (per sender, kept from its first report on).
    pub object_id: u16,
    /// The [`TruthRoadUser::name`] of the road user it is.
    pub road_user: String,
}

/// One message generated at a step and captured.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TruthMessage {
    /// Sender's StationID.
    pub station_id: u32,
    /// Its kind: `"cam"`, `"cpm_v1"`, `"cpm_v2"` or `"denm"`.
    #[serde(with = "message_name")]
    pub message: MessageType,
    /// The C2P record that carries it.
    pub record: Record,
    /// Capture time of its frame (the C2P and pcap time stamp), Unix ns.
    pub capture_unix_ns: u64,
    /// CPMs: every perceived object's id and the road user it is, in the message's order.
    /// Omitted when empty (CAMs, CPMs without objects).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<TruthObject>,
}

/// One step (one NDJSON line): the state of every road user at the step's instant, and the
/// messages generated then.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthStep {
    /// Step number, from 0.
    pub step: u64,
    /// The step's instant, Unix ns: the time of every state here and the generation time of
    /// every message.
    pub time_unix_ns: u64,
    /// The same instant as TimestampIts, ms (what the messages carry).
    pub timestamp_its_ms: u64,
    /// Capture time of the ego's C2P NAV record of the step, Unix ns; omitted if none was
    /// written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nav_capture_unix_ns: Option<u64>,
    /// Every road user, in the scenario's order.
    pub road_users: Vec<TruthRoadUser>,
    /// The messages generated at this step, in capture order.
    pub messages: Vec<TruthMessage>,
}

impl TruthStep {
    /// The road user called `name`.
    pub fn road_user(&self, name: &str) -> Option<&TruthRoadUser> {
        self.road_users.iter().find(|u| u.name == name)
    }

    /// The road user a report of station `station_id` is about: the station's own road user
    /// when `object_id` is `None` (a CAM, a CPM's originating container), else the one its
    /// CPMs of this step call `object_id`.
    pub fn reported_road_user(
        &self,
        station_id: u32,
        object_id: Option<u16>,
    ) -> Option<&TruthRoadUser> {
        let Some(object_id) = object_id else {
            return self
                .road_users
                .iter()
                .find(|u| u.station_id == Some(station_id));
        };
        let name = &self
            .messages
            .iter()
            .filter(|m| m.station_id == station_id)
            .flat_map(|m| &m.objects)
            .find(|o| o.object_id == object_id)?
            .road_user;
        self.road_user(name)
    }
}

/// Rounds a truth value (m, m/s, deg) to 1e-6, as the truth file gives it.
pub(crate) fn micro(value: f64) -> f64 {
    (value * 1e6).round() / 1e6
}

/// Writes `steps` as NDJSON, one line each.
pub fn write_ndjson<W: Write>(mut writer: W, steps: &[TruthStep]) -> std::io::Result<W> {
    for step in steps {
        serde_json::to_writer(&mut writer, step)?;
        writer.write_all(b"\n")?;
    }
    Ok(writer)
}

/// Why a truth file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The reader failed.
    #[error("truth line {line}: {error}")]
    Io {
        /// 1-based line number.
        line: usize,
        /// What the reader said.
        error: std::io::Error,
    },
    /// A line is not a truth step.
    #[error("truth line {line}: {error}")]
    Json {
        /// 1-based line number.
        line: usize,
        /// What serde_json expected, and where in the line.
        error: serde_json::Error,
    },
}

/// Reads an NDJSON truth file: every line must be one [`TruthStep`].
pub fn read_ndjson<R: BufRead>(reader: R) -> Result<Vec<TruthStep>, ReadError> {
    reader
        .lines()
        .enumerate()
        .map(|(index, line)| {
            let line_number = index + 1;
            let text = line.map_err(|error| ReadError::Io {
                line: line_number,
                error,
            })?;
            serde_json::from_str(&text).map_err(|error| ReadError::Json {
                line: line_number,
                error,
            })
        })
        .collect()
}

/// The truth file's names of the message types (the codec's own serde names are its variant
/// names).
mod message_name {
    use serde::{de, Deserialize, Deserializer, Serializer};
    use v2xgw_codec::MessageType;

    const ALL: [MessageType; 4] = [
        MessageType::Cam,
        MessageType::CpmV1,
        MessageType::CpmV2,
        MessageType::Denm,
    ];

    fn name(message: MessageType) -> &'static str {
        match message {
            MessageType::Cam => "cam",
            MessageType::CpmV1 => "cpm_v1",
            MessageType::CpmV2 => "cpm_v2",
            MessageType::Denm => "denm",
        }
    }

    pub fn serialize<S: Serializer>(
        message: &MessageType,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(name(*message))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<MessageType, D::Error> {
        let text = String::deserialize(deserializer)?;
        ALL.into_iter().find(|&m| name(m) == text).ok_or_else(|| {
            de::Error::custom(format!(
                "unknown message `{text}`, expected one of {}",
                ALL.map(name).join(", ")
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step() -> TruthStep {
        TruthStep {
            step: 3,
            time_unix_ns: 1_781_517_600_300_000_000,
            timestamp_its_ms: 708_602_405_300,
            nav_capture_unix_ns: None,
            road_users: vec![
                TruthRoadUser {
                    name: "sv".into(),
                    station_id: Some(1003),
                    class: StationType::PassengerCar,
                    east_m: -1.6,
                    north_m: 31.5,
                    speed_mps: 6.0,
                    heading_deg: 180.0,
                    length_m: 4.6,
                    width_m: 1.8,
                },
                TruthRoadUser {
                    name: "pedestrian".into(),
                    station_id: None,
                    class: StationType::Pedestrian,
                    east_m: 6.0,
                    north_m: -2.0,
                    speed_mps: 0.0,
                    heading_deg: 270.0,
                    length_m: 0.4,
                    width_m: 0.6,
                },
            ],
            messages: vec![
                TruthMessage {
                    station_id: 1003,
                    message: MessageType::Cam,
                    record: Record::DsrcRx,
                    capture_unix_ns: 1_781_517_600_305_000_000,
                    objects: Vec::new(),
                },
                TruthMessage {
                    station_id: 1003,
                    message: MessageType::CpmV1,
                    record: Record::DsrcRx,
                    capture_unix_ns: 1_781_517_600_306_000_000,
                    objects: vec![TruthObject {
                        object_id: 1,
                        road_user: "pedestrian".into(),
                    }],
                },
            ],
        }
    }

    #[test]
    fn a_written_step_reads_back_equal_and_omits_what_is_empty() {
        let steps = vec![step(), step()];
        let bytes = write_ndjson(Vec::new(), &steps).unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        assert_eq!(text.lines().count(), 2);
        assert!(!text.contains("nav_capture_unix_ns"));
        assert!(text.contains(r#""message":"cam","record":"dsrc_rx""#));
        assert!(text.contains(r#""message":"cpm_v1""#));
        assert_eq!(
            text.matches("\"objects\"").count(),
            2,
            "only the CPMs list objects"
        );
        assert_eq!(read_ndjson(&bytes[..]).unwrap(), steps);
    }

    #[test]
    fn reports_name_the_station_s_road_user_or_the_object_s() {
        let s = step();
        assert_eq!(s.reported_road_user(1003, None).unwrap().name, "sv");
        assert_eq!(
            s.reported_road_user(1003, Some(1)).unwrap().name,
            "pedestrian"
        );
        assert!(s.reported_road_user(1003, Some(2)).is_none());
        assert!(s.reported_road_user(2001, None).is_none());
        assert!(s.road_user("ev").is_none());
    }

    #[test]
    fn a_bad_line_is_named_by_its_number() {
        let good = write_ndjson(Vec::new(), &[step()]).unwrap();
        let mut text = good.clone();
        text.extend_from_slice(b"{\"step\": 4}\n");
        let error = read_ndjson(&text[..]).unwrap_err();
        assert!(matches!(error, ReadError::Json { line: 2, .. }), "{error}");
        assert!(
            error.to_string().starts_with("truth line 2: missing field"),
            "{error}"
        );
        let renamed = String::from_utf8(good)
            .unwrap()
            .replace("\"cam\"", "\"CAM\"");
        let error = read_ndjson(renamed.as_bytes()).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("unknown message `CAM`, expected one of cam, cpm_v1"),
            "{error}"
        );
    }
}
