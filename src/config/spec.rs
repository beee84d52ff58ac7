//! What every key of the configuration holds: its kind, its allowed values and its meaning.
//!
//! One table serves the value checks (`validate`) and the messages for type errors and missing
//! keys, so a range is written once. `config/README.md` documents the same keys for people.

use std::fmt;

use v2xgw_codec::link::Framing;
use v2xgw_frames::{
    DimensionOrder, MeasurementTimeSign, Reading, ReferencePointPolicy, VelocityConvention,
    YawConvention,
};

use super::locate::{KeyPath, PathSegment};
use crate::pipeline::senders::SuspectPolicy;

/// What `[outputs.mqtt] publish` may list.
pub const MQTT_PUBLISH: [&str; 4] = ["fused", "cam", "cpm", "denm"];

/// The its-client `message_format`s a relayed CAM may have (`[outputs.mqtt] cam_format`).
pub const CAM_FORMATS: [&str; 2] = ["asn1/uper", "json/raw"];

/// What a key's value must be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A TOML integer or float within `min..max`, each end closed unless marked open.
    Number {
        /// Lower end.
        min: f64,
        /// Whether `min` itself is refused.
        min_open: bool,
        /// Upper end (`f64::INFINITY`: none, but the value must be finite).
        max: f64,
        /// Whether `max` itself is refused.
        max_open: bool,
    },
    /// A TOML integer within `min..=max`.
    Integer {
        /// Smallest value.
        min: u64,
        /// Largest value (`u64::MAX`: no upper end).
        max: u64,
    },
    /// `true` or `false`.
    Bool,
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// A string of the form described.
    Text(&'static str),
    /// An array of strings, each of the form described.
    TextList(&'static str),
    /// A table with the contents described.
    Table(&'static str),
    /// An array of tables (`[[name]]`), as described.
    TableArray(&'static str),
    /// A table of tables (`[name.<key>]`), as described.
    TableMap(&'static str),
}

impl Kind {
    /// The TOML type, with an article: "a number", "a string".
    pub fn type_name(&self) -> &'static str {
        match self {
            Kind::Number { .. } => "a number",
            Kind::Integer { .. } => "an integer",
            Kind::Bool => "a boolean",
            Kind::Choice(_) | Kind::Text(_) => "a string",
            Kind::TextList(_) => "an array of strings",
            Kind::Table(_) | Kind::TableMap(_) => "a table",
            Kind::TableArray(_) => "an array of tables",
        }
    }

    /// Whether `number` is a value this (numeric) kind allows.
    pub fn allows_number(&self, number: f64) -> bool {
        match *self {
            Kind::Number {
                min,
                min_open,
                max,
                max_open,
            } => {
                let above = if min_open {
                    number > min
                } else {
                    number >= min
                };
                let below = if max_open {
                    number < max
                } else {
                    number <= max
                };
                number.is_finite() && above && below
            }
            _ => false,
        }
    }

    /// Whether `integer` is a value this (integer) kind allows.
    pub fn allows_integer(&self, integer: u64) -> bool {
        match *self {
            Kind::Integer { min, max } => (min..=max).contains(&integer),
            _ => false,
        }
    }
}

impl fmt::Display for Kind {
    /// The allowed values in words: "a number > 0 and <= 30", `"cam", "nav" or "fixed"`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Kind::Number {
                min,
                min_open,
                max,
                max_open,
            } => {
                let low = if min_open { ">" } else { ">=" };
                write!(f, "a number {low} {min}")?;
                if max.is_finite() {
                    let high = if max_open { "<" } else { "<=" };
                    write!(f, " and {high} {max}")?;
                }
                Ok(())
            }
            Kind::Integer { min, max: u64::MAX } => write!(f, "an integer >= {min}"),
            Kind::Integer { min, max } => write!(f, "an integer from {min} to {max}"),
            Kind::Bool => f.write_str("true or false"),
            Kind::Choice(choices) => {
                for (i, choice) in choices.iter().enumerate() {
                    let separator = match i {
                        0 => "",
                        i if i + 1 == choices.len() => " or ",
                        _ => ", ",
                    };
                    write!(f, "{separator}\"{choice}\"")?;
                }
                Ok(())
            }
            Kind::Text(form)
            | Kind::TextList(form)
            | Kind::Table(form)
            | Kind::TableArray(form)
            | Kind::TableMap(form) => f.write_str(form),
        }
    }
}

/// One key of the configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeySpec {
    /// The key's path: table keys joined by `.`, `*` for any key (a station type or class
    /// name), `[]` after a key for any index of its array.
    pub pattern: &'static str,
    /// What its value must be.
    pub kind: Kind,
    /// What it means, with its unit.
    pub meaning: &'static str,
}

impl KeySpec {
    /// The allowed values and the meaning: "a number > 0 and <= 30 (ego length, m)".
    pub fn allowed(&self) -> String {
        format!("{} ({})", self.kind, self.meaning)
    }
}

/// The names of a list of values (`&[T]`, each with a `const fn name`), as a constant array;
/// with a second argument, that name after them.
macro_rules! names_of {
    ($values:expr) => {{
        let mut names = [""; $values.len()];
        let mut i = 0;
        while i < names.len() {
            names[i] = $values[i].name();
            i += 1;
        }
        names
    }};
    ($values:expr, $last:expr) => {{
        let mut names = [$last; $values.len() + 1];
        let mut i = 0;
        while i < $values.len() {
            names[i] = $values[i].name();
            i += 1;
        }
        names
    }};
}

/// The names of `inputs[].framing`'s values: the codec's framings over UDP.
pub const FRAMINGS: [&str; Framing::OVER_UDP.len()] = names_of!(Framing::OVER_UDP);

/// `auto` as a reading: decided from the sender's data.
const AUTO: &str = Reading::<VelocityConvention>::AUTO;
/// The readings of `cpm_conventions.*.velocity`.
const VELOCITIES: [&str; VelocityConvention::ALL.len() + 1] =
    names_of!(VelocityConvention::ALL, AUTO);
/// The readings of `cpm_conventions.*.dimensions`.
const DIMENSIONS: [&str; DimensionOrder::ALL.len() + 1] = names_of!(DimensionOrder::ALL, AUTO);
/// The readings of `cpm_conventions.*.measurement_time`.
const MEASUREMENT_TIMES: [&str; MeasurementTimeSign::ALL.len() + 1] =
    names_of!(MeasurementTimeSign::ALL, AUTO);
/// The readings of `cpm_conventions.*.yaw`.
const YAWS: [&str; YawConvention::ALL.len() + 1] = names_of!(YawConvention::ALL, AUTO);
/// The policies of `cpm_conventions.*.reference_point`.
const REFERENCE_POINTS: [&str; ReferencePointPolicy::ALL.len() + 1] =
    names_of!(ReferencePointPolicy::ALL, AUTO);

/// The pose sources of `ego.pose_source`, as written in TOML.
pub const POSE_SOURCES: &[&str] = &["cam", "nav", "fixed"];

/// The policies of `suspects.policy`.
const SUSPECT_POLICIES: [&str; SuspectPolicy::ALL.len()] = names_of!(SuspectPolicy::ALL);

/// The levels of `log.level`, as written in TOML.
pub const LOG_LEVELS: &[&str] = &["error", "warn", "info", "debug", "trace"];

/// The formats of `log.format`, as written in TOML.
pub const LOG_FORMATS: &[&str] = &["text", "json"];

/// The forms of `outputs.planner_form`, as written in TOML.
pub const PLANNER_FORMS: &[&str] = &["compact", "full"];

/// The policies of `security.policy`, as written in TOML.
pub const SIGNATURE_POLICIES: &[&str] = &["off", "log", "enforce"];

const fn number(min: f64, max: f64) -> Kind {
    Kind::Number {
        min,
        min_open: false,
        max,
        max_open: false,
    }
}

const fn positive(max: f64) -> Kind {
    Kind::Number {
        min: 0.0,
        min_open: true,
        max,
        max_open: false,
    }
}

const NON_NEGATIVE: Kind = number(0.0, f64::INFINITY);
const SPEED: Kind = number(0.0, 100.0);
const HALF_ANGLE: Kind = number(0.0, 180.0);
const LATITUDE: Kind = number(-90.0, 90.0);
const LONGITUDE: Kind = number(-180.0, 180.0);
const ALTITUDE: Kind = number(-500.0, 9000.0);

const fn key(pattern: &'static str, kind: Kind, meaning: &'static str) -> KeySpec {
    KeySpec {
        pattern,
        kind,
        meaning,
    }
}

/// Every key of the configuration.
pub const KEYS: &[KeySpec] = &[
    key(
        "ego",
        Kind::Table("an [ego] table with station_id, pose_source, length_m and width_m"),
        "the vehicle the gateway runs in",
    ),
    key(
        "ego.station_id",
        Kind::Integer {
            min: 0,
            max: u32::MAX as u64,
        },
        "ETSI StationID of the ego station",
    ),
    key(
        "ego.pose_source",
        Kind::Choice(POSE_SOURCES),
        "where the ego pose comes from",
    ),
    key(
        "ego.fixed_pose",
        Kind::Table(
            "an [ego.fixed_pose] table with latitude_deg, longitude_deg, heading_deg and \
             optionally altitude_m",
        ),
        "the ego pose when pose_source = \"fixed\"",
    ),
    key(
        "ego.fixed_pose.latitude_deg",
        LATITUDE,
        "WGS84 latitude of the ego reference point, deg",
    ),
    key(
        "ego.fixed_pose.longitude_deg",
        LONGITUDE,
        "WGS84 longitude of the ego reference point, deg",
    ),
    key(
        "ego.fixed_pose.altitude_m",
        ALTITUDE,
        "ego height above the WGS84 ellipsoid, m",
    ),
    key(
        "ego.fixed_pose.heading_deg",
        Kind::Number {
            min: 0.0,
            min_open: false,
            max: 360.0,
            max_open: true,
        },
        "ego heading clockwise from north, deg",
    ),
    key(
        "ego.length_m",
        positive(30.0),
        "length of the ego vehicle's bounding box, m",
    ),
    key(
        "ego.width_m",
        positive(5.0),
        "width of the ego vehicle's bounding box, m",
    ),
    key(
        "origin",
        Kind::Table(
            "an [origin] table with latitude_deg, longitude_deg and altitude_m, or \
             first_fix = true alone",
        ),
        "the origin of the local east/north/up frame",
    ),
    key(
        "origin.latitude_deg",
        LATITUDE,
        "WGS84 latitude of the frame origin, deg",
    ),
    key(
        "origin.longitude_deg",
        LONGITUDE,
        "WGS84 longitude of the frame origin, deg",
    ),
    key(
        "origin.altitude_m",
        ALTITUDE,
        "frame origin's height above the WGS84 ellipsoid, m",
    ),
    key(
        "origin.first_fix",
        Kind::Bool,
        "take the first ego pose as the origin",
    ),
    key(
        "inputs",
        Kind::TableArray("one or more [[inputs]] tables, each with name, bind and framing"),
        "the UDP sockets datagrams arrive on",
    ),
    key(
        "inputs[]",
        Kind::Table("an [[inputs]] table with name, bind and framing"),
        "one UDP socket",
    ),
    key(
        "inputs[].name",
        Kind::Text("a non-empty name unique among the inputs"),
        "the input's name in metrics and logs",
    ),
    key(
        "inputs[].bind",
        Kind::Text("`IPv4:port` or `[IPv6]:port` with port 1..65535, e.g. \"0.0.0.0:7943\""),
        "address and UDP port to receive on",
    ),
    key(
        "inputs[].framing",
        Kind::Choice(&FRAMINGS),
        "what one datagram holds",
    ),
    key(
        "inputs[].multicast_group",
        Kind::Text("a multicast IP address (224.0.0.0/4 or ff00::/8) of the bind address's family"),
        "multicast group to join",
    ),
    key(
        "inputs[].multicast_interface",
        Kind::Text("the interface's IPv4 address (IPv4 group), or its name or index (IPv6 group)"),
        "interface to join the multicast group on",
    ),
    key(
        "inputs[].reuse_port",
        Kind::Bool,
        "let other sockets bind the same port (SO_REUSEADDR, SO_REUSEPORT)",
    ),
    key(
        "inputs[].receive_buffer_bytes",
        Kind::Integer {
            min: 4096,
            max: 268_435_456,
        },
        "kernel receive buffer SO_RCVBUF, bytes",
    ),
    key(
        "inputs[].station_rate_hz",
        Kind::Integer {
            min: 1,
            max: 100_000,
        },
        "datagrams a second each station may send to this input",
    ),
    key(
        "inputs[].allow",
        Kind::TextList("an array of IPv4 or IPv6 addresses, e.g. [\"192.168.20.2\"]"),
        "source addresses accepted",
    ),
    key(
        "inputs[].allow[]",
        Kind::Text("an IPv4 or IPv6 address in quotes, without port, e.g. \"192.168.20.2\""),
        "a source address accepted",
    ),
    key(
        "station_types",
        Kind::TableMap("[station_types.default] and optionally [station_types.<station type>]"),
        "hard bounds per sender station type",
    ),
    key(
        "station_types.*",
        Kind::Table("a table with every bound of a station type"),
        "hard bounds of one sender station type",
    ),
    key(
        "station_types.*.confidence_scale",
        number(1.0, 10.0),
        "multiplier from a 95 % confidence to a hard bound",
    ),
    key(
        "station_types.*.fallback_position_m",
        NON_NEGATIVE,
        "sender position radius without a confidence, m",
    ),
    key(
        "station_types.*.fallback_heading_deg",
        HALF_ANGLE,
        "sender heading half-width without a confidence, deg",
    ),
    key(
        "station_types.*.fallback_speed_mps",
        SPEED,
        "sender speed error without a confidence, m/s",
    ),
    key(
        "station_types.*.max_speed_mps",
        SPEED,
        "sender speed bound without a speed, m/s",
    ),
    key(
        "station_types.*.size_error_m",
        NON_NEGATIVE,
        "error of a reported sender length or width, m",
    ),
    key(
        "station_types.*.max_length_m",
        NON_NEGATIVE,
        "sender length without one, m",
    ),
    key(
        "station_types.*.max_width_m",
        NON_NEGATIVE,
        "sender width without one, m",
    ),
    key(
        "station_types.*.vertical_offset_m",
        NON_NEGATIVE,
        "sender altitude error plus object height above its tangent plane, m",
    ),
    key(
        "station_types.*.fallback_object_distance_m",
        NON_NEGATIVE,
        "object distance error without a confidence, m per axis",
    ),
    key(
        "station_types.*.fallback_object_speed_mps",
        SPEED,
        "object velocity error without a confidence, m/s",
    ),
    key(
        "station_types.*.max_object_speed_mps",
        SPEED,
        "object speed bound without a velocity, m/s",
    ),
    key(
        "station_types.*.fallback_object_yaw_deg",
        HALF_ANGLE,
        "object yaw half-width without a confidence, deg",
    ),
    key(
        "station_types.*.fallback_object_dimension_m",
        NON_NEGATIVE,
        "object dimension error without a confidence, m",
    ),
    key(
        "station_types.*.max_object_length_m",
        NON_NEGATIVE,
        "object length without one, m",
    ),
    key(
        "station_types.*.max_object_width_m",
        NON_NEGATIVE,
        "object width without one, m",
    ),
    key(
        "cpm_conventions",
        Kind::TableMap(
            "optionally [cpm_conventions.default], [cpm_conventions.<station type>] and \
             [cpm_conventions.<station id>]",
        ),
        "how senders fill the CPM fields that implementations write differently",
    ),
    key(
        "cpm_conventions.*",
        Kind::Table(
            "a table with any of velocity, dimensions, measurement_time, yaw and \
             reference_point",
        ),
        "the CPM conventions of the senders it names",
    ),
    key(
        "cpm_conventions.*.velocity",
        Kind::Choice(&VELOCITIES),
        "what a CPM v1 vehicle's xSpeed/ySpeed are",
    ),
    key(
        "cpm_conventions.*.dimensions",
        Kind::Choice(&DIMENSIONS),
        "CPM v1 planarObjectDimension1/2: (width, length) or (length, width)",
    ),
    key(
        "cpm_conventions.*.measurement_time",
        Kind::Choice(&MEASUREMENT_TIMES),
        "the sign of timeOfMeasurement (CPM v1) and measurementDeltaTime (CPM v2)",
    ),
    key(
        "cpm_conventions.*.yaw",
        Kind::Choice(&YAWS),
        "what a CPM v1 yawAngle is measured from, and which way",
    ),
    key(
        "cpm_conventions.*.reference_point",
        Kind::Choice(&REFERENCE_POINTS),
        "whether a CPM v1 objectRefPoint is trusted",
    ),
    key(
        "object_classes",
        Kind::TableMap("one or more [object_classes.<class>] tables"),
        "motion bounds per road-user class",
    ),
    key(
        "object_classes.*",
        Kind::Table("a table with max_acceleration_mps2 and max_turn_rate_radps"),
        "motion bounds of one road-user class",
    ),
    key(
        "object_classes.*.max_acceleration_mps2",
        number(0.0, 20.0),
        "bound on |d speed / dt|, m/s^2",
    ),
    key(
        "object_classes.*.max_turn_rate_radps",
        number(0.0, 10.0),
        "bound on |d heading / dt|, rad/s",
    ),
    key(
        "tracking",
        Kind::Table(
            "a [tracking] table with timeout_s, max_objects, reduction_order, stale_after_ms \
             and future_tolerance_ms",
        ),
        "track life cycle and message time limits",
    ),
    key(
        "tracking.timeout_s",
        positive(60.0),
        "time without an update before a track is dropped, s",
    ),
    key(
        "tracking.max_objects",
        Kind::Integer {
            min: 1,
            max: 10_000,
        },
        "most tracks held at once",
    ),
    key(
        "tracking.reduction_order",
        Kind::Integer { min: 1, max: 50 },
        "Girard order each state set is reduced to",
    ),
    key(
        "tracking.stale_after_ms",
        Kind::Integer {
            min: 1,
            max: 60_000,
        },
        "age on arrival beyond which a message is dropped, ms",
    ),
    key(
        "tracking.future_tolerance_ms",
        Kind::Integer {
            min: 0,
            max: 10_000,
        },
        "how far in the future a message may be generated, ms",
    ),
    key(
        "suspects",
        Kind::Table(
            "a [suspects] table with any of window_s, max_rejected_share, max_conflict_share, \
             min_evidence, near_m and policy",
        ),
        "when a sender is suspect, and what follows",
    ),
    key(
        "suspects.window_s",
        positive(60.0),
        "window the evidence shares are taken over, s",
    ),
    key(
        "suspects.max_rejected_share",
        number(0.0, 1.0),
        "largest share of a sender's strips rejected as inconsistent",
    ),
    key(
        "suspects.max_conflict_share",
        number(0.0, 1.0),
        "largest share of a sender's object-steps in conflict with another source",
    ),
    key(
        "suspects.min_evidence",
        Kind::Integer {
            min: 1,
            max: 10_000,
        },
        "least strips or object-steps in the window for a share to count",
    ),
    key(
        "suspects.near_m",
        number(0.0, 100.0),
        "how near another source's road user must be for a conflict, m",
    ),
    key(
        "suspects.policy",
        Kind::Choice(&SUSPECT_POLICIES),
        "what is done with a suspect sender's tracks",
    ),
    key(
        "outputs",
        Kind::Table(
            "an [outputs] table with ndjson and optionally rotate_bytes, planner, \
             planner_form, per_source_sets and mqtt",
        ),
        "where fused objects go",
    ),
    key(
        "outputs.ndjson",
        Kind::Text("\"stdout\" or a file path"),
        "where the NDJSON lines of fused objects go",
    ),
    key(
        "outputs.rotate_bytes",
        Kind::Integer {
            min: 4096,
            max: u64::MAX,
        },
        "size at which the NDJSON file is rotated, bytes",
    ),
    key(
        "outputs.planner",
        Kind::Text("`ip:port` with a host address and port 1..65535, e.g. \"127.0.0.1:7950\""),
        "where fused objects are sent as JSON datagrams",
    ),
    key(
        "outputs.planner_form",
        Kind::Choice(PLANNER_FORMS),
        "the form of the planner datagrams",
    ),
    key(
        "outputs.per_source_sets",
        Kind::Bool,
        "give each source of a fused object its own track's sets",
    ),
    key(
        "outputs.mqtt",
        Kind::Table(
            "an [outputs.mqtt] table with broker, client_id and optionally topic_prefix, qos, \
             keep_alive_s, buffer_messages, quadkey_level, publish, tls and downlink",
        ),
        "the fused road users to an MQTT broker",
    ),
    key(
        "outputs.mqtt.broker",
        Kind::Text("\"mqtt://HOST:PORT\" or \"mqtts://HOST:PORT\" (TLS), PORT 1..65535"),
        "the MQTT broker",
    ),
    key(
        "outputs.mqtt.client_id",
        Kind::Text("1..=64 of the characters A-Z a-z 0-9 _ - . (no topic wildcards or separators)"),
        "MQTT client identifier, also the messages' source_uuid and a topic level",
    ),
    key(
        "outputs.mqtt.topic_prefix",
        Kind::Text("topic levels separated by `/`, none empty, without `+` or `#`"),
        "topic levels before inQueue/v2x/...",
    ),
    key(
        "outputs.mqtt.qos",
        Kind::Integer { min: 0, max: 2 },
        "MQTT quality of service of the publications",
    ),
    key(
        "outputs.mqtt.keep_alive_s",
        Kind::Integer { min: 5, max: 3600 },
        "MQTT keep-alive interval, s",
    ),
    key(
        "outputs.mqtt.buffer_messages",
        Kind::Integer {
            min: 1,
            max: 1_000_000,
        },
        "messages held while the broker is unreachable",
    ),
    key(
        "outputs.mqtt.quadkey_level",
        Kind::Integer { min: 1, max: 24 },
        "level of the quadkey of a road user's position in its topic",
    ),
    key(
        "outputs.mqtt.publish",
        Kind::TextList(
            "an array of \"fused\", \"cam\", \"cpm\" and \"denm\", e.g. [\"fused\", \"cpm\"]",
        ),
        "what the uplink publishes: the fused road users, every CAM, CPM or DENM received",
    ),
    key(
        "outputs.mqtt.cam_format",
        Kind::Choice(&CAM_FORMATS),
        "its-client message format of relayed CAMs: the received bytes, or its JSON",
    ),
    key(
        "outputs.mqtt.publish[]",
        Kind::Choice(&MQTT_PUBLISH),
        "one kind of message the uplink publishes",
    ),
    key(
        "outputs.mqtt.tls",
        Kind::Table(
            "an [outputs.mqtt.tls] table with ca_file and optionally certificate_file and key_file",
        ),
        "TLS settings of an mqtts:// broker",
    ),
    key(
        "outputs.mqtt.tls.ca_file",
        Kind::Text("a PEM file path"),
        "CA certificates the broker's certificate must chain to",
    ),
    key(
        "outputs.mqtt.tls.certificate_file",
        Kind::Text("a PEM file path, with key_file"),
        "client certificate chain for client authentication",
    ),
    key(
        "outputs.mqtt.tls.key_file",
        Kind::Text("a PEM file path, with certificate_file"),
        "private key of the client certificate",
    ),
    key(
        "outputs.mqtt.downlink",
        Kind::Table(
            "an [outputs.mqtt.downlink] table with topic, clients and optionally station_type",
        ),
        "other gateways' fused road users, read from the broker as one more source",
    ),
    key(
        "outputs.mqtt.downlink.topic",
        Kind::Text("an MQTT topic filter: `+` a whole level, `#` the whole last level"),
        "topic filter subscribed to",
    ),
    key(
        "outputs.mqtt.downlink.station_type",
        Kind::Text("a station type name, as the [station_types] table names"),
        "station type the remote sources are listed as, whose bounds apply",
    ),
    key(
        "outputs.mqtt.downlink.clients",
        Kind::Table("a table of `client_id = station_id` entries, at least one"),
        "the gateways whose road users are accepted",
    ),
    key(
        "outputs.mqtt.downlink.clients.*",
        Kind::Integer {
            min: 0,
            max: u32::MAX as u64,
        },
        "station id a client's road users are listed under in `sources`",
    ),
    key(
        "metrics",
        Kind::Table("a [metrics] table with listen"),
        "the Prometheus endpoint",
    ),
    key(
        "metrics.listen",
        Kind::Text("\"127.0.0.1:PORT\" or \"[::1]:PORT\" with PORT 1..65535"),
        "address of the Prometheus endpoint, loopback only",
    ),
    key(
        "log",
        Kind::Table("a [log] table with level and format"),
        "logging",
    ),
    key("log.level", Kind::Choice(LOG_LEVELS), "tracing level"),
    key(
        "log.format",
        Kind::Choice(LOG_FORMATS),
        "how each log line is written",
    ),
    key(
        "security",
        Kind::Table("a [security] table with policy and certificates"),
        "signature checks of secured GeoNetworking packets",
    ),
    key(
        "security.policy",
        Kind::Choice(SIGNATURE_POLICIES),
        "whether signatures are checked, and whether a failed or unknown one is dropped",
    ),
    key(
        "security.certificates",
        Kind::Integer {
            min: 1,
            max: 1_000_000,
        },
        "signing certificates remembered for packets signed with a digest",
    ),
];

/// A key that configurations written for an earlier version may still set, and that nothing
/// reads: its unknown-key error says so and what to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RetiredKey {
    /// The key's path, as in [`KeySpec::pattern`].
    pub pattern: &'static str,
    /// What to do about it, and why.
    pub advice: &'static str,
}

/// Every retired key.
pub const RETIRED: &[RetiredKey] = &[RetiredKey {
    pattern: "object_classes.*.max_speed_mps",
    advice: "remove it from every object class: prediction bounds acceleration and turn rate, \
             not speed",
}];

/// The retired key at `path`, if it is one.
pub fn retired(path: &KeyPath) -> Option<&'static RetiredKey> {
    RETIRED.iter().find(|key| matches(key.pattern, path))
}

/// The spec of the key at `path`, if it is a key of the configuration.
pub fn lookup(path: &KeyPath) -> Option<&'static KeySpec> {
    KEYS.iter().find(|spec| matches(spec.pattern, path))
}

/// Whether `path` is an instance of `pattern` (see [`KeySpec::pattern`]).
fn matches(pattern: &str, path: &KeyPath) -> bool {
    let mut segments = path.0.iter();
    for part in pattern.split('.') {
        let (name, indexed) = match part.strip_suffix("[]") {
            Some(name) => (name, true),
            None => (part, false),
        };
        match segments.next() {
            Some(PathSegment::Key(key)) if name == "*" || key == name => {}
            _ => return false,
        }
        if indexed && !matches!(segments.next(), Some(PathSegment::Index(_))) {
            return false;
        }
    }
    segments.next().is_none()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(keys: &[&str]) -> KeyPath {
        keys.iter()
            .fold(KeyPath::default(), |path, key| match key.parse::<usize>() {
                Ok(index) => path.index(index),
                Err(_) => path.key(key),
            })
    }

    #[test]
    fn patterns_match_keys_indices_and_wildcards() {
        let bind = lookup(&path(&["inputs", "0", "bind"])).unwrap();
        assert_eq!(bind.pattern, "inputs[].bind");
        let allow = lookup(&path(&["inputs", "2", "allow", "1"])).unwrap();
        assert_eq!(allow.pattern, "inputs[].allow[]");
        let scale = lookup(&path(&["station_types", "bus", "confidence_scale"])).unwrap();
        assert_eq!(scale.pattern, "station_types.*.confidence_scale");
        assert!(lookup(&path(&["inputs", "bind"])).is_none());
        assert!(lookup(&path(&["ego", "station_id", "x"])).is_none());
        assert!(lookup(&path(&["egg"])).is_none());
    }

    #[test]
    fn allowed_values_read_as_words() {
        assert_eq!(
            lookup(&path(&["ego", "length_m"])).unwrap().allowed(),
            "a number > 0 and <= 30 (length of the ego vehicle's bounding box, m)"
        );
        assert_eq!(
            lookup(&path(&["ego", "fixed_pose", "heading_deg"]))
                .unwrap()
                .kind
                .to_string(),
            "a number >= 0 and < 360"
        );
        assert_eq!(NON_NEGATIVE.to_string(), "a number >= 0");
        assert_eq!(
            Kind::Choice(POSE_SOURCES).to_string(),
            "\"cam\", \"nav\" or \"fixed\""
        );
        assert_eq!(
            lookup(&path(&["outputs", "rotate_bytes"]))
                .unwrap()
                .kind
                .to_string(),
            "an integer >= 4096"
        );
    }

    #[test]
    fn ranges_refuse_their_open_ends_and_non_finite_numbers() {
        let heading = lookup(&path(&["ego", "fixed_pose", "heading_deg"])).unwrap();
        assert!(heading.kind.allows_number(0.0));
        assert!(heading.kind.allows_number(359.9));
        assert!(!heading.kind.allows_number(360.0));
        assert!(!NON_NEGATIVE.allows_number(f64::INFINITY));
        assert!(!NON_NEGATIVE.allows_number(f64::NAN));
        assert!(!positive(1.0).allows_number(0.0));
    }
}
