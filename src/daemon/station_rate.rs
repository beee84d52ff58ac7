//! Per-station rate limits at an input, before the pipeline's queue: a station that floods
//! (a faulty or hostile sender, a replayed burst) is held to its budget, so that its
//! datagrams cannot fill the queue and crowd out the other stations'.

use std::collections::HashMap;
use std::time::Instant;

use v2xgw_codec::header::PduHeader;
use v2xgw_codec::link::{parse_datagram, Framing};

/// How long a station's budget is remembered after its last datagram, s.
const FORGET_AFTER_S: f64 = 10.0;

/// A token bucket per station id: `rate_hz` datagrams a second, and bursts of as many.
#[derive(Debug)]
pub struct StationRate {
    rate_hz: f64,
    /// Per station: tokens left and when they were counted.
    buckets: HashMap<u32, (f64, Instant)>,
    pruned: Instant,
}

impl StationRate {
    /// A limit of `rate_hz` datagrams a second per station, bursts of one second's worth.
    pub fn new(rate_hz: f64, now: Instant) -> Self {
        Self {
            rate_hz,
            buckets: HashMap::new(),
            pruned: now,
        }
    }

    /// Whether a datagram from `station` at `now` is within its budget (and spends from it).
    pub fn allow(&mut self, station: u32, now: Instant) -> bool {
        if now.duration_since(self.pruned).as_secs_f64() >= FORGET_AFTER_S {
            self.buckets
                .retain(|_, (_, at)| now.duration_since(*at).as_secs_f64() < FORGET_AFTER_S);
            self.pruned = now;
        }
        let (tokens, at) = self.buckets.entry(station).or_insert((self.rate_hz, now));
        *tokens =
            (*tokens + now.duration_since(*at).as_secs_f64() * self.rate_hz).min(self.rate_hz);
        *at = now;
        if *tokens >= 1.0 {
            *tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// The sender's station id of a datagram (its facilities PDU's ItsPduHeader), if it has one;
/// what does not parse is left for the pipeline to reject with its reason.
pub fn station_of(framing: Framing, bytes: &[u8]) -> Option<u32> {
    let pdu = parse_datagram(framing, bytes).ok()?.pdu?;
    PduHeader::peek(pdu).ok().map(|header| header.station_id)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_station_gets_its_burst_then_its_rate_and_others_are_not_touched() {
        let start = Instant::now();
        let mut limit = StationRate::new(10.0, start);
        let allowed = (0..100).filter(|_| limit.allow(7, start)).count();
        assert_eq!(allowed, 10, "a burst of one second's worth");
        assert!(limit.allow(8, start), "another station has its own budget");
        assert!(!limit.allow(7, start + Duration::from_millis(50)));
        assert!(
            limit.allow(7, start + Duration::from_millis(150)),
            "one more after 0.1 s"
        );
        let later = start + Duration::from_secs(20);
        assert!(limit.allow(9, later));
        assert_eq!(
            limit.buckets.len(),
            1,
            "stations quiet for 10 s are forgotten"
        );
    }
}
