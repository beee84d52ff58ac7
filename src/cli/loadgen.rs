//! `v2xgw loadgen`: sends a daemon the C2P datagrams of a simulated load (stations driving
//! east on a grid, each sending CAMs and CPM v2s of the road users nearest it, made with the
//! simulator's encoders) at a set rate for a set time, reads its planner output back, and
//! prints one JSON summary: what the daemon lost (kernel and queue drops, and what it had not
//! processed by the end of the drain), the latency from a
//! datagram to the objects it published, and, given the daemon's pid, its CPU per datagram,
//! memory and open files over the run.
//!
//! The datagrams carry the simulation's times, which the daemon's clock follows, so they may
//! be made before they are sent: they are sent at their capture times' spacing.

use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use anyhow::Context;
use serde_json::{json, Value};
use v2xgw::pipeline::clock::its_ms_from_unix_ns;
use v2xgw::pipeline::settings::PUBLISH_PERIOD_MS;
use v2xgw_codec::link::capture::{frame_payload, C2P_UDP_PORT, LINKTYPE_ETHERNET};
use v2xgw_sim::load::{load_scenario, LoadShape};
use v2xgw_sim::Scenario;

/// The scenario whose origin, noise and station types the load takes.
const TEMPLATE: &str = include_str!("../../config/scenarios/bench_10_objects.toml");
/// Clock ticks per second of /proc/PID/stat (USER_HZ, 100 on Linux).
const TICKS_PER_S: f64 = 100.0;

/// Arguments of `v2xgw loadgen`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Where the daemon's OBU input listens.
    #[arg(long, default_value = "127.0.0.1:7943")]
    to: SocketAddr,
    /// Stations (road users), each sending CAMs.
    #[arg(long, default_value_t = 200)]
    stations: usize,
    /// Objects in each station's CPMs (the nearest road users); 0 for CAMs only.
    #[arg(long, default_value_t = 10)]
    objects: usize,
    /// CAMs and CPMs per second, all stations together.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// How long to send, s.
    #[arg(long, default_value_t = 10.0)]
    duration_s: f64,
    /// Listen here for the daemon's planner datagrams (its `outputs.planner`).
    #[arg(long)]
    planner: Option<SocketAddr>,
    /// The daemon's metrics address (its `metrics.listen`), for its counters.
    #[arg(long)]
    metrics: Option<SocketAddr>,
    /// The daemon's process id, for its CPU, memory and open files.
    #[arg(long)]
    pid: Option<u32>,
    /// Take the station types from this daemon configuration.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Seconds to wait after the last datagram for the daemon to finish.
    #[arg(long, default_value_t = 2.0)]
    drain_s: f64,
    /// Fail if the daemon's resident memory passes this, MiB (needs `--pid`).
    #[arg(long)]
    max_rss_mib: Option<f64>,
    /// Fail if the daemon's resident memory grows by more than this from a quarter of the run
    /// to its end, MiB (needs `--pid`).
    #[arg(long)]
    max_rss_growth_mib: Option<f64>,
}

/// One datagram of the load: its capture time (TimestampIts ms) and bytes.
struct Datagram {
    its_ms: f64,
    unix_ns: u128,
    bytes: Vec<u8>,
}

/// Sends the load and prints the summary; `Ok(false)` if the daemon lost datagrams or its
/// memory passed a bound given.
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let made = Instant::now();
    let datagrams = make_load(args)?;
    let made_s = made.elapsed().as_secs_f64();
    let planner = args.planner.map(listen_to_planner).transpose()?;
    let before = args.metrics.map(super::status::fetch).transpose()?;
    let sampler = sample(args.pid, args.metrics);
    let sent = send(&datagrams, args.to)?;
    std::thread::sleep(Duration::from_secs_f64(args.drain_s));
    let samples = sampler.stop();
    let after = args.metrics.map(super::status::fetch).transpose()?;
    let received = planner.map(Collector::stop).unwrap_or_default();
    let send_s = sent.last().zip(sent.first()).map_or(0.0, |(last, first)| {
        last.duration_since(*first).as_secs_f64()
    });
    let daemon = before.zip(after).map(|(b, a)| daemon_figures(&b, &a));
    let lost = daemon.as_ref().map(|d| d["lost"].as_u64().unwrap_or(0));
    let latencies = latencies_ms(&datagrams, &sent, &received);
    let process = process_figures(&samples, datagrams.len());
    let rss = &process["rss_mib"];
    let over = |figure: Option<f64>, bound: Option<f64>| {
        bound.is_some_and(|bound| figure.is_none_or(|figure| figure > bound))
    };
    let growth = rss["end"]
        .as_f64()
        .zip(rss["quarter"].as_f64())
        .map(|(e, q)| e - q);
    let memory_failed =
        over(rss["max"].as_f64(), args.max_rss_mib) || over(growth, args.max_rss_growth_mib);
    println!(
        "{}",
        json!({
            "stations": args.stations,
            "objects": args.objects,
            "datagrams": datagrams.len(),
            "made_in_s": made_s,
            "sent_in_s": send_s,
            "rate_hz": if send_s > 0.0 { datagrams.len() as f64 / send_s } else { 0.0 },
            "daemon": daemon,
            "planner_objects": received.len(),
            "latency_ms": percentiles(latencies),
            "process": process,
        })
    );
    Ok(lost.unwrap_or(0) == 0 && !memory_failed)
}

/// The load's datagrams (the UDP payloads of the simulated capture), in time order.
fn make_load(args: &Args) -> anyhow::Result<Vec<Datagram>> {
    let mut template = Scenario::parse("bench_10_objects.toml", TEMPLATE)?;
    if let Some(path) = &args.config {
        let config = super::load_config(path)?;
        template
            .set_station_types(config.station_types)
            .with_context(|| format!("the station types of {}", path.display()))?;
    }
    let start_unix_ms = SystemTime::now().duration_since(UNIX_EPOCH)?.as_millis() as u64;
    let shape = LoadShape {
        stations: args.stations,
        objects: args.objects,
        rate_hz: args.rate,
        duration_s: args.duration_s,
        start_unix_ms,
    };
    let scenario = load_scenario(&template, &shape)?;
    let simulation = v2xgw_sim::simulate(&scenario, scenario.scenario.seed)?;
    simulation
        .frames
        .iter()
        .map(|(unix_ns, frame)| {
            let payload = frame_payload(LINKTYPE_ETHERNET, frame, &[C2P_UDP_PORT])?
                .context("a simulated frame without its UDP datagram")?;
            Ok(Datagram {
                its_ms: its_ms_from_unix_ns(*unix_ns as i128),
                unix_ns: *unix_ns,
                bytes: payload.bytes.to_vec(),
            })
        })
        .collect()
}

/// Sends each datagram at its capture time's offset from the first; returns when each went.
fn send(datagrams: &[Datagram], to: SocketAddr) -> anyhow::Result<Vec<Instant>> {
    let socket = UdpSocket::bind(if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" })?;
    let Some(first) = datagrams.first() else {
        return Ok(Vec::new());
    };
    let start = Instant::now() + Duration::from_millis(100);
    let mut sent = Vec::with_capacity(datagrams.len());
    for datagram in datagrams {
        let due = start + Duration::from_nanos((datagram.unix_ns - first.unix_ns) as u64);
        // Sleep to just before it is due (the kernel wakes a sleeper some 50 us late), then
        // spin the rest.
        let now = Instant::now();
        if due > now + Duration::from_micros(200) {
            std::thread::sleep(due - now - Duration::from_micros(100));
        }
        while Instant::now() < due {
            std::hint::spin_loop();
        }
        socket
            .send_to(&datagram.bytes, to)
            .with_context(|| format!("sending to {to}"))?;
        sent.push(Instant::now());
    }
    Ok(sent)
}

/// A thread that collects until it is told to stop, then hands over what it collected.
struct Collector<T> {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<Vec<T>>,
}

impl<T: Send + 'static> Collector<T> {
    /// Runs `collect` on a thread; it returns once the flag it is given is set.
    fn spawn(collect: impl FnOnce(&AtomicBool) -> Vec<T> + Send + 'static) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let stopped = Arc::clone(&stop);
        let thread = std::thread::spawn(move || collect(&stopped));
        Self { stop, thread }
    }

    /// Stops the thread and returns what it collected.
    fn stop(self) -> Vec<T> {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap_or_default()
    }
}

/// Receives planner datagrams on a thread: when each came, and its object's `time_its_ms`.
fn listen_to_planner(address: SocketAddr) -> anyhow::Result<Collector<(Instant, f64)>> {
    let socket = socket2::Socket::new(
        socket2::Domain::for_address(address),
        socket2::Type::DGRAM,
        None,
    )?;
    // A step's objects come at once, about 11 kB each (capped by net.core.rmem_max).
    socket.set_recv_buffer_size(16 << 20)?;
    socket
        .bind(&address.into())
        .with_context(|| format!("binding {address}"))?;
    let socket = UdpSocket::from(socket);
    socket.set_read_timeout(Some(Duration::from_millis(100)))?;
    Ok(Collector::spawn(move |stopped| {
        let mut received = Vec::new();
        let mut buffer = vec![0u8; 65_536];
        while !stopped.load(Ordering::Relaxed) {
            let Ok(n) = socket.recv(&mut buffer) else {
                continue;
            };
            let at = Instant::now();
            if let Some(time) = object_time_its_ms(&buffer[..n]) {
                received.push((at, time));
            }
        }
        received
    }))
}

/// The `time_its_ms` of a planner datagram's object, read without parsing the rest.
fn object_time_its_ms(datagram: &[u8]) -> Option<f64> {
    const KEY: &[u8] = b"\"time_its_ms\":";
    let at = datagram.windows(KEY.len()).position(|w| w == KEY)? + KEY.len();
    let rest = &datagram[at..];
    let end = rest
        .iter()
        .position(|b| !(b.is_ascii_digit() || *b == b'.' || *b == b'-'))
        .unwrap_or(rest.len());
    std::str::from_utf8(&rest[..end]).ok()?.parse().ok()
}

/// Per planner datagram: the time from sending the datagram that started its publication
/// step (the first whose capture time reached the step's boundary) to receiving it, ms.
fn latencies_ms(datagrams: &[Datagram], sent: &[Instant], received: &[(Instant, f64)]) -> Vec<f64> {
    received
        .iter()
        .filter_map(|(at, time_its_ms)| {
            let boundary = (time_its_ms / PUBLISH_PERIOD_MS).floor() * PUBLISH_PERIOD_MS;
            let trigger = datagrams.partition_point(|d| d.its_ms < boundary);
            let sent_at = sent.get(trigger)?;
            Some(at.checked_duration_since(*sent_at)?.as_secs_f64() * 1000.0)
        })
        .collect()
}

/// p50, p99 and max of `values`, and how many.
fn percentiles(mut values: Vec<f64>) -> Value {
    values.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let index = ((values.len() as f64 - 1.0) * q).round() as usize;
        values.get(index).copied()
    };
    json!({ "samples": values.len(), "p50": at(0.5), "p99": at(0.99), "max": values.last() })
}

/// What the daemon's counters say of the run: the differences between two statuses.
fn daemon_figures(before: &Value, after: &Value) -> Value {
    let count = |status: &Value, path: &[&str]| {
        path.iter()
            .fold(status, |v, key| &v[key])
            .as_u64()
            .unwrap_or(0)
    };
    let delta = |path: &[&str]| count(after, path).saturating_sub(count(before, path));
    let kernel = |status: &Value| {
        status["kernel_drops_by_input"]
            .as_object()
            .map_or(0, |m| m.values().filter_map(Value::as_u64).sum::<u64>())
    };
    let kernel_drops = kernel(after).saturating_sub(kernel(before));
    let queue_full = delta(&["dropped_by_reason", "queue_full"]);
    // Received but not through the pipeline by the end of the drain: it did not keep up.
    let unprocessed = delta(&["received"])
        .saturating_sub(delta(&["decoded"]) + delta(&["rejected"]) + delta(&["dropped"]));
    json!({
        "received": delta(&["received"]),
        "decoded": delta(&["decoded"]),
        "rejected": delta(&["rejected"]),
        "dropped": delta(&["dropped"]),
        "kernel_drops": kernel_drops,
        "queue_full": queue_full,
        "unprocessed": unprocessed,
        "lost": kernel_drops + queue_full + unprocessed,
        "objects_published": delta(&["objects_published"]),
        "tracks": after["tracks"],
        "balanced": after["balanced"],
        "dropped_by_reason": after["dropped_by_reason"],
    })
}

/// One sample of the daemon process and its tracks.
#[derive(Debug, Clone, Copy)]
struct Sample {
    cpu_s: Option<f64>,
    rss_mib: Option<f64>,
    fds: Option<u64>,
    tracks: Option<u64>,
}

/// Samples the daemon once a second on a thread.
fn sample(pid: Option<u32>, metrics: Option<SocketAddr>) -> Collector<Sample> {
    Collector::spawn(move |stopped| {
        let take = || Sample {
            cpu_s: pid.and_then(cpu_s),
            rss_mib: pid.and_then(rss_mib),
            fds: pid.and_then(|p| {
                Some(std::fs::read_dir(format!("/proc/{p}/fd")).ok()?.count() as u64)
            }),
            tracks: metrics
                .and_then(|m| super::status::fetch(m).ok())
                .and_then(|s| s["tracks"].as_u64()),
        };
        let mut samples = vec![take()];
        let mut next = Instant::now();
        while !stopped.load(Ordering::Relaxed) {
            next += Duration::from_secs(1);
            while Instant::now() < next && !stopped.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(20));
            }
            samples.push(take());
        }
        samples
    })
}

/// User plus system CPU time of process `pid`, s (/proc/PID/stat fields 14 and 15).
fn cpu_s(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name, in parentheses, may hold spaces: count fields after it.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / TICKS_PER_S)
}

/// Resident memory of process `pid`, MiB (VmRSS).
fn rss_mib(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Start, a quarter of the way, max and end of the samples, and the CPU per datagram.
fn process_figures(samples: &[Sample], datagrams: usize) -> Value {
    let series = |f: fn(&Sample) -> Option<f64>| {
        let values: Vec<f64> = samples.iter().filter_map(f).collect();
        values.first().map(|first| {
            json!({
                "start": first,
                "quarter": values[values.len() / 4],
                "max": values.iter().copied().fold(f64::MIN, f64::max),
                "end": values.last(),
            })
        })
    };
    let cpu = samples
        .first()
        .zip(samples.last())
        .and_then(|(a, b)| Some((a.cpu_s?, b.cpu_s?)));
    json!({
        "cpu_us_per_datagram": cpu.map(|(a, b)| (b - a) / datagrams.max(1) as f64 * 1e6),
        "rss_mib": series(|s| s.rss_mib),
        "open_fds": series(|s| s.fds.map(|n| n as f64)),
        "tracks": series(|s| s.tracks.map(|n| n as f64)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_object_s_time_is_read_from_its_datagram() {
        let datagram = br#"{"fused_id":3,"class":"car","time_its_ms":708602405100.0,"x":1}"#;
        assert_eq!(object_time_its_ms(datagram), Some(708_602_405_100.0));
        assert_eq!(object_time_its_ms(b"{}"), None);
    }

    #[test]
    fn percentiles_of_a_hundred() {
        let figures = percentiles((1..=100).map(f64::from).collect());
        assert_eq!(figures["p50"], 51.0);
        assert_eq!(figures["p99"], 99.0);
        assert_eq!(figures["max"], 100.0);
    }
}
