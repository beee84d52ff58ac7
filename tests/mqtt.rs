//! The MQTT uplink against a real broker (Mosquitto on loopback, started by the test): the
//! daemon's fused objects arrive on its-client's topic layout, in the documented envelope,
//! one message per planner datagram; a broker restart loses nothing the buffer holds, what
//! the buffer could not hold is counted, and the planner output stays the replay's.

mod common;

use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::sync::mpsc::Receiver;

use serde_json::Value;
use v2xgw_frames::geodesy::{Geodetic, LocalTangentFrame};

use common::broker::{Broker, Received, Subscriber};
use common::daemon::{
    assert_matches_replay, datagrams, free_udp_port, listen, planner_objects, planner_socket,
    Daemon,
};
use common::repo;

const CLIENT_ID: &str = "truck-1001";
const PREFIX: &str = "fleet/test";
/// The example configuration's origin.
const ORIGIN: (f64, f64, f64) = (59.17, 17.63, 30.0);
const QUADKEY_LEVEL: usize = 18;
/// Unix ms of TimestampIts 0 minus the 5 leap seconds TimestampIts counts since 2017.
const UNIX_MS_AT_ITS_ZERO_SINCE_2017: i64 = 1_072_915_200_000 - 5_000;

/// The `[outputs.mqtt]` table for the broker at `url`, with `extra` keys (and tables).
fn uplink(url: &str, extra: &str) -> String {
    format!(
        "\n[outputs.mqtt]\nbroker = \"{url}\"\nclient_id = \"{CLIENT_ID}\"\n\
         topic_prefix = \"{PREFIX}\"\nquadkey_level = {QUADKEY_LEVEL}\n{extra}\n"
    )
}

/// A daemon publishing to the broker at `url` (its uplink with `extra` keys) and to a
/// planner socket: the daemon, its input port and the planner datagrams.
fn gateway(name: &str, url: &str, extra: &str) -> (Daemon, u16, Receiver<Vec<u8>>) {
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start_with(
        name,
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
        &uplink(url, extra),
    );
    (daemon, port, received)
}

fn subscribe(broker: &Broker) -> Subscriber {
    Subscriber::start(broker, &format!("{PREFIX}/inQueue/v2x/fused/{CLIENT_ID}/#"))
}

/// A validator of `docs/mqtt-fused.schema.json`, its `$ref` to the fused-object schema
/// resolved to the file beside it.
fn envelope_validator() -> jsonschema::Validator {
    let read = |path: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(repo(path)).expect(path)).expect(path)
    };
    let fused = read("docs/fused-object.schema.json");
    let envelope = read("docs/mqtt-fused.schema.json");
    let id = fused["$id"].as_str().expect("$id").to_owned();
    let registry = jsonschema::Registry::new()
        .add(id, fused)
        .expect("fused schema")
        .prepare()
        .expect("registry");
    jsonschema::options()
        .with_registry(&registry)
        .build(&envelope)
        .expect("a valid JSON Schema")
}

/// Validators of the envelope fields its-client's CPM schema defines too (`source_uuid`,
/// `timestamp`), or none (said) without `../shared`.
fn its_client_envelope_fields() -> Vec<(String, jsonschema::Validator)> {
    let path = repo("../shared/its-client-schemas/cpm_schema_2-1-1.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        println!(
            "its-client schema check skipped: {} is absent",
            path.display()
        );
        return Vec::new();
    };
    let schema: Value = serde_json::from_str(&text).expect("its-client CPM schema");
    ["source_uuid", "timestamp"]
        .into_iter()
        .map(|field| {
            let validator = jsonschema::validator_for(&schema["properties"][field])
                .expect("its-client field schema");
            (field.to_owned(), validator)
        })
        .collect()
}

/// The WGS84 bounds (west, south, east, north, deg) of a Web Mercator quadkey tile: the
/// inverse of the topic's quadkey, so that a position can be checked to lie in it.
fn tile_bounds_deg(digits: &[u8]) -> (f64, f64, f64, f64) {
    let (mut x, mut y) = (0u64, 0u64);
    for &d in digits {
        x = 2 * x + u64::from(d & 1);
        y = 2 * y + u64::from(d >> 1);
    }
    let n = (1u64 << digits.len()) as f64;
    let lon = |x: f64| x / n * 360.0 - 180.0;
    let lat = |y: f64| (PI * (1.0 - 2.0 * y / n)).sinh().atan().to_degrees();
    (
        lon(x as f64),
        lat(y as f64 + 1.0),
        lon(x as f64 + 1.0),
        lat(y as f64),
    )
}

/// Checks one message's topic and envelope; returns its fused object.
fn checked(
    (topic, payload): &Received,
    validator: &jsonschema::Validator,
    its_client: &[(String, jsonschema::Validator)],
) -> Value {
    let envelope: Value = serde_json::from_slice(payload).expect("an MQTT payload is JSON");
    let errors: Vec<String> = validator
        .iter_errors(&envelope)
        .map(|e| e.to_string())
        .collect();
    assert!(errors.is_empty(), "{topic}: {errors:?}");
    for (field, schema) in its_client {
        assert!(
            schema.is_valid(&envelope[field]),
            "{field} {} fails its-client's schema",
            envelope[field]
        );
    }
    let object = envelope["message"].clone();
    let time_its_ms = object["time_its_ms"].as_f64().expect("time");
    assert_eq!(
        envelope["timestamp"].as_i64(),
        Some(time_its_ms.floor() as i64 + UNIX_MS_AT_ITS_ZERO_SINCE_2017)
    );
    let geodetic = |g: &Value| {
        Geodetic::new(
            g["lat_deg"].as_f64().unwrap(),
            g["lon_deg"].as_f64().unwrap(),
            g["alt_m"].as_f64().unwrap(),
        )
        .expect("a position")
    };
    let origin = geodetic(&envelope["origin"]);
    assert_eq!((origin.lat_deg, origin.lon_deg, origin.alt_m), ORIGIN);
    // The position is the occupancy centre, on the tangent plane.
    let position = geodetic(&envelope["position"]);
    let enu = LocalTangentFrame::new(origin)
        .unwrap()
        .enu_from_geodetic(&position);
    let centre = &object["occupancy_enu"]["centre"];
    for (axis, got) in enu.iter().enumerate() {
        let want = centre.get(axis).and_then(Value::as_f64).unwrap_or(0.0);
        assert!(
            (got - want).abs() < 1e-3,
            "{topic}: axis {axis}: {got} vs {want}"
        );
    }
    // Topic: prefix, queue, type, uuid, then one quadkey digit per level, of the position.
    let head = format!("{PREFIX}/inQueue/v2x/fused/{CLIENT_ID}/");
    let digits: Vec<u8> = topic
        .strip_prefix(&head)
        .unwrap_or_else(|| panic!("{topic} does not start with {head}"))
        .split('/')
        .map(|level| match level {
            "0" | "1" | "2" | "3" => level.as_bytes()[0] - b'0',
            _ => panic!("{topic}: level `{level}` is not a quadkey digit"),
        })
        .collect();
    assert_eq!(digits.len(), QUADKEY_LEVEL, "{topic}");
    let (west, south, east, north) = tile_bounds_deg(&digits);
    assert!(
        (west..east).contains(&position.lon_deg) && (south..north).contains(&position.lat_deg),
        "{topic}: {position:?} outside its tile {west} {south} {east} {north}"
    );
    object
}

/// (time, fused id) of a fused object.
fn key(object: &Value) -> (String, u64) {
    (
        object["time_its_ms"].to_string(),
        object["fused_id"].as_u64().unwrap(),
    )
}

/// Sends `datagrams` to the daemon's input port and waits until all `total` so far are
/// processed.
fn feed(daemon: &Daemon, port: u16, datagrams: &[Vec<u8>], total: usize) -> Value {
    let sender = std::net::UdpSocket::bind("127.0.0.1:0").expect("sender");
    for d in datagrams {
        sender.send_to(d, ("127.0.0.1", port)).expect("send");
    }
    daemon.wait_for(
        |s| s["received"] == total as u64 && s["balanced"] == true,
        "every datagram to be processed",
    )
}

#[test]
fn fused_objects_arrive_on_their_quadkey_topics_as_documented_one_per_planner_datagram() {
    let Some(broker) = Broker::start("topics") else {
        return;
    };
    let subscriber = subscribe(&broker);
    let (daemon, port, received) = gateway("mqtt-topics", &broker.url(), "");
    let datagrams = datagrams();
    feed(&daemon, port, &datagrams, datagrams.len());
    daemon.stop();
    let planned = planner_objects(&received);
    let messages = subscriber.wait_for(planned.len());
    let validator = envelope_validator();
    let its_client = its_client_envelope_fields();
    if messages.len() != planned.len() {
        let got: BTreeSet<_> = messages
            .iter()
            .map(|m| key(&checked(m, &validator, &[])))
            .collect();
        let missing: Vec<_> = (0..planned.len())
            .filter(|&i| !got.contains(&key(&planned[i])))
            .map(|i| (i, key(&planned[i])))
            .collect();
        panic!(
            "{} messages for {} objects; missing: {missing:?}",
            messages.len(),
            planned.len()
        );
    }
    // QoS 1 from one client on one connection keeps the order.
    for (message, object) in messages.iter().zip(&planned) {
        assert_eq!(&checked(message, &validator, &its_client), object);
    }
    let tiles: BTreeSet<&str> = messages.iter().map(|(t, _)| t.as_str()).collect();
    println!(
        "{} messages in the documented envelope on {} quadkey topics, each the planner's object",
        messages.len(),
        tiles.len()
    );
}

#[test]
fn a_broker_restart_loses_nothing_the_buffer_holds_and_counts_what_it_could_not() {
    const BUFFER: usize = 40;
    let Some(mut broker) = Broker::start("restart") else {
        return;
    };
    let subscriber = subscribe(&broker);
    let (daemon, port, received) = gateway(
        "mqtt-restart",
        &broker.url(),
        &format!("buffer_messages = {BUFFER}"),
    );
    let datagrams = datagrams();
    let total = datagrams.len();
    // The capture at about 3x real time, one 100 ms step (7 datagrams) every 30 ms: the
    // input is never quiet (the daemon would publish on its own after 200 ms), so the
    // planner output must be the replay's, broker or not.
    let feeder = std::thread::spawn(move || {
        let sender = std::net::UdpSocket::bind("127.0.0.1:0").expect("sender");
        for step in datagrams.chunks(7) {
            for d in step {
                sender.send_to(d, ("127.0.0.1", port)).expect("send");
            }
            std::thread::sleep(std::time::Duration::from_millis(30));
        }
    });
    let processed = |share: usize| move |s: &Value| s["received"].as_u64() >= Some(share as u64);
    daemon.wait_for(processed(total / 3), "a third of the capture");
    broker.stop();
    let status = daemon.wait_for(processed(2 * total / 3), "two thirds of the capture");
    assert_eq!(status["mqtt"]["connected"], 0, "{}", status["mqtt"]);
    assert_eq!(
        status["mqtt"]["buffered"], BUFFER as u64,
        "{}",
        status["mqtt"]
    );
    assert!(
        status["mqtt"]["overflow"].as_u64() > Some(0),
        "{}",
        status["mqtt"]
    );
    broker.restart();
    feeder.join().expect("feeder");
    let status = daemon.wait_for(
        |s| {
            s["received"] == total as u64
                && s["balanced"] == true
                && s["mqtt"]["connected"] == 1
                && s["mqtt"]["buffered"] == 0
        },
        "every datagram processed and the buffer drained",
    );
    // Connected since, so nothing overflows any more: this is the final count.
    let overflow = status["mqtt"]["overflow"].as_u64().unwrap() as usize;
    daemon.stop();
    let all = planner_objects(&received);

    let messages = subscriber.wait_for(all.len() - overflow);
    let validator = envelope_validator();
    let got: BTreeSet<(String, u64)> = messages
        .iter()
        .map(|m| key(&checked(m, &validator, &[])))
        .collect();
    // What is missing is what the buffer dropped, counted, and it is one run of the oldest
    // messages it held: what came before the outage and after the reconnection arrived.
    let missing: Vec<usize> = (0..all.len())
        .filter(|&i| !got.contains(&key(&all[i])))
        .collect();
    assert_eq!(
        missing.len(),
        overflow,
        "missing messages = counted overflow"
    );
    assert!(
        missing.windows(2).all(|w| w[1] == w[0] + 1),
        "the dropped messages are one run: {missing:?}"
    );
    assert!(missing[0] > 0 && missing[missing.len() - 1] < all.len() - BUFFER);
    println!(
        "{} objects; {overflow} (objects {}..={}) dropped from the {BUFFER}-message buffer \
         during the outage and counted, the other {} arrived",
        all.len(),
        missing[0],
        missing[missing.len() - 1],
        got.len()
    );
    assert_matches_replay(all, total);
}

#[test]
fn over_tls_with_a_client_certificate_the_objects_arrive_and_an_untrusted_broker_gets_none() {
    let Some((broker, tls)) = Broker::start_tls("tls") else {
        return;
    };
    let subscriber = subscribe(&broker);
    let url = format!("mqtts://127.0.0.1:{}", broker.tls_port.expect("TLS port"));
    let tls_table = |ca: &std::path::Path| {
        format!(
            "[outputs.mqtt.tls]\nca_file = \"{}\"\ncertificate_file = \"{}\"\nkey_file = \"{}\"",
            ca.display(),
            tls.client.0.display(),
            tls.client.1.display()
        )
    };
    let datagrams = datagrams();

    // A CA that did not sign the broker's certificate: the handshake fails every time, the
    // objects wait in the buffer, nothing reaches the broker.
    let (daemon, port, _) = gateway("mqtt-untrusted", &url, &tls_table(&tls.other_ca));
    feed(&daemon, port, &datagrams[..140], 140);
    let status = daemon.wait_for(
        |s| s["mqtt"]["connection_errors"].as_u64() >= Some(2),
        "failed handshakes",
    );
    assert_eq!(status["mqtt"]["connected"], 0, "{}", status["mqtt"]);
    assert_eq!(status["mqtt"]["sent"], Value::Null, "{}", status["mqtt"]);
    assert_eq!(
        status["mqtt"]["buffered"], status["objects_published"],
        "{}",
        status["mqtt"]
    );
    daemon.stop();

    // The broker's CA and a client certificate it accepts.
    let (daemon, port, received) = gateway("mqtt-tls", &url, &tls_table(&tls.ca));
    feed(&daemon, port, &datagrams, datagrams.len());
    daemon.stop();
    let planned = planner_objects(&received);
    let messages = subscriber.wait_for(planned.len());
    assert_eq!(
        messages.len(),
        planned.len(),
        "only the trusted gateway's, all of them"
    );
    let validator = envelope_validator();
    for (message, object) in messages.iter().zip(&planned) {
        assert_eq!(&checked(message, &validator, &[]), object);
    }
}
