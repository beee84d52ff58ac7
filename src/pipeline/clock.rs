//! ETSI time: TimestampIts (ms since 2004-01-01T00:00:00Z, leap seconds included), the
//! receive clock in it, and generationDeltaTime (TimestampIts mod 65536) resolved against it.

/// Unix time of 2004-01-01T00:00:00Z, seconds.
const EPOCH_2004_UNIX_S: i64 = 1_072_915_200;

/// Unix times (s) at which a leap second had been inserted since 2004 (the first instant after
/// each: 2006-01-01, 2009-01-01, 2012-07-01, 2015-07-01, 2017-01-01). None has been announced
/// since; IERS Bulletin C decides the next one.
const LEAP_SECONDS_UNIX_S: [i64; 5] = [
    1_136_073_600,
    1_230_768_000,
    1_341_100_800,
    1_435_708_800,
    1_483_228_800,
];

/// Period of generationDeltaTime, ms.
const DELTA_PERIOD_MS: i64 = 65_536;

/// A TimestampIts in milliseconds (may be fractional for a receive clock).
pub type ItsMs = f64;

/// The TimestampIts (ms) of a Unix time given in nanoseconds.
///
/// EN 302 637-2's example: 2007-01-01T00:00:00Z is 94,694,401,000 ms (one leap second in).
pub fn its_ms_from_unix_ns(unix_ns: i128) -> ItsMs {
    let unix_s = unix_ns.div_euclid(1_000_000_000) as i64;
    let leaps = LEAP_SECONDS_UNIX_S.iter().filter(|&&t| unix_s >= t).count() as i64;
    let whole_ms = (unix_s - EPOCH_2004_UNIX_S + leaps) * 1000;
    whole_ms as f64 + unix_ns.rem_euclid(1_000_000_000) as f64 / 1e6
}

/// The Unix time (whole ms) of a TimestampIts: the inverse of [`its_ms_from_unix_ns`]. The
/// leap second itself (TimestampIts counts it, Unix time repeats a second) maps to the
/// second after it.
pub fn unix_ms_from_its_ms(its_ms: ItsMs) -> i64 {
    let its_s = its_ms.div_euclid(1000.0) as i64;
    // The i-th leap second (from 0) is TimestampIts second t - epoch + i, t the Unix second
    // after it: TimestampIts seconds after that one count it.
    let leaps = LEAP_SECONDS_UNIX_S
        .iter()
        .enumerate()
        .filter(|&(i, &t)| its_s > t - EPOCH_2004_UNIX_S + i as i64)
        .count() as i64;
    (its_ms.floor() as i64) + (EPOCH_2004_UNIX_S - leaps) * 1000
}

/// The full TimestampIts (ms) of a generationDeltaTime, against the receive clock `now_ms`:
/// the latest time congruent to `delta_ms` modulo 65536 that is not later than
/// `now_ms + future_tolerance_ms`. A message generated longer than 65.5 s ago cannot be told
/// from a recent one; the staleness limit (at most 60 s) then drops what is too old.
pub fn resolve_delta_ms(delta_ms: u16, now_ms: ItsMs, future_tolerance_ms: u64) -> i64 {
    let latest = (now_ms + future_tolerance_ms as f64).floor() as i64;
    let offset = (latest - i64::from(delta_ms)).rem_euclid(DELTA_PERIOD_MS);
    latest - offset
}

#[cfg(test)]
mod tests {
    use super::*;

    const NS_PER_S: i128 = 1_000_000_000;

    #[test]
    fn standard_example_2007_has_one_leap_second() {
        // 2007-01-01T00:00:00Z = Unix 1167609600 s.
        assert_eq!(
            its_ms_from_unix_ns(1_167_609_600 * NS_PER_S),
            94_694_401_000.0
        );
    }

    #[test]
    fn epoch_and_five_leap_seconds_after_2017() {
        assert_eq!(its_ms_from_unix_ns(1_072_915_200 * NS_PER_S), 0.0);
        // 2017-01-01T00:00:00Z: 13 years of days (4 leap years) + 5 leap seconds.
        let days: i64 = 13 * 365 + 4;
        assert_eq!(
            its_ms_from_unix_ns(1_483_228_800 * NS_PER_S),
            ((days * 86_400 + 5) * 1000) as f64
        );
        // The second before it had only four.
        assert_eq!(
            its_ms_from_unix_ns(1_483_228_799 * NS_PER_S),
            ((days * 86_400 - 1 + 4) * 1000) as f64
        );
    }

    #[test]
    fn unix_time_of_a_timestamp_its_inverts_the_conversion() {
        for unix_s in [
            1_072_915_200,
            1_167_609_600,
            1_483_228_799,
            1_483_228_800,
            1_781_517_600,
        ] {
            let its = its_ms_from_unix_ns(unix_s * NS_PER_S + 250_000_000);
            assert_eq!(
                unix_ms_from_its_ms(its),
                unix_s as i64 * 1000 + 250,
                "{unix_s}"
            );
        }
    }

    #[test]
    fn fractional_milliseconds_are_kept() {
        let t = its_ms_from_unix_ns(1_072_915_200 * NS_PER_S + 1_500_000);
        assert_eq!(t, 1.5);
    }

    #[test]
    fn delta_resolves_to_the_latest_congruent_time() {
        let now = 1_000_000_000.0;
        // now mod 65536 = 1_000_000_000 - 15258 * 65536 = 51_712.
        assert_eq!(1_000_000_000_i64.rem_euclid(65_536), 51_712);
        assert_eq!(resolve_delta_ms(51_712, now, 0), 1_000_000_000);
        assert_eq!(resolve_delta_ms(51_612, now, 0), 1_000_000_000 - 100);
        // Just after the wrap: delta 100 was generated 51.612 s ago.
        assert_eq!(resolve_delta_ms(100, now, 0), 1_000_000_000 - 51_612);
        // A message stamped 50 ms ahead of the receive clock, within tolerance.
        assert_eq!(resolve_delta_ms(51_762, now, 100), 1_000_000_050);
        // Beyond the tolerance it is taken as 65.486 s old.
        assert_eq!(resolve_delta_ms(51_762, now, 20), 1_000_000_050 - 65_536);
    }

    #[test]
    fn delta_wraps_across_zero() {
        // now mod 65536 = 10: a delta of 65530 is 16 ms ago.
        let now = (65_536 * 20_000 + 10) as f64;
        assert_eq!(resolve_delta_ms(65_530, now, 0), 65_536 * 20_000 - 6);
    }
}
