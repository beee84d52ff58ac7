//! Senders that write CPM v1 the way other implementations do (`config/README.md`,
//! `[cpm_conventions]`): the occluded crossing simulated with the side vehicle (SV, station
//! 1003) writing one convention, and replayed with that convention declared. Every published
//! set must contain the truth and every road user keep one fused id; read literally instead,
//! the same capture misses or splits a road user, so each test could fail.
//!
//! The SV here has an RTK-grade receiver and a precise sensor: with the scenario's looser
//! confidences a misread of a metre or two (a front point read as the centre) stays inside
//! the bounds and shows nothing, which is sound but tests nothing.

mod common;

use common::truth_check::{Checked, Simulated};
use v2xgw_codec::MessageType;

const SCENARIO: &str = "config/scenarios/occluded_crossing.toml";
const CONFIG: &str = "config/v2xgw.toml";

/// The occluded crossing with a precise SV that has `[stations.writes]` `writes` (TOML keys),
/// and every `(from, to)` of `edits` applied to the scenario (each `from` once in it).
fn scenario_with_sv(writes: &str, edits: &[(&str, &str)]) -> String {
    let text = std::fs::read_to_string(common::repo(SCENARIO)).expect("scenario");
    let start = text.find("station_id = 1003").expect("the SV");
    let end = text
        .find("\n# RSU on a pole")
        .expect("the RSU after the SV");
    let precise = [
        (
            "position_semi_major_m = [0.8, 1.5]",
            "position_semi_major_m = [0.1, 0.2]",
        ),
        (
            "position_semi_minor_m = [0.5, 1.0]",
            "position_semi_minor_m = [0.05, 0.1]",
        ),
        (
            "object_distance_m = [0.3, 1.0]",
            "object_distance_m = [0.1, 0.2]",
        ),
    ];
    let mut sv = text[start..end].to_owned();
    for (from, to) in precise {
        assert_eq!(sv.matches(from).count(), 1, "`{from}` in the SV's block");
        sv = sv.replacen(from, to, 1);
    }
    let mut text = format!(
        "{}{sv}\n[stations.writes]\n{writes}\n{}",
        &text[..start],
        &text[end..]
    );
    for (from, to) in edits {
        assert_eq!(text.matches(from).count(), 1, "`{from}` in the scenario");
        text = text.replacen(from, to, 1);
    }
    text
}

/// [`scenario_with_sv`] without further edits.
fn scenario_with_sv_writing(writes: &str) -> String {
    scenario_with_sv(writes, &[])
}

/// The daemon configuration with `[cpm_conventions.1003]` `declared` (TOML keys).
fn config_declaring_for_sv(declared: &str) -> String {
    let text = std::fs::read_to_string(common::repo(CONFIG)).expect("config");
    format!("{text}\n[cpm_conventions.1003]\n{declared}\n")
}

/// Every CPM reading the TR's, as TOML keys.
const LITERAL: &str = "velocity = \"relative\"\ndimensions = \"width_length\"\n\
                       measurement_time = \"measured_minus_generated\"\n\
                       yaw = \"counter_clockwise\"\nreference_point = \"trust\"";

/// The SV's station id.
const SV: u32 = 1003;

/// How a misread SV shows.
#[derive(PartialEq)]
enum Detected {
    /// Suspect within 2 s of its first CPM, every set without an SV source containing the
    /// truth.
    Suspect,
    /// Not suspect: its sets still meet the other sources' (see the test).
    NotYet,
}

/// One field the SV writes other than literally, and what `auto` must make of it.
struct Written<'a> {
    /// The test's name.
    name: &'a str,
    /// The field's configuration key.
    field: &'a str,
    /// The reading the SV follows.
    reading: &'a str,
    /// A reading it does not (declared, it must show as `detected` says).
    wrong: &'a str,
    /// How the wrong reading shows.
    detected: Detected,
    /// Whether `auto` must decide the field (the reference point is measured as `unknown`
    /// while both policies stand, so it need not).
    decides: bool,
}

/// Simulates `scenario`, whose SV writes as `written` says, then replays it three ways:
/// - with the SV's reading declared: sound, the SV never suspect;
/// - with nothing declared (`auto`): sound at every step, before the decision (the sets
///   cover every reading left) and after it; the right reading decided within 2 s of the
///   SV's first CPM, in one log line;
/// - with the wrong reading declared: as `written.detected` says.
///
/// Returns the wrong reading's misses and duplicates.
fn declared_auto_and_wrong(scenario: &str, written: &Written) -> usize {
    let Written {
        name,
        field,
        reading,
        wrong,
        ..
    } = *written;
    let simulated = Simulated::new(&format!("conventions-{name}"), scenario);
    let first_cpm_ms = simulated.first_message_ms(SV, MessageType::CpmV1);

    let config = simulated.config(
        "declared.toml",
        &config_declaring_for_sv(&format!("{field} = \"{reading}\"")),
    );
    let declared = simulated.check(&config);
    declared.assert_sound();
    assert_eq!(
        declared.suspect_since_ms(SV),
        None,
        "{name}: the SV read right is suspect"
    );

    let auto = simulated.check(CONFIG);
    auto.assert_sound();
    assert_eq!(
        auto.suspect_since_ms(SV),
        None,
        "{name}: the SV under auto is suspect"
    );
    let readings = &auto.summary["senders"][SV.to_string()]["readings"];
    if !written.decides {
        println!("{name}: auto left {field} at {}", readings["fields"][field]);
        assert!(
            readings["pending"].as_array().is_some_and(|p| p.is_empty()),
            "{name}: {readings}"
        );
    } else {
        auto_decided(&simulated, &auto, written);
    }

    let config = simulated.config(
        "wrong.toml",
        &config_declaring_for_sv(&format!("{field} = \"{wrong}\"")),
    );
    let misread = simulated.check(&config);
    let suspect_after_ms = misread.suspect_since_ms(SV).map(|t| t - first_cpm_ms);
    println!(
        "{name}: declared {wrong}, {} misses ({} of sets without the SV) and {} duplicates in \
         {} objects; the SV suspect after {suspect_after_ms:?} ms; evidence {}",
        misread.misses.len(),
        misread.misses_without(SV).len(),
        misread.duplicates.len(),
        misread.checked,
        misread.summary["senders"][SV.to_string()]["total"]
    );
    if written.detected == Detected::Suspect {
        let after_ms = suspect_after_ms.unwrap_or_else(|| panic!("{name}: never suspect"));
        assert!(
            after_ms <= 2000.0,
            "{name}: suspect only after {after_ms} ms"
        );
        let without = misread.misses_without(SV);
        assert!(
            without.is_empty(),
            "{name}: {} misses of sets without the SV, the first: {:?}",
            without.len(),
            &without[..without.len().min(3)]
        );
    } else {
        assert_eq!(
            suspect_after_ms, None,
            "{name}: now detected: update the test"
        );
    }
    misread.failures()
}

/// Asserts that `auto` decided `written.field` right, within 2 s of the SV's first CPM, in
/// one log line.
fn auto_decided(simulated: &Simulated, auto: &Checked, written: &Written) {
    let Written {
        name,
        field,
        reading,
        ..
    } = *written;
    let readings = &auto.summary["senders"][SV.to_string()]["readings"];
    assert_eq!(
        readings["fields"][field]["remaining"],
        serde_json::json!([reading]),
        "{name}: {readings}"
    );
    let after_ms = readings["decided_its_ms"][field]
        .as_f64()
        .unwrap_or_else(|| panic!("{name}: {field} not decided: {readings}"))
        - simulated.first_message_ms(SV, MessageType::CpmV1);
    println!("{name}: auto decided {field} = {reading} {after_ms} ms after the SV's first CPM");
    assert!(after_ms <= 2000.0, "{name}: decided after {after_ms} ms");
    let logged: Vec<&str> = auto
        .log_lines("CPM convention decided")
        .into_iter()
        .filter(|l| l.contains("station_id=1003") && l.contains(&format!("field=\"{field}\"")))
        .collect();
    assert_eq!(logged.len(), 1, "{name}: one line per decision: {logged:?}");
    assert!(logged[0].contains(reading), "{}", logged[0]);
}

/// The scenario with the SV writing `writes` and seeing the approaching truck too: with the
/// SV heading south, ground velocities in its axes and in east/north ones differ only by
/// their sign, which a static scene never shows (nor needs: its sets are the same).
fn sv_seeing_the_truck(writes: &str) -> String {
    scenario_with_sv(
        writes,
        &[
            (
                "perceives = [\"pedestrian\", \"pv\"]",
                "perceives = [\"pedestrian\", \"pv\", \"ev\"]",
            ),
            // From the start: the two are 97 m apart.
            ("sensor_range_m = 60.0", "sensor_range_m = 120.0"),
        ],
    )
}

#[test]
fn ground_velocity_in_east_north_axes() {
    let failures = declared_auto_and_wrong(
        &sv_seeing_the_truck("velocity = \"ground_east_north\""),
        &Written {
            name: "ground-east-north",
            field: "velocity",
            reading: "ground_east_north",
            wrong: "relative",
            detected: Detected::Suspect,
            decides: true,
        },
    );
    assert!(
        failures > 0,
        "reading the SV's velocities as relative missed nothing"
    );
}

#[test]
fn ground_velocity_in_body_axes() {
    let failures = declared_auto_and_wrong(
        &sv_seeing_the_truck("velocity = \"ground_body\""),
        &Written {
            name: "ground-body",
            field: "velocity",
            reading: "ground_body",
            wrong: "relative",
            detected: Detected::Suspect,
            decides: true,
        },
    );
    assert!(
        failures > 0,
        "reading the SV's velocities as relative missed nothing"
    );
}

#[test]
fn relative_velocity() {
    let failures = declared_auto_and_wrong(
        &scenario_with_sv_writing("velocity = \"relative\""),
        &Written {
            name: "relative",
            field: "velocity",
            reading: "relative",
            wrong: "ground_body",
            detected: Detected::Suspect,
            decides: true,
        },
    );
    assert!(
        failures > 0,
        "reading the SV's relative velocities as ground velocities missed nothing"
    );
}

#[test]
fn length_first_dimensions() {
    let failures = declared_auto_and_wrong(
        &scenario_with_sv_writing("dimensions = \"length_width\""),
        &Written {
            name: "length-width",
            field: "dimensions",
            reading: "length_width",
            wrong: "width_length",
            detected: Detected::Suspect,
            decides: true,
        },
    );
    assert!(
        failures > 0,
        "reading the SV's dimensions as (width, length) missed nothing"
    );
}

/// The occluded crossing with the SV measuring 500 ms before generation, writing the time
/// with `sign`, and seeing the approaching truck too (where a second's error is metres).
fn sv_measuring_early(sign: &str) -> String {
    scenario_with_sv(
        &format!("measurement_time = \"{sign}\"\nmeasured_before_ms = 500"),
        &[(
            "perceives = [\"pedestrian\", \"pv\"]",
            "perceives = [\"pedestrian\", \"pv\", \"ev\"]",
        )],
    )
}

#[test]
fn the_measurement_time_sign_is_decided_from_the_first_nonzero_time_unless_declared() {
    for (sign, name) in [
        ("generated_minus_measured", "time-reverse"),
        ("measured_minus_generated", "time-literal"),
    ] {
        let simulated = Simulated::new(&format!("conventions-{name}"), &sv_measuring_early(sign));
        // Undeclared, the sign is `auto`: decided by the SV's first CPM, whichever it is.
        let auto = simulated.check(CONFIG);
        auto.assert_sound();
        let decision = &auto.summary["senders"][SV.to_string()]["measurement_time"];
        assert_eq!(decision["reading"], sign, "{name}: {decision}");
        // The SV's first CPM (step 0) measures at generation (nothing is older); its second,
        // 100 ms later, is the first with a nonzero time and arrives 6 ms after generation.
        let after_ms = decision["decided_its_ms"].as_f64().expect("decided")
            - simulated.first_message_ms(SV, MessageType::CpmV1);
        println!("{name}: measurement_time decided {after_ms} ms after the SV's first CPM");
        assert_eq!(after_ms, 106.0, "{name}: {decision}");
        assert_eq!(decision["contradicted"], 0);
        let logged = auto.log_lines("measurement-time sign decided");
        assert_eq!(logged.len(), 1, "{name}: one line per decision: {logged:?}");
        assert!(
            logged[0].contains("station_id=1003") && logged[0].contains(sign),
            "{}",
            logged[0]
        );
        // Declared the other way round, the SV's sets are a second off.
        let other = if sign == "generated_minus_measured" {
            "measured_minus_generated"
        } else {
            "generated_minus_measured"
        };
        let wrong = simulated.config(
            "wrong.toml",
            &config_declaring_for_sv(&format!("measurement_time = \"{other}\"")),
        );
        let misread = simulated.check(&wrong);
        // Every object with a nonzero time reads as measured after its message: suspect.
        let suspect_after_ms = misread
            .suspect_since_ms(SV)
            .map(|t| t - simulated.first_message_ms(SV, MessageType::CpmV1));
        let without = misread.misses_without(SV);
        println!(
            "{name}: declared {other}, {} misses ({} of sets without the SV) and {} \
             duplicates; the SV suspect after {suspect_after_ms:?} ms",
            misread.misses.len(),
            without.len(),
            misread.duplicates.len()
        );
        assert!(
            misread.failures() > 0,
            "{name}: the wrong sign missed nothing"
        );
        assert!(misread.summary["senders"][SV.to_string()]["measurement_time"].is_null());
        let after_ms = suspect_after_ms.unwrap_or_else(|| panic!("{name}: never suspect"));
        assert!(after_ms <= 2000.0, "{name}: suspect after {after_ms} ms");
        assert!(
            without.is_empty(),
            "{name}: {:?}",
            &without[..without.len().min(3)]
        );
    }
}

/// The scenario with the SV writing `writes` and driving south-east: seen from a southbound
/// car, the scene's boxes lie at 0 or 180 deg, where clockwise and counter-clockwise agree.
fn sv_driving_south_east(writes: &str) -> String {
    scenario_with_sv(writes, &[("heading_deg = 180.0", "heading_deg = 135.0")])
}

#[test]
fn clockwise_yaw() {
    let failures = declared_auto_and_wrong(
        &sv_driving_south_east("yaw = \"clockwise\""),
        &Written {
            name: "yaw-clockwise",
            field: "yaw",
            reading: "clockwise",
            wrong: "counter_clockwise",
            detected: Detected::Suspect,
            decides: true,
        },
    );
    assert!(
        failures > 0,
        "reading the SV's clockwise yaws counter-clockwise missed nothing"
    );
}

#[test]
fn absolute_map_yaw() {
    let failures = declared_auto_and_wrong(
        &scenario_with_sv_writing("yaw = \"east_counter_clockwise\""),
        &Written {
            name: "yaw-east",
            field: "yaw",
            reading: "east_counter_clockwise",
            wrong: "counter_clockwise",
            detected: Detected::Suspect,
            decides: true,
        },
    );
    assert!(
        failures > 0,
        "reading the SV's map yaws as body yaws missed nothing"
    );
}

#[test]
fn front_points_labelled_mid() {
    // Not detected when declared `trust`: the SV's set of the parked car, 2.25 m ahead of
    // it, still meets the others' sets with sizes and headings that meet; fused with them it
    // cuts the truth off.
    let failures = declared_auto_and_wrong(
        &scenario_with_sv_writing("reference_point = \"front_as_mid\""),
        &Written {
            name: "front-as-mid",
            field: "reference_point",
            reading: "unknown",
            wrong: "trust",
            detected: Detected::NotYet,
            decides: false,
        },
    );
    assert!(
        failures > 0,
        "trusting the SV's `mid` labels on front points missed nothing"
    );
}

#[test]
fn front_points_labelled_mid_on_objects_numbered_with_station_ids() {
    // The SV numbers the parked car with its station id (102 here: CPM v1 ids are 0..255), so
    // its view of it must meet the car's own CAM track, whatever else is near. The car's
    // receiver is RTK-grade (0.4 m hard bound), so a front point read as the centre, 2.25 m
    // off, shows.
    let pv = "station_id = 1002\nroad_user = \"pv\"\ncam = true\nlatency_ms = 3\n\
              [stations.confidence]\nposition_semi_major_m = [0.8, 1.5]\n\
              position_semi_minor_m = [0.5, 1.0]";
    let precise_pv = "station_id = 102\nroad_user = \"pv\"\ncam = true\nlatency_ms = 3\n\
                      [stations.confidence]\nposition_semi_major_m = [0.1, 0.2]\n\
                      position_semi_minor_m = [0.05, 0.1]";
    let failures = declared_auto_and_wrong(
        &scenario_with_sv(
            "reference_point = \"front_as_mid\"\nobject_ids = \"station_ids\"",
            &[(pv, precise_pv)],
        ),
        &Written {
            name: "front-as-mid-ids",
            field: "reference_point",
            reading: "unknown",
            wrong: "trust",
            detected: Detected::Suspect,
            decides: true,
        },
    );
    assert!(
        failures > 0,
        "trusting the SV's `mid` labels on front points missed nothing"
    );
}

#[test]
fn front_points_labelled_top_mid_need_nothing_declared() {
    let text = scenario_with_sv_writing("reference_point = \"front_as_top_mid\"");
    let simulated = Simulated::new("conventions-front-top-mid", &text);
    simulated.check(CONFIG).assert_sound();
}

#[test]
fn an_artery_like_sender_declared_by_its_station_type_and_overridden_by_id() {
    // Every Artery-C reading at once, declared for passenger cars; a station-id table then
    // overrides one key with the value it already has, as a fleet's exception would.
    let writes = "velocity = \"ground_east_north\"\ndimensions = \"length_width\"\n\
                  measurement_time = \"generated_minus_measured\"\nmeasured_before_ms = 200\n\
                  reference_point = \"front_as_mid\"";
    let simulated = Simulated::new("conventions-artery", &scenario_with_sv_writing(writes));
    let text = std::fs::read_to_string(common::repo(CONFIG)).expect("config");
    let declared = format!(
        "{text}\n[cpm_conventions.passenger_car]\nvelocity = \"ground_east_north\"\n\
         dimensions = \"length_width\"\nmeasurement_time = \"generated_minus_measured\"\n\
         reference_point = \"unknown\"\n\n[cpm_conventions.1003]\nyaw = \"counter_clockwise\"\n"
    );
    let config = simulated.config("artery.toml", &declared);
    simulated.check(&config).assert_sound();
    // Undeclared, `auto` reads it soundly too; declared literal, it misses.
    simulated.check(CONFIG).assert_sound();
    let literal = simulated.config("literal.toml", &config_declaring_for_sv(LITERAL));
    assert!(simulated.check(&literal).failures() > 0);
}

/// Real data: the 562 CPM v2 of ms-van3t's sample trace (`../shared/real-data/`). Its 686
/// objects' measurementDeltaTime are never negative and mostly positive; read with the
/// CDD's sign most would be measured after their message was generated. So `auto` decides
/// `generated_minus_measured`, as ms-van3t's source writes it (measured before generation
/// positive), and nothing in the trace contradicts that.
#[test]
fn auto_reads_ms_van3t_s_measurement_times_as_measured_before_generation() {
    use v2xgw::pipeline::senders::Senders;
    use v2xgw_codec::link::capture::{frame_datagram, read_capture, C2P_UDP_PORT};
    use v2xgw_codec::link::Framing;
    use v2xgw_codec::view::view;

    let path = common::repo("../shared/real-data/captures/ms-van3t_sample_trace.pcapng");
    let Ok(bytes) = std::fs::read(&path) else {
        eprintln!("SKIP: {} is absent", path.display());
        return;
    };
    let mut senders = Senders::default();
    let (mut objects, mut positive, mut negative) = (0, 0, 0);
    for frame in read_capture(&bytes).expect("pcapng") {
        let datagram = frame_datagram(frame.link_type, &frame.data, C2P_UDP_PORT, Framing::Auto)
            .expect("a frame")
            .expect("a GN frame");
        let message = v2xgw_codec::decode(datagram.pdu.expect("a PDU")).expect("decodes");
        let v = view(&message);
        for object in &v.objects {
            objects += 1;
            positive += usize::from(object.measurement_delta_ms > 0);
            negative += usize::from(object.measurement_delta_ms < 0);
            senders.measurement_time(v.station_id, object.measurement_delta_ms, 0.0);
        }
    }
    assert_eq!((objects, negative), (686, 0));
    assert!(positive > 600, "{positive} positive times");
    let decision = senders.report()[&100].measurement_time.expect("decided");
    assert_eq!(decision.reading, "generated_minus_measured");
    assert!(decision.evidence_ms > 0);
    assert_eq!(decision.contradicted, 0);
}

/// A sender whose GNSS is 6 m off north (its confidences bound 1.6 to 3 m): its own CAM track
/// and its CPM objects are where no other source sees them. It is suspect within 2 s of its
/// first message, and every set without its sources contains the truth.
#[test]
fn a_sender_biased_beyond_its_bounds_is_suspect_and_the_others_stay_sound() {
    let text = std::fs::read_to_string(common::repo(SCENARIO)).expect("scenario");
    let sv = text.find("station_id = 1003").expect("the SV");
    let text = format!(
        "{}station_id = 1003\nposition_bias_m = [0.0, 6.0]{}",
        &text[..sv],
        &text[sv + "station_id = 1003".len()..]
    );
    let simulated = Simulated::new("conventions-biased", &text);
    // Every sender's reference points trusted: `unknown` ones (the `auto` default) would
    // widen the SV's object sets by their boxes' half-diagonals, which hides 2.5 m of the
    // 6 m bias.
    let text = std::fs::read_to_string(common::repo(CONFIG)).expect("config");
    let trusted = simulated.config(
        "trusted.toml",
        &format!("{text}\n[cpm_conventions.default]\nreference_point = \"trust\"\n"),
    );
    let checked = simulated.check(&trusted);
    let first_ms = simulated.first_message_ms(SV, MessageType::Cam);
    let after_ms = checked.suspect_since_ms(SV).map(|t| t - first_ms);
    let without = checked.misses_without(SV);
    println!(
        "biased SV: suspect {after_ms:?} ms after its first CAM; {} misses, {} of sets without \
         it; evidence {}; readings {}",
        checked.misses.len(),
        without.len(),
        checked.summary["senders"][SV.to_string()]["total"],
        checked.summary["senders"][SV.to_string()]["readings"]
    );
    let after_ms = after_ms.expect("the biased SV is suspect");
    assert!(after_ms <= 2000.0, "suspect only after {after_ms} ms");
    assert!(without.is_empty(), "{:?}", &without[..without.len().min(3)]);
    // One WARN line in the 10 s run (repeated at most every 10 s), naming the SV.
    let warned = checked.log_lines("suspect sender");
    assert_eq!(warned.len(), 1, "{warned:?}");
    assert!(
        warned[0].contains("WARN") && warned[0].contains("station_id=1003"),
        "{}",
        warned[0]
    );
    for other in [1001, 1002, 2001] {
        assert_eq!(
            checked.suspect_since_ms(other),
            None,
            "{other} suspect: {}",
            checked.summary["senders"]
        );
    }
}
