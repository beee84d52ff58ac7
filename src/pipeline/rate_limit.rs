//! Log lines that may come with every datagram (a malformed stream, a hostile sender) let
//! through at most once per period per kind, with the count of those held back.

use std::collections::BTreeMap;

/// At most one line per key and period of the receive clock.
#[derive(Debug, Clone)]
pub struct RateLimit {
    period_ms: f64,
    /// Per key: when a line last went out, and how many were held back since.
    last: BTreeMap<String, (f64, u64)>,
}

impl RateLimit {
    /// One line per key every `period_ms` at most.
    pub fn new(period_ms: f64) -> Self {
        Self {
            period_ms,
            last: BTreeMap::new(),
        }
    }

    /// Whether a line for `key` at receive time `now_ms` may go out: `Some(held back since
    /// the last one)` if so, `None` (counted) if not. The keys are a bounded set (kinds of
    /// rejection), so the table stays small.
    pub fn allow(&mut self, key: &str, now_ms: f64) -> Option<u64> {
        match self.last.get_mut(key) {
            Some((at, held)) if now_ms - *at < self.period_ms => {
                *held += 1;
                None
            }
            Some((at, held)) => {
                let since = *held;
                *at = now_ms;
                *held = 0;
                Some(since)
            }
            None => {
                self.last.insert(key.to_owned(), (now_ms, 0));
                Some(0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_per_key_and_period_with_the_count_held_back() {
        let mut limit = RateLimit::new(10_000.0);
        assert_eq!(limit.allow("btp/truncated", 0.0), Some(0));
        assert_eq!(limit.allow("btp/truncated", 10.0), None);
        assert_eq!(limit.allow("gn_basic/bad_version", 20.0), Some(0));
        assert_eq!(limit.allow("btp/truncated", 9_999.0), None);
        assert_eq!(limit.allow("btp/truncated", 10_000.0), Some(2));
        assert_eq!(limit.allow("btp/truncated", 10_001.0), None);
    }
}
