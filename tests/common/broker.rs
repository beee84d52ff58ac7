//! A Mosquitto broker on a loopback port for the MQTT tests (Debian's `mosquitto`, started
//! and stopped by the test), and a subscriber recording every message it is sent.

use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rumqttc::{Client, Event, MqttOptions, Packet, QoS};

use super::daemon::free_tcp_port;

/// The broker binary.
const MOSQUITTO: &str = "mosquitto";

/// A running (or stopped, to be restarted on the same port) Mosquitto.
pub struct Broker {
    child: Option<Child>,
    /// Its loopback TCP port.
    pub port: u16,
    /// Its TLS port, if it has one (see [`Broker::start_tls`]).
    pub tls_port: Option<u16>,
    dir: PathBuf,
}

/// PEM files for a TLS broker and its clients, made with the `openssl` command.
pub struct TlsFiles {
    /// The CA that signed the broker's and the client's certificates.
    pub ca: PathBuf,
    /// A client certificate the broker accepts, and its key.
    pub client: (PathBuf, PathBuf),
    /// A CA that signed neither.
    pub other_ca: PathBuf,
}

/// Runs `openssl` with `args` in `dir`.
fn openssl(dir: &std::path::Path, args: &[&str]) {
    let out = Command::new("openssl")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run openssl");
    assert!(
        out.status.success(),
        "openssl {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A CA (`name`.pem / .key) in `dir`.
fn make_ca(dir: &std::path::Path, name: &str) {
    let (cert, key) = (format!("{name}.pem"), format!("{name}.key"));
    openssl(
        dir,
        &[
            "req",
            "-x509",
            "-newkey",
            "ec",
            "-pkeyopt",
            "ec_paramgen_curve:P-256",
            "-nodes",
            "-days",
            "2",
            "-subj",
            &format!("/CN={name}"),
            "-keyout",
            &key,
            "-out",
            &cert,
        ],
    );
}

/// A certificate `name`.pem / .key in `dir`, signed by the CA `ca`, for `san`.
fn make_certificate(dir: &std::path::Path, name: &str, ca: &str, san: &str) {
    let (cert, key, csr) = (
        format!("{name}.pem"),
        format!("{name}.key"),
        format!("{name}.csr"),
    );
    openssl(
        dir,
        &[
            "req",
            "-newkey",
            "ec",
            "-pkeyopt",
            "ec_paramgen_curve:P-256",
            "-nodes",
            "-subj",
            &format!("/CN={name}"),
            "-keyout",
            &key,
            "-out",
            &csr,
        ],
    );
    std::fs::write(
        dir.join(format!("{name}.ext")),
        format!("subjectAltName={san}\n"),
    )
    .expect("extension file");
    openssl(
        dir,
        &[
            "x509",
            "-req",
            "-in",
            &csr,
            "-CA",
            &format!("{ca}.pem"),
            "-CAkey",
            &format!("{ca}.key"),
            "-CAcreateserial",
            "-days",
            "2",
            "-extfile",
            &format!("{name}.ext"),
            "-out",
            &cert,
        ],
    );
}

impl Broker {
    /// [`Broker::start`] with a second listener on [`Broker::tls_port`] that speaks TLS
    /// and requires a client certificate of the test CA; `None` like `start`, or when
    /// `openssl` is missing (a failure under `V2XGW_REQUIRE_MOSQUITTO`).
    pub fn start_tls(name: &str) -> Option<(Broker, TlsFiles)> {
        let mut broker = Broker::start(name)?;
        if Command::new("openssl").arg("version").output().is_err() {
            assert!(
                std::env::var_os("V2XGW_REQUIRE_MOSQUITTO").is_none(),
                "V2XGW_REQUIRE_MOSQUITTO is set but `openssl` cannot be run"
            );
            println!("skipped: `openssl` is not installed");
            return None;
        }
        let dir = broker.dir.clone();
        make_ca(&dir, "ca");
        make_ca(&dir, "other-ca");
        make_certificate(&dir, "broker", "ca", "IP:127.0.0.1");
        make_certificate(&dir, "client", "ca", "DNS:truck-1001");
        for entry in std::fs::read_dir(&dir).expect("broker dir") {
            let path = entry.expect("entry").path();
            // Mosquitto reads its key as its own user.
            std::fs::set_permissions(&path, std::os::unix::fs::PermissionsExt::from_mode(0o644))
                .expect("permissions");
        }
        let tls_port = free_tcp_port();
        let config = dir.join("mosquitto.conf");
        let mut text = std::fs::read_to_string(&config).expect("broker config");
        text.push_str(&format!(
            "listener {tls_port} 127.0.0.1\ncafile {0}/ca.pem\ncertfile {0}/broker.pem\n\
             keyfile {0}/broker.key\nrequire_certificate true\n",
            dir.display()
        ));
        std::fs::write(&config, text).expect("broker config");
        broker.stop();
        broker.tls_port = Some(tls_port);
        broker.restart();
        let files = TlsFiles {
            ca: dir.join("ca.pem"),
            client: (dir.join("client.pem"), dir.join("client.key")),
            other_ca: dir.join("other-ca.pem"),
        };
        Some((broker, files))
    }

    /// Starts a broker with persistence (sessions and queued messages survive a restart);
    /// `None`, having said why, when Mosquitto is not installed, unless
    /// `V2XGW_REQUIRE_MOSQUITTO` is set (as in CI), which makes that a failure.
    pub fn start(name: &str) -> Option<Broker> {
        let installed = Command::new(MOSQUITTO)
            .arg("-h")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok();
        if !installed {
            assert!(
                std::env::var_os("V2XGW_REQUIRE_MOSQUITTO").is_none(),
                "V2XGW_REQUIRE_MOSQUITTO is set but `{MOSQUITTO}` cannot be run"
            );
            println!("skipped: `{MOSQUITTO}` is not installed (apt-get install mosquitto)");
            return None;
        }
        let dir = std::env::temp_dir().join(format!("v2xgw-broker-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("broker dir");
        // Started as root, Mosquitto drops to its own user, which must write its database.
        std::fs::set_permissions(&dir, std::os::unix::fs::PermissionsExt::from_mode(0o777))
            .expect("broker dir permissions");
        let port = free_tcp_port();
        std::fs::write(
            dir.join("mosquitto.conf"),
            format!(
                "listener {port} 127.0.0.1\nallow_anonymous true\npersistence true\n\
                 persistence_location {}/\nmax_queued_messages 100000\n",
                dir.display()
            ),
        )
        .expect("broker config");
        let mut broker = Broker {
            child: None,
            port,
            tls_port: None,
            dir,
        };
        broker.restart();
        Some(broker)
    }

    /// Starts the broker (again) on its port and waits until it accepts connections.
    pub fn restart(&mut self) {
        assert!(self.child.is_none(), "the broker is running");
        let child = Command::new(MOSQUITTO)
            .arg("-c")
            .arg(self.dir.join("mosquitto.conf"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start mosquitto");
        self.child = Some(child);
        let deadline = Instant::now() + Duration::from_secs(10);
        for port in std::iter::once(self.port).chain(self.tls_port) {
            while TcpStream::connect(("127.0.0.1", port)).is_err() {
                assert!(
                    Instant::now() < deadline,
                    "mosquitto did not listen on {port}"
                );
                std::thread::sleep(Duration::from_millis(20));
            }
        }
    }

    /// Stops the broker with SIGTERM (it writes its persistence file) and waits for it.
    pub fn stop(&mut self) {
        let mut child = self.child.take().expect("the broker is running");
        let sent = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .expect("kill");
        assert!(sent.success());
        child.wait().expect("wait for mosquitto");
    }

    /// `mqtt://127.0.0.1:PORT`.
    pub fn url(&self) -> String {
        format!("mqtt://127.0.0.1:{}", self.port)
    }
}

impl Drop for Broker {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// One message received: topic and payload.
pub type Received = (String, Vec<u8>);

/// A subscriber with a persistent session (MQTT 3.1.1, clean session off, QoS 1), so that
/// what the broker queued for it while it was away reaches it after a broker restart.
pub struct Subscriber {
    messages: Arc<Mutex<Vec<Received>>>,
}

impl Subscriber {
    /// Subscribes to `filter` on `broker` and returns once the broker acknowledged it.
    pub fn start(broker: &Broker, filter: &str) -> Subscriber {
        // One client id per subscriber: a second client with the same id would take over.
        static SUBSCRIBERS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = SUBSCRIBERS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let id = format!("test-subscriber-{}-{}-{n}", std::process::id(), broker.port);
        let mut options = MqttOptions::new(id, "127.0.0.1", broker.port);
        options
            .set_clean_session(false)
            .set_keep_alive(Duration::from_secs(5))
            .set_max_packet_size(1 << 20, 1 << 20);
        let (client, mut connection) = Client::new(options, 16);
        let messages = Arc::new(Mutex::new(Vec::new()));
        let (subscribed_tx, subscribed) = std::sync::mpsc::channel();
        let sink = messages.clone();
        let topic_filter = filter.to_owned();
        std::thread::spawn(move || {
            for event in connection.iter() {
                match event {
                    // A broker that lost the session (it should not: persistence is on)
                    // gets the subscription again.
                    Ok(Event::Incoming(Packet::ConnAck(ack))) if !ack.session_present => {
                        let _ = client.try_subscribe(topic_filter.as_str(), QoS::AtLeastOnce);
                    }
                    Ok(Event::Incoming(Packet::Publish(publish))) => sink
                        .lock()
                        .unwrap()
                        .push((publish.topic, publish.payload.to_vec())),
                    Ok(Event::Incoming(Packet::SubAck(_))) => {
                        let _ = subscribed_tx.send(());
                    }
                    Ok(_) => {}
                    // Iterating on after an error reconnects.
                    Err(_) => std::thread::sleep(Duration::from_millis(50)),
                }
            }
        });
        subscribed
            .recv_timeout(Duration::from_secs(10))
            .expect("the broker acknowledged the subscription");
        Subscriber { messages }
    }

    /// Every message received so far.
    pub fn received(&self) -> Vec<Received> {
        self.messages.lock().unwrap().clone()
    }

    /// Waits until at least `count` messages arrived (30 s at most: then the caller's checks
    /// tell what is missing), then 200 ms more for any surplus; returns them all.
    pub fn wait_for(&self, count: usize) -> Vec<Received> {
        let deadline = Instant::now() + Duration::from_secs(30);
        while self.messages.lock().unwrap().len() < count && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(200));
        self.received()
    }
}
