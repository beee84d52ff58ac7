//! End to end: `v2xgw check-config` on the bundled example and on broken copies of it, each
//! with the exact message a user sees.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The bundled example, relative to the repository root.
const EXAMPLE: &str = "config/v2xgw.toml";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn example() -> String {
    std::fs::read_to_string(repo().join(EXAMPLE)).expect("the example is readable")
}

/// What `v2xgw check-config` did: exit code, stdout, stderr.
struct Outcome {
    code: i32,
    stdout: String,
    stderr: String,
}

fn check_config(file: &Path) -> Outcome {
    let output = Command::new(env!("CARGO_BIN_EXE_v2xgw"))
        .arg("check-config")
        .arg(file)
        .current_dir(repo())
        .output()
        .expect("v2xgw runs");
    Outcome {
        code: output.status.code().expect("v2xgw exits"),
        stdout: String::from_utf8(output.stdout).unwrap(),
        stderr: String::from_utf8(output.stderr).unwrap(),
    }
}

/// A temporary file named after the test, removed when dropped.
struct TempFile(PathBuf);

impl TempFile {
    fn new(test: &str, contents: &[u8]) -> Self {
        let path = std::env::temp_dir().join(format!(
            "v2xgw-config-test-{}-{test}.toml",
            std::process::id()
        ));
        std::fs::write(&path, contents).expect("the temporary file is writable");
        Self(path)
    }

    fn name(&self) -> String {
        self.0.display().to_string()
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// The example with every `(from, to)` applied; each `from` must occur exactly once.
fn edit(edits: &[(&str, &str)]) -> String {
    edits.iter().fold(example(), |text, (from, to)| {
        assert_eq!(
            text.matches(from).count(),
            1,
            "`{from}` is in the example once"
        );
        text.replacen(from, to, 1)
    })
}

/// 1-based line and column of `needle` inside the first occurrence of `context` in `text`.
fn position(text: &str, context: &str, needle: &str) -> (usize, usize) {
    let start = text
        .find(context)
        .unwrap_or_else(|| panic!("`{context}` is in the text"));
    let within = context
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` is in `{context}`"));
    let before = &text[..start + within];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1,
    )
}

/// Runs `check-config` on `text` written to a temporary file; asserts exit code 1, nothing on
/// stdout, and returns stderr with the file's name replaced by `FILE`.
fn rejected(test: &str, text: &str) -> String {
    let file = TempFile::new(test, text.as_bytes());
    let outcome = check_config(&file.0);
    assert_eq!(outcome.code, 1, "exit code; stderr: {}", outcome.stderr);
    assert_eq!(outcome.stdout, "");
    outcome.stderr.replace(&file.name(), "FILE")
}

#[test]
fn the_bundled_example_is_valid() {
    let outcome = check_config(Path::new(EXAMPLE));
    assert_eq!(outcome.stderr, "");
    assert_eq!(outcome.stdout, "config/v2xgw.toml: ok\n");
    assert_eq!(outcome.code, 0);
}

#[test]
fn an_unknown_key_names_the_key_suggests_the_closest_and_lists_the_allowed() {
    let text = edit(&[(
        "reuse_port = false\n",
        "reuse_port = false\nreuse_prot = true\n",
    )]);
    let (line, column) = position(&text, "reuse_prot = true", "reuse_prot");
    assert_eq!(
        rejected("unknown-key", &text),
        format!(
            "FILE:{line}:{column}: key `inputs[0].reuse_prot`: unknown key (did you mean \
             `reuse_port`?); allowed: `name`, `bind`, `framing`, `multicast_group`, \
             `multicast_interface`, `reuse_port`, `receive_buffer_bytes`, `allow`, \
             `station_rate_hz`\n"
        )
    );
}

#[test]
fn an_unknown_table_is_an_unknown_key_of_the_document() {
    let text = edit(&[("[metrics]\n", "[metric]\n")]);
    let (line, column) = position(&text, "[metric]", "metric");
    assert_eq!(
        rejected("unknown-table", &text),
        format!(
            "FILE:{line}:{column}: key `metric`: unknown key (did you mean `metrics`?); \
             allowed: `ego`, `origin`, `inputs`, `station_types`, `cpm_conventions`, \
             `object_classes`, `tracking`, `suspects`, `outputs`, `metrics`, `log`, `security`\n"
        )
    );
}

#[test]
fn a_string_for_a_number_is_a_wrong_type_with_the_range_and_unit() {
    let text = edit(&[("length_m = 12.0\n", "length_m = \"12\"\n")]);
    let (line, column) = position(&text, "length_m = \"12\"", "\"12\"");
    assert_eq!(
        rejected("wrong-type-string", &text),
        format!(
            "FILE:{line}:{column}: key `ego.length_m`: \"12\" is a string, not a number; \
             allowed: a number > 0 and <= 30 (length of the ego vehicle's bounding box, m)\n"
        )
    );
}

#[test]
fn a_float_for_an_integer_is_a_wrong_type() {
    let text = edit(&[("station_id = 1001\n", "station_id = 1001.5\n")]);
    let (line, column) = position(&text, "station_id = 1001.5", "1001.5");
    assert_eq!(
        rejected("wrong-type-float", &text),
        format!(
            "FILE:{line}:{column}: key `ego.station_id`: 1001.5 is a float, not an integer; \
             allowed: an integer from 0 to 4294967295 (ETSI StationID of the ego station)\n"
        )
    );
}

#[test]
fn a_number_for_a_choice_is_a_wrong_type_listing_the_choices() {
    let text = edit(&[("level = \"info\"\n", "level = 3\n")]);
    let (line, column) = position(&text, "level = 3", "3");
    assert_eq!(
        rejected("wrong-type-choice", &text),
        format!(
            "FILE:{line}:{column}: key `log.level`: 3 is an integer, not a string; allowed: \
             \"error\", \"warn\", \"info\", \"debug\" or \"trace\" (tracing level)\n"
        )
    );
}

#[test]
fn a_string_for_a_list_is_a_wrong_type() {
    let text = edit(&[(
        "# allow = [\"192.168.20.2\"]\n",
        "allow = \"192.168.20.2\"\n",
    )]);
    let (line, column) = position(&text, "allow = \"192.168.20.2\"", "\"");
    assert_eq!(
        rejected("wrong-type-list", &text),
        format!(
            "FILE:{line}:{column}: key `inputs[0].allow`: \"192.168.20.2\" is a string, not \
             an array of strings; allowed: an array of IPv4 or IPv6 addresses, e.g. \
             [\"192.168.20.2\"] (source addresses accepted)\n"
        )
    );
}

#[test]
fn an_unknown_choice_lists_the_choices_and_suggests_the_closest() {
    let text = edit(&[("pose_source = \"cam\"\n", "pose_source = \"nva\"\n")]);
    let (line, column) = position(&text, "pose_source = \"nva\"", "\"nva\"");
    assert_eq!(
        rejected("unknown-choice", &text),
        format!(
            "FILE:{line}:{column}: key `ego.pose_source`: unknown value \"nva\" (did you mean \
             `nav`?); allowed: \"cam\", \"nav\" or \"fixed\" (where the ego pose comes from)\n"
        )
    );
}

#[test]
fn a_missing_key_is_reported_at_its_table_with_what_it_takes() {
    let text = edit(&[("width_m = 2.55\n", "")]);
    let (line, column) = position(&text, "[ego]", "[");
    assert_eq!(
        rejected("missing-key", &text),
        format!(
            "FILE:{line}:{column}: key `ego.width_m`: missing required key; allowed: a number \
             > 0 and <= 5 (width of the ego vehicle's bounding box, m)\n"
        )
    );
}

#[test]
fn a_missing_bound_of_a_station_type_names_the_station_type() {
    let text = edit(&[(
        "max_width_m = 2.2               # width without one, m: cars are at most about 2.1 m\n",
        "",
    )]);
    let (line, column) = position(&text, "[station_types.passenger_car]", "[");
    assert_eq!(
        rejected("missing-bound", &text),
        format!(
            "FILE:{line}:{column}: key `station_types.passenger_car.max_width_m`: missing \
             required key; allowed: a number >= 0 (sender width without one, m)\n"
        )
    );
}

#[test]
fn a_missing_table_says_what_it_holds() {
    let text = edit(&[(
        "[metrics]\n# Prometheus text endpoint (HTTP), loopback only: \"127.0.0.1:PORT\" or \
         \"[::1]:PORT\".\nlisten = \"127.0.0.1:9187\"\n",
        "",
    )]);
    assert_eq!(
        rejected("missing-table", &text),
        "FILE:1:1: key `metrics`: missing required table; allowed: a [metrics] table with \
         listen (the Prometheus endpoint)\n"
    );
}

#[test]
fn a_missing_fixed_pose_is_required_by_the_pose_source() {
    let text = edit(&[("pose_source = \"cam\"\n", "pose_source = \"fixed\"\n")]);
    let (line, column) = position(&text, "[ego]", "[");
    assert_eq!(
        rejected("missing-fixed-pose", &text),
        format!(
            "FILE:{line}:{column}: key `ego.fixed_pose`: missing required table: pose_source = \
             \"fixed\" needs it; allowed: an [ego.fixed_pose] table with latitude_deg, \
             longitude_deg, heading_deg and optionally altitude_m (the ego pose when \
             pose_source = \"fixed\")\n"
        )
    );
}

#[test]
fn an_out_of_range_number_gives_the_range_and_unit() {
    let text = edit(&[("timeout_s = 2.0\n", "timeout_s = 0.0\n")]);
    let (line, column) = position(&text, "timeout_s = 0.0", "0.0");
    assert_eq!(
        rejected("out-of-range", &text),
        format!(
            "FILE:{line}:{column}: key `tracking.timeout_s`: 0 is out of range; allowed: a \
             number > 0 and <= 60 (time without an update before a track is dropped, s)\n"
        )
    );
}

#[test]
fn a_negative_station_id_is_out_of_range() {
    let text = edit(&[("station_id = 1001\n", "station_id = -3\n")]);
    let (line, column) = position(&text, "station_id = -3", "-3");
    assert_eq!(
        rejected("out-of-range-integer", &text),
        format!(
            "FILE:{line}:{column}: key `ego.station_id`: -3 is out of range; allowed: an \
             integer from 0 to 4294967295 (ETSI StationID of the ego station)\n"
        )
    );
}

#[test]
fn an_unclassified_object_class_must_bound_every_class() {
    let text = edit(&[(
        "max_turn_rate_radps = 6.5       # bound on |d heading / dt|, rad/s (0..10): the pedestrian's\n",
        "max_turn_rate_radps = 2.0\n",
    )]);
    let (line, column) = position(&text, "max_turn_rate_radps = 2.0", "2.0");
    assert_eq!(
        rejected("unknown-class-bound", &text),
        format!(
            "FILE:{line}:{column}: key `object_classes.unknown.max_turn_rate_radps`: 2 is below \
             object_classes.pedestrian.max_turn_rate_radps = 6.5: an object without a class \
             may be a pedestrian; allowed: a number >= 6.5 (the largest of every class)\n"
        )
    );
}

/// The station type names, as the messages list them.
const STATION_TYPE_NAMES: &str = "`unknown`, `pedestrian`, `cyclist`, `moped`, `motorcycle`, \
     `passenger_car`, `bus`, `light_truck`, `heavy_truck`, `trailer`, `special_vehicle`, \
     `tram`, `light_vru_vehicle`, `animal`, `agricultural`, `road_side_unit`";

#[test]
fn a_bad_station_type_name_lists_the_etsi_names() {
    let text = edit(&[("[station_types.cyclist]\n", "[station_types.truck]\n")]);
    let (line, column) = position(&text, "[station_types.truck]", "[");
    assert_eq!(
        rejected("station-type", &text),
        format!(
            "FILE:{line}:{column}: key `station_types.truck`: `truck` is not a station type; \
             allowed: `default`, {STATION_TYPE_NAMES}\n"
        )
    );
}

#[test]
fn a_misspelt_station_type_name_suggests_the_closest() {
    let text = edit(&[(
        "[station_types.heavy_truck]\n",
        "[station_types.heavy_trucks]\n",
    )]);
    let (line, column) = position(&text, "[station_types.heavy_trucks]", "[");
    assert_eq!(
        rejected("station-type-typo", &text),
        format!(
            "FILE:{line}:{column}: key `station_types.heavy_trucks`: `heavy_trucks` is not a \
             station type (did you mean `heavy_truck`?); allowed: `default`, \
             {STATION_TYPE_NAMES}\n"
        )
    );
}

#[test]
fn a_bad_object_class_name_lists_the_class_names() {
    let text = edit(&[("[object_classes.cyclist]\n", "[object_classes.bicycle]\n")]);
    let (line, column) = position(&text, "[object_classes.bicycle]", "[");
    assert_eq!(
        rejected("object-class", &text),
        format!(
            "FILE:{line}:{column}: key `object_classes.bicycle`: `bicycle` is not an object \
             class; allowed: `default`, {STATION_TYPE_NAMES}\n"
        )
    );
}

#[test]
fn a_metrics_address_that_is_not_loopback_is_refused() {
    let text = edit(&[(
        "listen = \"127.0.0.1:9187\"\n",
        "listen = \"0.0.0.0:9187\"\n",
    )]);
    let (line, column) = position(&text, "listen = \"0.0.0.0:9187\"", "\"");
    assert_eq!(
        rejected("metrics-not-loopback", &text),
        format!(
            "FILE:{line}:{column}: key `metrics.listen`: `0.0.0.0` is not a loopback address \
             (the endpoint has no authentication); allowed: \"127.0.0.1:PORT\" or \
             \"[::1]:PORT\" with PORT 1..65535 (address of the Prometheus endpoint, loopback \
             only)\n"
        )
    );
}

#[test]
fn a_bind_address_without_port_is_refused() {
    let text = edit(&[("bind = \"0.0.0.0:7943\"\n", "bind = \"0.0.0.0\"\n")]);
    let (line, column) = position(&text, "bind = \"0.0.0.0\"", "\"");
    assert_eq!(
        rejected("bind-no-port", &text),
        format!(
            "FILE:{line}:{column}: key `inputs[0].bind`: `0.0.0.0` has no port; allowed: \
             `IPv4:port` or `[IPv6]:port` with port 1..65535, e.g. \"0.0.0.0:7943\" (address \
             and UDP port to receive on)\n"
        )
    );
}

#[test]
fn a_bind_address_that_is_not_an_address_is_refused() {
    let text = edit(&[(
        "bind = \"0.0.0.0:7943\"\n",
        "bind = \"192.168.20.300:7943\"\n",
    )]);
    let (line, column) = position(&text, "bind = \"192.168.20.300:7943\"", "\"");
    assert_eq!(
        rejected("bind-bad-address", &text),
        format!(
            "FILE:{line}:{column}: key `inputs[0].bind`: `192.168.20.300:7943` is not an \
             address with a port; allowed: `IPv4:port` or `[IPv6]:port` with port 1..65535, \
             e.g. \"0.0.0.0:7943\" (address and UDP port to receive on)\n"
        )
    );
}

#[test]
fn every_value_error_is_reported_in_file_order() {
    let text = edit(&[
        (
            "listen = \"127.0.0.1:9187\"\n",
            "listen = \"0.0.0.0:9187\"\n",
        ),
        ("timeout_s = 2.0\n", "timeout_s = 0.0\n"),
        ("bind = \"0.0.0.0:7943\"\n", "bind = \"0.0.0.0:0\"\n"),
    ]);
    let lines: Vec<String> = rejected("several", &text)
        .lines()
        .map(|line| line.split(": ").nth(1).unwrap_or_default().to_owned())
        .collect();
    assert_eq!(
        lines,
        [
            "key `inputs[0].bind`",
            "key `tracking.timeout_s`",
            "key `metrics.listen`"
        ]
    );
}

#[test]
fn a_syntax_error_names_the_key_on_its_line() {
    let text = edit(&[("max_objects = 256\n", "max_objects = 256 256\n")]);
    let (line, column) = position(&text, "max_objects = 256 256", "256 256");
    assert_eq!(
        rejected("syntax", &text),
        format!(
            "FILE:{line}:{column}: key `tracking.max_objects`: invalid TOML: `256 256` is not \
             a value; allowed: an integer from 1 to 10000 (most tracks held at once)\n"
        )
    );
}

#[test]
fn a_file_that_is_not_utf8_is_refused_at_the_first_bad_byte() {
    let file = TempFile::new("not-utf8", b"[ego]\nstation_id = 1\xff\n");
    let outcome = check_config(&file.0);
    assert_eq!(outcome.code, 1);
    assert_eq!(
        outcome.stderr,
        format!(
            "{}:2:15: byte 0xff is not UTF-8 text; allowed: a TOML file in UTF-8\n",
            file.name()
        )
    );
}

#[test]
fn an_unreadable_file_is_exit_code_2() {
    let missing = std::env::temp_dir().join(format!(
        "v2xgw-config-test-{}-absent.toml",
        std::process::id()
    ));
    let outcome = check_config(&missing);
    assert_eq!(outcome.code, 2);
    assert_eq!(outcome.stdout, "");
    assert_eq!(
        outcome.stderr,
        format!(
            "v2xgw: cannot read {}: No such file or directory (os error 2)\n",
            missing.display()
        )
    );
    let directory = check_config(&std::env::temp_dir());
    assert_eq!(directory.code, 2);
    assert!(
        directory.stderr.starts_with(&format!(
            "v2xgw: cannot read {}: ",
            std::env::temp_dir().display()
        )),
        "{}",
        directory.stderr
    );
}
