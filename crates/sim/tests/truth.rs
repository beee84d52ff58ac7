//! The truth format against the committed fixture: the reader reads what the simulator writes
//! (field for field and byte for byte back), and `docs/truth-format.md`'s example is a line of
//! the fixture.

use std::path::PathBuf;

use v2xgw_sim::truth::{read_ndjson, write_ndjson};
use v2xgw_sim::{simulate, Scenario};

/// `path` below the workspace root.
fn workspace(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

const FIXTURE_TRUTH: &str = "fixtures/scenario/occluded_crossing.truth.ndjson";

fn fixture() -> Vec<u8> {
    std::fs::read(workspace(FIXTURE_TRUTH)).expect("the fixture's truth")
}

#[test]
fn the_fixture_reads_and_writes_back_byte_for_byte() {
    let bytes = fixture();
    let steps = read_ndjson(&bytes[..]).expect("truth steps");
    assert_eq!(steps.len(), 100);
    assert!(steps.iter().zip(0..).all(|(s, i)| s.step == i));
    assert!(write_ndjson(Vec::new(), &steps).unwrap() == bytes);
}

#[test]
fn the_fixture_reads_as_the_steps_the_simulator_makes() {
    let scenario = Scenario::read(&workspace("config/scenarios/occluded_crossing.toml")).unwrap();
    let simulated = simulate(&scenario, scenario.scenario.seed).unwrap();
    assert_eq!(read_ndjson(&fixture()[..]).unwrap(), simulated.steps);
}

#[test]
fn the_documented_example_is_a_line_of_the_fixture() {
    let doc = std::fs::read_to_string(workspace("docs/truth-format.md")).unwrap();
    let example = doc
        .lines()
        .find(|l| l.starts_with("{\"step\":"))
        .expect("an example line");
    let fixture = String::from_utf8(fixture()).unwrap();
    assert!(fixture.lines().any(|l| l == example));
}
