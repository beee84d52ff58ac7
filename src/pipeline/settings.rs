//! The pipeline's settings, resolved once from a validated [`Config`]: bounds per station
//! type, motion bounds per object class, limits and the ego.

use std::collections::BTreeMap;
use std::net::IpAddr;

use v2xgw_codec::link::Framing;
use v2xgw_codec::MessageType;
use v2xgw_estimator::{Gain, MotionBounds, TrackConfig};
use v2xgw_frames::{BoundsConfig, SenderConventions, StationType};

use super::senders::SuspectSettings;
use crate::config::{Config, PoseSource, Security};

/// How often fused objects are published, ms of the receive clock.
pub const PUBLISH_PERIOD_MS: f64 = 100.0;

/// One input as the pipeline sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct InputSettings {
    /// Its name (metrics, logs).
    pub name: String,
    /// The UDP port it is bound to.
    pub port: u16,
    /// Framing of its datagrams.
    pub framing: Framing,
    /// Accepted source addresses; `None`: any.
    pub allow: Option<Vec<IpAddr>>,
}

/// Everything the pipeline needs from the configuration.
#[derive(Debug, Clone)]
pub struct Settings {
    /// The inputs, in configuration order.
    pub inputs: Vec<InputSettings>,
    /// Hard-bound settings per sender station type.
    pub bounds: BoundsConfig,
    /// How each sender fills the CPM fields that implementations write differently.
    pub conventions: SenderConventions,
    /// When a sender is suspect, and what follows.
    pub suspects: SuspectSettings,
    /// Motion bounds per object class name.
    pub classes: BTreeMap<String, MotionBounds>,
    /// Motion bounds for a class that is not configured: the largest of every class.
    pub unknown_class: MotionBounds,
    /// Girard order of every state set.
    pub reduction_order: usize,
    /// Whether each published source carries its own track's sets.
    pub per_source_sets: bool,
    /// Tracks without an update for this long are dropped, ms.
    pub timeout_ms: f64,
    /// Most tracks held at once.
    pub max_objects: usize,
    /// Messages older than this are dropped, ms.
    pub stale_after_ms: f64,
    /// Messages generated further ahead than this are dropped, ms.
    pub future_tolerance_ms: u64,
    /// The ego's station id.
    pub ego_station_id: u32,
    /// Where the ego pose comes from.
    pub pose_source: PoseSource,
    /// Ego bounding-box length, m.
    pub ego_length_m: f64,
    /// Ego bounding-box width, m.
    pub ego_width_m: f64,
    /// The configured origin (lat deg, lon deg, alt m); `None`: the first ego fix.
    pub origin: Option<(f64, f64, f64)>,
    /// The MQTT downlink's sources, if one is configured.
    pub downlink: Option<DownlinkSettings>,
    /// Which received messages are handed on for the MQTT uplink to relay.
    pub relay: Relay,
    /// Signature checks of secured packets.
    pub security: Security,
}

/// Which kinds of received message the MQTT uplink relays (`[outputs.mqtt] publish`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Relay {
    /// CAMs.
    pub cam: bool,
    /// CPMs, of either version.
    pub cpm: bool,
    /// DENMs.
    pub denm: bool,
}

impl Relay {
    /// Whether messages of `message_type` are relayed.
    pub fn includes(&self, message_type: MessageType) -> bool {
        match message_type {
            MessageType::Cam => self.cam,
            MessageType::CpmV1 | MessageType::CpmV2 => self.cpm,
            MessageType::Denm => self.denm,
        }
    }
}

/// Who the MQTT downlink accepts and how their road users are listed.
#[derive(Debug, Clone, PartialEq)]
pub struct DownlinkSettings {
    /// This gateway's own client id (its messages are never read back).
    pub own_client_id: String,
    /// Accepted client ids and the station id each one's road users are listed under.
    pub clients: BTreeMap<String, u32>,
    /// Station type of the remote sources.
    pub station_type: StationType,
    /// Bound on how far a remote road user may lie off its sender's tangent plane, m.
    pub vertical_offset_m: f64,
}

impl DownlinkSettings {
    /// Whether `station_id` names a downlink source.
    pub fn is_remote(&self, station_id: u32) -> bool {
        self.clients.values().any(|&id| id == station_id)
    }
}

impl Settings {
    /// Resolves a validated configuration. Errors only on what validation cannot see
    /// (an address that does not parse).
    pub fn new(config: &Config) -> Result<Self, String> {
        let inputs = config
            .inputs
            .iter()
            .map(|input| {
                let bind: std::net::SocketAddr = input
                    .bind
                    .parse()
                    .map_err(|e| format!("inputs `{}`: bind: {e}", input.name))?;
                let allow = match &input.allow {
                    Some(list) => Some(
                        list.iter()
                            .map(|a| {
                                a.parse::<IpAddr>().map_err(|e| {
                                    format!("inputs `{}`: allow `{a}`: {e}", input.name)
                                })
                            })
                            .collect::<Result<Vec<_>, _>>()?,
                    ),
                    None => None,
                };
                Ok(InputSettings {
                    name: input.name.clone(),
                    port: bind.port(),
                    framing: input.framing,
                    allow,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let mut bounds = BoundsConfig {
            default: *config
                .station_types
                .get("default")
                .ok_or("station_types.default is missing")?,
            overrides: Vec::new(),
        };
        for (name, b) in &config.station_types {
            if name != "default" {
                let station_type = StationType::from_name(name)
                    .ok_or_else(|| format!("station_types.{name}: not a station type"))?;
                bounds.overrides.push((station_type, *b));
            }
        }
        let mut conventions = SenderConventions::default();
        for (name, overrides) in &config.cpm_conventions {
            if name == "default" {
                conventions.default = *overrides;
            } else if let Ok(station_id) = name.parse::<u32>() {
                conventions.stations.insert(station_id, *overrides);
            } else {
                let station_type = StationType::from_name(name)
                    .ok_or_else(|| format!("cpm_conventions.{name}: not a station type or id"))?;
                conventions.station_types.insert(station_type, *overrides);
            }
        }
        let classes: BTreeMap<String, MotionBounds> = config
            .object_classes
            .iter()
            .map(|(name, c)| {
                (
                    name.clone(),
                    MotionBounds {
                        max_accel: c.max_acceleration_mps2,
                        max_turn_rate: c.max_turn_rate_radps,
                    },
                )
            })
            .collect();
        let unknown_class = classes.values().fold(
            MotionBounds {
                max_accel: 0.0,
                max_turn_rate: 0.0,
            },
            |a, b| MotionBounds {
                max_accel: a.max_accel.max(b.max_accel),
                max_turn_rate: a.max_turn_rate.max(b.max_turn_rate),
            },
        );
        let origin = match (
            config.origin.latitude_deg,
            config.origin.longitude_deg,
            config.origin.first_fix,
        ) {
            (Some(lat), Some(lon), false) => {
                Some((lat, lon, config.origin.altitude_m.unwrap_or(0.0)))
            }
            _ => None,
        };
        let downlink = config.outputs.mqtt.as_ref().and_then(|mqtt| {
            let downlink = mqtt.downlink.as_ref()?;
            let station_type =
                StationType::from_name(&downlink.station_type).unwrap_or(StationType::Unknown);
            Some(DownlinkSettings {
                own_client_id: mqtt.client_id.clone(),
                clients: downlink.clients.clone(),
                station_type,
                vertical_offset_m: bounds.for_station(station_type).vertical_offset_m,
            })
        });
        let publishes = |what: &str| {
            config
                .outputs
                .mqtt
                .as_ref()
                .is_some_and(|mqtt| mqtt.publish.iter().any(|p| p == what))
        };
        let relay = Relay {
            cam: publishes("cam"),
            cpm: publishes("cpm"),
            denm: publishes("denm"),
        };
        Ok(Self {
            downlink,
            relay,
            security: config.security,
            inputs,
            bounds,
            conventions,
            suspects: config.suspects,
            classes,
            unknown_class,
            reduction_order: config.tracking.reduction_order as usize,
            per_source_sets: config.outputs.per_source_sets,
            timeout_ms: config.tracking.timeout_s * 1000.0,
            max_objects: config.tracking.max_objects as usize,
            stale_after_ms: config.tracking.stale_after_ms as f64,
            future_tolerance_ms: config.tracking.future_tolerance_ms,
            ego_station_id: config.ego.station_id,
            pose_source: config.ego.pose_source,
            ego_length_m: config.ego.length_m,
            ego_width_m: config.ego.width_m,
            origin,
        })
    }

    /// The filter settings of a track of road-user class `class` (the largest bounds of all
    /// classes when it is not configured: sound for any of them).
    pub fn track_config(&self, class: &str) -> TrackConfig {
        TrackConfig {
            bounds: *self.classes.get(class).unwrap_or(&self.unknown_class),
            max_order: self.reduction_order,
            gain: Gain::default(),
        }
    }
}
