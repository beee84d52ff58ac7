//! Where fused objects go: NDJSON (stdout, or a file rotated by size) and JSON datagrams to
//! the planner. One JSON object per fused road user, the same in both (see
//! `docs/fused-object.schema.json`).

pub mod ndjson;
pub mod planner;

use crate::pipeline::publish::FusedObject;

/// The JSON text of one fused object (one line of NDJSON, one planner datagram).
pub fn object_json(object: &FusedObject) -> String {
    // Serialising plain structs of numbers and strings cannot fail.
    serde_json::to_string(object).unwrap_or_default()
}
