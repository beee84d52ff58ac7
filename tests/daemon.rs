//! The real daemon end to end: `v2xgw run` on loopback (unicast and multicast), fed the
//! scenario capture's datagrams; what it sends the planner must equal what `v2xgw replay`
//! prints for the same frames, and `v2xgw status` must account for every datagram.

mod common;

use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde_json::Value;

use common::daemon::{
    assert_matches_compact_replay, assert_matches_replay, datagrams, feed, free_udp_port, listen,
    planner_objects, planner_socket, Daemon,
};
use common::{bad_datagrams, capture_datagrams, fused_objects, interleave, pdu_offset, repo, Slot};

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
    let datagrams = datagrams();
    let status = feed(&daemon, port, &datagrams, datagrams.len());
    assert_accounted(&status, datagrams.len());
    daemon.stop();
    assert_matches_replay(planner_objects(&received), datagrams.len());
}

#[test]
fn the_planner_gets_the_compact_form_one_ethernet_frame_per_road_user() {
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start_compact(
        "compact",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
    );
    let datagrams = datagrams();
    feed(&daemon, port, &datagrams, datagrams.len());
    daemon.stop();
    std::thread::sleep(Duration::from_millis(200));
    let payloads: Vec<Vec<u8>> = received.try_iter().collect();
    assert!(!payloads.is_empty());
    let largest = payloads.iter().map(Vec::len).max().unwrap_or(0);
    assert!(largest <= 1200, "a planner datagram of {largest} bytes");
    let objects: Vec<Value> = payloads
        .iter()
        .map(|p| serde_json::from_slice(p).expect("planner datagram is JSON"))
        .collect();
    assert!(objects.iter().all(|o| o["frame"] == "ego"));
    assert_matches_compact_replay(objects, datagrams.len());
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

    // A valid file that also changes [outputs] is refused as a whole: the outputs are open
    // sockets, files and broker connections, reopened only by a restart.
    let tightened = |t: String| {
        t.replace("stale_after_msec", "stale_after_ms")
            .replace("stale_after_ms = 500", "stale_after_ms = 1")
    };
    daemon.reload(|t| tightened(t).replace("\n[metrics]", "per_source_sets = true\n[metrics]"));
    std::thread::sleep(Duration::from_millis(500));
    send(70..140);
    let status = daemon.wait_for(received(140), "the next 10 steps");
    assert_eq!(
        status["dropped_by_reason"]["stale"],
        Value::Null,
        "{status}"
    );
    assert_eq!(status["decoded_by_type"]["cam"], 60, "{status}");

    // A valid one applies: with a 1 ms staleness limit the messages captured 2 ms or more
    // after generation (all but the EV's own CAM) are dropped as stale.
    daemon.reload(|t| t.replace("per_source_sets = true\n[metrics]", "\n[metrics]"));
    std::thread::sleep(Duration::from_millis(500));
    send(140..210);
    let status = daemon.wait_for(received(210), "the last 10 steps");
    assert_eq!(status["dropped_by_reason"]["stale"], 50, "{status}");
    assert_eq!(status["decoded_by_type"]["cam"], 70, "{status}");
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
        None,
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

/// Station 7777 floods the input (ten copies of an RSU CPM, re-signed as its own, beside each
/// of the scenario's datagrams, about 5,000 a second): beyond its budget (100 a second, bursts
/// of 100) its datagrams are dropped at the input and counted as `station_rate`, the queue
/// never fills, and every other station's datagram is decoded as without the flood.
#[test]
fn a_flooding_station_is_held_to_its_rate_and_the_others_are_all_heard() {
    const COPIES: usize = 10;
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let _received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start(
        "flood",
        &format!("bind = \"127.0.0.1:{port}\"\nstation_rate_hz = 100"),
        planner_addr,
    );
    let datagrams = datagrams();
    let mut flood = datagrams
        .iter()
        // protocolVersion 2, messageId 14: a CPM v2 (the RSU's).
        .find(|d| pdu_offset(d).is_some_and(|at| d[at..at + 2] == [2, 14]))
        .expect("a CPM v2")
        .clone();
    let at = pdu_offset(&flood).expect("a PDU");
    flood[at + 2..at + 6].copy_from_slice(&7777u32.to_be_bytes());
    let sender = UdpSocket::bind("127.0.0.1:0").expect("sender");
    for datagram in &datagrams {
        sender.send_to(datagram, ("127.0.0.1", port)).expect("send");
        for _ in 0..COPIES {
            sender.send_to(&flood, ("127.0.0.1", port)).expect("send");
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let sent = datagrams.len() * (COPIES + 1);
    let status = daemon.wait_for(
        |s| s["received"] == sent as u64 && s["balanced"] == true,
        "every datagram to be accounted for",
    );
    daemon.stop();
    let dropped = &status["dropped_by_reason"];
    assert_eq!(dropped.get("queue_full"), None, "{status}");
    let limited = dropped["station_rate"]
        .as_u64()
        .expect("station_rate drops");
    let flooded = (datagrams.len() * COPIES) as u64;
    // 100 at once, then 100 a second over the 1.4 s or more the sending takes.
    assert!(
        flooded - 400 <= limited && limited <= flooded - 100,
        "{limited} of {flooded} dropped: {status}"
    );
    // The other stations' CAMs and CPMs v1 all decoded (7777's copies are CPMs v2).
    let decoded = &status["decoded_by_type"];
    assert_eq!(decoded["cam"], 300, "{status}");
    assert_eq!(decoded["cpm_v1"], 200, "{status}");
    assert!(decoded["cpm_v2"].as_u64() >= Some(100), "{status}");
    println!("{limited} of {flooded} flooding datagrams dropped at the input; {status}");
}

/// A directory of its own for a test's files, removed when the test ends.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("v2xgw-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The status once the daemon has stopped publishing (its tracks aged out after the input
/// went quiet): the published count unchanged for a second.
fn settled(daemon: &Daemon) -> Value {
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut last = daemon.status().expect("status");
    loop {
        std::thread::sleep(Duration::from_secs(1));
        let now = daemon.status().expect("status");
        if now["objects_published"] == last["objects_published"] {
            return now;
        }
        assert!(Instant::now() < deadline, "still publishing: {now}");
        last = now;
    }
}

/// The objects of an NDJSON file, each line checked to be whole JSON.
fn ndjson_objects(path: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(path).expect("NDJSON output");
    assert!(text.is_empty() || text.ends_with('\n'), "a cut last line");
    fused_objects(&text)
}

#[test]
fn an_unreachable_planner_is_counted_and_holds_nothing_up() {
    // Nothing listens there: loopback answers each datagram with ICMP port unreachable, which
    // the planner socket (connected) reports as a failed send.
    let planner = SocketAddr::from((Ipv4Addr::LOCALHOST, free_udp_port()));
    let dir = TempDir::new("unreachable");
    let ndjson = dir.0.join("out.ndjson");
    let port = free_udp_port();
    let daemon = Daemon::start_in(
        "unreachable",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner,
        "",
        &[],
        Some(&ndjson),
    );
    let datagrams = datagrams();
    feed(&daemon, port, &datagrams, datagrams.len());
    let status = settled(&daemon);
    assert_accounted(&status, datagrams.len());
    assert_eq!(
        status["dropped_by_reason"].get("queue_full"),
        None,
        "{status}"
    );
    daemon.stop();
    let errors = status["outputs"]["planner_send_errors"]
        .as_u64()
        .expect("counted");
    let published = status["objects_published"].as_u64().expect("published");
    assert!(0 < errors && errors <= published, "{status}");
    // The NDJSON output is what a replay prints, as if the planner were there.
    assert_matches_replay(ndjson_objects(&ndjson), datagrams.len());
    println!("{errors} of {published} planner datagrams refused; {status}");
}

#[test]
fn a_full_disk_loses_ndjson_lines_counted_and_the_planner_gets_every_object() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("SKIP: no /dev/full");
        return;
    }
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start_in(
        "disk-full",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
        "",
        &[],
        Some(full),
    );
    let datagrams = datagrams();
    feed(&daemon, port, &datagrams, datagrams.len());
    let status = settled(&daemon);
    assert_accounted(&status, datagrams.len());
    daemon.stop();
    let outputs = &status["outputs"];
    // Every line written at a step's end, and lost: each step's write fails once.
    assert_eq!(
        outputs["ndjson_lines_lost"], status["objects_published"],
        "{status}"
    );
    assert!(
        outputs["ndjson_write_errors"].as_u64() >= Some(1),
        "{status}"
    );
    assert_eq!(outputs["planner_send_errors"], 0, "{status}");
    assert_matches_replay(planner_objects(&received), datagrams.len());
}

/// A tmpfs mounted for a test, unmounted when it ends.
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// A tmpfs of `size` (mount's syntax) at `at`, or `None` if it cannot be mounted (not
    /// root).
    fn mount(at: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(at).expect("mount point");
        let mounted = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(at)
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        mounted.then(|| Tmpfs(at.to_owned()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn ndjson_lines_flow_again_once_the_disk_has_room() {
    use std::io::Write;
    let dir = TempDir::new("disk-room");
    let Some(disk) = Tmpfs::mount(&dir.0.join("disk"), "16m") else {
        eprintln!("SKIP: cannot mount a tmpfs (needs root)");
        return;
    };
    // Fill the disk, then leave 256 KiB: the first half's output does not fit.
    let filler_path = disk.0.join("filler");
    let mut filler = std::fs::File::create(&filler_path).expect("filler");
    let chunk = vec![0u8; 1 << 16];
    while filler.write_all(&chunk).is_ok() {}
    let len = filler.metadata().expect("filler").len();
    filler
        .set_len(len.saturating_sub(256 << 10))
        .expect("truncate");
    drop(filler);
    let ndjson = disk.0.join("out.ndjson");
    let planner = planner_socket();
    let planner_addr = planner.local_addr().expect("addr");
    let _received = listen(planner);
    let port = free_udp_port();
    let daemon = Daemon::start_in(
        "disk-room",
        &format!("bind = \"127.0.0.1:{port}\""),
        planner_addr,
        "",
        &[],
        Some(&ndjson),
    );
    let datagrams = datagrams();
    let (first, second) = datagrams.split_at(datagrams.len() / 2);
    let status = feed(&daemon, port, first, first.len());
    let lost_while_full = status["outputs"]["ndjson_lines_lost"]
        .as_u64()
        .expect("counted");
    assert!(lost_while_full > 0, "{status}");
    std::fs::remove_file(&filler_path).expect("room again");
    feed(&daemon, port, second, datagrams.len());
    let status = settled(&daemon);
    let lost = status["outputs"]["ndjson_lines_lost"]
        .as_u64()
        .expect("counted");
    let published = status["objects_published"].as_u64().expect("published");
    // Whole lines only, each published object either written or counted lost, and more
    // written than the room there was while the disk was full.
    let written = ndjson_objects(&ndjson).len() as u64;
    let size = std::fs::metadata(&ndjson).expect("output").len();
    daemon.stop();
    assert_eq!(written + lost, published, "{status}");
    assert!(size > 256 << 10, "{size} bytes written");
    println!("{lost} of {published} lines lost while the disk was full, {written} written");
}
