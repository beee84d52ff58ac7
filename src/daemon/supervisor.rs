//! The service manager's side of the daemon (systemd `Type=notify`, with `sd-notify`): ready
//! once the inputs are bound and the pipeline runs, stopping when a signal ends it, and the
//! watchdog pinged from the pipeline loop, so that a stalled pipeline gets the service
//! restarted. Without `NOTIFY_SOCKET` (not under systemd) every call does nothing.

use std::time::{Duration, Instant};

use sd_notify::NotifyState;
use tracing::warn;

/// Tells the service manager that the daemon is ready, with a status line.
pub fn ready(status: &str) {
    send(&[NotifyState::Ready, NotifyState::Status(status)]);
}

/// Tells the service manager that the daemon is stopping.
pub fn stopping() {
    send(&[NotifyState::Stopping]);
}

fn send(states: &[NotifyState<'_>]) {
    if let Err(e) = sd_notify::notify(states) {
        warn!(error = %e, "service manager notification failed");
    }
}

/// The watchdog as the service manager set it (`WATCHDOG_USEC`, for this process): pinged at
/// half its period at most.
pub struct Watchdog {
    every: Option<Duration>,
    last: Option<Instant>,
}

impl Watchdog {
    /// The watchdog from the environment; disabled when the service manager set none.
    pub fn from_env() -> Self {
        Self {
            every: sd_notify::watchdog_enabled().map(|period| period / 2),
            last: None,
        }
    }

    /// Pings the service manager if half the watchdog period has passed since the last ping.
    pub fn ping(&mut self) {
        let Some(every) = self.every else {
            return;
        };
        if self.last.is_some_and(|last| last.elapsed() < every) {
            return;
        }
        self.last = Some(Instant::now());
        send(&[NotifyState::Watchdog]);
    }
}
