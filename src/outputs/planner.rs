//! The planner output: one UDP datagram of JSON per fused road user, in the configured form.

use std::net::{SocketAddr, UdpSocket};

use anyhow::Context;

use super::compact::compact_json;
use crate::config::PlannerForm;
use crate::pipeline::publish::FusedObject;

/// A UDP socket bound to an ephemeral port of the target's family and connected to the
/// planner, so that the kernel reports what ICMP says of it (port unreachable: the next send
/// fails with "connection refused") instead of dropping it.
#[derive(Debug)]
pub struct PlannerSender {
    socket: UdpSocket,
    target: SocketAddr,
    form: PlannerForm,
}

impl PlannerSender {
    /// A sender of `form` datagrams to `address` (`ip:port`).
    pub fn open(address: &str, form: PlannerForm) -> anyhow::Result<Self> {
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
        Ok(Self {
            socket,
            target,
            form,
        })
    }

    /// The planner's address.
    pub fn target(&self) -> SocketAddr {
        self.target
    }

    /// Sends `object` (whose full form is `full`) as one datagram (never blocks on a full
    /// peer: UDP).
    pub fn send(&self, object: &FusedObject, full: &str) -> std::io::Result<()> {
        let sent = match self.form {
            PlannerForm::Full => self.socket.send(full.as_bytes()),
            PlannerForm::Compact => {
                let compact = compact_json(object).map_err(std::io::Error::other)?;
                self.socket.send(compact.as_bytes())
            }
        };
        sent.map(drop)
    }
}
