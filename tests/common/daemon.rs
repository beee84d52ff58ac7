//! The daemon under test: `v2xgw run` started on loopback with the example configuration,
//! the capture's datagrams to feed it, a planner socket to collect its output and the check
//! that this output is the replay's.

use std::collections::BTreeMap;
use std::net::{Ipv4Addr, SocketAddr, TcpListener, UdpSocket};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::Value;

use super::{capture_datagrams, fused_objects, replay_in_form, repo, v2xgw};

pub const CAPTURE: &str = "fixtures/scenario/occluded_crossing.pcap";
pub const CONFIG: &str = "config/v2xgw.toml";

/// The UDP payloads of the capture, in order.
pub fn datagrams() -> Vec<Vec<u8>> {
    capture_datagrams(CAPTURE)
        .into_iter()
        .map(|(_, d)| d)
        .collect()
}

pub fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("port")
        .port()
}

pub fn free_tcp_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("port")
        .port()
}

/// A running daemon, killed if a test fails before it stops it.
pub struct Daemon {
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
    /// fragment replacing the `bind = ...` line), publishing the full form to `planner`. The tests send a
    /// capture's 10 s in milliseconds, so each station's rate is not limited unless `input`
    /// sets `station_rate_hz`.
    pub fn start(name: &str, input: &str, planner: SocketAddr) -> Daemon {
        Self::start_with(name, input, planner, "")
    }

    /// [`Daemon::start`] with `tables` (TOML) appended to the configuration.
    pub fn start_with(name: &str, input: &str, planner: SocketAddr, tables: &str) -> Daemon {
        Self::start_in(name, input, planner, tables, &[], None)
    }

    /// [`Daemon::start_with`] with `env` set in the daemon's environment, and the NDJSON
    /// output written to `ndjson` (stdout, discarded, if `None`).
    pub fn start_in(
        name: &str,
        input: &str,
        planner: SocketAddr,
        tables: &str,
        env: &[(&str, &std::ffi::OsStr)],
        ndjson: Option<&std::path::Path>,
    ) -> Daemon {
        Self::launch(name, input, planner, "full", tables, env, ndjson)
    }

    /// [`Daemon::start`], sending the planner the compact form (the example configuration's
    /// default) instead of the full one the other tests compare with the replay's NDJSON.
    pub fn start_compact(name: &str, input: &str, planner: SocketAddr) -> Daemon {
        Self::launch(name, input, planner, "compact", "", &[], None)
    }

    fn launch(
        name: &str,
        input: &str,
        planner: SocketAddr,
        planner_form: &str,
        tables: &str,
        env: &[(&str, &std::ffi::OsStr)],
        ndjson: Option<&std::path::Path>,
    ) -> Daemon {
        let dir = std::env::temp_dir().join(format!("v2xgw-daemon-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let metrics = format!("127.0.0.1:{}", free_tcp_port());
        let text = std::fs::read_to_string(repo(CONFIG)).expect("config");
        let input = if input.contains("station_rate_hz") {
            input.to_owned()
        } else {
            format!("{input}\nstation_rate_hz = 100000")
        };
        let text = text
            .replace("bind = \"0.0.0.0:7943\"", &input)
            .replace(
                "listen = \"127.0.0.1:9187\"",
                &format!("listen = \"{metrics}\""),
            )
            .replace(
                "planner = \"127.0.0.1:7950\"",
                &format!("planner = \"{planner}\""),
            )
            .replace(
                "# planner_form = \"compact\"",
                &format!("planner_form = \"{planner_form}\""),
            )
            .replace("level = \"info\"", "level = \"warn\"")
            .replace(
                "ndjson = \"stdout\"",
                &format!(
                    "ndjson = {:?}",
                    ndjson.map_or("stdout".into(), |p| p.display().to_string())
                ),
            )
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

    /// The daemon's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The daemon's metrics address.
    pub fn metrics(&self) -> &str {
        &self.metrics
    }

    pub fn status(&self) -> Option<Value> {
        let out = v2xgw(&["status", "--metrics", &self.metrics]);
        serde_json::from_str(out.stdout.trim()).ok()
    }

    /// Polls `v2xgw status` until `done` holds (60 s at most).
    pub fn wait_for(&self, done: impl Fn(&Value) -> bool, what: &str) -> Value {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let status = self.status();
            if let Some(status) = &status {
                if done(status) {
                    return status.clone();
                }
            }
            assert!(
                Instant::now() < deadline,
                "timed out waiting for {what}; last status: {status:?}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    pub fn signal(&self, name: &str) {
        let pid = self.child.id().to_string();
        let sent = Command::new("kill")
            .args([name, &pid])
            .status()
            .expect("kill");
        assert!(sent.success());
    }

    /// Rewrites the config file with `edit` applied, then sends SIGHUP.
    pub fn reload(&self, edit: impl Fn(String) -> String) {
        let text = std::fs::read_to_string(&self.config).expect("config");
        std::fs::write(&self.config, edit(text)).expect("write config");
        self.signal("-HUP");
    }

    /// SIGTERM, then the exit status must be success.
    pub fn stop(mut self) {
        self.signal("-TERM");
        let status = self.child.wait().expect("wait");
        assert!(status.success(), "v2xgw run exited with {status}");
    }
}

/// A planner socket on loopback with a receive buffer large enough for a burst of output.
pub fn planner_socket() -> UdpSocket {
    let socket = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::DGRAM, None)
        .expect("planner socket");
    socket.set_recv_buffer_size(16 << 20).expect("SO_RCVBUF");
    socket
        .bind(&SocketAddr::from((Ipv4Addr::LOCALHOST, 0)).into())
        .expect("bind");
    socket.into()
}

/// Collects planner datagrams on `socket` until the test ends.
pub fn listen(socket: UdpSocket) -> mpsc::Receiver<Vec<u8>> {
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
pub fn planner_objects(received: &mpsc::Receiver<Vec<u8>>) -> Vec<Value> {
    std::thread::sleep(Duration::from_millis(200));
    received
        .try_iter()
        .map(|d| serde_json::from_slice(&d).expect("planner datagram is JSON"))
        .collect()
}

/// Fused objects by publication time.
pub fn by_time(objects: Vec<Value>) -> BTreeMap<String, Vec<Value>> {
    let mut map: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    for o in objects {
        map.entry(o["time_its_ms"].to_string()).or_default().push(o);
    }
    map
}

/// Every step the replay published before its final flush, up to the step due at the last
/// datagram sent, must be in the daemon's output with the same objects, byte for byte.
pub fn assert_matches_replay(run: Vec<Value>, sent: usize) {
    assert_matches_replay_in(run, sent, "full");
}

/// [`assert_matches_replay`] for the planner's compact form (`v2xgw replay --form compact`).
pub fn assert_matches_compact_replay(run: Vec<Value>, sent: usize) {
    assert_matches_replay_in(run, sent, "compact");
}

fn assert_matches_replay_in(run: Vec<Value>, sent: usize, form: &str) {
    let replayed = replay_in_form(CAPTURE, CONFIG, form);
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
pub fn brief(objects: &[Value]) -> String {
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

/// Sends `datagrams` to the daemon's input port and waits until all `total` so far are
/// processed.
pub fn feed(daemon: &Daemon, port: u16, datagrams: &[Vec<u8>], total: usize) -> Value {
    let sender = UdpSocket::bind("127.0.0.1:0").expect("sender");
    for d in datagrams {
        sender.send_to(d, ("127.0.0.1", port)).expect("send");
    }
    daemon.wait_for(
        |s| s["received"] == total as u64 && s["balanced"] == true,
        "every datagram to be processed",
    )
}
