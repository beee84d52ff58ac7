//! The real daemon end to end: `v2xgw run` on loopback (unicast and multicast), fed the
//! scenario capture's datagrams; what it sends the planner must equal what `v2xgw replay`
//! prints for the same frames, and `v2xgw status` must account for every datagram.

mod common;

use std::collections::BTreeMap;
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, TcpListener, UdpSocket};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::Value;

use common::{
    bad_datagrams, capture_datagrams, fused_objects, interleave, replay, repo, v2xgw, Slot,
};

const CAPTURE: &str = "fixtures/scenario/occluded_crossing.pcap";
const CONFIG: &str = "config/v2xgw.toml";

/// The UDP payloads of the capture, in order.
fn datagrams() -> Vec<Vec<u8>> {
    capture_datagrams(CAPTURE)
        .into_iter()
        .map(|(_, d)| d)
        .collect()
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("port")
        .port()
}

fn free_tcp_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("port")
        .port()
}

/// A running daemon, killed if a test fails before it stops it.
struct Daemon {
    child: Child,
    metrics: String,
    dir: PathBuf,
    config: PathBuf,
}

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Daemon {
    /// Starts `v2xgw run` with the example config, its input bound as `input` (a TOML
    /// fragment replacing the `bind = ...` line), publishing to `planner`.
    fn start(name: &str, input: &str, planner: SocketAddr) -> Daemon {
        Self::start_with(name, input, planner, "")
    }

    /// [`Daemon::start`] with `tables` (TOML) appended to the configuration.
    fn start_with(name: &str, input: &str, planner: SocketAddr, tables: &str) -> Daemon {
        Self::start_in(name, input, planner, tables, &[])
    }

    /// [`Daemon::start_with`] with `env` set in the daemon's environment.
    fn start_in(
        name: &str,
        input: &str,
        planner: SocketAddr,
        tables: &str,
        env: &[(&str, &std::ffi::OsStr)],
    ) -> Daemon {
        let dir = std::env::temp_dir().join(format!("v2xgw-daemon-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let metrics = format!("127.0.0.1:{}", free_tcp_port());
        let text = std::fs::read_to_string(repo(CONFIG)).expect("config");
        let text = text
            .replace("bind = \"0.0.0.0:7943\"", input)
            .replace(
                "listen = \"127.0.0.1:9187\"",
                &format!("listen = \"{metrics}\""),
            )
            .replace(
                "planner = \"127.0.0.1:7950\"",
                &format!("planner = \"{planner}\""),
            )
            .replace("level = \"info\"", "level = \"warn\"")
            + tables;
        let config = dir.join("v2xgw.toml");
        std::fs::write(&config, text).expect("write config");
        let child = Command::new(env!("CARGO_BIN_EXE_v2xgw"))
            .args(["run", "--config"])
            .arg(&config)
            .envs(env.iter().copied())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start v2xgw run");
        let daemon = Daemon {
            child,
            metrics,
            dir,
            config,
        };
        daemon.wait_for(|_| true, "the metrics endpoint");
        daemon
    }

    fn status(&self) -> Option<Value> {
        let out = v2xgw(&["status", "--metrics", &self.metrics]);
        serde_json::from_str(out.stdout.trim()).ok()
    }

    /// Polls `v2xgw status` until `done` holds (60 s at most).
    fn wait_for(&self, done: impl Fn(&Value) -> bool, what: &str) -> Value {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            if let Some(status) = self.status() {
                if done(&status) {
                    return status;
                }
            }
            assert!(Instant::now() < deadline, "timed out waiting for {what}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn signal(&self, name: &str) {
        let pid = self.child.id().to_string();
        let sent = Command::new("kill")
            .args([name, &pid])
            .status()
            .expect("kill");
        assert!(sent.success());
    }

    /// Rewrites the config file with `edit` applied, then sends SIGHUP.
    fn reload(&self, edit: impl Fn(String) -> String) {
        let text = std::fs::read_to_string(&self.config).expect("config");
        std::fs::write(&self.config, edit(text)).expect("write config");
        self.signal("-HUP");
    }

    /// SIGTERM, then the exit status must be success.
    fn stop(mut self) {
        self.signal("-TERM");
        let status = self.child.wait().expect("wait");
        assert!(status.success(), "v2xgw run exited with {status}");
    }
}

/// A planner socket on loopback with a receive buffer large enough for a burst of output.
fn planner_socket() -> UdpSocket {
    let socket = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::DGRAM, None)
        .expect("planner socket");
    socket.set_recv_buffer_size(16 << 20).expect("SO_RCVBUF");
    socket
        .bind(&SocketAddr::from((Ipv4Addr::LOCALHOST, 0)).into())
        .expect("bind");
    socket.into()
}

/// Collects planner datagrams on `socket` until the test ends.
fn listen(socket: UdpSocket) -> mpsc::Receiver<Vec<u8>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut buf = vec![0u8; 65_536];
        while let Ok(n) = socket.recv(&mut buf) {
            if tx.send(buf[..n].to_vec()).is_err() {
                return;
            }
        }
    });
    rx
}

/// The planner datagrams received, as JSON.
fn planner_objects(received: &mpsc::Receiver<Vec<u8>>) -> Vec<Value> {
    std::thread::sleep(Duration::from_millis(200));
    received
        .try_iter()
        .map(|d| serde_json::from_slice(&d).expect("planner datagram is JSON"))
        .collect()
}

/// Fused objects by publication time.
fn by_time(objects: Vec<Value>) -> BTreeMap<String, Vec<Value>> {
    let mut map: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    for o in objects {
        map.entry(o["time_its_ms"].to_string()).or_default().push(o);
    }
    map
}

/// Every step the replay published before its final flush, up to the step due at the last
/// datagram sent, must be in the daemon's output with the same objects, byte for byte.
fn assert_matches_replay(run: Vec<Value>, sent: usize) {
    let replayed = replay(CAPTURE, CONFIG);
    assert!(replayed.status.success(), "{}", replayed.stderr);
    let mut expected = by_time(fused_objects(&replayed.stdout));
    expected.pop_last(); // the flush at the end of the capture
    let got = by_time(run);
    let steps = (sent / 7).saturating_sub(1); // 7 datagrams per 100 ms step
    let expected: Vec<_> = expected.into_iter().take(steps).collect();
    assert!(!expected.is_empty());
    for (time, objects) in &expected {
        let run = got.get(time).cloned().unwrap_or_default();
        assert!(
            &run == objects,
            "step {time}: the daemon's planner output differs from the replay's:\n run: {}\n replay: {}",
            brief(&run),
            brief(objects)
        );
    }
    println!(
        "{} steps, {} objects identical to the replay",
        expected.len(),
        expected.iter().map(|(_, o)| o.len()).sum::<usize>()
    );
}

/// Id, sources and area of each object: enough to see how two outputs differ.
fn brief(objects: &[Value]) -> String {
    objects
        .iter()
        .map(|o| {
            let sources: Vec<String> = o["sources"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|s| format!("{}/{}", s["station_id"], s["object_id"]))
                        .collect()
                })
                .unwrap_or_default();
            format!(
                "#{} [{}] {} m^2 centre {}",
                o["fused_id"],
                sources.join(" "),
                o["occupancy_enu"]["area_m2"],
                o["state_enu"]["centre"]
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn assert_accounted(status: &Value, sent: usize) {
    assert_eq!(status["received"], sent as u64, "{status}");
    assert_eq!(status["balanced"], true, "{status}");
    assert_eq!(status["rejected"], 0, "{status}");
    assert_eq!(
        status["decoded_by_type"]["cam"],
        300 * sent as u64 / 700,
        "{status}"
    );
}

#[test]
fn unicast_daemon_publishes_what_replay_prints_and_accounts_for_every_datagram() {
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start(
        "unicast",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
    );
    let sender = UdpSocket::bind("127.0.0.1:0").expect("sender");
    let datagrams = datagrams();
    for d in &datagrams {
        sender.send_to(d, ("127.0.0.1", port)).expect("send");
    }
    let status = daemon.wait_for(
        |s| s["received"] == datagrams.len() as u64 && s["balanced"] == true,
        "every datagram to be processed",
    );
    assert_accounted(&status, datagrams.len());
    daemon.stop();
    assert_matches_replay(planner_objects(&received), datagrams.len());
}

#[test]
fn multicast_daemon_joins_its_group_on_loopback() {
    let group = Ipv4Addr::new(239, 255, 77, 1);
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let received = listen(planner);
    let port = free_udp_port();
    let input = format!(
        "bind = \"0.0.0.0:{port}\"\nmulticast_group = \"{group}\"\nmulticast_interface = \"127.0.0.1\""
    );
    let daemon = Daemon::start("multicast", &input, planner_addr);
    let sender =
        socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::DGRAM, None).expect("sender");
    sender
        .set_multicast_if_v4(&Ipv4Addr::LOCALHOST)
        .expect("IP_MULTICAST_IF");
    sender.set_multicast_loop_v4(true).expect("loop");
    let target: socket2::SockAddr = SocketAddrV4::new(group, port).into();
    let datagrams = datagrams();
    let sent = 140; // the first 20 steps
    for d in &datagrams[..sent] {
        if let Err(e) = sender.send_to(d, &target) {
            eprintln!("SKIP: this host cannot send multicast on loopback: {e}");
            return;
        }
    }
    let status = daemon.wait_for(
        |s| s["received"] == sent as u64 && s["balanced"] == true,
        "the multicast datagrams",
    );
    assert_accounted(&status, sent);
    daemon.stop();
    assert_matches_replay(planner_objects(&received), sent);
}

#[test]
fn sighup_applies_a_valid_config_and_keeps_the_old_one_when_the_new_is_invalid() {
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let port = free_udp_port();
    let daemon = Daemon::start(
        "sighup",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
    );
    let sender = UdpSocket::bind("127.0.0.1:0").expect("sender");
    let datagrams = datagrams();
    let send = |range: std::ops::Range<usize>| {
        for d in &datagrams[range] {
            sender.send_to(d, ("127.0.0.1", port)).expect("send");
        }
    };
    let received = |n: usize| move |s: &Value| s["received"] == n as u64 && s["balanced"] == true;

    // An invalid file (a typo'd key) is refused: the daemon keeps running on the old one.
    daemon.reload(|t| t.replace("stale_after_ms", "stale_after_msec"));
    send(0..70);
    let status = daemon.wait_for(received(70), "the first 10 steps");
    assert_eq!(
        status["dropped_by_reason"]["stale"],
        Value::Null,
        "{status}"
    );
    assert_eq!(status["decoded_by_type"]["cam"], 30, "{status}");

    // A valid one applies: with a 1 ms staleness limit the messages captured 2 ms or more
    // after generation (all but the EV's own CAM) are dropped as stale.
    daemon.reload(|t| {
        t.replace("stale_after_msec", "stale_after_ms")
            .replace("stale_after_ms = 500", "stale_after_ms = 1")
    });
    std::thread::sleep(Duration::from_millis(500));
    send(70..140);
    let status = daemon.wait_for(received(140), "the next 10 steps");
    assert_eq!(status["dropped_by_reason"]["stale"], 50, "{status}");
    assert_eq!(status["decoded_by_type"]["cam"], 40, "{status}");
    daemon.stop();
}

#[test]
fn bad_datagrams_among_good_ones_never_stop_the_daemon_or_change_its_output() {
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start(
        "bad-input",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
    );
    let sender = UdpSocket::bind("127.0.0.1:0").expect("sender");
    let good = datagrams();
    let bad = bad_datagrams(&good);
    for slot in interleave(good.len(), bad.len()) {
        let d = match slot {
            Slot::Good(i) => &good[i],
            Slot::Bad(i, _) => &bad[i],
        };
        sender.send_to(d, ("127.0.0.1", port)).expect("send");
        // Paced so that the kernel's socket buffer never overflows on a loaded machine.
        std::thread::sleep(Duration::from_micros(100));
    }
    let total = good.len() + bad.len();
    let status = daemon.wait_for(
        |s| s["received"] == total as u64 && s["balanced"] == true,
        "every datagram, good and bad",
    );
    assert_eq!(status["decoded_by_type"]["cam"], 300, "{status}");
    let not_used = status["rejected"].as_u64().expect("rejected")
        + status["dropped"].as_u64().expect("dropped");
    // The capture's own 100 NAV records are dropped (the pose comes from the CAM).
    assert_eq!(not_used, bad.len() as u64 + 100, "{status}");
    daemon.stop();
    assert_matches_replay(planner_objects(&received), good.len());
}

/// A sender whose GNSS is 6 m off (the occluded crossing with `position_bias_m` on the SV,
/// station 1003) shows in the daemon's metrics: `v2xgw status` lists it as the one suspect.
#[test]
fn the_daemon_s_status_names_a_suspect_sender() {
    let text =
        std::fs::read_to_string(repo("config/scenarios/occluded_crossing.toml")).expect("scenario");
    let text = text.replacen(
        "station_id = 1003",
        "station_id = 1003\nposition_bias_m = [0.0, 6.0]",
        1,
    );
    let simulated = common::truth_check::Simulated::new("daemon-biased", &text);
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let _received = listen(planner);
    let port = free_udp_port();
    // Reference points trusted, as in tests/conventions.rs's biased sender: `unknown` ones
    // hide part of the bias.
    let daemon = Daemon::start_with(
        "suspect",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
        "\n[cpm_conventions.default]\nreference_point = \"trust\"\n",
    );
    let sender = UdpSocket::bind("127.0.0.1:0").expect("sender");
    let datagrams = capture_datagrams(&simulated.pcap);
    for (_, d) in &datagrams {
        sender.send_to(d, ("127.0.0.1", port)).expect("send");
    }
    let status = daemon.wait_for(
        |s| {
            s["received"] == datagrams.len() as u64
                && s["suspect_senders"] == serde_json::json!(["1003"])
        },
        "the biased sender to be suspect",
    );
    assert_eq!(status["once_suspect_senders"], serde_json::json!(["1003"]));
    daemon.stop();
}

#[test]
fn under_systemd_it_says_ready_pings_the_watchdog_and_says_it_is_stopping() {
    // The service manager's notification socket and a 200 ms watchdog, as systemd sets them
    // for a `Type=notify` unit with `WatchdogSec=`.
    let dir = std::env::temp_dir().join(format!("v2xgw-notify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("notify.sock");
    let manager = std::os::unix::net::UnixDatagram::bind(&path).expect("notify socket");
    manager
        .set_read_timeout(Some(Duration::from_secs(10)))
        .expect("timeout");
    let planner = planner_socket();
    let input = format!("bind = \"127.0.0.1:{}\"", free_udp_port());
    let daemon = Daemon::start_in(
        "notify",
        &input,
        planner.local_addr().expect("planner"),
        "",
        &[
            ("NOTIFY_SOCKET", path.as_os_str()),
            ("WATCHDOG_USEC", std::ffi::OsStr::new("200000")),
        ],
    );
    let read = || {
        let mut buffer = [0u8; 512];
        let len = manager.recv(&mut buffer).expect("a notification");
        String::from_utf8_lossy(&buffer[..len]).into_owned()
    };
    let (mut ready, mut pings) = (None, 0);
    let start = Instant::now();
    while ready.is_none() || pings < 3 {
        let message = read();
        if message.contains("READY=1") {
            ready = Some(message);
        } else if message == "WATCHDOG=1\n" {
            pings += 1;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "ready {ready:?}, {pings} pings"
        );
    }
    assert!(
        ready
            .as_deref()
            .is_some_and(|r| r.contains("STATUS=inputs bound: 1")),
        "{ready:?}"
    );
    // The pings come from the pipeline loop at about half the watchdog period while idle.
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    daemon.stop();
    let mut stopping = false;
    while !stopping {
        stopping = read().contains("STOPPING=1");
    }
    std::fs::remove_dir_all(&dir).ok();
}
