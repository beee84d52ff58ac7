//! The planner output: one UDP datagram of JSON per fused road user.

use std::net::{SocketAddr, UdpSocket};

use anyhow::Context;

/// A UDP socket bound to an ephemeral port of the target's family and connected to the
/// planner, so that the kernel reports what ICMP says of it (port unreachable: the next send
/// fails with "connection refused") instead of dropping it.
#[derive(Debug)]
pub struct PlannerSender {
    socket: UdpSocket,
    target: SocketAddr,
}

impl PlannerSender {
    /// A sender to `address` (`ip:port`).
    pub fn open(address: &str) -> anyhow::Result<Self> {
        let target: SocketAddr = address
            .parse()
            .with_context(|| format!("outputs.planner `{address}`"))?;
        let local: SocketAddr = if target.is_ipv4() {
            "0.0.0.0:0".parse()?
        } else {
            "[::]:0".parse()?
        };
        let socket = UdpSocket::bind(local)?;
        socket.connect(target)?;
        Ok(Self { socket, target })
    }

    /// The planner's address.
    pub fn target(&self) -> SocketAddr {
        self.target
    }

    /// Sends one object's JSON as one datagram (never blocks on a full peer: UDP).
    pub fn send(&self, json: &str) -> std::io::Result<()> {
        self.socket.send(json.as_bytes()).map(drop)
    }
}
