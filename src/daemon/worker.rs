//! The pipeline thread: takes events from the bounded queue in order, runs the pipeline,
//! publishes (NDJSON and planner datagrams), and publishes on its own when the input is quiet.

use std::net::SocketAddr;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use anyhow::Context;
use tracing::{info, warn};
use v2xgw_frames::geodesy::LocalTangentFrame;

use super::metrics;
use super::supervisor::Watchdog;
use crate::config::Config;
use crate::outputs::mqtt::{DownlinkSink, MqttUplink};
use crate::outputs::ndjson::{LinesLost, NdjsonSink};
use crate::outputs::object_json;
use crate::outputs::planner::PlannerSender;
use crate::pipeline::rate_limit::RateLimit;
use crate::pipeline::settings::PUBLISH_PERIOD_MS;
use crate::pipeline::{Arrival, Pipeline, Publication};

/// What the queue carries.
pub enum Event {
    /// A datagram from input `input`.
    Datagram {
        /// Index of the input.
        input: usize,
        /// UDP source.
        source: SocketAddr,
        /// Host receive time, Unix ns.
        received_unix_ns: i128,
        /// Host receive instant (latency).
        received: Instant,
        /// The bytes.
        bytes: Vec<u8>,
    },
    /// A message from the MQTT downlink: another gateway's fused road user.
    Downlink(Vec<u8>),
    /// A new, validated configuration (SIGHUP).
    Reload(Box<Config>),
    /// Drain what is queued before this, flush, stop.
    Shutdown,
}

/// The publishers.
pub struct Outputs {
    /// What they were opened from: a reload may not change it.
    configured: crate::config::Outputs,
    ndjson: NdjsonSink,
    planner: Option<PlannerSender>,
    mqtt: Option<MqttUplink>,
    /// Output failures come with every object while they last: one line per output and
    /// [`OUTPUT_WARNING_PERIOD_MS`] (of host time since `opened`).
    warnings: RateLimit,
    opened: Instant,
}

/// At most one WARN line per failing output in this period.
const OUTPUT_WARNING_PERIOD_MS: f64 = 10_000.0;

impl Outputs {
    /// Opens the configured outputs; the MQTT uplink's tasks run on `runtime`, and downlink
    /// messages go to `on_downlink`.
    pub fn open(
        config: &Config,
        runtime: &tokio::runtime::Handle,
        on_downlink: DownlinkSink,
    ) -> anyhow::Result<Self> {
        let ndjson = NdjsonSink::open(&config.outputs.ndjson, config.outputs.rotate_bytes)
            .with_context(|| format!("outputs.ndjson `{}`", config.outputs.ndjson))?;
        let planner = config
            .outputs
            .planner
            .as_deref()
            .map(|address| PlannerSender::open(address, config.outputs.planner_form))
            .transpose()?;
        let mqtt = config
            .outputs
            .mqtt
            .as_ref()
            .map(|mqtt| MqttUplink::start(mqtt, runtime, on_downlink))
            .transpose()
            .context("outputs.mqtt")?;
        Ok(Self {
            configured: config.outputs.clone(),
            ndjson,
            planner,
            mqtt,
            warnings: RateLimit::new(OUTPUT_WARNING_PERIOD_MS),
            opened: Instant::now(),
        })
    }

    /// Whether a WARN line about output `output` may go out now: `Some(held back since the
    /// last one)` if so.
    fn may_warn(&mut self, output: &str) -> Option<u64> {
        let now_ms = self.opened.elapsed().as_secs_f64() * 1000.0;
        self.warnings.allow(output, now_ms)
    }

    /// Counts (and says, rate-limited) NDJSON lines lost to a failed write.
    fn ndjson_failed(&mut self, lost: &LinesLost) {
        metrics::ndjson_lines_lost(lost.lines);
        if let Some(held_back) = self.may_warn("ndjson") {
            warn!(error = %lost.error, lines_lost = lost.lines, held_back, "NDJSON output failed; retried at the next step");
        }
    }

    /// Publishes every object of `publication`, whose sets are in `frame`.
    fn publish(&mut self, publication: &Publication, frame: Option<&LocalTangentFrame>) {
        for object in &publication.objects {
            let json = object_json(object);
            if let Err(lost) = self.ndjson.write_line(&json) {
                self.ndjson_failed(&lost);
            }
            let failed = self.planner.as_ref().and_then(|planner| {
                let error = planner.send(object, &json).err()?;
                Some((error, planner.target()))
            });
            if let Some((e, target)) = failed {
                metrics::planner_error();
                if let Some(held_back) = self.may_warn("planner") {
                    warn!(error = %e, %target, held_back, "planner datagram not sent");
                }
            }
            if let (Some(mqtt), Some(frame)) = (&self.mqtt, frame) {
                mqtt.publish_fused(object, &json, frame);
            }
        }
        metrics::published(publication.objects.len());
        if let Err(lost) = self.ndjson.flush() {
            self.ndjson_failed(&lost);
        }
    }
}

/// Runs the pipeline until [`Event::Shutdown`] (or every sender is gone), pinging `watchdog`
/// at every turn of the loop (at least once per publication period while it runs).
pub fn run(
    mut pipeline: Pipeline,
    mut outputs: Outputs,
    events: Receiver<Event>,
    mut watchdog: Watchdog,
) {
    let period = Duration::from_secs_f64(PUBLISH_PERIOD_MS / 1000.0);
    // The pipeline clock follows the data; when the input is quiet it is moved on by the
    // host time elapsed since the last datagram, so tracks keep being published.
    let mut last_data: Option<(i128, Instant)> = None;
    loop {
        watchdog.ping();
        let event = match events.recv_timeout(period) {
            Ok(event) => event,
            Err(RecvTimeoutError::Timeout) => {
                if let Some((data_ns, at)) = last_data {
                    if at.elapsed() >= 2 * period {
                        let now = data_ns + at.elapsed().as_nanos() as i128;
                        for publication in pipeline.advance(now) {
                            outputs.publish(&publication, pipeline.frame());
                        }
                        metrics::senders(&pipeline.senders());
                    }
                }
                continue;
            }
            Err(RecvTimeoutError::Disconnected) => break,
        };
        match event {
            Event::Datagram {
                input,
                source,
                received_unix_ns,
                received,
                bytes,
            } => {
                let framing = pipeline.inputs()[input].framing;
                let ingested = pipeline.ingest(&Arrival {
                    input: Some(input),
                    framing,
                    received_unix_ns,
                    source: Some(source),
                    bytes: &bytes,
                });
                for publication in &ingested.publications {
                    outputs.publish(publication, pipeline.frame());
                }
                if let (Some(relayed), Some(mqtt)) = (&ingested.relayed, &outputs.mqtt) {
                    mqtt.publish_relayed(relayed);
                }
                if !ingested.publications.is_empty() {
                    metrics::senders(&pipeline.senders());
                }
                metrics::outcome(&ingested.outcome);
                if let Some(verdict) = ingested.signature {
                    metrics::signature(verdict);
                }
                metrics::latency(received.elapsed().as_secs_f64());
                metrics::tracks(pipeline.track_count());
                if let Some(clock) = pipeline.clock_unix_ns() {
                    last_data = Some((clock, Instant::now()));
                }
            }
            Event::Downlink(payload) => {
                metrics::downlink(pipeline.ingest_remote(&payload));
                metrics::tracks(pipeline.track_count());
            }
            Event::Reload(config) if config.outputs != outputs.configured => {
                warn!("new configuration refused: [outputs] changed; restart the daemon to reopen them; the old one stays");
            }
            Event::Reload(config) => match pipeline.reconfigure(&config) {
                Ok(()) => info!("configuration reloaded"),
                Err(e) => warn!(error = %e, "new configuration refused; the old one stays"),
            },
            Event::Shutdown => break,
        }
    }
    if let Some(publication) = pipeline.flush() {
        outputs.publish(&publication, pipeline.frame());
    }
    if let Some(mqtt) = outputs.mqtt.take() {
        mqtt.close();
    }
    let accounting = pipeline.accounting();
    info!(
        datagrams = accounting.datagrams_in,
        decoded = accounting.decoded.values().sum::<u64>(),
        rejected = accounting.rejected.values().sum::<u64>(),
        dropped = accounting.dropped.values().sum::<u64>(),
        "pipeline stopped"
    );
}
