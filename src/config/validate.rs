//! Value checks that serde cannot express: ranges (from [`super::spec`]), address syntax,
//! names, cross-key rules.

use std::collections::BTreeMap;
use std::net::{IpAddr, SocketAddr};

use v2xgw_frames::{ConventionOverrides, StationBounds, StationType};

use crate::outputs::mqtt::broker::BrokerUrl;
use crate::outputs::mqtt::topic;
use crate::pipeline::senders::SuspectSettings;

use super::locate::KeyPath;
use super::schema::{
    ClassBounds, Config, Ego, Input, MqttDownlink, MqttOutput, Origin, Outputs, PoseSource,
    Tracking,
};
use super::spec;

/// One value problem, by key path; [`super::load`] adds the line and column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The offending key.
    pub path: KeyPath,
    /// What is wrong.
    pub what: String,
    /// What is allowed instead.
    pub allowed: String,
}

/// Collects problems, each under a key path.
#[derive(Default)]
struct Checker {
    problems: Vec<Problem>,
}

impl Checker {
    fn report(&mut self, path: KeyPath, what: impl Into<String>, allowed: impl Into<String>) {
        self.problems.push(Problem {
            path,
            what: what.into(),
            allowed: allowed.into(),
        });
    }

    /// The spec of `path`, which every checked key has (a test walks them all).
    fn spec(path: &KeyPath) -> Option<&'static spec::KeySpec> {
        let found = spec::lookup(path);
        debug_assert!(found.is_some(), "no spec for `{path}`");
        found
    }

    /// `value` must be a number its spec allows.
    fn number(&mut self, path: KeyPath, value: f64) {
        if let Some(spec) = Self::spec(&path) {
            if !spec.kind.allows_number(value) {
                self.report(path, format!("{value} is out of range"), spec.allowed());
            }
        }
    }

    /// `value` must be an integer its spec allows.
    fn integer(&mut self, path: KeyPath, value: u64) {
        if let Some(spec) = Self::spec(&path) {
            if !spec.kind.allows_integer(value) {
                self.report(path, format!("{value} is out of range"), spec.allowed());
            }
        }
    }

    /// A problem with `path`'s value whose allowed values are those of its spec.
    fn against_spec(&mut self, path: KeyPath, what: impl Into<String>) {
        let allowed = Self::spec(&path).map(spec::KeySpec::allowed);
        self.report(path, what, allowed.unwrap_or_default());
    }

    fn non_empty(&mut self, path: KeyPath, value: &str) {
        if value.trim().is_empty() {
            self.against_spec(path, "empty");
        }
    }

    fn socket_addr(&mut self, path: KeyPath, value: &str) -> Option<SocketAddr> {
        let parsed = value.parse::<SocketAddr>().ok();
        if parsed.is_none() {
            let what = if value.parse::<IpAddr>().is_ok() {
                format!("`{value}` has no port")
            } else {
                format!("`{value}` is not an address with a port")
            };
            self.against_spec(path, what);
        }
        parsed
    }

    fn ip_addr(&mut self, path: KeyPath, value: &str) -> Option<IpAddr> {
        let parsed = value.parse::<IpAddr>().ok();
        if parsed.is_none() {
            self.against_spec(path, format!("`{value}` is not an IP address"));
        }
        parsed
    }
}

/// Every value problem of `config` (in table order; [`super::load`] sorts them by line).
pub fn check(config: &Config) -> Vec<Problem> {
    let mut c = Checker::default();
    let root = KeyPath::default();
    ego(&mut c, &root.key("ego"), &config.ego);
    origin(&mut c, &root.key("origin"), &config.origin);
    inputs(&mut c, &root.key("inputs"), &config.inputs);
    station_types(&mut c, &root.key("station_types"), &config.station_types);
    cpm_conventions(
        &mut c,
        &root.key("cpm_conventions"),
        &config.cpm_conventions,
    );
    object_classes(&mut c, &root.key("object_classes"), &config.object_classes);
    tracking(&mut c, &root.key("tracking"), &config.tracking);
    suspects(&mut c, &root.key("suspects"), &config.suspects);
    outputs(&mut c, &root.key("outputs"), &config.outputs);
    c.integer(
        root.key("security").key("certificates"),
        config.security.certificates,
    );
    let listen = root.key("metrics").key("listen");
    if let Some(addr) = c.socket_addr(listen.clone(), &config.metrics.listen) {
        if !addr.ip().is_loopback() {
            c.against_spec(
                listen,
                format!(
                    "`{}` is not a loopback address (the endpoint has no authentication)",
                    addr.ip()
                ),
            );
        } else if addr.port() == 0 {
            c.against_spec(listen, "port 0 is not a port to listen on");
        }
    }
    c.problems
}

fn latitude_longitude(c: &mut Checker, path: &KeyPath, latitude_deg: f64, longitude_deg: f64) {
    c.number(path.key("latitude_deg"), latitude_deg);
    c.number(path.key("longitude_deg"), longitude_deg);
}

fn ego(c: &mut Checker, path: &KeyPath, ego: &Ego) {
    c.number(path.key("length_m"), ego.length_m);
    c.number(path.key("width_m"), ego.width_m);
    let pose_path = path.key("fixed_pose");
    match (ego.pose_source, &ego.fixed_pose) {
        (PoseSource::Fixed, None) => c.against_spec(
            pose_path,
            "missing required table: pose_source = \"fixed\" needs it",
        ),
        (PoseSource::Fixed, Some(pose)) => {
            latitude_longitude(c, &pose_path, pose.latitude_deg, pose.longitude_deg);
            c.number(pose_path.key("altitude_m"), pose.altitude_m);
            c.number(pose_path.key("heading_deg"), pose.heading_deg);
        }
        (PoseSource::Cam | PoseSource::Nav, Some(_)) => c.report(
            pose_path,
            "given, but pose_source is not \"fixed\"",
            "[ego.fixed_pose] only with pose_source = \"fixed\"; remove it or set \
             pose_source = \"fixed\"",
        ),
        (PoseSource::Cam | PoseSource::Nav, None) => {}
    }
}

fn origin(c: &mut Checker, path: &KeyPath, origin: &Origin) {
    let keys = ["latitude_deg", "longitude_deg", "altitude_m"];
    let coordinates = [origin.latitude_deg, origin.longitude_deg, origin.altitude_m];
    let allowed = "latitude_deg, longitude_deg and altitude_m, or first_fix = true alone";
    if origin.first_fix {
        for (key, value) in keys.into_iter().zip(coordinates) {
            if value.is_some() {
                c.report(
                    path.key(key),
                    "given together with first_fix = true",
                    allowed,
                );
            }
        }
        return;
    }
    if coordinates.iter().all(Option::is_none) {
        c.report(
            path.clone(),
            "no coordinates and no first_fix = true",
            allowed,
        );
        return;
    }
    for (key, value) in keys.into_iter().zip(coordinates) {
        match value {
            Some(value) => c.number(path.key(key), value),
            None => c.against_spec(
                path.key(key),
                "missing required key: the origin needs all three coordinates",
            ),
        }
    }
}

fn inputs(c: &mut Checker, path: &KeyPath, inputs: &[Input]) {
    if inputs.is_empty() {
        c.against_spec(path.clone(), "no input");
    }
    let mut names = BTreeMap::new();
    let mut binds: BTreeMap<SocketAddr, (usize, &Input)> = BTreeMap::new();
    for (index, input) in inputs.iter().enumerate() {
        let path = path.index(index);
        c.non_empty(path.key("name"), &input.name);
        if let Some(first) = names.insert(input.name.as_str(), index) {
            c.against_spec(
                path.key("name"),
                format!("`{}` is also the name of inputs[{first}]", input.name),
            );
        }
        let bind = c.socket_addr(path.key("bind"), &input.bind);
        if let Some(bind) = bind {
            if bind.port() == 0 {
                c.against_spec(path.key("bind"), "port 0 is not a port to receive on");
            }
            if let Some((first, other)) = binds.insert(bind, (index, input)) {
                if !(input.reuse_port && other.reuse_port) {
                    c.report(
                        path.key("bind"),
                        format!(
                            "`{bind}` is bound by inputs[{first}] (`{}`) too",
                            other.name
                        ),
                        "a different address, or reuse_port = true on both inputs",
                    );
                } else if input.framing != other.framing {
                    c.report(
                        path.key("framing"),
                        format!(
                            "differs from inputs[{first}] (`{}`) on the same address",
                            other.name
                        ),
                        format!("the same framing as inputs[{first}]"),
                    );
                }
            }
        }
        multicast(c, &path, input, bind);
        c.integer(path.key("station_rate_hz"), input.station_rate_hz);
        if let Some(bytes) = input.receive_buffer_bytes {
            c.integer(path.key("receive_buffer_bytes"), bytes);
        }
        if let Some(allow) = &input.allow {
            if allow.is_empty() {
                c.report(
                    path.key("allow"),
                    "empty: it would reject every datagram",
                    "one or more source IP addresses, or no `allow` key to accept any source",
                );
            }
            for (i, source) in allow.iter().enumerate() {
                c.ip_addr(path.key("allow").index(i), source);
            }
        }
    }
}

fn multicast(c: &mut Checker, path: &KeyPath, input: &Input, bind: Option<SocketAddr>) {
    let Some(group) = &input.multicast_group else {
        if input.multicast_interface.is_some() {
            c.report(
                path.key("multicast_interface"),
                "given without multicast_group",
                "multicast_interface only together with multicast_group",
            );
        }
        return;
    };
    let group_path = path.key("multicast_group");
    let Some(group) = c.ip_addr(group_path.clone(), group) else {
        return;
    };
    if !group.is_multicast() {
        c.against_spec(group_path, format!("`{group}` is not a multicast address"));
    } else if let Some(bind) = bind.filter(|b| b.is_ipv4() != group.is_ipv4()) {
        c.against_spec(
            group_path,
            format!("`{group}` is of another IP family than bind `{bind}`"),
        );
    }
    if let Some(interface) = &input.multicast_interface {
        let interface_path = path.key("multicast_interface");
        if interface.trim().is_empty() {
            c.against_spec(interface_path, "empty");
        } else if group.is_ipv4() && interface.parse::<std::net::Ipv4Addr>().is_err() {
            c.against_spec(
                interface_path,
                format!("`{interface}` is not an IPv4 address, as an IPv4 group needs"),
            );
        }
    }
}

/// `name` must be one of `names`; `kind` names what it should be ("a station type").
fn name_in(c: &mut Checker, path: &KeyPath, name: &str, names: &[String], kind: &str) {
    name_in_or(c, path, name, names, kind, None);
}

/// [`name_in`], where `otherwise` (in words) would also do.
fn name_in_or(
    c: &mut Checker,
    path: &KeyPath,
    name: &str,
    names: &[String],
    kind: &str,
    otherwise: Option<&str>,
) {
    if names.iter().any(|n| n == name) {
        return;
    }
    let mut what = format!("`{name}` is not {kind}");
    if let Some(close) = super::closest(name, names.iter().map(String::as_str)) {
        what.push_str(&format!(" (did you mean `{close}`?)"));
    }
    let mut allowed = names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ");
    if let Some(otherwise) = otherwise {
        allowed.push_str(&format!(", or {otherwise}"));
    }
    c.report(path.clone(), what, allowed);
}

fn station_types(c: &mut Checker, path: &KeyPath, types: &BTreeMap<String, StationBounds>) {
    if !types.contains_key("default") {
        c.against_spec(
            path.key("default"),
            "missing required table: [station_types.default] bounds every type not listed",
        );
    }
    let names = table_names();
    for (name, bounds) in types {
        let path = path.key(name);
        name_in(c, &path, name, &names, "a station type");
        // Every field, by its serde name, so that a field frames adds is checked too (a
        // missing spec is caught by the tests).
        let before = c.problems.len();
        if let Ok(fields) = toml::Table::try_from(bounds) {
            for (field, value) in fields {
                let value = value.as_float().unwrap_or(f64::NAN);
                c.number(path.key(&field), value);
            }
        }
        // frames' own invariants, should they ever be stricter than the spec's ranges.
        if c.problems.len() == before {
            if let Err(error) = bounds.validate() {
                c.report(
                    path.clone(),
                    error.to_string(),
                    "bounds that frames accepts",
                );
            }
        }
    }
}

/// The names a `[station_types.<name>]` or `[object_classes.<name>]` table may have:
/// `default` and every station type's.
fn table_names() -> Vec<String> {
    std::iter::once("default".to_owned())
        .chain(StationType::NAMED.iter().map(|t| t.name().to_owned()))
        .collect()
}

/// Every `[cpm_conventions.<sender>]` table names `default`, a station type or a station id.
fn cpm_conventions(
    c: &mut Checker,
    path: &KeyPath,
    tables: &BTreeMap<String, ConventionOverrides>,
) {
    let names = table_names();
    for name in tables.keys() {
        if name.parse::<u32>().is_err() {
            name_in_or(
                c,
                &path.key(name),
                name,
                &names,
                "a station type or a station id",
                Some("a station id from 0 to 4294967295"),
            );
        }
    }
}

fn object_classes(c: &mut Checker, path: &KeyPath, classes: &BTreeMap<String, ClassBounds>) {
    if classes.is_empty() {
        c.against_spec(path.clone(), "no object class");
    }
    let names = table_names();
    for (name, class) in classes {
        let path = path.key(name);
        name_in(c, &path, name, &names, "an object class");
        c.number(
            path.key("max_acceleration_mps2"),
            class.max_acceleration_mps2,
        );
        c.number(path.key("max_turn_rate_radps"), class.max_turn_rate_radps);
    }
    // A class not listed takes the largest bounds of all, so `default` must be them; an
    // object without a class may be any road user, so `unknown` must bound every class too.
    type Reason = fn(&str) -> String;
    let catch_alls: [(&str, Reason); 2] = [
        ("default", |_| {
            "a class not listed takes the largest bounds of all classes".to_owned()
        }),
        ("unknown", |name| {
            format!("an object without a class may be a {name}")
        }),
    ];
    for (catch_all, reason) in catch_alls {
        if let Some(class) = classes.get(catch_all) {
            bounds_every_class(c, &path.key(catch_all), class, classes, reason);
        }
    }
}

/// `catch_all` (at `path`) must be at least as loose as every class in each bound; `reason`
/// says why, given the name of the class it is below.
fn bounds_every_class(
    c: &mut Checker,
    path: &KeyPath,
    catch_all: &ClassBounds,
    classes: &BTreeMap<String, ClassBounds>,
    reason: fn(&str) -> String,
) {
    type Field = fn(&ClassBounds) -> f64;
    let fields: [(&str, Field); 2] = [
        ("max_acceleration_mps2", |c| c.max_acceleration_mps2),
        ("max_turn_rate_radps", |c| c.max_turn_rate_radps),
    ];
    for (field, get) in fields {
        let loosest = classes
            .iter()
            .filter(|(_, class)| get(class) > get(catch_all))
            // The first (by name) of the loosest.
            .min_by(|a, b| get(b.1).total_cmp(&get(a.1)));
        if let Some((name, class)) = loosest {
            let reason = reason(name);
            c.report(
                path.key(field),
                format!(
                    "{} is below object_classes.{name}.{field} = {}: {reason}",
                    get(catch_all),
                    get(class)
                ),
                format!("a number >= {} (the largest of every class)", get(class)),
            );
        }
    }
}

fn tracking(c: &mut Checker, path: &KeyPath, tracking: &Tracking) {
    c.number(path.key("timeout_s"), tracking.timeout_s);
    c.integer(path.key("max_objects"), tracking.max_objects.into());
    c.integer(path.key("reduction_order"), tracking.reduction_order.into());
    c.integer(path.key("stale_after_ms"), tracking.stale_after_ms);
    c.integer(
        path.key("future_tolerance_ms"),
        tracking.future_tolerance_ms,
    );
}

fn suspects(c: &mut Checker, path: &KeyPath, suspects: &SuspectSettings) {
    c.number(path.key("window_s"), suspects.window_s);
    c.number(path.key("max_rejected_share"), suspects.max_rejected_share);
    c.number(path.key("max_conflict_share"), suspects.max_conflict_share);
    c.integer(path.key("min_evidence"), suspects.min_evidence);
    c.number(path.key("near_m"), suspects.near_m);
}

fn outputs(c: &mut Checker, path: &KeyPath, outputs: &Outputs) {
    c.non_empty(path.key("ndjson"), &outputs.ndjson);
    if let Some(bytes) = outputs.rotate_bytes {
        if outputs.ndjson == "stdout" {
            c.report(
                path.key("rotate_bytes"),
                "given, but ndjson is \"stdout\"",
                "rotate_bytes only with an ndjson file path",
            );
        } else {
            c.integer(path.key("rotate_bytes"), bytes);
        }
    }
    if let Some(planner) = &outputs.planner {
        let planner_path = path.key("planner");
        if let Some(addr) = c.socket_addr(planner_path.clone(), planner) {
            if addr.ip().is_unspecified() {
                c.against_spec(
                    planner_path,
                    format!("`{}` is not a host to send to", addr.ip()),
                );
            } else if addr.port() == 0 {
                c.against_spec(planner_path, "port 0 is not a port to send to");
            }
        }
    }
    if let Some(mqtt) = &outputs.mqtt {
        mqtt_output(c, &path.key("mqtt"), mqtt);
    }
}

fn mqtt_output(c: &mut Checker, path: &KeyPath, mqtt: &MqttOutput) {
    let broker = BrokerUrl::parse(&mqtt.broker);
    if let Err(what) = &broker {
        c.against_spec(path.key("broker"), what.clone());
    }
    if let Some(what) = topic::client_id_problem(&mqtt.client_id) {
        c.against_spec(path.key("client_id"), what);
    }
    if let Some(what) = topic::prefix_problem(&mqtt.topic_prefix) {
        c.against_spec(path.key("topic_prefix"), what);
    }
    c.integer(path.key("qos"), u64::from(mqtt.qos));
    c.integer(path.key("keep_alive_s"), mqtt.keep_alive_s);
    c.integer(path.key("buffer_messages"), mqtt.buffer_messages);
    c.integer(path.key("quadkey_level"), u64::from(mqtt.quadkey_level));
    for (index, what) in mqtt.publish.iter().enumerate() {
        if !spec::MQTT_PUBLISH.contains(&what.as_str()) {
            c.against_spec(
                path.key("publish").index(index),
                format!("`{what}` cannot be published"),
            );
        }
    }
    if !spec::CAM_FORMATS.contains(&mqtt.cam_format.as_str()) {
        c.against_spec(
            path.key("cam_format"),
            format!("`{}` is no its-client message format", mqtt.cam_format),
        );
    }
    if let Some(downlink) = &mqtt.downlink {
        mqtt_downlink(c, &path.key("downlink"), downlink, &mqtt.client_id);
    }
    let tls_broker = broker.as_ref().is_ok_and(|b| b.tls);
    let Some(tls) = &mqtt.tls else {
        if tls_broker {
            c.report(
                path.key("broker"),
                "an mqtts:// broker without [outputs.mqtt.tls]",
                "mqtts:// with a tls table naming at least ca_file",
            );
        }
        return;
    };
    let tls_path = path.key("tls");
    if !tls_broker && broker.is_ok() {
        c.report(
            tls_path.clone(),
            "given, but the broker is mqtt://",
            "a tls table only with an mqtts:// broker",
        );
    }
    c.non_empty(tls_path.key("ca_file"), &tls.ca_file);
    let pairing = "certificate_file and key_file together, or neither";
    match (&tls.certificate_file, &tls.key_file) {
        (Some(_), None) => c.report(
            tls_path.key("certificate_file"),
            "given without key_file",
            pairing,
        ),
        (None, Some(_)) => c.report(
            tls_path.key("key_file"),
            "given without certificate_file",
            pairing,
        ),
        _ => {}
    }
}

fn mqtt_downlink(c: &mut Checker, path: &KeyPath, downlink: &MqttDownlink, own_id: &str) {
    if let Some(what) = topic::filter_problem(&downlink.topic) {
        c.against_spec(path.key("topic"), what);
    }
    name_in(
        c,
        &path.key("station_type"),
        &downlink.station_type,
        &table_names()[1..],
        "a station type",
    );
    let clients = path.key("clients");
    if downlink.clients.is_empty() {
        c.against_spec(clients.clone(), "no client listed");
    }
    let mut station_ids = BTreeMap::new();
    for (client, &station_id) in &downlink.clients {
        let entry = clients.key(client);
        if let Some(what) = topic::client_id_problem(client) {
            c.report(
                entry.clone(),
                what,
                "a client id as outputs.mqtt.client_id allows",
            );
        } else if client == own_id {
            c.report(
                entry.clone(),
                "this gateway's own client id",
                "other gateways' client ids (its own messages are never read back)",
            );
        }
        if let Some(other) = station_ids.insert(station_id, client) {
            c.report(
                entry,
                format!("station id {station_id} is also `{other}`'s"),
                "a station id of its own per client",
            );
        }
    }
}
