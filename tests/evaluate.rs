//! `v2xgw evaluate` against the independent check of `tests/common/truth_check.rs` (zonotope
//! containment from the parsed NDJSON, areas as published): the bundled occluded crossing,
//! replayed and evaluated, gives per actor the same objects, containment, centre error, mean
//! area (evaluate's from the polygon's vertices) and duplicates; and the occluded pedestrian
//! is in the ego's picture from the first step although its own sensors never see it.

mod common;

use common::truth_check::check_replay;
use common::{replay, repo, v2xgw};
use serde_json::Value;

const CAPTURE: &str = "fixtures/scenario/occluded_crossing.pcap";
const TRUTH: &str = "fixtures/scenario/occluded_crossing.truth.ndjson";
const CONFIG: &str = "config/v2xgw.toml";

/// `v2xgw evaluate --json` of `capture` replayed with `config`, against `truth`.
fn evaluated(capture: &str, truth: &str, config: &str, name: &str) -> Value {
    let output = replay(capture, config);
    assert!(output.status.success(), "{}", output.stderr);
    let fused = std::env::temp_dir().join(format!(
        "v2xgw-evaluate-{name}-{}.ndjson",
        std::process::id()
    ));
    std::fs::write(&fused, &output.stdout).expect("write fused");
    let fused = fused.to_str().expect("utf-8").to_owned();
    let json = evaluation(truth, &fused, &[]);
    let table = v2xgw(&["evaluate", "--truth", truth, &fused]);
    println!("{}", table.stdout);
    std::fs::remove_file(&fused).ok();
    json
}

/// `v2xgw replay CAPTURE --config CONFIG --per-source-sets` to stdout (it must succeed).
fn replayed_per_source(capture: &str, config: &str) -> common::Output {
    let output = v2xgw(&[
        "replay",
        capture,
        "--config",
        config,
        "--per-source-sets",
        "--ndjson",
        "-",
    ]);
    assert!(output.status.success(), "{}", output.stderr);
    output
}

/// `v2xgw evaluate --json` of the published objects in the file `fused` against `truth`,
/// with `extra` arguments.
fn evaluation(truth: &str, fused: &str, extra: &[&str]) -> Value {
    let mut args = vec!["evaluate", "--truth", truth, fused, "--json"];
    args.extend(extra);
    let out = v2xgw(&args);
    assert!(out.status.success(), "{}", out.stderr);
    serde_json::from_str(out.stdout.trim()).expect("JSON")
}

/// Asserts that every row of `evaluation` (actor and source) holds its actor in the state
/// and occupancy sets of every object it has.
fn assert_every_row_holds_its_actor(evaluation: &Value) {
    for r in evaluation["actors"].as_array().expect("rows") {
        assert_eq!(r["state_contained"], r["objects"], "{r}");
        assert_eq!(r["occupancy_contained"], r["objects"], "{r}");
    }
}

#[test]
fn evaluate_agrees_with_the_independent_check_on_the_occluded_crossing() {
    let checked = check_replay(CAPTURE, TRUTH, CONFIG);
    checked.assert_sound();
    let evaluation = evaluated(
        &repo(CAPTURE).display().to_string(),
        &repo(TRUTH).display().to_string(),
        CONFIG,
        "crossing",
    );
    assert_eq!(evaluation["mixed"], 0);
    assert_eq!(evaluation["unmatched"], 0);
    // Without per-source sets in the output, the fused rows only.
    let actors = evaluation["actors"].as_array().expect("actors");
    assert!(actors.iter().all(|a| a["source"] == "fused"));
    let names: Vec<&str> = actors
        .iter()
        .map(|a| a["actor"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["ev", "pv", "pedestrian", "sv"]);
    let mut duplicates = 0;
    // The ego's own track is never published.
    assert_eq!(actors[0]["objects"], 0);
    for actor in &actors[1..] {
        let name = actor["actor"].as_str().unwrap();
        let stats = &checked.stats[name];
        let objects = actor["objects"].as_u64().unwrap() as usize;
        assert_eq!(objects, stats.objects(), "{name}");
        assert_eq!(actor["state_contained"], objects, "{name}");
        assert_eq!(actor["occupancy_contained"], objects, "{name}");
        assert_eq!(actor["worst_miss_m"], 0.0, "{name}");
        assert_eq!(actor["worst_speed_miss_mps"], 0.0, "{name}");
        let rmse = actor["centre_rmse_m"].as_f64().unwrap();
        assert!(
            (rmse - stats.centre_rmse_m()).abs() < 1e-9,
            "{name}: {rmse}"
        );
        let area = actor["mean_area_m2"].as_f64().unwrap();
        assert!(
            (area - stats.mean_area_m2()).abs() < 1e-6 * stats.mean_area_m2(),
            "{name}: {area} vs {}",
            stats.mean_area_m2()
        );
        let ids = &checked.ids[name];
        let switches = ids.windows(2).filter(|w| w[0] != w[1]).count();
        if actor["duplicate_steps"] == 0 {
            assert_eq!(actor["id_switches"], switches, "{name}");
        }
        duplicates += actor["duplicate_steps"].as_u64().unwrap() as usize;
    }
    assert_eq!(duplicates, checked.duplicates.len());
    // The pedestrian, hidden from the ego by the parked car, is in the fused picture from the
    // first step through V2X, and never through the ego's own sensors.
    // (The first publication follows the first step's messages: 0.1 s.)
    let first = actors[1]["first_published_s"].as_f64().unwrap();
    assert!(first <= 0.1, "{first}");
    let pedestrian = &actors[2];
    assert_eq!(pedestrian["first_published_s"], first);
    assert!(pedestrian["first_local_s"].is_null());
    assert_eq!(
        actors[1]["first_local_s"], first,
        "the ego sees the parked car itself"
    );
}

#[test]
fn evaluate_reports_the_misses_of_a_misread_sender() {
    // The side vehicle writes ground velocities in east/north axes; declared relative, its
    // parked car moves at its own speed: sets miss, and evaluate says by how far.
    let scenario =
        std::fs::read_to_string(repo("config/scenarios/occluded_crossing.toml")).expect("scenario");
    let at = scenario
        .find("\n# RSU on a pole")
        .expect("the RSU after the SV");
    let scenario = format!(
        "{}\n[stations.writes]\nvelocity = \"ground_east_north\"\n{}",
        &scenario[..at],
        &scenario[at..]
    );
    let simulated = common::truth_check::Simulated::new("evaluate-misread", &scenario);
    let config = simulated.config(
        "relative.toml",
        &format!(
            "{}\n[cpm_conventions.1003]\nvelocity = \"relative\"\n",
            std::fs::read_to_string(repo(CONFIG)).expect("config")
        ),
    );
    let checked = simulated.check(&config);
    assert!(
        !checked.misses.is_empty(),
        "the misread sender missed nothing"
    );
    let evaluation = evaluated(&simulated.pcap, &simulated.truth, &config, "misread");
    let actors = evaluation["actors"].as_array().expect("actors");
    let missed: usize = actors
        .iter()
        .map(|a| (a["objects"].as_u64().unwrap() - a["state_contained"].as_u64().unwrap()) as usize)
        .sum();
    let worst = |key: &str| {
        actors
            .iter()
            .map(|a| a[key].as_f64().unwrap())
            .fold(0.0, f64::max)
    };
    let (worst_m, worst_mps) = (worst("worst_miss_m"), worst("worst_speed_miss_mps"));
    println!(
        "misread: {missed} state sets miss, the worst by {worst_m:.2} m and {worst_mps:.2} m/s"
    );
    assert!(missed > 0 && worst_m + worst_mps > 0.0);
}

#[test]
fn per_source_sets_follow_the_schema_and_every_source_holds_the_truth() {
    let text = std::fs::read_to_string(repo(CONFIG)).expect("config");
    let dir = std::env::temp_dir().join(format!("v2xgw-evaluate-sources-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let config = dir.join("per-source.toml");
    let text = text.replacen("[outputs]\n", "[outputs]\nper_source_sets = true\n", 1);
    assert!(
        text.contains("per_source_sets = true"),
        "no [outputs] line in {CONFIG}"
    );
    std::fs::write(&config, text).expect("write config");
    let config = config.to_str().expect("utf-8").to_owned();

    // The output with per-source sets follows the schema, and each fused state and occupancy
    // set is no larger than the smallest of its sources'.
    let output = replay(CAPTURE, &config);
    assert!(output.status.success(), "{}", output.stderr);
    let schema: Value = serde_json::from_str(
        &std::fs::read_to_string(repo("docs/fused-object.schema.json")).expect("schema"),
    )
    .expect("schema JSON");
    let validator = jsonschema::validator_for(&schema).expect("a valid JSON Schema");
    for line in output.stdout.lines() {
        let object: Value = serde_json::from_str(line).expect("JSON line");
        if let Err(e) = validator.validate(&object) {
            panic!("output line does not follow the schema: {e}\n{line}");
        }
    }
    assert_fused_never_larger(&output.stdout, 290);

    let evaluation = evaluated(
        &repo(CAPTURE).display().to_string(),
        &repo(TRUTH).display().to_string(),
        &config,
        "sources",
    );
    let rows = evaluation["actors"].as_array().expect("rows");
    let row = |actor: &str, source: &str| {
        rows.iter()
            .find(|r| r["actor"] == actor && r["source"] == source)
            .unwrap_or_else(|| panic!("no row {actor}/{source}"))
    };
    // Every source of every actor holds the truth at every step it contributes.
    assert_every_row_holds_its_actor(&evaluation);
    // The paper's crossing: the ego sees the parked car itself; the pedestrian only the SV
    // and the RSU see. The fused set of each is smaller than any one source's on average.
    for (actor, sources) in [
        ("pv", &["local", "1003", "2001"][..]),
        ("pedestrian", &["1003", "2001"][..]),
    ] {
        let fused = row(actor, "fused")["mean_area_m2"].as_f64().unwrap();
        for source in sources {
            let area = row(actor, source)["mean_area_m2"].as_f64().unwrap();
            assert!(
                fused < area,
                "{actor}: fused {fused} m^2, {source} {area} m^2"
            );
        }
    }
    assert!(rows
        .iter()
        .all(|r| !(r["actor"] == "pedestrian" && r["source"] == "local")));
    std::fs::remove_dir_all(&dir).ok();
}

/// Asserts that `ndjson` (published objects with per-source sets) has at least `least`
/// objects and that no fused state or occupancy set is larger than the smallest of its fused
/// sources' own.
fn assert_fused_never_larger(ndjson: &str, least: usize) {
    let (mut objects, mut larger) = (0, Vec::new());
    for line in ndjson.lines() {
        let object: Value = serde_json::from_str(line).expect("JSON line");
        let smallest = |set: &str, area: &str| {
            object["sources"]
                .as_array()
                .expect("sources")
                .iter()
                .filter(|s| s["fused"] == true)
                .map(|s| s["sets"][set][area].as_f64().expect("area"))
                .fold(f64::INFINITY, f64::min)
        };
        let exceeds = |set: &str, area: &str| {
            object[set][area].as_f64().expect("area") > smallest(set, area) * (1.0 + 1e-9)
        };
        objects += 1;
        if exceeds("state_enu", "position_area_m2") || exceeds("occupancy_enu", "area_m2") {
            larger.push(format!(
                "at {}: state {} vs {}, occupancy {} vs {}",
                object["time_its_ms"],
                object["state_enu"]["position_area_m2"],
                smallest("state_enu", "position_area_m2"),
                object["occupancy_enu"]["area_m2"],
                smallest("occupancy_enu", "area_m2"),
            ));
        }
    }
    assert!(objects >= least, "{objects} objects");
    assert!(
        larger.is_empty(),
        "{} fused sets larger than their smallest source's, the first {:?}",
        larger.len(),
        &larger[..larger.len().min(3)]
    );
}

#[test]
fn the_busy_junction_holds_every_actor_in_every_source_s_and_the_fused_sets() {
    let text =
        std::fs::read_to_string(repo("config/scenarios/busy_junction.toml")).expect("scenario");
    let simulated = common::truth_check::Simulated::new("evaluate-junction", &text);
    let output = replayed_per_source(&simulated.pcap, CONFIG);
    assert_fused_never_larger(&output.stdout, 1500);
    let fused = simulated.config("fused.ndjson", &output.stdout);
    let evaluation = evaluation(&simulated.truth, &fused, &[]);
    let rows = evaluation["actors"].as_array().expect("rows");
    let actors: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| r["actor"].as_str().unwrap()).collect();
    assert!(actors.len() >= 20, "{} actors", actors.len());
    assert_every_row_holds_its_actor(&evaluation);
    // Every actor but the ego (never published) is in the picture.
    for r in rows
        .iter()
        .filter(|r| r["source"] == "fused" && r["actor"] != "ev")
    {
        assert!(r["steps"].as_u64().unwrap() > 0, "{r}");
    }
    println!(
        "busy junction: {} rows, {} objects whose sources report different actors",
        rows.len(),
        evaluation["mixed"]
    );
}

#[test]
fn docs_evaluation_md_shows_what_evaluate_prints_for_the_crossing() {
    // Both crossing tables in docs/evaluation.md are the output of its three commands (here on
    // the bundled capture, which `v2xgw simulate` makes byte for byte): with the default
    // configuration, and with the senders' CPM readings declared as the page says.
    let doc = std::fs::read_to_string(repo("docs/evaluation.md")).expect("docs/evaluation.md");
    let dir = std::env::temp_dir().join(format!("v2xgw-evaluate-doc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let declared = dir.join("declared.toml");
    std::fs::write(
        &declared,
        format!(
            "{}\n[cpm_conventions.default]\nvelocity = \"relative\"\n\
             dimensions = \"width_length\"\nyaw = \"counter_clockwise\"\n\
             reference_point = \"trust\"\n",
            std::fs::read_to_string(repo(CONFIG)).expect("config")
        ),
    )
    .expect("write config");
    for config in [CONFIG, declared.to_str().expect("utf-8")] {
        let output = replayed_per_source(CAPTURE, config);
        let fused = dir.join("fused.ndjson");
        std::fs::write(&fused, &output.stdout).expect("write fused");
        let table = v2xgw(&["evaluate", "--truth", TRUTH, fused.to_str().expect("utf-8")]);
        assert!(table.status.success(), "{}", table.stderr);
        assert!(
            doc.contains(table.stdout.trim()),
            "docs/evaluation.md is out of date for {config}; the table is now:\n{}",
            table.stdout
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_degraded_crossing_holds_every_actor_but_in_the_biased_sender_s_sets() {
    // 30 % of every station's messages lost, the SV's GNSS 6 m off beyond its bounds. Its
    // reference points trusted: `unknown` ones would hide 2.4 m of the bias (see
    // tests/conventions.rs).
    let (simulated, output) = replayed_trusted("degraded_crossing");
    let summary = output.summary();
    let decoded = summary["accounting"]["decoded"]
        .as_object()
        .expect("decoded")
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum::<u64>();
    assert!(decoded < 500, "{decoded} messages: the losses are missing");
    assert_eq!(summary["senders"]["1003"]["suspect"], true, "{summary}");
    assert_fused_never_larger(&output.stdout, 250);
    let fused = simulated.config("fused.ndjson", &output.stdout);
    // The biased sender's own sets miss; without them every set holds its actor.
    let all = evaluation(&simulated.truth, &fused, &[]);
    let biased_misses: u64 = all["actors"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["source"] == "1003")
        .map(|r| r["objects"].as_u64().unwrap() - r["state_contained"].as_u64().unwrap())
        .sum();
    assert!(biased_misses > 0, "the biased sender's sets hold the truth");
    let without = evaluation(&simulated.truth, &fused, &["--exclude-station", "1003"]);
    assert_eq!(without["mixed"], 0);
    assert_eq!(without["unmatched"], 0);
    assert_every_row_holds_its_actor(&without);
    for r in without["actors"].as_array().unwrap() {
        if r["actor"] != "ev" && r["source"] == "fused" {
            assert!(r["steps"].as_u64().unwrap() > 80, "{r}");
        }
    }
}

#[test]
fn complementary_senders_give_a_fused_set_smaller_than_either() {
    // Two senders at right angles to a parked van, each long across its line of sight: the
    // fused set is about their intersection.
    let (simulated, output) = replayed_trusted("complementary");
    assert_fused_never_larger(&output.stdout, 100);
    let fused = simulated.config("fused.ndjson", &output.stdout);
    let evaluation = evaluation(&simulated.truth, &fused, &[]);
    assert_every_row_holds_its_actor(&evaluation);
    let rows = evaluation["actors"].as_array().expect("rows");
    let van = |source: &str, key: &str| {
        rows.iter()
            .find(|r| r["actor"] == "van" && r["source"] == source)
            .unwrap_or_else(|| panic!("no van row {source}"))[key]
            .as_f64()
            .unwrap()
    };
    let smaller_area = van("1003", "mean_area_m2").min(van("1004", "mean_area_m2"));
    let smaller_rmse = van("1003", "centre_rmse_m").min(van("1004", "centre_rmse_m"));
    println!(
        "complementary: van fused {:.1} m^2 (sources {:.1}, {:.1}), centre RMSE {:.2} m (sources \
         {:.2}, {:.2})",
        van("fused", "mean_area_m2"),
        van("1003", "mean_area_m2"),
        van("1004", "mean_area_m2"),
        van("fused", "centre_rmse_m"),
        van("1003", "centre_rmse_m"),
        van("1004", "centre_rmse_m")
    );
    // 0.81 and 0.30 on this scene (docs/tightening.md: the fusion is a weighted sum).
    assert!(van("fused", "mean_area_m2") < 0.85 * smaller_area);
    assert!(van("fused", "centre_rmse_m") < 0.4 * smaller_rmse);
}

#[test]
fn the_paper_s_table_i_scene_holds_both_actors_with_fused_sets_below_every_source_s() {
    // The paper's test-track run as inferred (config/scenarios/README.md), its senders' CPM v1
    // readings declared as the paper's system knew them.
    let (simulated, output) = replayed_declaring("paper_table1", LITERAL);
    assert_fused_never_larger(&output.stdout, 190);
    let fused = simulated.config("fused.ndjson", &output.stdout);
    let evaluation = evaluation(&simulated.truth, &fused, &[]);
    assert_every_row_holds_its_actor(&evaluation);
    let table = v2xgw(&["evaluate", "--truth", &simulated.truth, &fused]).stdout;
    let doc = std::fs::read_to_string(repo("docs/evaluation.md")).expect("docs/evaluation.md");
    assert!(
        doc.contains(table.trim()),
        "docs/evaluation.md is out of date; the paper scene's table is now:\n{table}"
    );
    let rows = evaluation["actors"].as_array().expect("rows");
    for actor in ["sv", "rsu"] {
        let of = |source: &str| {
            rows.iter()
                .find(|r| r["actor"] == actor && r["source"] == source)
                .unwrap_or_else(|| panic!("no {actor} row {source}"))
        };
        let fused = of("fused");
        assert_eq!(fused["steps"], 99, "{fused}");
        assert_eq!(
            fused["first_local_s"], 0.1,
            "{fused}: the ego sees it from the start"
        );
        for source in ["local", "1003", "2001"] {
            let area = |r: &Value| r["mean_area_m2"].as_f64().unwrap();
            assert!(
                area(fused) < area(of(source)),
                "{actor}: fused {fused} vs {}",
                of(source)
            );
        }
    }
}

/// Every CPM reading the TR's, as `[cpm_conventions]` keys.
const LITERAL: &str = "velocity = \"relative\"\ndimensions = \"width_length\"\n\
                       measurement_time = \"measured_minus_generated\"\n\
                       yaw = \"counter_clockwise\"\nreference_point = \"trust\"";

/// `config/scenarios/NAME.toml` simulated, and replayed with per-source sets and every
/// sender's reference points trusted (the scenarios' senders label them right).
fn replayed_trusted(name: &str) -> (common::truth_check::Simulated, common::Output) {
    replayed_declaring(name, "reference_point = \"trust\"")
}

/// `config/scenarios/NAME.toml` simulated, and replayed with per-source sets and
/// `[cpm_conventions.default]` `conventions` (TOML keys).
fn replayed_declaring(
    name: &str,
    conventions: &str,
) -> (common::truth_check::Simulated, common::Output) {
    let text =
        std::fs::read_to_string(repo(&format!("config/scenarios/{name}.toml"))).expect("scenario");
    let simulated = common::truth_check::Simulated::new(&format!("evaluate-{name}"), &text);
    let config = simulated.config(
        "declared.toml",
        &format!(
            "{}\n[cpm_conventions.default]\n{conventions}\n",
            std::fs::read_to_string(repo(CONFIG)).expect("config")
        ),
    );
    let output = replayed_per_source(&simulated.pcap, &config);
    (simulated, output)
}
