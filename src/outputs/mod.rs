//! Where fused objects go: NDJSON (stdout, or a file rotated by size), JSON datagrams to
//! the planner and an MQTT broker. One JSON object per fused road user, the same in all
//! three (see `docs/fused-object.schema.json`; MQTT wraps it in an envelope).

pub mod mqtt;
pub mod ndjson;
pub mod planner;

use crate::pipeline::publish::FusedObject;

/// The JSON text of one fused object (one line of NDJSON, one planner datagram).
pub fn object_json(object: &FusedObject) -> String {
    // Serialising plain structs of numbers and strings cannot fail.
    serde_json::to_string(object).unwrap_or_default()
}
