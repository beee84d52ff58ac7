//! Datagrams that arrive more than once (a radio that hears a packet twice, an OBU that
//! forwards it twice, a replayed burst): the second copy of a facilities PDU from the same
//! station is dropped and counted, so that one measurement counts once.

use std::collections::HashMap;
use std::hash::{DefaultHasher, Hash, Hasher};

/// The PDUs seen within a horizon, by sender and content.
#[derive(Debug, Clone)]
pub struct Duplicates {
    /// (station id, hash of the PDU) -> generation time, TimestampIts ms.
    seen: HashMap<(u32, u64), f64>,
    /// How long a PDU is remembered after its generation time, ms: anything older is stale
    /// and dropped before it gets here.
    horizon_ms: f64,
    /// When the table was last pruned, receive clock ms.
    pruned_ms: f64,
}

impl Duplicates {
    /// Remembers PDUs for `horizon_ms` after their generation time.
    pub fn new(horizon_ms: f64) -> Self {
        Self {
            seen: HashMap::new(),
            horizon_ms,
            pruned_ms: f64::NEG_INFINITY,
        }
    }

    /// Whether `pdu` from `station` was seen before; remembers it. `generated_ms` is its
    /// generation time and `now_ms` the receive clock, both TimestampIts ms.
    ///
    /// Two PDUs are the same when their bytes hash alike (64-bit SipHash): different
    /// messages of one station at one time, such as a CPM's segments, differ in their bytes.
    pub fn repeated(&mut self, station: u32, pdu: &[u8], generated_ms: f64, now_ms: f64) -> bool {
        if now_ms - self.pruned_ms >= self.horizon_ms {
            self.seen.retain(|_, at| now_ms - *at <= self.horizon_ms);
            self.pruned_ms = now_ms;
        }
        let mut hasher = DefaultHasher::new();
        pdu.hash(&mut hasher);
        self.seen
            .insert((station, hasher.finish()), generated_ms)
            .is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_copy_is_repeated_other_bytes_or_stations_are_not() {
        let mut duplicates = Duplicates::new(1_000.0);
        assert!(!duplicates.repeated(1, b"cam", 0.0, 0.0));
        assert!(duplicates.repeated(1, b"cam", 0.0, 10.0));
        assert!(!duplicates.repeated(2, b"cam", 0.0, 10.0));
        assert!(!duplicates.repeated(1, b"cpm segment 2", 0.0, 10.0));
    }

    #[test]
    fn what_is_older_than_the_horizon_is_forgotten() {
        let mut duplicates = Duplicates::new(1_000.0);
        assert!(!duplicates.repeated(1, b"cam", 0.0, 0.0));
        assert!(!duplicates.repeated(1, b"other", 1_500.0, 1_500.0));
        assert_eq!(duplicates.seen.len(), 1, "the first one is pruned");
    }
}
