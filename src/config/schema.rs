//! The configuration's serde structs, one per TOML table; every table denies unknown keys.

use std::collections::BTreeMap;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer};
use v2xgw_codec::link::Framing;
use v2xgw_frames::{ConventionOverrides, StationBounds};

use super::spec;
use crate::pipeline::senders::SuspectSettings;

/// The whole configuration file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// `[ego]`: the vehicle the gateway runs in.
    pub ego: Ego,
    /// `[origin]`: the geodetic origin of the local ENU frame.
    pub origin: Origin,
    /// `[[inputs]]`: the UDP sockets datagrams arrive on (at least one).
    pub inputs: Vec<Input>,
    /// `[station_types.<name>]`: hard-bound settings per sender station type (frames'
    /// `StationBounds`); `<name>` is `default` or a frames `StationType` name.
    pub station_types: BTreeMap<String, StationBounds>,
    /// `[cpm_conventions.<sender>]`: how senders fill the CPM fields that implementations
    /// write differently; `<sender>` is `default`, a station type name or a station id, each
    /// overriding what it gives over the one before (optional: every reading `auto`).
    #[serde(default)]
    pub cpm_conventions: BTreeMap<String, ConventionOverrides>,
    /// `[object_classes.<name>]`: motion bounds (process noise) per road-user class.
    pub object_classes: BTreeMap<String, ClassBounds>,
    /// `[tracking]`: track life cycle and message time limits.
    pub tracking: Tracking,
    /// `[suspects]`: when a sender is suspect and what follows (optional: the defaults).
    #[serde(default)]
    pub suspects: SuspectSettings,
    /// `[outputs]`: where fused objects go.
    pub outputs: Outputs,
    /// `[metrics]`: the Prometheus endpoint.
    pub metrics: Metrics,
    /// `[log]`: logging (optional; level `info` when absent).
    #[serde(default)]
    pub log: Log,
    /// `[security]`: signature checks of secured GeoNetworking packets (optional: `log`).
    #[serde(default)]
    pub security: Security,
}

/// `[security]`: what is done with the signatures of secured packets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Security {
    /// Whether signatures are checked, and what a failed or unknown one does.
    #[serde(default)]
    pub policy: SignaturePolicy,
    /// Signing certificates remembered (1..=1000000), for packets signed with a digest.
    #[serde(default = "default_certificates")]
    pub certificates: u64,
}

impl Default for Security {
    fn default() -> Self {
        Self {
            policy: SignaturePolicy::default(),
            certificates: default_certificates(),
        }
    }
}

fn default_certificates() -> u64 {
    4096
}

/// What the signature of a secured packet decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SignaturePolicy {
    /// Not checked.
    Off,
    /// Checked and counted; one that fails or has an unknown signer is logged and used.
    #[default]
    Log,
    /// Checked and counted; one that fails or has an unknown signer is dropped.
    Enforce,
}

/// `[ego]`: the ego vehicle.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ego {
    /// ETSI StationID of the ego station (0..=4294967295): its CPMs are local perception.
    pub station_id: u32,
    /// Where the ego pose comes from.
    pub pose_source: PoseSource,
    /// `[ego.fixed_pose]`: the pose, required when `pose_source = "fixed"`, refused otherwise.
    pub fixed_pose: Option<FixedPose>,
    /// Ego bounding-box length, m.
    pub length_m: f64,
    /// Ego bounding-box width, m.
    pub width_m: f64,
}

/// Source of the ego pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseSource {
    /// The ego's own CAM (matched by station id).
    Cam,
    /// The OBU's C2P NAV records.
    Nav,
    /// A fixed pose from `[ego.fixed_pose]` (bench tests, a parked vehicle).
    Fixed,
}

/// `[ego.fixed_pose]`: a fixed ego pose.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedPose {
    /// WGS84 latitude of the ETSI reference point, deg (-90..=90).
    pub latitude_deg: f64,
    /// WGS84 longitude of the ETSI reference point, deg (-180..=180).
    pub longitude_deg: f64,
    /// Altitude above the WGS84 ellipsoid, m (optional, 0 when absent).
    #[serde(default)]
    pub altitude_m: f64,
    /// ETSI heading, clockwise from north, deg (0..360).
    pub heading_deg: f64,
}

/// `[origin]`: the local ENU frame's origin: coordinates, or `first_fix = true`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    /// WGS84 latitude, deg (-90..=90); with `longitude_deg` and `altitude_m`.
    pub latitude_deg: Option<f64>,
    /// WGS84 longitude, deg (-180..=180).
    pub longitude_deg: Option<f64>,
    /// Altitude above the WGS84 ellipsoid, m (-500..=9000).
    pub altitude_m: Option<f64>,
    /// Take the first ego pose received as the origin, instead of coordinates.
    #[serde(default)]
    pub first_fix: bool,
}

/// `[[inputs]]`: one UDP socket.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Input {
    /// Unique name, used in metrics and logs.
    pub name: String,
    /// Bind address `ip:port` (IPv4 or `[IPv6]:port`).
    pub bind: String,
    /// What a datagram holds: one of [`Framing::OVER_UDP`].
    #[serde(deserialize_with = "framing_over_udp")]
    pub framing: Framing,
    /// Multicast group to join (an IP address of the bind address's family), if any.
    pub multicast_group: Option<String>,
    /// Interface to join the group on: its IPv4 address, or for IPv6 its name or index.
    pub multicast_interface: Option<String>,
    /// Set SO_REUSEPORT (and SO_REUSEADDR) so other programs can bind the same port.
    #[serde(default)]
    pub reuse_port: bool,
    /// SO_RCVBUF, bytes (4096..=268435456); the kernel default when absent.
    pub receive_buffer_bytes: Option<u64>,
    /// Source IP addresses accepted; absent: any source.
    pub allow: Option<Vec<String>>,
    /// Datagrams a second each station (by the stationID of its messages) may send here
    /// (1..=100000), in bursts of a second's worth; more are dropped and counted.
    #[serde(default = "default_station_rate_hz")]
    pub station_rate_hz: u64,
}

/// One of [`Framing::OVER_UDP`], by its name. Any other name, a capture-only framing's too,
/// is serde's unknown-variant error listing only those, so that a typo is never suggested to
/// be a framing that is refused.
fn framing_over_udp<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Framing, D::Error> {
    let name = String::deserialize(deserializer)?;
    Framing::OVER_UDP
        .iter()
        .copied()
        .find(|framing| framing.name() == name)
        .ok_or_else(|| D::Error::unknown_variant(&name, &spec::FRAMINGS))
}

/// `[object_classes.<name>]`: the motion bounds of one road-user class.
///
/// Kept apart from the estimator's `MotionBounds` (`max_accel`, `max_turn_rate`: no units in
/// the names, no serde): the daemon maps these onto it.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassBounds {
    /// Bound on |d speed / dt|, m/s^2 (0..=20).
    pub max_acceleration_mps2: f64,
    /// Bound on |d heading / dt|, rad/s (0..=10).
    pub max_turn_rate_radps: f64,
}

/// `[tracking]`: track life cycle and message time limits.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tracking {
    /// A track with no update for this long is dropped, s (> 0, <= 60).
    pub timeout_s: f64,
    /// Most tracks held at once (1..=10000); new objects beyond it are dropped and counted.
    pub max_objects: u32,
    /// Girard order each state set is reduced to (1..=50).
    pub reduction_order: u32,
    /// Messages older than this (receive clock minus generation time) are dropped, ms
    /// (1..=60000).
    pub stale_after_ms: u64,
    /// Messages generated further than this in the future are dropped, ms (0..=10000).
    pub future_tolerance_ms: u64,
}

/// `[outputs]`: where fused objects go.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// NDJSON destination: `"stdout"` or a file path.
    pub ndjson: String,
    /// Rotate the NDJSON file when it reaches this size, bytes (>= 4096; file only).
    pub rotate_bytes: Option<u64>,
    /// Planner address `ip:port` for JSON datagrams, if any.
    pub planner: Option<String>,
    /// The form of the planner datagrams.
    #[serde(default)]
    pub planner_form: PlannerForm,
    /// Whether each source of a published road user carries its own track's state and
    /// occupancy sets (`sources[].sets`).
    #[serde(default)]
    pub per_source_sets: bool,
    /// The fused road users to an MQTT broker, if any.
    pub mqtt: Option<MqttOutput>,
}

/// The form of a planner datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerForm {
    /// What a planner acts on, in the ego frame, at millimetre precision, in one Ethernet
    /// frame (`docs/planner-object.schema.json`).
    #[default]
    Compact,
    /// The NDJSON line's object, with every set's generators (`docs/fused-object.schema.json`).
    Full,
}

/// `[outputs.mqtt]`: the MQTT uplink (its-client's topic layout).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MqttOutput {
    /// Broker URL: `mqtt://host:port` (TCP) or `mqtts://host:port` (TLS).
    pub broker: String,
    /// MQTT client identifier, also every message's `source_uuid` and a topic level.
    pub client_id: String,
    /// First topic level(s), its-client's namespace (`<prefix>/inQueue/v2x/...`).
    #[serde(default = "default_topic_prefix")]
    pub topic_prefix: String,
    /// MQTT quality of service of the publications (0, 1 or 2).
    #[serde(default = "default_qos")]
    pub qos: u8,
    /// MQTT keep-alive interval, s (5..=3600).
    #[serde(default = "default_keep_alive_s")]
    pub keep_alive_s: u64,
    /// Messages held while the broker is unreachable (1..=1000000); the oldest go first.
    #[serde(default = "default_buffer_messages")]
    pub buffer_messages: u64,
    /// Level of the quadkey topic levels (1..=24): tiles of about 40000 km / 2^level.
    #[serde(default = "default_quadkey_level")]
    pub quadkey_level: u8,
    /// What is published: `fused` (the fused road users), and every `cam`, `cpm` (TS 103
    /// 324's) or `denm` received, in its-client's envelope.
    #[serde(default = "default_mqtt_publish")]
    pub publish: Vec<String>,
    /// its-client `message_format` of relayed CAMs: `asn1/uper` (the received bytes, base64)
    /// or `json/raw` (its-client's JSON). CPMs and DENMs are always `json/raw`, the only form
    /// its-client's schemas give them.
    #[serde(default = "default_cam_format")]
    pub cam_format: String,
    /// TLS files (PEM), with an `mqtts://` broker only.
    pub tls: Option<MqttTls>,
    /// Fused road users of other gateways, read from the same broker.
    pub downlink: Option<MqttDownlink>,
}

/// `[outputs.mqtt.downlink]`: other gateways' fused road users as one more source.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MqttDownlink {
    /// Topic filter subscribed to (wildcards allowed).
    pub topic: String,
    /// Station type the remote sources are listed as; its `[station_types]` bounds give the
    /// vertical offset for moving their sets between tangent planes.
    #[serde(default = "default_downlink_station_type")]
    pub station_type: String,
    /// The accepted publishers: client id (`source_uuid`) -> the station id their road users
    /// are listed under in `sources`.
    pub clients: BTreeMap<String, u32>,
}

fn default_downlink_station_type() -> String {
    "unknown".to_owned()
}

fn default_mqtt_publish() -> Vec<String> {
    vec!["fused".to_owned()]
}

fn default_station_rate_hz() -> u64 {
    100
}

fn default_cam_format() -> String {
    "asn1/uper".to_owned()
}

fn default_topic_prefix() -> String {
    "v2xgw".to_owned()
}

fn default_qos() -> u8 {
    1
}

fn default_keep_alive_s() -> u64 {
    30
}

fn default_buffer_messages() -> u64 {
    2_000
}

fn default_quadkey_level() -> u8 {
    18
}

/// `[outputs.mqtt.tls]`: the broker's CA and, for client authentication, a certificate and
/// its key, all PEM files.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MqttTls {
    /// CA certificate(s) the broker's certificate must chain to.
    pub ca_file: String,
    /// Client certificate chain, with `key_file`.
    pub certificate_file: Option<String>,
    /// Private key of the client certificate (PKCS#8, PKCS#1 or SEC1).
    pub key_file: Option<String>,
}

/// `[metrics]`: the Prometheus text endpoint.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metrics {
    /// Listen address `ip:port`; loopback only, port 1..=65535.
    pub listen: String,
}

/// `[log]`: logging.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Log {
    /// Level of the tracing output (`RUST_LOG` overrides it).
    #[serde(default)]
    pub level: LogLevel,
    /// How each line is written.
    #[serde(default)]
    pub format: LogFormat,
}

/// How log lines are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogFormat {
    /// Text for people: time, level, target, message, fields.
    #[default]
    Text,
    /// One JSON object per line (tracing-subscriber's: `timestamp`, `level`, `fields`,
    /// `target`), for journald exporters and log shippers.
    Json,
}

/// A tracing level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogLevel {
    /// Errors only.
    Error,
    /// Warnings and errors.
    Warn,
    /// Informational messages and above.
    #[default]
    Info,
    /// Debug messages and above.
    Debug,
    /// Everything.
    Trace,
}
