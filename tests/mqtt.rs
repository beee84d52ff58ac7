//! The MQTT uplink and downlink against a real broker (Mosquitto on loopback, started by the
//! test): the daemon's fused objects arrive on its-client's topic layout, in the documented
//! envelope, one message per planner datagram, over TLS too, and the CAMs and CPMs received in
//! its-client's envelopes; a broker restart loses nothing
//! the buffer holds, what the buffer could not hold is counted, and the planner output stays
//! the replay's; a second gateway fuses the first one's road users and holds the truth.

mod common;

use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::sync::mpsc::Receiver;

use serde_json::Value;
use v2xgw_frames::geodesy::{Geodetic, LocalTangentFrame};

use base64::Engine;
use common::broker::{Broker, Received, Subscriber};
use common::daemon::{
    assert_matches_replay, datagrams, feed, free_udp_port, listen, planner_objects, planner_socket,
    Daemon,
};
use common::repo;
use v2xgw_codec::its_client::{self, to_its_client};
use v2xgw_codec::link::{parse_datagram, Framing};
use v2xgw_codec::view::{view, GenerationTime};
use v2xgw_codec::{decode_with_port, ItsMessage};

const CLIENT_ID: &str = "truck-1001";
const PREFIX: &str = "fleet/test";
/// The example configuration's origin.
const ORIGIN: (f64, f64, f64) = (59.17, 17.63, 30.0);
const QUADKEY_LEVEL: usize = 18;
/// Unix ms of TimestampIts 0 minus the 5 leap seconds TimestampIts counts since 2017.
const UNIX_MS_AT_ITS_ZERO_SINCE_2017: i64 = 1_072_915_200_000 - 5_000;

/// The `[outputs.mqtt]` table for the broker at `url` as `client_id`, with `extra` keys
/// (and tables).
fn uplink(url: &str, client_id: &str, extra: &str) -> String {
    format!(
        "\n[outputs.mqtt]\nbroker = \"{url}\"\nclient_id = \"{client_id}\"\n\
         topic_prefix = \"{PREFIX}\"\nquadkey_level = {QUADKEY_LEVEL}\n{extra}\n"
    )
}

/// A daemon publishing to the broker at `url` (its uplink with `extra` keys) and to a
/// planner socket: the daemon, its input port and the planner datagrams.
fn gateway(name: &str, url: &str, extra: &str) -> (Daemon, u16, Receiver<Vec<u8>>) {
    gateway_as(name, url, CLIENT_ID, extra)
}

/// [`gateway`] with its own client id.
fn gateway_as(
    name: &str,
    url: &str,
    client_id: &str,
    extra: &str,
) -> (Daemon, u16, Receiver<Vec<u8>>) {
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start_with(
        name,
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
        &uplink(url, client_id, extra),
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
    let head = format!("{PREFIX}/inQueue/v2x/fused/{CLIENT_ID}/");
    assert_topic_tile(topic, &head, position.lat_deg, position.lon_deg);
    object
}

/// `topic` is `head` then one quadkey digit per level, [`QUADKEY_LEVEL`] of them, of a tile
/// holding the position.
fn assert_topic_tile(topic: &str, head: &str, lat_deg: f64, lon_deg: f64) {
    let digits: Vec<u8> = topic
        .strip_prefix(head)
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
        (west..east).contains(&lon_deg) && (south..north).contains(&lat_deg),
        "{topic}: ({lat_deg}, {lon_deg}) outside its tile {west} {south} {east} {north}"
    );
}

/// (time, fused id) of a fused object.
fn key(object: &Value) -> (String, u64) {
    (
        object["time_its_ms"].to_string(),
        object["fused_id"].as_u64().unwrap(),
    )
}

/// Sends each step's (port, datagram) pairs, one step every `period_ms`, from a thread.
fn paced(steps: Vec<Vec<(u16, Vec<u8>)>>, period_ms: u64) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let sender = std::net::UdpSocket::bind("127.0.0.1:0").expect("sender");
        for step in steps {
            for (port, d) in step {
                sender.send_to(&d, ("127.0.0.1", port)).expect("send");
            }
            std::thread::sleep(std::time::Duration::from_millis(period_ms));
        }
    })
}

/// Every message of `message_type` ("cam" or "cpm") of `datagrams` that its-client has a
/// schema for arrived once, in order, as that schema says (checked against it when
/// `../shared` has it): a CAM as its own bytes, a CPM as its-client's JSON of the datagram's
/// CPM; on the topic of its sender and of the quadkey of its reference position, stamped with
/// its generation (reference) time. Returns how many of that type were left out (CPMs v1).
fn check_relayed(relayed: &Subscriber, datagrams: &[Vec<u8>], message_type: &str) -> usize {
    let of_type: Vec<(Vec<u8>, ItsMessage)> = datagrams
        .iter()
        .filter_map(|d| {
            let parsed = parse_datagram(Framing::C2p, d).expect("a capture datagram");
            let pdu = parsed.pdu?.to_vec();
            let message = decode_with_port(&pdu, parsed.btp_port()).ok()?;
            (its_client::message_type(&message) == message_type).then_some((pdu, message))
        })
        .collect();
    let (sent, left_out): (Vec<_>, Vec<_>) = of_type
        .into_iter()
        .partition(|(_, message)| to_its_client(message).is_ok());
    let received = relayed.wait_for(sent.len());
    assert_eq!(received.len(), sent.len(), "one message per {message_type}");
    let schema = std::fs::read_to_string(repo(&format!(
        "../shared/its-client-schemas/{}",
        match message_type {
            "cam" => "cam_schema_2-4-0.json",
            _ => "cpm_schema_2-1-1.json",
        }
    )))
    .ok()
    .map(|text| {
        let schema: Value = serde_json::from_str(&text).expect("its-client schema");
        jsonschema::validator_for(&schema).expect("a valid JSON Schema")
    });
    if schema.is_none() {
        println!("its-client {message_type} schema check skipped: ../shared is absent");
    }
    for ((topic, payload), (pdu, message)) in received.iter().zip(&sent) {
        let envelope: Value = serde_json::from_slice(payload).expect("JSON");
        if let Some(schema) = &schema {
            let errors: Vec<String> = schema
                .iter_errors(&envelope)
                .map(|e| e.to_string())
                .collect();
            assert!(errors.is_empty(), "{topic}: {errors:?}");
        }
        if message_type == "cam" {
            let bytes = base64::engine::general_purpose::STANDARD
                .decode(envelope["message"]["payload"].as_str().expect("payload"))
                .expect("base64");
            assert_eq!(&bytes, pdu, "the CAM's own bytes");
        } else {
            let its_client = to_its_client(message).expect("its-client form");
            assert_eq!(envelope["message"], its_client.message, "the CPM's JSON");
            assert_eq!(envelope["version"], its_client.version);
        }
        let message_view = view(message);
        let station = message_view.station_id;
        let uuid = format!("{CLIENT_ID}_{station}");
        assert_eq!(envelope["source_uuid"], uuid.as_str());
        let its_ms = envelope["timestamp"].as_i64().unwrap() - UNIX_MS_AT_ITS_ZERO_SINCE_2017;
        match message_view.time {
            GenerationTime::DeltaMs(delta) => {
                assert_eq!(
                    its_ms.rem_euclid(65_536),
                    i64::from(delta),
                    "generation time"
                )
            }
            GenerationTime::TimestampItsMs(reference) => {
                assert_eq!(its_ms, reference as i64, "reference time")
            }
        }
        let position = &message_view.reference_position;
        assert_topic_tile(
            topic,
            &format!("{PREFIX}/inQueue/v2x/{message_type}/{uuid}/"),
            position.latitude_deg.expect("a latitude"),
            position.longitude_deg.expect("a longitude"),
        );
    }
    println!(
        "{} {message_type} messages relayed in its-client's envelope, {} left out",
        received.len(),
        left_out.len()
    );
    left_out.len()
}

#[test]
fn fused_objects_arrive_on_their_quadkey_topics_as_documented_one_per_planner_datagram() {
    let Some(broker) = Broker::start("topics") else {
        return;
    };
    let subscriber = subscribe(&broker);
    let cams = Subscriber::start(&broker, &format!("{PREFIX}/inQueue/v2x/cam/#"));
    let cpms = Subscriber::start(&broker, &format!("{PREFIX}/inQueue/v2x/cpm/#"));
    let (daemon, port, received) = gateway(
        "mqtt-topics",
        &broker.url(),
        "publish = [\"fused\", \"cam\", \"cpm\"]",
    );
    let datagrams = datagrams();
    let status = feed(&daemon, port, &datagrams, datagrams.len());
    daemon.stop();
    check_relayed(&cams, &datagrams, "cam");
    let left_out = check_relayed(&cpms, &datagrams, "cpm");
    assert!(left_out > 0, "the capture has CPMs of TR 103 562");
    assert_eq!(status["mqtt"]["not_relayed"], left_out, "{status}");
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
    let steps = datagrams
        .chunks(7)
        .map(|step| step.iter().map(|d| (port, d.clone())).collect())
        .collect();
    let feeder = paced(steps, 30);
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

/// The StationID in the ITS PDU header of a C2P datagram's message (bytes 2..6 of the
/// facilities PDU: protocolVersion and messageID take one byte each, then the 32-bit id);
/// `None` for a record without a message (the OBU's NAV records).
fn sender_station(datagram: &[u8]) -> Option<u32> {
    let parsed = parse_datagram(Framing::C2p, datagram).expect("a capture datagram");
    let header = parsed.pdu?.get(2..6)?;
    Some(u32::from_be_bytes(header.try_into().ok()?))
}

#[test]
fn a_gateway_fuses_another_gateway_s_road_users_from_the_downlink_and_still_holds_the_truth() {
    // The stations that see the pedestrian: the side vehicle and the RSU.
    const WITNESSES: [u32; 2] = [1003, 2001];
    const A_AS_SEEN_BY_B: u64 = 5_000_001;
    let Some(broker) = Broker::start("two-gateways") else {
        return;
    };
    let url = broker.url();
    // A hears every station; B hears neither witness of the pedestrian, and reads A.
    let (a, a_port, a_planner) = gateway_as("gateway-a", &url, "gateway-a", "");
    let downlink = format!(
        "[outputs.mqtt.downlink]\ntopic = \"{PREFIX}/inQueue/v2x/fused/gateway-a/#\"\n\
         station_type = \"road_side_unit\"\n\
         [outputs.mqtt.downlink.clients]\ngateway-a = {A_AS_SEEN_BY_B}"
    );
    let (b, b_port, b_planner) = gateway_as("gateway-b", &url, "gateway-b", &downlink);
    // Give B's subscription time to reach the broker before A publishes.
    b.wait_for(|s| s["mqtt"]["connected"] == 1, "B connected");
    std::thread::sleep(std::time::Duration::from_millis(200));
    let heard_by_a_only = |d: &Vec<u8>| sender_station(d).is_some_and(|id| WITNESSES.contains(&id));
    let datagrams = datagrams();
    let to_b = datagrams.iter().filter(|d| !heard_by_a_only(d)).count();
    // Half real time: A's road users reach B well within B's staleness limits.
    let steps = datagrams
        .chunks(7)
        .map(|step| {
            step.iter()
                .flat_map(|d| {
                    let b = (!heard_by_a_only(d)).then(|| (b_port, d.clone()));
                    std::iter::once((a_port, d.clone())).chain(b)
                })
                .collect()
        })
        .collect();
    paced(steps, 50).join().expect("feeder");
    a.wait_for(
        |s| s["received"] == datagrams.len() as u64,
        "A to take every datagram",
    );
    let status = b.wait_for(|s| s["received"] == to_b as u64, "B to take its datagrams");
    let outcomes = status["downlink_by_outcome"].clone();
    a.stop();
    b.stop();
    let tracked = outcomes["tracked"].as_u64().unwrap_or(0);
    for (outcome, count) in outcomes.as_object().expect("outcomes") {
        // Only timing may keep one of A's road users out: nothing is malformed, foreign
        // or second-hand.
        assert!(
            ["tracked", "stale", "future", "out_of_order"].contains(&outcome.as_str()),
            "{outcome}: {count}"
        );
    }
    let rejected: u64 = outcomes
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, _)| *k != "tracked")
        .filter_map(|(_, v)| v.as_u64())
        .sum();
    assert!(tracked > 10 * rejected.max(1), "{outcomes}");

    // A's fused ids, by the road user their sources name.
    let truth = common::truth_steps("fixtures/scenario/occluded_crossing.truth.ndjson");
    let step_at = |time: f64| truth.iter().find(|s| s.timestamp_its_ms as f64 == time);
    let mut a_actor: std::collections::BTreeMap<u64, String> = Default::default();
    for object in planner_objects(&a_planner) {
        let Some(step) = step_at(object["time_its_ms"].as_f64().unwrap()) else {
            continue;
        };
        if let Some(user) = common::source_road_user(step, &object["sources"][0]) {
            a_actor.insert(object["fused_id"].as_u64().unwrap(), user.name.clone());
        }
    }
    // Every one of B's road users at a truth step holds its actor; some of them are the
    // pedestrian B knows only from A.
    let (mut checked, mut pedestrian_from_a_only) = (0, 0);
    for object in planner_objects(&b_planner) {
        let Some(step) = step_at(object["time_its_ms"].as_f64().unwrap()) else {
            continue;
        };
        let sources = object["sources"].as_array().unwrap();
        let actors: BTreeSet<String> = sources
            .iter()
            .map(|s| {
                if s["remote"] == true {
                    assert_eq!(s["station_id"].as_u64(), Some(A_AS_SEEN_BY_B));
                    a_actor[&s["object_id"].as_u64().expect("A's fused id")].clone()
                } else {
                    common::source_road_user(step, s)
                        .expect("a road user")
                        .name
                        .clone()
                }
            })
            .collect();
        assert_eq!(actors.len(), 1, "B fused different road users: {actors:?}");
        let name = actors.first().unwrap();
        let user = step.road_user(name).expect("in the truth");
        let time = &object["time_its_ms"];
        assert!(
            common::zonotope(&object["state_enu"])
                .contains(&common::TruthGeometry::state(user))
                .unwrap(),
            "{name} at {time}: truth outside B's state set"
        );
        let occupancy = common::zonotope(&object["occupancy_enu"]);
        for corner in user.corners() {
            assert!(
                occupancy
                    .contains(&nalgebra::DVector::from_row_slice(&corner))
                    .unwrap(),
                "{name} at {time}: a footprint corner outside B's occupancy set"
            );
        }
        checked += 1;
        if name == "pedestrian" && sources.iter().all(|s| s["remote"] == true) {
            pedestrian_from_a_only += 1;
        }
    }
    assert!(checked > 100, "{checked}");
    assert!(
        pedestrian_from_a_only > 0,
        "B never saw the pedestrian through A"
    );
    println!(
        "B tracked {tracked} of A's road users ({outcomes}); {checked} of its objects hold \
         their actor, {pedestrian_from_a_only} of them the pedestrian, whom only A's senders see"
    );
}
