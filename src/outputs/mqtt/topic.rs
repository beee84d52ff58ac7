//! Topics in its-client's layout: `<prefix>/inQueue/v2x/<type>/<source_uuid>/<quadkey>`, the
//! quadkey of the position written one digit per level so that a subscriber picks an area
//! with a wildcard (`.../1/2/0/2/#`).
//!
//! its-client publishes what a station sends on `inQueue` and receives what the IoT3 server
//! relays on `outQueue`; v2xgw is such a client, so its uplink uses `inQueue`.

use std::f64::consts::PI;

/// Largest latitude of the Web Mercator square, deg (arctan(sinh(pi))).
const MAX_MERCATOR_LATITUDE_DEG: f64 = 85.051_128_779_806_59;

/// Longest client id accepted (MQTT 5 brokers must take 23 characters; Mosquitto, EMQX and
/// HiveMQ take far more).
const MAX_CLIENT_ID_CHARS: usize = 64;

/// The quadkey (Bing Maps tile system, Web Mercator) of a WGS84 position at `level`
/// (1..=24): one digit 0..3 per level, x bit plus twice the y bit. Latitudes beyond the
/// Mercator square are clamped to its edge.
pub fn quadkey(latitude_deg: f64, longitude_deg: f64, level: u8) -> String {
    let latitude = latitude_deg.clamp(-MAX_MERCATOR_LATITUDE_DEG, MAX_MERCATOR_LATITUDE_DEG);
    let x = (longitude_deg.clamp(-180.0, 180.0) + 180.0) / 360.0;
    let sin = latitude.to_radians().sin();
    let y = 0.5 - ((1.0 + sin) / (1.0 - sin)).ln() / (4.0 * PI);
    let tiles = (1u64 << level) as f64;
    let tile = |t: f64| (t * tiles).floor().clamp(0.0, tiles - 1.0) as u64;
    let (tile_x, tile_y) = (tile(x), tile(y));
    (0..level)
        .rev()
        .map(|bit| {
            let digit = ((tile_x >> bit) & 1) + 2 * ((tile_y >> bit) & 1);
            char::from(b'0' + digit as u8)
        })
        .collect()
}

/// The topic of a message of `message_type` from `source_uuid` at a position.
pub fn uplink_topic(prefix: &str, message_type: &str, source_uuid: &str, quadkey: &str) -> String {
    let mut topic = format!("{prefix}/inQueue/v2x/{message_type}/{source_uuid}");
    topic.reserve(2 * quadkey.len());
    for digit in quadkey.chars() {
        topic.push('/');
        topic.push(digit);
    }
    topic
}

/// Why `prefix` cannot start a topic, if it cannot.
pub fn prefix_problem(prefix: &str) -> Option<String> {
    if prefix.split('/').any(str::is_empty) {
        Some(format!("`{prefix}` has an empty topic level"))
    } else if prefix.contains(['+', '#']) {
        Some(format!("`{prefix}` has a wildcard"))
    } else {
        None
    }
}

/// Why `filter` is not a valid MQTT topic filter, if it is not.
pub fn filter_problem(filter: &str) -> Option<String> {
    let levels: Vec<&str> = filter.split('/').collect();
    for (i, level) in levels.iter().enumerate() {
        let wildcard_inside = level.len() > 1 && level.contains(['+', '#']);
        if wildcard_inside || (*level == "#" && i + 1 != levels.len()) {
            return Some(format!(
                "`{filter}`: a wildcard must be a whole level, `#` the last one"
            ));
        }
    }
    filter
        .is_empty()
        .then(|| "an empty topic filter".to_owned())
}

/// Why `client_id` cannot be a client id and topic level, if it cannot.
pub fn client_id_problem(client_id: &str) -> Option<String> {
    let valid = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
    if client_id.is_empty() || client_id.chars().count() > MAX_CLIENT_ID_CHARS {
        Some(format!(
            "`{client_id}` is not 1..={MAX_CLIENT_ID_CHARS} characters long"
        ))
    } else if !client_id.chars().all(valid) {
        Some(format!(
            "`{client_id}` has a character outside A-Z a-z 0-9 _ - ."
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// its-client's own quadkey test vectors (its Rust mobility module).
    #[test]
    fn quadkeys_are_its_client_s() {
        let (lat, lon) = (48.626_355_6, 2.249_212_3);
        assert_eq!(quadkey(lat, lon, 12), "120220011203");
        assert_eq!(quadkey(lat, lon, 18), "120220011203100323");
        assert_eq!(quadkey(lat, lon, 24), "120220011203100323112320");
        assert_eq!(quadkey(8.368_942_8, -14.316_555_5, 12), "033321211101");
    }

    /// Bing Maps' tile system: the four level-1 tiles, and the poles and the antimeridian
    /// clamped into the square's edge tiles.
    #[test]
    fn quadrants_and_edges() {
        assert_eq!(quadkey(45.0, -90.0, 1), "0");
        assert_eq!(quadkey(45.0, 90.0, 1), "1");
        assert_eq!(quadkey(-45.0, -90.0, 1), "2");
        assert_eq!(quadkey(-45.0, 90.0, 1), "3");
        assert_eq!(quadkey(90.0, 180.0, 3), "111");
        assert_eq!(quadkey(-90.0, -180.0, 3), "222");
    }

    #[test]
    fn topics_have_one_level_per_quadkey_digit() {
        assert_eq!(
            uplink_topic("fleet/a", "fused", "truck-7", "1202"),
            "fleet/a/inQueue/v2x/fused/truck-7/1/2/0/2"
        );
    }

    #[test]
    fn prefixes_and_client_ids_that_would_break_topics_are_refused() {
        assert_eq!(prefix_problem("fleet/a"), None);
        assert!(prefix_problem("fleet//a").unwrap().contains("empty"));
        assert!(prefix_problem("fleet/#").unwrap().contains("wildcard"));
        assert_eq!(filter_problem("v2xgw/inQueue/v2x/fused/+/1/2/#"), None);
        assert!(filter_problem("a/b#").is_some());
        assert!(filter_problem("a/#/b").is_some());
        assert!(filter_problem("").is_some());
        assert_eq!(client_id_problem("truck-7.a_b"), None);
        assert!(client_id_problem("a/b").unwrap().contains("character"));
        assert!(client_id_problem("").unwrap().contains("long"));
        assert!(client_id_problem(&"x".repeat(65)).unwrap().contains("long"));
    }
}
