//! The gateway's pipeline, the same for a live socket and a capture replay:
//! datagram -> link layers -> facilities message -> frames (ENU measurements) -> tracks ->
//! (every publish period) association, fusion and occupancy -> fused objects.
//!
//! [`Pipeline::ingest`] takes a datagram through the link layers and the codec and hands the
//! message to its handler: `cam` (a station's own state), `cpm` (perceived objects), `nav`
//! (the OBU's fix); `stations` holds what they share (the frame origin, sender frames,
//! station tracks), `ego` the fixed ego pose. Every datagram ends in an [`accounting::Outcome`]
//! whose [`reasons`] are typed. Every publish period, [`publish`] fuses the tracks, and
//! [`senders`] weighs what the step and the track updates say about each sender (suspects,
//! and the measurement-time signs decided from the data); `rate_limit` keeps the log of
//! malformed datagrams readable.
//!
//! The pipeline has no clock of its own: every call carries the receive time, so a replay
//! with capture timestamps gives the same output as the live run that captured them.

pub mod accounting;
mod cam;
mod capture;
pub mod classes;
pub mod clock;
mod cpm;
mod duplicates;
mod ego;
mod nav;
pub mod publish;
pub(crate) mod rate_limit;
mod readings;
pub mod reasons;
pub mod remote;
pub mod senders;
pub mod settings;
mod stations;
pub mod tracks;

use std::collections::BTreeMap;
use std::net::SocketAddr;

use duplicates::Duplicates;
use rate_limit::RateLimit;
use tracing::{debug, warn};
use v2xgw_codec::link::{c2p, parse_datagram, Datagram, Framing};
use v2xgw_codec::view::{view, GenerationTime};
use v2xgw_codec::{decode_with_port, ItsMessage};
use v2xgw_estimator::Associator;
use v2xgw_frames::{EgoPose, Geodetic, LocalTangentFrame};
use v2xgw_its::StationType;
use v2xgw_security::{Verdict, Verifier};

use crate::config::{Config, FixedPose, PoseSource, Security, SignaturePolicy};
use accounting::{Accounting, Outcome};
use clock::{its_ms_from_unix_ns, resolve_delta_ms};
use publish::{fuse_tracks, step_time_ms, EgoPrediction, FusedObject, Step, StepContext};
use reasons::{Decoded, DropReason, Rejection};
use senders::{SenderReport, Senders};
use settings::{Settings, PUBLISH_PERIOD_MS};
use tracks::{station_key, TrackTable};

/// At most one WARN line per kind of malformed datagram this often, ms.
const REJECTION_LOG_PERIOD_MS: f64 = 10_000.0;

/// One datagram as it arrived.
#[derive(Debug, Clone, Copy)]
pub struct Arrival<'a> {
    /// Index of the input in the configuration; `None` for a captured GN frame that came with
    /// its own link framing.
    pub input: Option<usize>,
    /// Framing to parse it with.
    pub framing: Framing,
    /// Receive time, Unix nanoseconds: the host clock (or the capture's time stamp). A C2P
    /// record's own receive time takes precedence; only a datagram that decodes (a message or
    /// a NAV record) moves the pipeline clock.
    pub received_unix_ns: i128,
    /// UDP source, if it came over UDP.
    pub source: Option<SocketAddr>,
    /// The datagram.
    pub bytes: &'a [u8],
}

/// What one datagram did.
#[derive(Debug, Clone, PartialEq)]
pub struct Ingested {
    /// How it ended.
    pub outcome: Outcome,
    /// Publications that fell due at its receive time (before it was applied).
    pub publications: Vec<Publication>,
    /// The message itself, when it is in time and the MQTT uplink relays its kind.
    pub relayed: Option<Relayed>,
    /// The verdict on its signature ([`Verdict::label`]), when it was secured and checked.
    pub signature: Option<&'static str>,
}

/// A received message as the MQTT uplink relays it.
#[derive(Debug, Clone, PartialEq)]
pub struct Relayed {
    /// The sender.
    pub station_id: u32,
    /// Its generation time (a DENM's and CPM's reference time), TimestampIts ms, resolved
    /// against the receive clock.
    pub generated_its_ms: f64,
    /// Its reference position (a DENM's event position), if available.
    pub position_deg: Option<(f64, f64)>,
    /// The UPER bytes of the facilities PDU.
    pub pdu: Vec<u8>,
    /// The message, decoded.
    pub message: ItsMessage,
}

/// Fused objects published at one step.
#[derive(Debug, Clone, PartialEq)]
pub struct Publication {
    /// The step's receive-clock time, TimestampIts ms.
    pub now_its_ms: f64,
    /// The road users.
    pub objects: Vec<FusedObject>,
}

/// The pipeline state: frame origin, tracks, ego, counters (cloneable: a snapshot for tests
/// and benchmarks).
#[derive(Clone)]
pub struct Pipeline {
    settings: Settings,
    fixed_pose: Option<FixedPose>,
    frame: Option<LocalTangentFrame>,
    /// A fixed ego pose, once the frame exists.
    fixed_ego: Option<EgoPose>,
    tracks: TrackTable,
    associator: Associator,
    /// Evidence about each sender, and the suspects.
    senders: Senders,
    /// Rate of the WARN lines for malformed datagrams and failed signatures.
    rejection_log: RateLimit,
    /// The signature checks, unless `[security] policy = "off"`.
    verifier: Option<Verifier>,
    /// The PDUs seen lately, to drop a second copy.
    duplicates: Duplicates,
    accounting: Accounting,
    next_step_ms: Option<f64>,
    clock_unix_ns: Option<i128>,
    /// Station types announced in CAMs, for CPM v2 senders (whose messages carry none).
    station_types: BTreeMap<u32, StationType>,
    /// Steps that failed (an estimator error), counted.
    failed_steps: u64,
    /// The inputs' UDP ports, in configuration order (for captured frames).
    input_ports: Vec<u16>,
}

impl Pipeline {
    /// A pipeline for a validated configuration.
    pub fn new(config: &Config) -> Result<Self, String> {
        let settings = Settings::new(config)?;
        let input_ports = settings.inputs.iter().map(|i| i.port).collect();
        let senders = Senders::new(settings.suspects);
        let frame = match settings.origin {
            Some((lat, lon, alt)) => Some(
                Geodetic::new(lat, lon, alt)
                    .and_then(LocalTangentFrame::new)
                    .map_err(|e| format!("origin: {e}"))?,
            ),
            None => None,
        };
        let mut pipeline = Self {
            verifier: verifier_for(&settings.security),
            duplicates: Duplicates::new(
                settings.stale_after_ms + settings.future_tolerance_ms as f64,
            ),
            settings,
            fixed_pose: config.ego.fixed_pose,
            frame,
            fixed_ego: None,
            tracks: TrackTable::default(),
            associator: Associator::new(),
            senders,
            rejection_log: RateLimit::new(REJECTION_LOG_PERIOD_MS),
            accounting: Accounting::default(),
            next_step_ms: None,
            clock_unix_ns: None,
            station_types: BTreeMap::new(),
            failed_steps: 0,
            input_ports,
        };
        if pipeline.settings.pose_source == PoseSource::Fixed {
            pipeline.set_fixed_ego()?;
        }
        Ok(pipeline)
    }

    /// Applies a new configuration (SIGHUP) and keeps the tracks: bounds, classes and
    /// limits apply to what arrives from now on (existing tracks keep their motion bounds).
    /// The origin and the inputs cannot change while running: such a configuration is
    /// refused and the old one stays.
    pub fn reconfigure(&mut self, config: &Config) -> Result<(), String> {
        let settings = Settings::new(config)?;
        if settings.origin != self.settings.origin {
            return Err("the origin changed: restart the daemon to move the frame".into());
        }
        if settings.inputs != self.settings.inputs {
            return Err("the inputs changed: restart the daemon to rebind sockets".into());
        }
        self.senders.set_settings(settings.suspects);
        if settings.security != self.settings.security {
            self.verifier = verifier_for(&settings.security);
        }
        let old = std::mem::replace(&mut self.settings, settings);
        self.fixed_pose = config.ego.fixed_pose;
        if self.settings.pose_source == PoseSource::Fixed {
            if let Err(e) = self.set_fixed_ego() {
                self.settings = old;
                return Err(e);
            }
        } else {
            self.fixed_ego = None;
        }
        Ok(())
    }

    /// The counters.
    pub fn accounting(&self) -> &Accounting {
        &self.accounting
    }

    /// Number of live tracks (the ego's own included).
    pub fn track_count(&self) -> usize {
        self.tracks.count()
    }

    /// Every sender heard: its evidence and whether it is suspect.
    pub fn senders(&self) -> BTreeMap<u32, SenderReport> {
        self.senders.report()
    }

    /// Steps that failed on an estimator error (logged; their objects were not published).
    pub fn failed_steps(&self) -> u64 {
        self.failed_steps
    }

    /// The local frame every `_enu` set is in, once its origin is known.
    pub fn frame(&self) -> Option<&LocalTangentFrame> {
        self.frame.as_ref()
    }

    /// The inputs, in configuration order.
    pub fn inputs(&self) -> &[settings::InputSettings] {
        &self.settings.inputs
    }

    /// The pipeline clock: the receive time (Unix ns) of the latest datagram that decoded, or
    /// of the latest [`Pipeline::advance`].
    pub fn clock_unix_ns(&self) -> Option<i128> {
        self.clock_unix_ns
    }

    /// Publishes every step due up to `now_unix_ns` (one per publish period of the pipeline
    /// clock) and returns them. [`Pipeline::ingest`] calls it with each datagram's time; a
    /// live daemon also calls it when the input has been quiet.
    pub fn advance(&mut self, now_unix_ns: i128) -> Vec<Publication> {
        if self.clock_unix_ns.is_some_and(|c| c > now_unix_ns) {
            return Vec::new();
        }
        self.clock_unix_ns = Some(now_unix_ns);
        let now_ms = its_ms_from_unix_ns(now_unix_ns);
        let mut out = Vec::new();
        let Some(mut next) = self.next_step_ms else {
            self.next_step_ms = Some(next_step_after(now_ms));
            return out;
        };
        while next <= now_ms {
            out.push(self.publish_at(next));
            next += PUBLISH_PERIOD_MS;
        }
        self.next_step_ms = Some(next);
        out
    }

    /// Publishes at the pipeline clock regardless of the period (end of a replay, shutdown);
    /// `None` before any datagram parsed.
    pub fn flush(&mut self) -> Option<Publication> {
        let now = self.clock_unix_ns?;
        Some(self.publish_at(its_ms_from_unix_ns(now)))
    }

    fn publish_at(&mut self, now_ms: f64) -> Publication {
        self.tracks.expire(now_ms - self.settings.timeout_ms);
        let time_ms = step_time_ms(&self.tracks, now_ms);
        let objects = match self.fused_objects(now_ms, time_ms) {
            Ok(step) => {
                for (station_id, evidence) in step.evidence {
                    self.senders.record(station_id, now_ms, evidence);
                }
                step.objects
            }
            Err(e) => {
                self.failed_steps += 1;
                tracing::warn!(error = %e, "publication step failed; nothing published");
                Vec::new()
            }
        };
        self.senders.review(now_ms);
        Publication {
            now_its_ms: now_ms,
            objects,
        }
    }

    /// The step at `time_ms`, with the ego pose from the fixed pose or the ego's own track.
    fn fused_objects(&mut self, now_ms: f64, time_ms: f64) -> Result<Step, String> {
        let ego_track = self
            .tracks
            .get(&station_key(self.settings.ego_station_id))
            .map(|entry| EgoPrediction::new(entry, time_ms / 1000.0))
            .transpose()?;
        let ego = self
            .fixed_ego
            .clone()
            .or_else(|| ego_track.as_ref().map(EgoPrediction::pose));
        let context = StepContext {
            now_ms,
            ego_station_id: self.settings.ego_station_id,
            ego: ego.as_ref(),
            ego_track: ego_track.as_ref(),
            reduction_order: self.settings.reduction_order,
            per_source_sets: self.settings.per_source_sets,
            senders: &self.senders,
            downlink: self.settings.downlink.as_ref(),
        };
        fuse_tracks(&self.tracks, &mut self.associator, &context, time_ms)
    }

    /// Takes one datagram through the pipeline: its outcome is counted and returned with the
    /// publications that fell due before it (see [`Arrival`] for its clock).
    pub fn ingest(&mut self, arrival: &Arrival<'_>) -> Ingested {
        let mut effects = Effects::default();
        let outcome = self.process(arrival, &mut effects);
        if !matches!(outcome, Outcome::Decoded(_)) {
            debug!(
                input = arrival.input.map(|i| self.settings.inputs[i].name.as_str()),
                source = ?arrival.source,
                reason = outcome.label(),
                len = arrival.bytes.len(),
                "datagram not used"
            );
        }
        if let Outcome::Rejected(rejection) = &outcome {
            self.warn_rejected(rejection, its_ms_from_unix_ns(arrival.received_unix_ns));
        }
        self.accounting.count(&outcome);
        if let Some(verdict) = effects.signature {
            self.accounting.count_signature(verdict);
        }
        Ingested {
            outcome,
            publications: effects.publications,
            relayed: effects.relayed,
            signature: effects.signature,
        }
    }

    /// Counts a datagram that was rejected before it reached the pipeline (a capture frame
    /// whose IP/UDP layers did not parse).
    pub fn reject(&mut self, rejection: Rejection) {
        debug!(reason = %rejection, "datagram rejected");
        let now_ms = self.clock_unix_ns.map_or(0.0, its_ms_from_unix_ns);
        self.warn_rejected(&rejection, now_ms);
        self.accounting.count(&Outcome::Rejected(rejection));
    }

    /// Checks a secured datagram's signature (unless the policy is off), noting the verdict
    /// in `effects`; a failed or unknown one gets a rate-limited WARN line, and is to be
    /// dropped (the reason returned) under policy `enforce`.
    fn check_signature(
        &mut self,
        datagram: &Datagram<'_>,
        now_ms: f64,
        effects: &mut Effects,
    ) -> Option<DropReason> {
        let (verifier, envelope) = (self.verifier.as_mut()?, datagram.secured_envelope?);
        let verdict = verifier.verify(envelope);
        let label = verdict.label();
        effects.signature = Some(label);
        if matches!(verdict, Verdict::Unsigned | Verdict::Verified { .. }) {
            return None;
        }
        let enforce = self.settings.security.policy == SignaturePolicy::Enforce;
        if let Some(since) = self
            .rejection_log
            .allow(&format!("signature/{label}"), now_ms)
        {
            let signer = match &verdict {
                Verdict::SignerUnknown { signer } => hex::encode(signer),
                _ => String::new(),
            };
            warn!(
                verdict = label,
                detail = %match &verdict {
                    Verdict::Failed(failure) => failure.to_string(),
                    _ => "no certificate known for the signer".to_owned(),
                },
                signer = signer.as_str(),
                dropped = enforce,
                since_last_line = since,
                "secured packet's signature not verified"
            );
        }
        enforce.then_some(DropReason::Signature(label))
    }

    /// A WARN line for a malformed datagram: at most one per kind of rejection every ten
    /// seconds of the receive clock, with how many of that kind came in between (each one is
    /// counted and logged at DEBUG anyway).
    fn warn_rejected(&mut self, rejection: &Rejection, now_ms: f64) {
        let reason = rejection.to_string();
        if let Some(since) = self.rejection_log.allow(&reason, now_ms) {
            warn!(
                reason = reason.as_str(),
                since_last_line = since,
                "malformed datagram rejected"
            );
        }
    }

    fn process(&mut self, arrival: &Arrival<'_>, effects: &mut Effects) -> Outcome {
        if let (Some(i), Some(source)) = (arrival.input, arrival.source) {
            if let Some(allow) = &self.settings.inputs[i].allow {
                if !allow.contains(&source.ip()) {
                    return Outcome::Dropped(DropReason::SourceNotAllowed);
                }
            }
        }
        let datagram = match parse_datagram(arrival.framing, arrival.bytes) {
            Ok(d) => d,
            Err(e) => return Outcome::Rejected(Rejection::from(&e)),
        };
        // The OBU's own receive time when it gives one (C2P), else the host's or capture's.
        // Only a datagram that decodes moves the clock: garbage cannot expire the tracks.
        let received_unix_ns = datagram.layers.c2p.map_or(arrival.received_unix_ns, |c2p| {
            i128::from(c2p.time().unix_ms()) * 1_000_000
        });
        let now_ms = its_ms_from_unix_ns(received_unix_ns);
        if let Some(c2p::Repr::Nav { nav, .. }) = &datagram.layers.c2p {
            effects.publications.extend(self.advance(received_unix_ns));
            if self.settings.pose_source != PoseSource::Nav {
                return Outcome::Dropped(DropReason::NavNotPoseSource);
            }
            return self.on_nav(nav, now_ms);
        }
        if let Some(dropped) = self.check_signature(&datagram, now_ms, effects) {
            return Outcome::Dropped(dropped);
        }
        let Some(pdu) = datagram.pdu else {
            return Outcome::Dropped(DropReason::NoFacilitiesPdu);
        };
        if let Some(name) = datagram.btp_port_name() {
            if !matches!(name, "CAM" | "DENM" | "CPM") {
                return Outcome::Dropped(DropReason::NotDecoded(name));
            }
        }
        let message = match decode_with_port(pdu, datagram.btp_port()) {
            Ok(m) => m,
            Err(e) => return Outcome::Rejected(Rejection::from(&e)),
        };
        effects.publications.extend(self.advance(received_unix_ns));
        let kind = Decoded::Message(message.message_type());
        let view = view(&message);
        let generated_ms = match view.time {
            GenerationTime::DeltaMs(delta) => {
                resolve_delta_ms(delta, now_ms, self.settings.future_tolerance_ms) as f64
            }
            GenerationTime::TimestampItsMs(t) => t as f64,
        };
        if generated_ms > now_ms + self.settings.future_tolerance_ms as f64 {
            return Outcome::Dropped(DropReason::Future);
        }
        if now_ms - generated_ms > self.settings.stale_after_ms {
            return Outcome::Dropped(DropReason::Stale);
        }
        if self
            .duplicates
            .repeated(view.station_id, pdu, generated_ms, now_ms)
        {
            return Outcome::Dropped(DropReason::Duplicate);
        }
        let outcome = match message {
            ItsMessage::Denm(_) => Outcome::Decoded(kind),
            ItsMessage::Cam(_) => self.on_cam(&view, kind, generated_ms, now_ms),
            ItsMessage::CpmV1(_) | ItsMessage::CpmV2(_) => {
                self.on_cpm(&view, kind, generated_ms, now_ms)
            }
        };
        if self.settings.relay.includes(message.message_type()) {
            let position = &view.reference_position;
            effects.relayed = Some(Relayed {
                station_id: view.station_id,
                generated_its_ms: generated_ms,
                position_deg: position.latitude_deg.zip(position.longitude_deg),
                pdu: pdu.to_vec(),
                message,
            });
        }
        outcome
    }
}

/// What taking one datagram does besides its outcome.
#[derive(Debug, Default)]
struct Effects {
    publications: Vec<Publication>,
    relayed: Option<Relayed>,
    signature: Option<&'static str>,
}

/// The verifier `[security]` asks for, if any.
fn verifier_for(security: &Security) -> Option<Verifier> {
    (security.policy != SignaturePolicy::Off).then(|| Verifier::new(security.certificates as usize))
}

/// The first step time after `now_ms`: the next multiple of the publish period.
fn next_step_after(now_ms: f64) -> f64 {
    ((now_ms / PUBLISH_PERIOD_MS).floor() + 1.0) * PUBLISH_PERIOD_MS
}
