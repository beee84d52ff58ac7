//! The MQTT uplink (rumqttc, MQTT v5): every fused road user as JSON
//! ([`message::FusedEnvelope`]) and, if configured, every CAM, CPM or DENM received
//! ([`message::RelayEnvelope`]), under its-client's topic layout ([`topic`]); and the downlink,
//! other gateways' road users handed to the pipeline.
//!
//! The pipeline thread only pushes into a bounded [`outbox::Outbox`] and never waits on the
//! network. Two tasks on the daemon's runtime do the rest: the connection task polls
//! rumqttc's event loop, reconnecting with exponential backoff, and on every disconnect puts
//! the publications rumqttc had not yet completed back into the outbox; the forwarding task
//! hands messages from the outbox to rumqttc while connected. So while the broker is away the
//! outbox fills, keeps the newest `buffer_messages` and counts what it drops, and after the
//! reconnection it drains in order.

pub mod broker;
pub mod message;
pub mod outbox;
pub mod topic;

use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use rumqttc::v5::mqttbytes::v5::{Filter, Packet};
use rumqttc::v5::mqttbytes::QoS;
use rumqttc::v5::{AsyncClient, Event, EventLoop, MqttOptions, Request};
use rumqttc::{Outgoing, TlsConfiguration, Transport};
use tokio::sync::watch;
use tokio::task::JoinHandle;
use tracing::{debug, info, warn};
use v2xgw_frames::geodesy::LocalTangentFrame;

use crate::config::MqttOutput;
use crate::daemon::metrics;
use crate::outputs::json_text;
use crate::pipeline::publish::FusedObject;
use crate::pipeline::Relayed;
use broker::BrokerUrl;
use message::{CamFormat, FusedEnvelope, RelayEnvelope, FUSED_MESSAGE_TYPE};
use outbox::{Message, Outbox};

/// First wait before reconnecting; doubled after each failure up to [`MAX_BACKOFF`].
const MIN_BACKOFF: Duration = Duration::from_millis(100);
/// Longest wait between reconnection attempts.
const MAX_BACKOFF: Duration = Duration::from_secs(10);
/// Requests rumqttc queues between the forwarding task and its event loop.
const CLIENT_CHANNEL: usize = 16;
/// Largest packet accepted from the broker, bytes (rumqttc's default is 10 KiB; a fused
/// object is about 12 KB, several times that with per-source sets).
const MAX_INCOMING_PACKET_BYTES: u32 = 1 << 20;
/// How long a clean shutdown waits for the outbox to drain to a connected broker.
const DRAIN_TIMEOUT: Duration = Duration::from_secs(2);

/// A running uplink.
pub struct MqttUplink {
    outbox: Arc<Outbox>,
    client_id: String,
    topic_prefix: String,
    quadkey_level: u8,
    cam_format: CamFormat,
    connected: watch::Receiver<bool>,
    closing: watch::Sender<bool>,
    tasks: [JoinHandle<()>; 2],
    runtime: tokio::runtime::Handle,
}

impl MqttUplink {
    /// Starts the connection and forwarding tasks on `runtime` (connecting in the
    /// background: an unreachable broker is retried, not an error). With a downlink, every
    /// message on its topic goes to `on_downlink` (from the connection task: it must not
    /// wait).
    pub fn start(
        config: &MqttOutput,
        runtime: &tokio::runtime::Handle,
        on_downlink: DownlinkSink,
    ) -> anyhow::Result<Self> {
        let broker = BrokerUrl::parse(&config.broker).map_err(anyhow::Error::msg)?;
        let mut options = MqttOptions::new(&config.client_id, &broker.host, broker.port);
        options
            .set_keep_alive(Duration::from_secs(config.keep_alive_s.max(5)))
            .set_max_packet_size(Some(MAX_INCOMING_PACKET_BYTES));
        if broker.tls {
            options.set_transport(Transport::tls_with_config(tls(config)?));
        }
        let qos = match config.qos {
            0 => QoS::AtMostOnce,
            1 => QoS::AtLeastOnce,
            _ => QoS::ExactlyOnce,
        };
        // Before the connection task can set it.
        metrics::mqtt_connected(false);
        let (client, eventloop) = AsyncClient::new(options, CLIENT_CHANNEL);
        let outbox = Arc::new(Outbox::new(config.buffer_messages as usize));
        let (connected_tx, connected) = watch::channel(false);
        let downlink = config.downlink.as_ref().map(|d| Downlink {
            filter: Filter {
                // Not this gateway's own publications (MQTT v5 "no local").
                nolocal: true,
                ..Filter::new(d.topic.clone(), QoS::AtLeastOnce)
            },
            client: client.clone(),
            sink: on_downlink,
        });
        let connection = runtime.spawn(drive(
            eventloop,
            outbox.clone(),
            connected_tx,
            broker.to_string(),
            downlink,
        ));
        let (closing, closing_rx) = watch::channel(false);
        let forwarding = runtime.spawn(forward(
            client,
            outbox.clone(),
            connected.clone(),
            closing_rx,
            qos,
        ));
        Ok(Self {
            outbox,
            client_id: config.client_id.clone(),
            topic_prefix: config.topic_prefix.clone(),
            quadkey_level: config.quadkey_level,
            cam_format: CamFormat::from_setting(&config.cam_format),
            connected,
            closing,
            tasks: [connection, forwarding],
            runtime: runtime.clone(),
        })
    }

    /// Queues `object`, whose JSON is `json` ([`crate::outputs::object_json`]), its sets in
    /// `frame`, for the broker; never waits.
    pub fn publish_fused(&self, object: &FusedObject, json: &str, frame: &LocalTangentFrame) {
        let envelope = FusedEnvelope::new(object, &self.client_id, frame);
        let position = (envelope.position.lat_deg, envelope.position.lon_deg);
        let json = envelope.json(json);
        self.queue(FUSED_MESSAGE_TYPE, &self.client_id, Some(position), json);
    }

    /// Queues a received message for the broker; never waits. Without a reference position
    /// its topic has no quadkey levels. A CPM of TR 103 562, which its-client has no schema
    /// for, is counted and left out.
    pub fn publish_relayed(&self, relayed: &Relayed) {
        match RelayEnvelope::new(relayed, &self.client_id, self.cam_format) {
            Ok(envelope) => {
                let json = json_text(&envelope);
                self.queue(
                    envelope.message_type,
                    &envelope.source_uuid,
                    relayed.position_deg,
                    json,
                );
            }
            Err(unsupported) => {
                metrics::mqtt_not_relayed(relayed.message.message_type());
                debug!(station = relayed.station_id, "not relayed: {unsupported}");
            }
        }
    }

    /// Queues `json` on the topic of `message_type` from `source_uuid` at `position_deg`.
    fn queue(
        &self,
        message_type: &str,
        source_uuid: &str,
        position_deg: Option<(f64, f64)>,
        json: String,
    ) {
        let quadkey = position_deg
            .map(|(lat, lon)| topic::quadkey(lat, lon, self.quadkey_level))
            .unwrap_or_default();
        let message = Message {
            topic: topic::uplink_topic(&self.topic_prefix, message_type, source_uuid, &quadkey),
            payload: json.into_bytes(),
        };
        let (dropped, buffered) = self.outbox.push(message);
        buffer_metrics(dropped, buffered);
    }

    /// Hands what the outbox holds to a connected broker, disconnects, and stops both tasks,
    /// waiting [`DRAIN_TIMEOUT`] at most for each. Called from the pipeline thread (not a
    /// runtime thread).
    pub fn close(self) {
        let Self {
            outbox,
            connected,
            closing,
            tasks: [connection, forwarding],
            runtime,
            ..
        } = self;
        closing.send_replace(true);
        runtime.block_on(async move {
            // The forwarding task ends after its disconnect request, or at once when not
            // connected; the connection task once that request is written.
            let forwarded = tokio::time::timeout(DRAIN_TIMEOUT, forwarding).await;
            if !*connected.borrow() {
                connection.abort();
                return;
            }
            let disconnected = tokio::time::timeout(DRAIN_TIMEOUT, connection).await;
            if forwarded.is_err() || disconnected.is_err() {
                warn!("MQTT uplink: no clean disconnect within {DRAIN_TIMEOUT:?}");
            }
        });
        if !outbox.is_empty() {
            warn!(
                messages = outbox.len(),
                "MQTT uplink closed with messages unsent"
            );
        }
    }
}

/// rumqttc's TLS settings from `[outputs.mqtt.tls]` (rustls with the ring provider).
fn tls(config: &MqttOutput) -> anyhow::Result<TlsConfiguration> {
    // rumqttc builds its rustls configuration with the process's default provider. rustls
    // deprecates ring's for lacking post-quantum key exchange; aws-lc-rs has it but needs
    // cmake and a C cross toolchain per target (see the README's aarch64 notes).
    #[allow(deprecated)]
    let _ = rustls::crypto::ring::default_provider().install_default();
    let tls = config
        .tls
        .as_ref()
        .context("outputs.mqtt: an mqtts:// broker needs [outputs.mqtt.tls]")?;
    let read = |path: &str| std::fs::read(path).with_context(|| format!("reading `{path}`"));
    let client_auth = match (&tls.certificate_file, &tls.key_file) {
        (Some(certificate), Some(key)) => Some((read(certificate)?, read(key)?)),
        _ => None,
    };
    Ok(TlsConfiguration::Simple {
        ca: read(&tls.ca_file)?,
        alpn: None,
        client_auth,
    })
}

/// Where downlink messages go: called with each payload, from the connection task.
pub type DownlinkSink = Box<dyn Fn(Vec<u8>) + Send + Sync>;

/// The downlink's subscription and the sink its messages go to.
struct Downlink {
    filter: Filter,
    client: AsyncClient,
    sink: DownlinkSink,
}

/// Polls the event loop for ever: tracks the connection state, counts what is written,
/// subscribes the downlink at every connection and hands its messages on; after a failure
/// requeues rumqttc's unfinished publications and waits before retrying.
async fn drive(
    mut eventloop: EventLoop,
    outbox: Arc<Outbox>,
    connected: watch::Sender<bool>,
    broker: String,
    downlink: Option<Downlink>,
) {
    let mut backoff = MIN_BACKOFF;
    let mut disconnecting = false;
    loop {
        let event = eventloop.poll().await;
        if disconnecting && event.is_err() {
            // The broker closed the connection after our DISCONNECT: everything before it
            // was read. (Closing first, with its acknowledgements unread, would reset the
            // connection and could discard our last publications in the broker's buffer.)
            return;
        }
        match event {
            Ok(Event::Incoming(Packet::ConnAck(_))) => {
                info!(broker = broker.as_str(), "MQTT connected");
                connected.send_replace(true);
                metrics::mqtt_connected(true);
                backoff = MIN_BACKOFF;
                if let Some(downlink) = &downlink {
                    // A clean session every time: subscribe again.
                    let filter = [downlink.filter.clone()];
                    if let Err(e) = downlink.client.try_subscribe_many(filter) {
                        warn!(error = %e, topic = downlink.filter.path.as_str(), "MQTT downlink not subscribed");
                    }
                }
            }
            Ok(Event::Incoming(Packet::Publish(publish))) => {
                if let Some(downlink) = &downlink {
                    (downlink.sink)(publish.payload.to_vec());
                }
            }
            Ok(Event::Outgoing(Outgoing::Publish(_))) => metrics::mqtt_sent(),
            Ok(Event::Outgoing(Outgoing::Disconnect)) => disconnecting = true,
            Ok(_) => {}
            Err(e) => {
                if connected.send_replace(false) {
                    warn!(broker = broker.as_str(), error = %e, "MQTT connection lost; buffering");
                } else if backoff == MIN_BACKOFF || backoff == MAX_BACKOFF {
                    // The first failed attempt, then one line per attempt at the longest
                    // backoff: every 10 s while the broker stays unreachable.
                    warn!(
                        broker = broker.as_str(),
                        error = %e,
                        buffered = outbox.len(),
                        "MQTT broker unreachable; buffering"
                    );
                }
                metrics::mqtt_connected(false);
                metrics::mqtt_connection_error();
                let unsent: Vec<Message> = eventloop
                    .pending
                    .drain(..)
                    .filter_map(|request| match request {
                        Request::Publish(publish) => Some(Message {
                            topic: String::from_utf8_lossy(&publish.topic).into_owned(),
                            payload: publish.payload.to_vec(),
                        }),
                        _ => None,
                    })
                    .collect();
                requeue(&outbox, unsent);
                tokio::time::sleep(backoff).await;
                backoff = (backoff * 2).min(MAX_BACKOFF);
            }
        }
    }
}

/// Hands the outbox's messages to rumqttc, oldest first, while the broker is connected;
/// once `closing`, hands over what is left (if connected) and disconnects.
async fn forward(
    client: AsyncClient,
    outbox: Arc<Outbox>,
    mut connected: watch::Receiver<bool>,
    mut closing: watch::Receiver<bool>,
    qos: QoS,
) {
    loop {
        let message = tokio::select! {
            biased;
            _ = closing.wait_for(|c| *c) => break,
            message = next_while_connected(&outbox, &mut connected) => message,
        };
        metrics::mqtt_buffered(outbox.len());
        if !hand_over(&client, message, qos).await {
            return;
        }
    }
    if *connected.borrow() {
        while let Some(message) = outbox.try_pop() {
            if !hand_over(&client, message, qos).await {
                return;
            }
        }
        // Queued behind the publications: rumqttc writes them first.
        let _ = client.disconnect().await;
    }
}

/// Hands `message` to rumqttc; false once its event loop is gone.
async fn hand_over(client: &AsyncClient, message: Message, qos: QoS) -> bool {
    client
        .publish(message.topic, qos, false, message.payload)
        .await
        .is_ok()
}

/// The oldest message once the broker is connected. Cancelled (by closing) only where it
/// waits, so it never drops a message it took.
async fn next_while_connected(outbox: &Outbox, connected: &mut watch::Receiver<bool>) -> Message {
    loop {
        if connected.wait_for(|up| *up).await.is_err() {
            // The connection task is gone: nothing will be sent again.
            std::future::pending::<()>().await;
        }
        let message = outbox.pop().await;
        if *connected.borrow() {
            return message;
        }
        // The broker went away while this task waited for a message.
        requeue(outbox, vec![message]);
    }
}

/// Puts `unsent` back at the outbox's front ([`Outbox::requeue`]) and records the result.
fn requeue(outbox: &Outbox, unsent: Vec<Message>) {
    let dropped = outbox.requeue(unsent);
    buffer_metrics(dropped, outbox.len());
}

/// Records the outbox's length and the messages it just dropped.
fn buffer_metrics(dropped: usize, buffered: usize) {
    metrics::mqtt_buffered(buffered);
    if dropped > 0 {
        metrics::mqtt_overflow(dropped);
    }
}
