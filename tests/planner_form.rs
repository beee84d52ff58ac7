//! The planner's compact form against the full one, on the bundled scenario
//! (`v2xgw replay --form compact` and `--form full`): object for object, every compact bound
//! holds the full set it comes from (so it still holds the truth), the polygon adds next to no
//! area, every object follows `docs/planner-object.schema.json` and fits one Ethernet frame
//! (<= 1,200 bytes), road users of three and four sources included.

mod common;

use serde_json::Value;

use common::{fused_objects, replay_in_form, repo, zonotope};

const CAPTURE: &str = "fixtures/scenario/occluded_crossing.pcap";
const CONFIG: &str = "config/v2xgw.toml";

/// The replay's objects in `form`, with the byte length of each line.
fn replay(form: &str) -> Vec<(usize, Value)> {
    let output = replay_in_form(CAPTURE, CONFIG, form);
    assert!(output.status.success(), "{}", output.stderr);
    output
        .stdout
        .lines()
        .map(str::len)
        .zip(fused_objects(&output.stdout))
        .collect()
}

fn pair(value: &Value) -> [f64; 2] {
    [
        value[0].as_f64().expect("number"),
        value[1].as_f64().expect("number"),
    ]
}

/// Whether `p` is inside the counter-clockwise convex `polygon` (or on its boundary).
fn inside(polygon: &[[f64; 2]], p: [f64; 2]) -> bool {
    (0..polygon.len()).all(|i| {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    })
}

/// Shoelace area of a counter-clockwise polygon.
fn area(polygon: &[[f64; 2]]) -> f64 {
    (0..polygon.len())
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        / 2.0
}

#[test]
fn every_compact_object_holds_its_full_sets_follows_its_schema_and_fits_a_frame() {
    let full = replay("full");
    let compact = replay("compact");
    assert_eq!(full.len(), compact.len());
    assert!(full.len() >= 290, "{} objects", full.len());
    let schema: Value = serde_json::from_str(
        &std::fs::read_to_string(repo("docs/planner-object.schema.json")).expect("schema"),
    )
    .expect("schema JSON");
    let validator = jsonschema::validator_for(&schema).expect("a valid JSON Schema");
    let (mut largest, mut total, mut worst_area) = (0, 0, 0.0f64);
    let mut largest_by_sources = [0usize; 5];
    for ((_, f), (bytes, c)) in full.iter().zip(&compact) {
        if let Err(e) = validator.validate(c) {
            panic!("a compact object does not follow its schema: {e}\n{c}");
        }
        assert_eq!(c["fused_id"], f["fused_id"]);
        assert_eq!(c["time_its_ms"], f["time_its_ms"]);
        assert_eq!(
            c["frame"], "ego",
            "the scenario's ego has a pose from the start"
        );
        let sources = c["sources"].as_array().expect("sources").len();
        assert_eq!(sources, f["sources"].as_array().expect("sources").len());
        largest_by_sources[sources.min(4)] = largest_by_sources[sources.min(4)].max(*bytes);
        largest = largest.max(*bytes);
        total += bytes;

        // The occupancy polygon holds the full occupancy set's vertices, exactly.
        let polygon: Vec<[f64; 2]> = c["occupancy_m"]
            .as_array()
            .expect("polygon")
            .iter()
            .map(pair)
            .collect();
        assert!(polygon.len() <= 16, "{} vertices", polygon.len());
        let occupancy = &f["occupancy_ego"];
        for vertex in occupancy["vertices"].as_array().expect("vertices") {
            let vertex = pair(vertex);
            assert!(inside(&polygon, vertex), "{vertex:?} outside {c}");
        }
        worst_area = worst_area.max(area(&polygon) / occupancy["area_m2"].as_f64().unwrap());

        // The intervals hold the full state set's interval hull and size bounds.
        let hull = zonotope(&f["state_ego"]).interval_hull();
        let bounds = [
            pair(&c["position_m"][0]),
            pair(&c["position_m"][1]),
            pair(&c["speed_mps"]),
        ];
        for (k, [lo, hi]) in bounds.into_iter().enumerate() {
            assert!(lo <= hull.lo[k] && hull.hi[k] <= hi, "axis {k}: {c}");
        }
        for (compact_key, full_key) in [
            ("length_m", "length_bounds_m"),
            ("width_m", "width_bounds_m"),
        ] {
            let ([lo, hi], [full_lo, full_hi]) = (pair(&c[compact_key]), pair(&f[full_key]));
            assert!(lo <= full_lo && full_hi <= hi, "{compact_key}: {c}");
        }
        let [centre, half_width] = pair(&c["heading_deg"]);
        let full_centre = f["heading_deg"].as_f64().unwrap();
        let full_half_width = f["heading_half_width_deg"].as_f64().unwrap();
        let off = (centre - full_centre + 540.0).rem_euclid(360.0) - 180.0;
        assert!(
            half_width >= 180.0 || off.abs() + full_half_width <= half_width,
            "heading: {c}"
        );
    }
    assert!(
        largest <= 1200,
        "the largest planner object is {largest} bytes"
    );
    assert!(
        largest_by_sources[3] > 0 && largest_by_sources[4] > 0,
        "road users of three and four sources: {largest_by_sources:?}"
    );
    assert!(
        worst_area <= 1.01,
        "a polygon {worst_area} times its set's area"
    );
    println!(
        "{} objects: compact {:.0} bytes on average, {largest} at most ({largest_by_sources:?} by \
         sources); full {:.0} on average; polygon area at most {worst_area:.4} of the set's",
        compact.len(),
        total as f64 / compact.len() as f64,
        full.iter().map(|(b, _)| *b).sum::<usize>() as f64 / full.len() as f64,
    );
}
