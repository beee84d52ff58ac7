//! Where fused objects go: NDJSON (stdout, or a file rotated by size), JSON datagrams to
//! the planner and an MQTT broker. One JSON object per fused road user: the full form in
//! NDJSON and MQTT (`docs/fused-object.schema.json`; MQTT wraps it in an envelope), the
//! compact one ([`compact`], `docs/planner-object.schema.json`) or the full one to the planner.

pub mod compact;
pub mod mqtt;
pub mod ndjson;
pub mod planner;

use serde::Serialize;

use crate::pipeline::publish::FusedObject;

/// The JSON of one fused object (one line of NDJSON, one planner datagram, the `message` of
/// an MQTT envelope), serialised once for all of them.
pub fn object_json(object: &FusedObject) -> String {
    json_text(object)
}

/// The JSON text of `value`, a plain struct of numbers and strings (which cannot fail to
/// serialise).
pub fn json_text(value: &impl Serialize) -> String {
    serde_json::to_string(value).unwrap_or_default()
}
