//! The daemon's metrics (Prometheus text over HTTP, via metrics-exporter-prometheus) and their
//! names, which `v2xgw status` reads back.

use std::net::SocketAddr;

use anyhow::Context;
use metrics::{counter, gauge, histogram};
use metrics_exporter_prometheus::PrometheusBuilder;

use std::collections::BTreeMap;

use v2xgw_codec::MessageType;

use crate::pipeline::accounting::Outcome;
use crate::pipeline::remote::DownlinkRejection;
use crate::pipeline::senders::SenderReport;

/// Datagrams received per input (counted before the queue).
pub const RECEIVED: &str = "v2xgw_datagrams_received_total";
/// Datagrams decoded and used, per message type.
pub const DECODED: &str = "v2xgw_datagrams_decoded_total";
/// Datagrams rejected as malformed, per `layer/kind`.
pub const REJECTED: &str = "v2xgw_datagrams_rejected_total";
/// Datagrams dropped, per reason (`queue_full`, `stale`, `source_not_allowed`, ...).
pub const DROPPED: &str = "v2xgw_datagrams_dropped_total";
/// The kernel's drop counter of each input's socket.
pub const KERNEL_DROPS: &str = "v2xgw_kernel_drops";
/// Live tracks.
pub const TRACKS: &str = "v2xgw_tracks";
/// Fused objects published.
pub const PUBLISHED: &str = "v2xgw_objects_published_total";
/// Receive to end of processing, seconds.
pub const LATENCY: &str = "v2xgw_datagram_latency_seconds";
/// Planner datagrams that could not be sent.
pub const PLANNER_ERRORS: &str = "v2xgw_planner_send_errors_total";
/// NDJSON writes that failed (each retried at the next publication step).
pub const NDJSON_WRITE_ERRORS: &str = "v2xgw_ndjson_write_errors_total";
/// NDJSON lines lost to failed writes.
pub const NDJSON_LINES_LOST: &str = "v2xgw_ndjson_lines_lost_total";
/// 1 while a sender (label `station_id`) is suspect, 0 after; only senders once suspect.
pub const SENDER_SUSPECT: &str = "v2xgw_sender_suspect";
/// 1 for the measurement-time sign (label `reading`) decided for a sender (`station_id`).
pub const SENDER_MEASUREMENT_TIME: &str = "v2xgw_sender_measurement_time";

/// 1 while the MQTT uplink is connected to its broker.
pub const MQTT_CONNECTED: &str = "v2xgw_mqtt_connected";
/// MQTT publications written to the broker connection.
pub const MQTT_SENT: &str = "v2xgw_mqtt_messages_sent_total";
/// MQTT publications waiting in the uplink's buffer.
pub const MQTT_BUFFERED: &str = "v2xgw_mqtt_buffered_messages";
/// MQTT publications dropped, oldest first, because the buffer was full.
pub const MQTT_OVERFLOW: &str = "v2xgw_mqtt_buffer_overflow_total";
/// Failed MQTT connections and connection attempts.
pub const MQTT_CONNECTION_ERRORS: &str = "v2xgw_mqtt_connection_errors_total";
/// Received messages of a relayed kind left out, per message type (`message`): those
/// its-client has no schema for (CPMs of TR 103 562).
pub const MQTT_NOT_RELAYED: &str = "v2xgw_mqtt_not_relayed_total";

/// Secured datagrams by signature verdict (`verdict`: `verified`, `signer_unknown`,
/// `unsigned`, `bad_signature`, `bad_key`, `unsupported`, `malformed`).
pub const SIGNATURES: &str = "v2xgw_signatures_total";

/// Downlink messages, by outcome: `tracked` or the reason they were not used.
pub const DOWNLINK: &str = "v2xgw_downlink_messages_total";

/// Per CPM v1 sender (`station_id`), field (`field`) and reading the configuration allows
/// (`reading`): 1 while the reading is still applied, 0 once the sender's data ruled it out.
pub const SENDER_READING: &str = "v2xgw_sender_reading";

/// Latency histogram buckets, seconds (10 us .. 1 s).
const LATENCY_BUCKETS_S: [f64; 11] = [
    1e-5, 2.5e-5, 5e-5, 1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3, 1e-2, 1e-1, 1.0,
];

/// Starts the HTTP scrape endpoint on `listen` (a tokio runtime must be running).
pub fn install(listen: SocketAddr) -> anyhow::Result<()> {
    PrometheusBuilder::new()
        .with_http_listener(listen)
        .set_buckets_for_metric(
            metrics_exporter_prometheus::Matcher::Full(LATENCY.to_owned()),
            &LATENCY_BUCKETS_S,
        )
        .context("latency buckets")?
        .install()
        .with_context(|| format!("metrics endpoint on {listen}"))
}

/// Counts a datagram received on `input`.
pub fn received(input: &str) {
    counter!(RECEIVED, "input" => input.to_owned()).increment(1);
}

/// Counts a datagram's outcome.
pub fn outcome(outcome: &Outcome) {
    match outcome {
        Outcome::Decoded(kind) => counter!(DECODED, "type" => kind.as_str()).increment(1),
        Outcome::Rejected(_) => counter!(REJECTED, "reason" => outcome.label()).increment(1),
        Outcome::Dropped(_) => counter!(DROPPED, "reason" => outcome.label()).increment(1),
    }
}

/// Records a datagram's receive-to-processed latency.
pub fn latency(seconds: f64) {
    histogram!(LATENCY).record(seconds);
}

/// Sets the live track count.
pub fn tracks(count: usize) {
    gauge!(TRACKS).set(count as f64);
}

/// Counts published objects.
pub fn published(count: usize) {
    counter!(PUBLISHED).increment(count as u64);
}

/// Counts a failed planner send.
pub fn planner_error() {
    counter!(PLANNER_ERRORS).increment(1);
}

/// Counts a failed NDJSON write and the lines it lost.
pub fn ndjson_lines_lost(lines: u64) {
    counter!(NDJSON_WRITE_ERRORS).increment(1);
    counter!(NDJSON_LINES_LOST).increment(lines);
}

/// Sets whether the MQTT uplink is connected.
pub fn mqtt_connected(up: bool) {
    gauge!(MQTT_CONNECTED).set(f64::from(u8::from(up)));
}

/// Counts an MQTT publication written to the connection.
pub fn mqtt_sent() {
    counter!(MQTT_SENT).increment(1);
}

/// Sets the MQTT buffer's length.
pub fn mqtt_buffered(messages: usize) {
    gauge!(MQTT_BUFFERED).set(messages as f64);
}

/// Counts MQTT publications dropped from a full buffer.
pub fn mqtt_overflow(messages: usize) {
    counter!(MQTT_OVERFLOW).increment(messages as u64);
}

/// Counts a failed MQTT connection or connection attempt.
pub fn mqtt_connection_error() {
    counter!(MQTT_CONNECTION_ERRORS).increment(1);
}

/// Counts a secured datagram's signature verdict.
pub fn signature(verdict: &'static str) {
    counter!(SIGNATURES, "verdict" => verdict).increment(1);
}

/// Counts a received message the uplink could not relay.
pub fn mqtt_not_relayed(message: MessageType) {
    counter!(MQTT_NOT_RELAYED, "message" => message.name()).increment(1);
}

/// Counts a downlink message's outcome.
pub fn downlink(outcome: Result<(), DownlinkRejection>) {
    let label = match &outcome {
        Ok(()) => "tracked",
        Err(rejection) => rejection.label(),
    };
    counter!(DOWNLINK, "outcome" => label).increment(1);
}

/// Sets the suspect and decision gauges of every sender that was ever suspect or decided.
pub fn senders(report: &BTreeMap<u32, SenderReport>) {
    for (station_id, sender) in report {
        if sender.times_suspected > 0 {
            gauge!(SENDER_SUSPECT, "station_id" => station_id.to_string())
                .set(f64::from(u8::from(sender.suspect)));
        }
        if let Some(decision) = sender.measurement_time {
            gauge!(
                SENDER_MEASUREMENT_TIME,
                "station_id" => station_id.to_string(),
                "reading" => decision.reading
            )
            .set(1.0);
        }
        for (field, state) in sender.readings.iter().flat_map(|r| &r.fields) {
            for reading in &state.allowed {
                gauge!(
                    SENDER_READING,
                    "station_id" => station_id.to_string(),
                    "field" => *field,
                    "reading" => *reading
                )
                .set(f64::from(u8::from(state.remaining.contains(reading))));
            }
        }
    }
}

/// Sets an input's kernel drop count.
pub fn kernel_drops(input: &str, drops: u64) {
    gauge!(KERNEL_DROPS, "input" => input.to_owned()).set(drops as f64);
}
