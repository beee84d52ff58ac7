//! `v2xgw run`: the long-running service. UDP inputs (socket2, tokio) feed a bounded queue;
//! one pipeline thread drains it in order; signals stop (SIGINT/SIGTERM: drain, flush,
//! exit 0) or reload (SIGHUP) it. Under systemd it is a `Type=notify` service with a
//! watchdog (`supervisor`).
//!
//! Back-pressure: when the queue is full the newest datagram is dropped and counted
//! (`dropped{reason="queue_full"}`); the kernel's own drops (socket buffer full) are read from
//! /proc and exported per input.

pub mod metrics;
mod socket;
mod station_rate;
mod supervisor;
mod worker;

use std::path::Path;
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::Context;
use tokio::signal::unix::{signal, SignalKind};
use tracing::{info, warn};

use crate::config::Config;
use crate::pipeline::accounting::Outcome;
use crate::pipeline::rate_limit::RateLimit;
use crate::pipeline::reasons::DropReason;
use crate::pipeline::remote::DownlinkRejection;
use crate::pipeline::Pipeline;
use station_rate::StationRate;
use v2xgw_codec::link::Framing;
use worker::{Event, Outputs};

/// Datagrams the queue holds between the sockets and the pipeline thread.
const QUEUE_CAPACITY: usize = 8192;

/// Largest UDP payload read.
const MAX_DATAGRAM: usize = 65_536;
/// At most one WARN line per drop reason and input this often, ms.
const DROP_LOG_PERIOD_MS: f64 = 1_000.0;

/// Runs the daemon until SIGINT or SIGTERM; `config_path` is re-read on SIGHUP.
pub fn run(config_path: &Path, config: Config) -> anyhow::Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("tokio runtime")?;
    runtime.block_on(serve(config_path, config))
}

async fn serve(config_path: &Path, config: Config) -> anyhow::Result<()> {
    let listen = config
        .metrics
        .listen
        .parse()
        .with_context(|| format!("metrics.listen `{}`", config.metrics.listen))?;
    let pipeline = Pipeline::new(&config).map_err(anyhow::Error::msg)?;
    // Bound before the metrics endpoint answers, so that a reachable endpoint means a
    // listening daemon; what arrives before the receivers start waits in the sockets.
    let sockets = config
        .inputs
        .iter()
        .map(socket::open)
        .collect::<anyhow::Result<Vec<_>>>()?;
    metrics::install(listen)?;
    let (events, queue) = sync_channel::<Event>(QUEUE_CAPACITY);
    let downlink_events = events.clone();
    let on_downlink = Box::new(move |payload| {
        if let Err(TrySendError::Full(_)) = downlink_events.try_send(Event::Downlink(payload)) {
            metrics::downlink(Err(DownlinkRejection::QueueFull));
        }
    });
    let outputs = Outputs::open(&config, &tokio::runtime::Handle::current(), on_downlink)?;
    let mut receivers = Vec::new();
    let mut bound_ports = Vec::new();
    for (index, (input, socket)) in config.inputs.iter().zip(sockets).enumerate() {
        let bound = socket.local_addr()?;
        info!(input = input.name.as_str(), %bound, framing = ?input.framing, "listening");
        bound_ports.push((input.name.clone(), bound.port()));
        receivers.push(tokio::spawn(receive(
            socket,
            Receiver {
                input: index,
                name: input.name.clone(),
                framing: input.framing,
                station_rate_hz: input.station_rate_hz as f64,
            },
            events.clone(),
        )));
    }
    let kernel = tokio::spawn(watch_kernel_drops(bound_ports));
    let watchdog = supervisor::Watchdog::from_env();
    let worker = std::thread::Builder::new()
        .name("pipeline".into())
        .spawn(move || worker::run(pipeline, outputs, queue, watchdog))
        .context("pipeline thread")?;
    supervisor::ready(&format!("inputs bound: {}", receivers.len()));

    let mut interrupt = signal(SignalKind::interrupt())?;
    let mut terminate = signal(SignalKind::terminate())?;
    let mut hangup = signal(SignalKind::hangup())?;
    loop {
        tokio::select! {
            _ = interrupt.recv() => break,
            _ = terminate.recv() => break,
            _ = hangup.recv() => reload(config_path, &events).await,
        }
    }
    supervisor::stopping();
    info!("stopping: draining the queue");
    for r in &receivers {
        r.abort();
    }
    kernel.abort();
    let sender = events.clone();
    drop(events);
    tokio::task::spawn_blocking(move || sender.send(Event::Shutdown))
        .await
        .context("shutdown")?
        .ok();
    tokio::task::spawn_blocking(move || worker.join())
        .await
        .context("joining the pipeline thread")?
        .map_err(|_| anyhow::anyhow!("the pipeline thread panicked"))?;
    info!("stopped");
    Ok(())
}

/// What a receive task needs to know of its input.
struct Receiver {
    /// The input's index in the configuration.
    input: usize,
    /// Its name, in metrics and logs.
    name: String,
    /// What its datagrams hold, to find the sender's station id.
    framing: Framing,
    /// The datagrams a second each station may send ([`station_rate::StationRate`]).
    station_rate_hz: f64,
}

/// Reads datagrams from one socket into the queue until aborted, holding each station to its
/// rate. What it drops (over a station's rate, or the queue full) is counted, and logged at
/// most once a second per reason with how many were held back.
async fn receive(socket: tokio::net::UdpSocket, receiver: Receiver, events: SyncSender<Event>) {
    let Receiver {
        input,
        name,
        framing,
        station_rate_hz,
    } = receiver;
    let mut buffer = vec![0u8; MAX_DATAGRAM];
    let start = Instant::now();
    let mut station_rate = StationRate::new(station_rate_hz, start);
    let mut log = RateLimit::new(DROP_LOG_PERIOD_MS);
    loop {
        let (len, source) = match socket.recv_from(&mut buffer).await {
            Ok(received) => received,
            Err(e) => {
                warn!(input = name.as_str(), error = %e, "receive failed");
                continue;
            }
        };
        let received = Instant::now();
        let received_unix_ns = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as i128);
        metrics::received(&name);
        let since_start_ms = received.duration_since(start).as_secs_f64() * 1e3;
        if let Some(station) = station_rate::station_of(framing, &buffer[..len]) {
            if !station_rate.allow(station, received) {
                metrics::outcome(&Outcome::Dropped(DropReason::StationRate));
                if let Some(held) = log.allow("station_rate", since_start_ms) {
                    warn!(
                        input = name.as_str(),
                        station,
                        rate_hz = station_rate_hz,
                        since_last_line = held,
                        "station over its rate: datagram dropped"
                    );
                }
                continue;
            }
        }
        let event = Event::Datagram {
            input,
            source,
            received_unix_ns,
            received,
            bytes: buffer[..len].to_vec(),
        };
        match events.try_send(event) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => {
                metrics::outcome(&Outcome::Dropped(DropReason::QueueFull));
                if let Some(held) = log.allow("queue_full", since_start_ms) {
                    warn!(
                        input = name.as_str(),
                        since_last_line = held,
                        "queue full: datagram dropped"
                    );
                }
            }
            Err(TrySendError::Disconnected(_)) => return,
        }
    }
}

/// Re-reads the configuration; a valid one goes to the pipeline, an invalid one is logged.
async fn reload(config_path: &Path, events: &SyncSender<Event>) {
    let name = config_path.display().to_string();
    let bytes = match std::fs::read(config_path) {
        Ok(bytes) => bytes,
        Err(e) => {
            warn!(file = name.as_str(), error = %e, "SIGHUP: configuration not readable; the old one stays");
            return;
        }
    };
    match crate::config::load_bytes(&name, &bytes) {
        Ok(config) => {
            let sender = events.clone();
            let sent =
                tokio::task::spawn_blocking(move || sender.send(Event::Reload(Box::new(config))))
                    .await;
            if !matches!(sent, Ok(Ok(()))) {
                warn!("SIGHUP: the pipeline is gone");
            }
        }
        Err(errors) => {
            for e in errors {
                warn!(error = %e, "SIGHUP: invalid configuration refused; the old one stays");
            }
        }
    }
}

/// Exports the kernel's drop counter of every input (name, bound port) once a second.
async fn watch_kernel_drops(inputs: Vec<(String, u16)>) {
    let mut every = tokio::time::interval(std::time::Duration::from_secs(1));
    loop {
        every.tick().await;
        for (name, port) in &inputs {
            if let Some(drops) = socket::kernel_drops(*port) {
                metrics::kernel_drops(name, drops);
            }
        }
    }
}
