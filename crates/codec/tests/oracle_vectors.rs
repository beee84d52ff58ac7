//! Vectors encoded by a decoder we did not write (asn1tools, cross-checked with pycrate): our
//! decode must give exactly asn1tools' values, and asn1tools' values must encode to its bytes.
//!
//! `fixtures/facilities/` (made by `make_vectors.py` there) cover every optional container of
//! each message; `../shared/bench-messages/` are the speed anchors (skipped when absent).

mod common;

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};
use v2xgw_codec::{decode, encode, json, ItsMessage};

/// asn1tools' JSON form -> our JSON form (JER): CHOICE `{"CHOICE": n, "value": v}` -> `{n: v}`,
/// BIT/OCTET STRING -> upper-case hex, a decoded open type -> its value. JER writes a BIT STRING
/// of fixed size as hex and one of variable size as `{"length", "value"}`; `shape` (our decode
/// of the same bytes, at the same place) only tells which of the two forms to write.
fn to_jer(value: &Value, shape: Option<&Value>) -> Value {
    let shape_of = |key: &str| shape.and_then(|s| s.get(key));
    match value {
        Value::Object(object) => {
            if let (Some(Value::String(name)), Some(inner)) =
                (object.get("CHOICE"), object.get("value"))
            {
                let mut choice = Map::new();
                choice.insert(name.clone(), to_jer(inner, shape_of(name)));
                return Value::Object(choice);
            }
            if let Some(Value::String(bits)) = object.get("bits_hex") {
                let hex = Value::from(bits.to_uppercase());
                return if shape_of("length").is_some() {
                    serde_json::json!({ "length": object["nbits"], "value": hex })
                } else {
                    hex
                };
            }
            if let Some(Value::String(bytes)) = object.get("bytes_hex") {
                return match object.get("value") {
                    Some(inner) => to_jer(inner, shape),
                    None => Value::from(bytes.to_uppercase()),
                };
            }
            Value::Object(
                object
                    .iter()
                    .map(|(k, v)| (k.clone(), to_jer(v, shape_of(k))))
                    .collect(),
            )
        }
        Value::Array(items) => Value::Array(
            items
                .iter()
                .enumerate()
                .map(|(i, v)| to_jer(v, shape.and_then(|s| s.get(i))))
                .collect(),
        ),
        other => other.clone(),
    }
}

/// `(field, default)` of every `field Type DEFAULT value` component in `asn1/`: JER leaves out a
/// component equal to its default, asn1tools' decoder writes it.
fn asn1_defaults() -> Vec<(String, Value)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../asn1");
    let mut defaults = Vec::new();
    for folder in std::fs::read_dir(root).unwrap() {
        let folder = folder.unwrap().path();
        if !folder.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(folder).unwrap() {
            let text = std::fs::read_to_string(file.unwrap().path()).unwrap();
            for line in text.lines().filter(|l| l.contains(" DEFAULT ")) {
                let field = line.split_whitespace().next().unwrap_or_default();
                let literal = line.split(" DEFAULT ").nth(1).unwrap_or_default();
                let literal = literal.trim().trim_end_matches(',').trim();
                let value = match literal {
                    "TRUE" => Value::from(true),
                    "FALSE" => Value::from(false),
                    // DENM: defaultValidity INTEGER ::= 600
                    "defaultValidity" => Value::from(600),
                    other => other
                        .parse::<i64>()
                        .map(Value::from)
                        .unwrap_or_else(|_| Value::from(other)),
                };
                defaults.push((field.to_owned(), value));
            }
        }
    }
    defaults
}

/// The path and the two values of the first place where `a` (ours) and `b` (asn1tools) differ;
/// a component only asn1tools writes is no difference when it holds its DEFAULT value.
fn first_difference(
    a: &Value,
    b: &Value,
    path: &str,
    defaults: &[(String, Value)],
) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let here = format!("{path}.{k}");
                match (x.get(k), y.get(k)) {
                    (Some(v), Some(w)) => first_difference(v, w, &here, defaults),
                    (None, Some(w)) if defaults.iter().any(|(f, d)| f == k && d == w) => None,
                    (v, w) => Some(format!("{here}: ours {v:?}, asn1tools {w:?}")),
                }
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (v, w))| first_difference(v, w, &format!("{path}[{i}]"), defaults)),
        _ if a == b => None,
        _ => Some(format!("{path}: ours {a}, asn1tools {b}")),
    }
}

/// The bench CPM v2 gives only the bytes of its containers: there, compare our container
/// re-encoded (its open type's contents) with those bytes instead of the decoded values.
fn opaque_where_oracle_is_opaque(message: &ItsMessage, ours: &mut Value, oracle: &Value) {
    let ItsMessage::CpmV2(cpm) = message else {
        return;
    };
    for (i, container) in cpm.containers.iter().enumerate() {
        let data = &oracle["payload"]["cpmContainers"][i]["containerData"];
        if data.get("value").is_none() {
            ours["payload"]["cpmContainers"][i]["containerData"] =
                Value::from(hex::encode_upper(container.encode_data().unwrap()));
        }
    }
}

/// The message tag of our JSON form for asn1tools' top-level type name.
fn message_tag(asn1_type: &str) -> &'static str {
    match asn1_type {
        "CAM" => "CAM",
        "CPM" => "CPMv1",
        "CollectivePerceptionMessage" => "CPMv2",
        "DENM" => "DENM",
        other => panic!("unexpected type {other}"),
    }
}

/// Checks one `NAME.hex` + `NAME.json` pair both ways.
fn check_vector(hex_path: &Path) {
    let name = hex_path.display();
    let bytes = hex::decode(std::fs::read_to_string(hex_path).unwrap().trim()).unwrap();
    let oracle: Value =
        serde_json::from_str(&std::fs::read_to_string(hex_path.with_extension("json")).unwrap())
            .unwrap();
    assert_eq!(
        oracle["uper_len"].as_u64(),
        Some(bytes.len() as u64),
        "{name}"
    );
    let message = decode(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut ours = json::to_value(&message).unwrap();
    opaque_where_oracle_is_opaque(&message, &mut ours, &oracle["value"]);
    let mut expected = to_jer(&oracle["value"], Some(&ours));
    expected["message"] = Value::from(message_tag(oracle["type"].as_str().unwrap()));
    if let Some(difference) = first_difference(&ours, &expected, "", &asn1_defaults()) {
        panic!("{name}: decoded values differ from asn1tools' at {difference}");
    }
    assert_eq!(encode(&message).unwrap(), bytes, "{name}: re-encoding");
    let from_oracle = json::from_value(expected).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(
        encode(&from_oracle).unwrap(),
        bytes,
        "{name}: asn1tools' values encode to its bytes"
    );
}

fn hex_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "hex"))
        .collect();
    files.sort();
    files
}

#[test]
fn fixture_vectors_match_asn1tools_both_ways() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/facilities");
    let files = hex_files(&dir);
    assert_eq!(files.len(), 11, "{files:?}");
    for file in &files {
        check_vector(file);
    }
}

#[test]
fn bench_messages_match_asn1tools_both_ways() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let files = hex_files(&shared.join("bench-messages"));
    assert_eq!(files.len(), 3);
    for file in &files {
        check_vector(file);
    }
}
