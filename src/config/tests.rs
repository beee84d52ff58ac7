//! Tests of the configuration module: the spec covers the schema and the README, and the
//! cross-key rules' messages.

use std::collections::BTreeSet;

use serde::de::value::{Error as ValueError, StrDeserializer};
use serde::de::IntoDeserializer;
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use v2xgw_codec::link::Framing;

use super::locate::KeyPath;
use super::schema::{LogFormat, LogLevel, PlannerForm, PoseSource};
use super::*;

const EXAMPLE: &str = include_str!("../../config/v2xgw.toml");
const README: &str = include_str!("../../config/README.md");

/// The example with every `(from, to)` applied; each `from` must occur exactly once.
fn edit(edits: &[(&str, &str)]) -> String {
    edits.iter().fold(EXAMPLE.to_owned(), |text, (from, to)| {
        assert_eq!(
            text.matches(from).count(),
            1,
            "`{from}` is in the example once"
        );
        text.replacen(from, to, 1)
    })
}

/// The example with every optional key set (not a valid combination, but every key the
/// schema has).
fn every_key() -> String {
    edit(&[
        ("pose_source = \"cam\"", "pose_source = \"fixed\""),
        ("# [ego.fixed_pose]", "[ego.fixed_pose]"),
        ("# latitude_deg = 59.17 ", "latitude_deg = 59.17 "),
        ("# longitude_deg = 17.63 ", "longitude_deg = 17.63 "),
        ("# altitude_m = 30.0 ", "altitude_m = 30.0 "),
        ("# heading_deg = 90.0 ", "heading_deg = 90.0 "),
        (
            "altitude_m = 30.0\n\n",
            "altitude_m = 30.0\nfirst_fix = false\n\n",
        ),
        ("# allow = [", "allow = ["),
        ("# station_rate_hz = ", "station_rate_hz = "),
        ("# multicast_group = ", "multicast_group = "),
        ("# multicast_interface = ", "multicast_interface = "),
        ("# rotate_bytes = ", "rotate_bytes = "),
        (
            "# [cpm_conventions.passenger_car]",
            "[cpm_conventions.passenger_car]",
        ),
        ("# velocity = ", "velocity = "),
        ("# dimensions = ", "dimensions = "),
        ("# measurement_time = ", "measurement_time = "),
        ("# yaw = ", "yaw = "),
        ("# reference_point = ", "reference_point = "),
        ("# [suspects]", "[suspects]"),
        ("# window_s = ", "window_s = "),
        ("# max_rejected_share = ", "max_rejected_share = "),
        ("# max_conflict_share = ", "max_conflict_share = "),
        ("# min_evidence = ", "min_evidence = "),
        ("# near_m = ", "near_m = "),
        ("# policy = \"apart\"", "policy = \"apart\""),
        ("# [outputs.mqtt]", "[outputs.mqtt]"),
        ("# broker = ", "broker = "),
        ("# client_id = ", "client_id = "),
        ("# topic_prefix = ", "topic_prefix = "),
        ("# qos = ", "qos = "),
        ("# keep_alive_s = ", "keep_alive_s = "),
        ("# buffer_messages = ", "buffer_messages = "),
        ("# quadkey_level = ", "quadkey_level = "),
        ("# publish = ", "publish = "),
        ("# cam_format = ", "cam_format = "),
        ("# [outputs.mqtt.tls]", "[outputs.mqtt.tls]"),
        ("# ca_file = ", "ca_file = "),
        ("# certificate_file = ", "certificate_file = "),
        ("# key_file = ", "key_file = "),
        ("# [outputs.mqtt.downlink]", "[outputs.mqtt.downlink]"),
        ("# topic = ", "topic = "),
        ("# station_type = ", "station_type = "),
        (
            "# [outputs.mqtt.downlink.clients]",
            "[outputs.mqtt.downlink.clients]",
        ),
        ("# edge-sodertalje = ", "edge-sodertalje = "),
        ("# [security]", "[security]"),
        ("# policy = \"log\"", "policy = \"log\""),
        ("# certificates = ", "certificates = "),
    ])
}

/// Every key path of `document`, array elements included.
fn key_paths(document: &DeTable<'_>) -> Vec<KeyPath> {
    fn walk(value: &DeValue<'_>, path: KeyPath, paths: &mut Vec<KeyPath>) {
        match value {
            DeValue::Table(table) => {
                for (key, value) in table.iter() {
                    let path = path.key(key.get_ref());
                    paths.push(path.clone());
                    walk(value.get_ref(), path, paths);
                }
            }
            DeValue::Array(array) => {
                for (index, element) in array.iter().enumerate() {
                    let path = path.index(index);
                    paths.push(path.clone());
                    walk(element.get_ref(), path, paths);
                }
            }
            _ => {}
        }
    }
    let mut paths = Vec::new();
    walk(
        &DeValue::Table(document.clone()),
        KeyPath::default(),
        &mut paths,
    );
    paths
}

/// The messages of loading `text`, with the file named `FILE`.
fn messages(text: &str) -> Vec<String> {
    match load("FILE", text) {
        Ok(_) => Vec::new(),
        Err(errors) => errors.iter().map(ToString::to_string).collect(),
    }
}

/// `FILE:LINE:COL: ` of `needle` inside the first `context` of `text`.
fn at(text: &str, context: &str, needle: &str) -> String {
    let offset = text.find(context).expect("context in text") + context.find(needle).unwrap();
    let (line, column) = locate::line_col(text, offset);
    format!("FILE:{line}:{column}: ")
}

#[test]
fn the_example_loads_and_every_optional_key_is_a_schema_key() {
    assert_eq!(messages(EXAMPLE), Vec::<String>::new());
    let text = every_key();
    // deny_unknown_fields: every key of this text is one of the schema's.
    let config: Config = toml::from_str(&text).expect("every key is a schema key");
    assert!(config.ego.fixed_pose.is_some());
    assert!(config.inputs[0].allow.is_some());
    assert!(config.inputs[0].multicast_interface.is_some());
    assert!(config.outputs.rotate_bytes.is_some());
    assert!(config.cpm_conventions["passenger_car"]
        .reference_point
        .is_some());
}

#[test]
fn cpm_conventions_name_a_station_type_or_id_and_take_only_their_readings() {
    let table = "[cpm_conventions.passenger_car]\nvelocity = \"ground_body\"\n\n\
                 [cpm_conventions.1003]\nyaw = \"clockwise\"\n\n[object_classes.unknown]";
    let text = edit(&[("[object_classes.unknown]", table)]);
    assert_eq!(messages(&text), Vec::<String>::new());
    let typo = text.replace(
        "[cpm_conventions.passenger_car]",
        "[cpm_conventions.passenger_cars]",
    );
    let errors = messages(&typo);
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].contains(
            "key `cpm_conventions.passenger_cars`: `passenger_cars` is not a station type or a \
             station id (did you mean `passenger_car`?)"
        ) && errors[0].ends_with(", or a station id from 0 to 4294967295"),
        "{}",
        errors[0]
    );
    let bad = text.replace("yaw = \"clockwise\"", "yaw = \"cw\"");
    let errors = messages(&bad);
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].contains("key `cpm_conventions.1003.yaw`")
            && errors[0].contains(
                "\"counter_clockwise\", \"clockwise\", \"east_counter_clockwise\" or \"auto\""
            ),
        "{}",
        errors[0]
    );
    let unknown = text.replace("yaw = \"clockwise\"", "speed = \"relative\"");
    assert_eq!(messages(&unknown).len(), 1);
}

#[test]
fn every_key_of_the_schema_has_a_spec() {
    let text = every_key();
    let document = DeTable::parse(&text).unwrap();
    let paths = key_paths(document.get_ref());
    assert!(paths.len() > 100, "{} keys", paths.len());
    for path in paths {
        assert!(spec::lookup(&path).is_some(), "no spec for `{path}`");
    }
}

#[test]
fn every_checked_key_has_a_spec() {
    // The checks debug_assert a spec for each key they look at; these configurations walk
    // every check, including the fixed pose's and the multicast group's.
    let text = every_key().replace("reuse_port = false", "reuse_port = true");
    let _ = validate::check(&toml::from_str(&text).unwrap());
    let _ = validate::check(&toml::from_str(EXAMPLE).unwrap());
}

/// The keys `config/README.md`'s tables document, as [`spec::KEYS`] patterns without a
/// trailing `[]` (an array documents its elements). A heading `` `[a.b]` ``, `` `[[a]]` `` or
/// `` `[a.<name>]` `` documents its table and the tables it is in (`a.b` and `a`; `a`; `a.*`
/// and `a`); each table row under it, a key of that table (`a.b.key`, `a[].key`, `a.*.key`)
/// named in its first cell.
fn readme_keys() -> BTreeSet<String> {
    let mut keys = BTreeSet::new();
    let mut table: Option<String> = None;
    for line in README.lines() {
        if line.starts_with('#') {
            let header = line.split('`').nth(1).filter(|h| h.starts_with('['));
            table = header.map(|header| {
                let array = header.starts_with("[[");
                let pattern = header.trim_matches(['[', ']']).replace("<name>", "*");
                let parents = pattern.match_indices('.').map(|(end, _)| &pattern[..end]);
                keys.extend(parents.map(str::to_owned));
                keys.insert(pattern.clone());
                if array {
                    format!("{pattern}[]")
                } else {
                    pattern
                }
            });
        } else if let Some(row) = line.strip_prefix("| `") {
            let key = row.split('`').next().unwrap_or_default();
            let table = table
                .as_ref()
                .unwrap_or_else(|| panic!("config/README.md: row `{key}` under no table heading"));
            keys.insert(format!("{table}.{key}"));
        }
    }
    keys
}

#[test]
fn the_readme_tables_document_exactly_the_spec_keys() {
    let documented = readme_keys();
    let specified: BTreeSet<String> = spec::KEYS
        .iter()
        .map(|spec| spec.pattern.trim_end_matches("[]").to_owned())
        .collect();
    let undocumented: Vec<_> = specified.difference(&documented).collect();
    assert!(
        undocumented.is_empty(),
        "keys of spec::KEYS that config/README.md's tables lack: {undocumented:?}"
    );
    let unspecified: Vec<_> = documented.difference(&specified).collect();
    assert!(
        unspecified.is_empty(),
        "keys in config/README.md's tables that spec::KEYS lacks: {unspecified:?}"
    );
}

#[test]
fn the_spec_choices_are_the_schema_enums() {
    fn parse<'de, T: Deserialize<'de>>(name: &'de str) -> Result<T, ValueError> {
        let deserializer: StrDeserializer<'de, ValueError> = name.into_deserializer();
        T::deserialize(deserializer)
    }
    for name in spec::POSE_SOURCES {
        assert!(parse::<PoseSource>(name).is_ok(), "{name}");
    }
    for name in spec::LOG_LEVELS {
        assert!(parse::<LogLevel>(name).is_ok(), "{name}");
    }
    for name in spec::LOG_FORMATS {
        assert!(parse::<LogFormat>(name).is_ok(), "{name}");
    }
    for name in spec::PLANNER_FORMS {
        assert!(parse::<PlannerForm>(name).is_ok(), "{name}");
    }
    assert!(parse::<PoseSource>("gps").is_err());
}

#[test]
fn an_input_takes_the_framings_over_udp_and_refuses_the_capture_only_ones() {
    for framing in Framing::ALL {
        let line = format!("framing = \"{framing}\"");
        let text = edit(&[("framing = \"c2p\"", line.as_str())]);
        let refused = format!(
            "{}key `inputs[0].framing`: unknown value \"{framing}\"; allowed: \"c2p\", \
             \"ethernet\", \"gn\", \"btp\", \"facilities\" or \"auto\" (what one datagram holds)",
            at(&text, &line, "\"")
        );
        match load("FILE", &text) {
            Ok(config) => {
                assert!(Framing::OVER_UDP.contains(framing), "{framing} accepted");
                assert_eq!(config.inputs[0].framing, *framing);
            }
            Err(_) => {
                assert!(!Framing::OVER_UDP.contains(framing), "{framing} refused");
                assert_eq!(messages(&text), [refused]);
            }
        }
    }
    // A typo is suggested only a framing that is accepted.
    let typo = messages(&edit(&[("framing = \"c2p\"", "framing = \"ieee8021\"")]));
    assert!(!typo[0].contains("did you mean"), "{typo:?}");
}

#[test]
fn closest_suggests_only_likely_typos() {
    assert_eq!(edit_distance("reuse_prot", "reuse_port"), 1);
    assert_eq!(edit_distance("kitten", "sitting"), 3);
    assert_eq!(edit_distance("", "abc"), 3);
    let names = ["listen", "level", "ndjson"];
    assert_eq!(closest("lisen", names), Some("listen"));
    assert_eq!(closest("levle", names), Some("level"));
    assert_eq!(closest("output", names), None);
    // Two edits in a two-letter name is no typo.
    assert_eq!(closest("gn", ["c2p", "btp"]), None);
}

#[test]
fn a_fixed_pose_is_refused_without_pose_source_fixed() {
    let text = edit(&[
        ("# [ego.fixed_pose]", "[ego.fixed_pose]"),
        ("# latitude_deg = 59.17 ", "latitude_deg = 59.17 "),
        ("# longitude_deg = 17.63 ", "longitude_deg = 17.63 "),
        ("# heading_deg = 90.0 ", "heading_deg = 360.0 "),
    ]);
    assert_eq!(
        messages(&text),
        [format!(
            "{}key `ego.fixed_pose`: given, but pose_source is not \"fixed\"; allowed: \
             [ego.fixed_pose] only with pose_source = \"fixed\"; remove it or set pose_source \
             = \"fixed\"",
            at(&text, "\n[ego.fixed_pose]", "[")
        )]
    );
    let fixed = text.replace("pose_source = \"cam\"", "pose_source = \"fixed\"");
    assert_eq!(
        messages(&fixed),
        [format!(
            "{}key `ego.fixed_pose.heading_deg`: 360 is out of range; allowed: a number >= 0 \
             and < 360 (ego heading clockwise from north, deg)",
            at(&fixed, "heading_deg = 360.0", "360.0")
        )]
    );
}

#[test]
fn the_origin_needs_all_coordinates_or_first_fix_alone() {
    let text = edit(&[("altitude_m = 30.0\n\n", "\n")]);
    assert_eq!(
        messages(&text),
        [format!(
            "{}key `origin.altitude_m`: missing required key: the origin needs all three \
             coordinates; allowed: a number >= -500 and <= 9000 (frame origin's height above \
             the WGS84 ellipsoid, m)",
            at(&text, "[origin]", "[")
        )]
    );
    let both = edit(&[(
        "altitude_m = 30.0\n\n",
        "altitude_m = 30.0\nfirst_fix = true\n\n",
    )]);
    let allowed = "allowed: latitude_deg, longitude_deg and altitude_m, or first_fix = true alone";
    assert_eq!(
        messages(&both),
        [
            format!(
                "{}key `origin.latitude_deg`: given together with first_fix = true; {allowed}",
                at(&both, "latitude_deg = 59.17\n", "59.17")
            ),
            format!(
                "{}key `origin.longitude_deg`: given together with first_fix = true; {allowed}",
                at(&both, "longitude_deg = 17.63\n", "17.63")
            ),
            format!(
                "{}key `origin.altitude_m`: given together with first_fix = true; {allowed}",
                at(&both, "altitude_m = 30.0\nfirst_fix", "30.0")
            ),
        ]
    );
}

#[test]
fn inputs_need_unique_names_and_addresses() {
    let second = "[[inputs]]\nname = \"obu\"\nbind = \"0.0.0.0:7943\"\nframing = \"gn\"\n\n\
                  [station_types.default]";
    let text = edit(&[("[station_types.default]", second)]);
    assert_eq!(
        messages(&text),
        [
            format!(
                "{}key `inputs[1].name`: `obu` is also the name of inputs[0]; allowed: a \
                 non-empty name unique among the inputs (the input's name in metrics and logs)",
                at(
                    &text,
                    "name = \"obu\"\nbind = \"0.0.0.0:7943\"\nframing = \"gn\"",
                    "\""
                )
            ),
            format!(
                "{}key `inputs[1].bind`: `0.0.0.0:7943` is bound by inputs[0] (`obu`) too; \
                 allowed: a different address, or reuse_port = true on both inputs",
                at(&text, "bind = \"0.0.0.0:7943\"\nframing = \"gn\"", "\"")
            ),
        ]
    );
}

#[test]
fn a_multicast_group_must_be_multicast_of_the_bind_family() {
    let unicast = edit(&[(
        "# multicast_group = \"239.118.122.97\"",
        "multicast_group = \"10.0.0.1\"",
    )]);
    assert_eq!(
        messages(&unicast),
        [format!(
            "{}key `inputs[0].multicast_group`: `10.0.0.1` is not a multicast address; \
             allowed: a multicast IP address (224.0.0.0/4 or ff00::/8) of the bind address's \
             family (multicast group to join)",
            at(&unicast, "multicast_group = \"10.0.0.1\"", "\"")
        )]
    );
    let v6 = edit(&[(
        "# multicast_group = \"239.118.122.97\"",
        "multicast_group = \"ff02::1\"",
    )]);
    assert_eq!(
        messages(&v6),
        [format!(
            "{}key `inputs[0].multicast_group`: `ff02::1` is of another IP family than bind \
             `0.0.0.0:7943`; allowed: a multicast IP address (224.0.0.0/4 or ff00::/8) of the \
             bind address's family (multicast group to join)",
            at(&v6, "multicast_group = \"ff02::1\"", "\"")
        )]
    );
}

#[test]
fn outputs_refuse_rotation_of_stdout_and_an_unspecified_planner() {
    let text = edit(&[
        ("# rotate_bytes = 104857600", "rotate_bytes = 104857600"),
        ("planner = \"127.0.0.1:7950\"", "planner = \"0.0.0.0:7950\""),
    ]);
    assert_eq!(
        messages(&text),
        [
            format!(
                "{}key `outputs.rotate_bytes`: given, but ndjson is \"stdout\"; allowed: \
                 rotate_bytes only with an ndjson file path",
                at(&text, "rotate_bytes = 104857600", "104857600")
            ),
            format!(
                "{}key `outputs.planner`: `0.0.0.0` is not a host to send to; allowed: \
                 `ip:port` with a host address and port 1..65535, e.g. \"127.0.0.1:7950\" \
                 (where fused objects are sent as JSON datagrams)",
                at(&text, "planner = \"0.0.0.0:7950\"", "\"")
            ),
        ]
    );
}

/// The example with `[outputs.mqtt]` set to `keys` (TOML lines).
fn with_mqtt(keys: &str) -> String {
    EXAMPLE.replace(
        "planner = \"127.0.0.1:7950\"\n",
        &format!("planner = \"127.0.0.1:7950\"\n[outputs.mqtt]\n{keys}\n"),
    )
}

#[test]
fn the_mqtt_uplink_loads_with_its_defaults() {
    let config = load(
        "FILE",
        &with_mqtt("broker = \"mqtt://[::1]:1883\"\nclient_id = \"truck-1001\""),
    )
    .expect("valid");
    let mqtt = config.outputs.mqtt.expect("mqtt");
    assert_eq!(
        (
            mqtt.topic_prefix.as_str(),
            mqtt.qos,
            mqtt.keep_alive_s,
            mqtt.buffer_messages,
            mqtt.quadkey_level
        ),
        ("v2xgw", 1, 30, 2_000, 18)
    );
}

#[test]
fn the_mqtt_uplink_refuses_what_would_break_its_connection_or_topics() {
    let text = with_mqtt(
        "broker = \"mqtts://broker:8883\"\nclient_id = \"truck/7\"\ntopic_prefix = \"a/+\"\n\
         qos = 3\nquadkey_level = 25",
    );
    let problems = messages(&text);
    let expect = [
        "key `outputs.mqtt.broker`: an mqtts:// broker without [outputs.mqtt.tls]",
        "key `outputs.mqtt.client_id`: `truck/7` has a character outside A-Z a-z 0-9 _ - .",
        "key `outputs.mqtt.topic_prefix`: `a/+` has a wildcard",
        "key `outputs.mqtt.qos`: 3 is out of range; allowed: an integer from 0 to 2",
        "key `outputs.mqtt.quadkey_level`: 25 is out of range",
    ];
    assert_eq!(problems.len(), expect.len(), "{problems:#?}");
    for (problem, expected) in problems.iter().zip(expect) {
        assert!(problem.contains(expected), "{problem}\n  lacks: {expected}");
    }
    let text = with_mqtt(
        "broker = \"mqtt://broker:1883\"\nclient_id = \"t\"\n\
         [outputs.mqtt.tls]\nca_file = \"ca.pem\"\ncertificate_file = \"c.pem\"",
    );
    let problems = messages(&text);
    assert_eq!(problems.len(), 2, "{problems:#?}");
    assert!(problems[0].contains("key `outputs.mqtt.tls`: given, but the broker is mqtt://"));
    assert!(problems[1].contains("key `outputs.mqtt.tls.certificate_file`: given without key_file"));
}

#[test]
fn every_bound_of_a_station_type_is_checked_not_only_the_first() {
    let text = edit(&[
        (
            "fallback_heading_deg = 180.0    # heading half-width",
            "fallback_heading_deg = 270.0    # heading half-width",
        ),
        (
            "max_speed_mps = 10.0            # speed bound without a speed, m/s: a running",
            "max_speed_mps = -1.0            # speed bound without a speed, m/s: a running",
        ),
    ]);
    assert_eq!(
        messages(&text),
        [
            format!(
                "{}key `station_types.pedestrian.fallback_heading_deg`: 270 is out of range; \
                 allowed: a number >= 0 and <= 180 (sender heading half-width without a \
                 confidence, deg)",
                at(&text, "fallback_heading_deg = 270.0", "270.0")
            ),
            format!(
                "{}key `station_types.pedestrian.max_speed_mps`: -1 is out of range; allowed: a \
                 number >= 0 and <= 100 (sender speed bound without a speed, m/s)",
                at(&text, "max_speed_mps = -1.0", "-1.0")
            ),
        ]
    );
}

#[test]
fn station_types_need_a_default() {
    let text = edit(&[("[station_types.default]", "[station_types.unknown]")]);
    assert_eq!(
        messages(&text),
        [format!(
            "{}key `station_types.default`: missing required table: [station_types.default] \
             bounds every type not listed; allowed: a table with every bound of a station type \
             (hard bounds of one sender station type)",
            at(&text, "[station_types.unknown]", "station_types")
        )]
    );
}

#[test]
fn syntax_errors_name_the_key_on_their_line_when_there_is_one() {
    let comma = edit(&[("latitude_deg = 59.17\n", "latitude_deg = 59,17\n")]);
    assert_eq!(
        messages(&comma),
        [format!(
            "{}key `origin.latitude_deg`: invalid TOML: unexpected key or value; allowed: a \
             number >= -90 and <= 90 (WGS84 latitude of the frame origin, deg)",
            at(&comma, "latitude_deg = 59,17", ",")
        )]
    );
    let empty = edit(&[("max_objects = 256\n", "max_objects =\n")]);
    assert_eq!(
        messages(&empty),
        [format!(
            "{}key `tracking.max_objects`: invalid TOML: no value; allowed: an integer from 1 \
             to 10000 (most tracks held at once)",
            at(&empty, "max_objects =\n", "\n")
        )]
    );
    let twice = edit(&[(
        "max_objects = 256\n",
        "max_objects = 256\nmax_objects = 3\n",
    )]);
    assert_eq!(
        messages(&twice),
        [format!(
            "{}invalid TOML: duplicate key `max_objects`; allowed: each key once in its table",
            at(&twice, "max_objects = 3", "m")
        )]
    );
    let header = edit(&[("[tracking]\n", "[tracking\n")]);
    assert_eq!(
        messages(&header),
        [format!(
            "{}invalid TOML: unclosed table; allowed: `]`",
            at(&header, "[tracking\n", "\n")
        )]
    );
}

#[test]
fn a_default_object_class_must_be_the_largest_bounds_of_all() {
    let text = edit(&[(
        "[object_classes.pedestrian]",
        "[object_classes.default]\nmax_acceleration_mps2 = 9.0\nmax_turn_rate_radps = 6.5\n\n\
         [object_classes.pedestrian]",
    )]);
    assert_eq!(
        messages(&text),
        [format!(
            "{}key `object_classes.default.max_acceleration_mps2`: 9 is below \
             object_classes.passenger_car.max_acceleration_mps2 = 10: a class not listed takes \
             the largest bounds of all classes; allowed: a number >= 10 (the largest of every \
             class)",
            at(&text, "max_acceleration_mps2 = 9.0", "9.0")
        )]
    );
    let loose = text.replace(
        "max_acceleration_mps2 = 9.0",
        "max_acceleration_mps2 = 10.0",
    );
    assert_eq!(messages(&loose), Vec::<String>::new());
}

#[test]
fn an_object_class_speed_bound_is_refused_as_no_longer_used() {
    for retired in spec::RETIRED {
        assert!(
            spec::KEYS.iter().all(|key| key.pattern != retired.pattern),
            "`{}` is retired and a key",
            retired.pattern
        );
    }
    let text = edit(&[(
        "max_turn_rate_radps = 2.5 ",
        "max_speed_mps = 21.5\nmax_turn_rate_radps = 2.5 ",
    )]);
    assert_eq!(
        messages(&text),
        [format!(
            "{}key `object_classes.cyclist.max_speed_mps`: no longer used: remove it from every \
             object class: prediction bounds acceleration and turn rate, not speed; allowed: \
             `max_acceleration_mps2` or `max_turn_rate_radps`",
            at(&text, "max_speed_mps = 21.5", "m")
        )]
    );
    // Any other unknown key of a class table is a typo, with its suggestion.
    let typo = edit(&[("max_turn_rate_radps = 2.5 ", "max_turn_rate_radsp = 2.5 ")]);
    assert_eq!(
        messages(&typo),
        [format!(
            "{}key `object_classes.cyclist.max_turn_rate_radsp`: unknown key (did you mean \
             `max_turn_rate_radps`?); allowed: `max_acceleration_mps2` or `max_turn_rate_radps`",
            at(&typo, "max_turn_rate_radsp", "m")
        )]
    );
}
