//! `v2xgw status`: reads a running daemon's metrics endpoint and prints its accounting:
//! datagrams received, decoded per type, rejected and dropped per reason, and whether they
//! add up; and its senders: the suspects, and the measurement-time signs decided.

use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context};
use serde_json::json;

use v2xgw::daemon::metrics::{
    DECODED, DOWNLINK, DROPPED, KERNEL_DROPS, MQTT_BUFFERED, MQTT_CONNECTED,
    MQTT_CONNECTION_ERRORS, MQTT_NOT_RELAYED, MQTT_OVERFLOW, MQTT_SENT, NDJSON_LINES_LOST,
    NDJSON_WRITE_ERRORS, PLANNER_ERRORS, PUBLISHED, RECEIVED, REJECTED, SENDER_MEASUREMENT_TIME,
    SENDER_READING, SENDER_SUSPECT, SIGNATURES, TRACKS,
};

/// Arguments of `v2xgw status`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The daemon's configuration (its `metrics.listen` address is read).
    #[arg(long, conflicts_with = "metrics", required_unless_present = "metrics")]
    config: Option<PathBuf>,
    /// The metrics address `ip:port`, instead of `--config`.
    #[arg(long)]
    metrics: Option<SocketAddr>,
}

/// Prints the status as JSON; `Ok(false)` when the counters do not add up.
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let address = match (&args.metrics, &args.config) {
        (Some(address), _) => *address,
        (None, Some(path)) => {
            let config = super::load_config(path)?;
            config
                .metrics
                .listen
                .parse()
                .with_context(|| format!("metrics.listen `{}`", config.metrics.listen))?
        }
        (None, None) => bail!("give --config or --metrics"),
    };
    let text = scrape(address)?;
    let status = Status::parse(&text);
    println!("{}", status.to_json());
    Ok(status.balances())
}

/// The status `v2xgw status` prints, of the daemon whose metrics are at `address`.
pub(super) fn fetch(address: SocketAddr) -> anyhow::Result<serde_json::Value> {
    Ok(Status::parse(&scrape(address)?).to_json())
}

/// GETs the Prometheus text from `address`.
fn scrape(address: SocketAddr) -> anyhow::Result<String> {
    let timeout = Duration::from_secs(5);
    let mut stream = TcpStream::connect_timeout(&address, timeout)
        .with_context(|| format!("connecting to the metrics endpoint {address}"))?;
    stream.set_read_timeout(Some(timeout))?;
    write!(
        stream,
        "GET /metrics HTTP/1.0\r\nHost: {address}\r\nConnection: close\r\n\r\n"
    )?;
    let mut response = String::new();
    stream.read_to_string(&mut response)?;
    let Some((head, body)) = response.split_once("\r\n\r\n") else {
        bail!("{address}: not an HTTP response");
    };
    if !head.starts_with("HTTP/1.1 200") && !head.starts_with("HTTP/1.0 200") {
        bail!(
            "{address}: {}",
            head.lines().next().unwrap_or("no status line")
        );
    }
    Ok(body.to_owned())
}

/// The counters of one scrape, by metric and label value.
#[derive(Debug, Default, PartialEq)]
struct Status {
    received: BTreeMap<String, u64>,
    decoded: BTreeMap<String, u64>,
    rejected: BTreeMap<String, u64>,
    dropped: BTreeMap<String, u64>,
    kernel_drops: BTreeMap<String, u64>,
    tracks: u64,
    published: u64,
    /// Per sender once suspect: whether it is now.
    suspects: BTreeMap<String, bool>,
    /// Per sender: its measurement-time sign decided from its data.
    measurement_time: BTreeMap<String, String>,
    /// Per CPM v1 sender and field: the readings still applied.
    readings: BTreeMap<String, BTreeMap<String, Vec<String>>>,
    /// The MQTT uplink's figures (`connected`, `sent`, `buffered`, `overflow`,
    /// `connection_errors`); empty without an uplink.
    mqtt: BTreeMap<&'static str, u64>,
    /// Output failures: `planner_send_errors`, `ndjson_write_errors`, `ndjson_lines_lost`
    /// (absent until the first).
    outputs: BTreeMap<&'static str, u64>,
    /// Downlink messages by outcome (`tracked` or a rejection reason).
    downlink: BTreeMap<String, u64>,
    /// Secured datagrams by signature verdict.
    signatures: BTreeMap<String, u64>,
}

impl Status {
    /// Reads the samples we export from Prometheus text (`name{label="value"} number`).
    fn parse(text: &str) -> Self {
        let mut status = Status::default();
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let Some((series, value)) = line.rsplit_once(' ') else {
                continue;
            };
            // Counters and our gauges hold whole numbers; the exporter prints them as such.
            let Ok(value) = value.parse::<f64>().map(|v| v.max(0.0) as u64) else {
                continue;
            };
            let (name, labels) = series.split_once('{').unwrap_or((series, ""));
            let label = label_value(labels);
            let named = |key: &str| {
                labels
                    .find(&format!("{key}=\""))
                    .map_or_else(String::new, |at| label_value(&labels[at..]))
            };
            let map = match name {
                SENDER_SUSPECT => {
                    status.suspects.insert(label, value == 1);
                    continue;
                }
                SENDER_MEASUREMENT_TIME => {
                    let (station, reading) = (named("station_id"), named("reading"));
                    status.measurement_time.insert(station, reading);
                    continue;
                }
                SENDER_READING => {
                    let remaining = status
                        .readings
                        .entry(named("station_id"))
                        .or_default()
                        .entry(named("field"))
                        .or_default();
                    if value == 1 {
                        remaining.push(named("reading"));
                    }
                    continue;
                }
                RECEIVED => &mut status.received,
                DECODED => &mut status.decoded,
                REJECTED => &mut status.rejected,
                DROPPED => &mut status.dropped,
                KERNEL_DROPS => &mut status.kernel_drops,
                DOWNLINK => &mut status.downlink,
                SIGNATURES => &mut status.signatures,
                TRACKS => {
                    status.tracks = value;
                    continue;
                }
                PUBLISHED => {
                    status.published = value;
                    continue;
                }
                PLANNER_ERRORS | NDJSON_WRITE_ERRORS | NDJSON_LINES_LOST => {
                    let key = match name {
                        PLANNER_ERRORS => "planner_send_errors",
                        NDJSON_WRITE_ERRORS => "ndjson_write_errors",
                        _ => "ndjson_lines_lost",
                    };
                    status.outputs.insert(key, value);
                    continue;
                }
                MQTT_CONNECTED
                | MQTT_SENT
                | MQTT_BUFFERED
                | MQTT_OVERFLOW
                | MQTT_CONNECTION_ERRORS
                | MQTT_NOT_RELAYED => {
                    let key = match name {
                        MQTT_CONNECTED => "connected",
                        MQTT_SENT => "sent",
                        MQTT_BUFFERED => "buffered",
                        MQTT_OVERFLOW => "overflow",
                        MQTT_NOT_RELAYED => "not_relayed",
                        _ => "connection_errors",
                    };
                    // not_relayed has one series per message type.
                    *status.mqtt.entry(key).or_default() += value;
                    continue;
                }
                _ => continue,
            };
            map.insert(label, value);
        }
        status
    }

    /// received == decoded + rejected + dropped.
    fn balances(&self) -> bool {
        let sum = |m: &BTreeMap<String, u64>| m.values().sum::<u64>();
        sum(&self.received) == sum(&self.decoded) + sum(&self.rejected) + sum(&self.dropped)
    }

    fn to_json(&self) -> serde_json::Value {
        let sum = |m: &BTreeMap<String, u64>| m.values().sum::<u64>();
        let outputs: BTreeMap<_, _> = [
            "planner_send_errors",
            "ndjson_write_errors",
            "ndjson_lines_lost",
        ]
        .into_iter()
        .map(|key| (key, self.outputs.get(key).copied().unwrap_or(0)))
        .collect();
        json!({
            "received": sum(&self.received),
            "decoded": sum(&self.decoded),
            "rejected": sum(&self.rejected),
            "dropped": sum(&self.dropped),
            "balanced": self.balances(),
            "received_by_input": self.received,
            "decoded_by_type": self.decoded,
            "rejected_by_reason": self.rejected,
            "dropped_by_reason": self.dropped,
            "kernel_drops_by_input": self.kernel_drops,
            "tracks": self.tracks,
            "objects_published": self.published,
            "suspect_senders": self
                .suspects
                .iter()
                .filter(|(_, now)| **now)
                .map(|(id, _)| id.as_str())
                .collect::<Vec<_>>(),
            "once_suspect_senders": self.suspects.keys().collect::<Vec<_>>(),
            "measurement_time_by_sender": self.measurement_time,
            "readings_by_sender": self.readings,
            "outputs": outputs,
            "mqtt": (!self.mqtt.is_empty()).then_some(&self.mqtt),
            "downlink_by_outcome": self.downlink,
            "signatures_by_verdict": self.signatures,
        })
    }
}

/// The value of the first label in `labels` (`key="value"...`), unescaped.
fn label_value(labels: &str) -> String {
    let Some((_, rest)) = labels.split_once("=\"") else {
        return String::new();
    };
    let mut value = String::new();
    let mut chars = rest.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => value.extend(chars.next()),
            '"' => break,
            c => value.push(c),
        }
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_our_counters_and_checks_the_balance() {
        let text = "# TYPE v2xgw_datagrams_received_total counter\n\
            v2xgw_datagrams_received_total{input=\"obu\"} 10\n\
            v2xgw_datagrams_decoded_total{type=\"cam\"} 6\n\
            v2xgw_datagrams_rejected_total{reason=\"gn/truncated\"} 3\n\
            v2xgw_datagrams_dropped_total{reason=\"queue_full\"} 1\n\
            v2xgw_tracks 4\n\
            other_metric 99\n";
        let status = Status::parse(text);
        assert_eq!(status.received["obu"], 10);
        assert!(status.suspects.is_empty());
        assert_eq!(status.rejected["gn/truncated"], 3);
        assert_eq!(status.tracks, 4);
        assert!(status.balances());
        let unbalanced = Status::parse(&text.replace("} 6", "} 5"));
        assert!(!unbalanced.balances());
    }

    #[test]
    fn reads_the_senders_suspects_and_decisions() {
        let text = "v2xgw_sender_suspect{station_id=\"1003\"} 1\n\
            v2xgw_sender_suspect{station_id=\"7\"} 0\n\
            v2xgw_sender_measurement_time{reading=\"generated_minus_measured\",station_id=\"100\"} 1\n\
            v2xgw_sender_reading{field=\"velocity\",reading=\"relative\",station_id=\"100\"} 0\n\
            v2xgw_sender_reading{field=\"velocity\",reading=\"ground_body\",station_id=\"100\"} 1\n\
            v2xgw_sender_reading{field=\"yaw\",reading=\"clockwise\",station_id=\"100\"} 1\n\
            v2xgw_sender_reading{field=\"yaw\",reading=\"counter_clockwise\",station_id=\"100\"} 1\n";
        let json = Status::parse(text).to_json();
        assert_eq!(
            json["readings_by_sender"],
            json!({"100": {"velocity": ["ground_body"], "yaw": ["clockwise", "counter_clockwise"]}})
        );
        assert_eq!(json["suspect_senders"], json!(["1003"]));
        assert_eq!(json["once_suspect_senders"], json!(["1003", "7"]));
        assert_eq!(
            json["measurement_time_by_sender"],
            json!({"100": "generated_minus_measured"})
        );
    }

    #[test]
    fn label_values_are_unescaped() {
        assert_eq!(label_value("reason=\"a\\\"b\"}"), "a\"b");
    }
}
