//! What each sender's messages say about the sender: evidence over a sliding window of the
//! receive clock, and whether it is suspect.
//!
//! A sender read the way it writes, within its bounds, gives sets that contain the truth, so
//! (a) the estimator never finds one of its strips inconsistent with its own track, and
//! (b) its view of a road user another source also sees meets that source's view. A sender
//! misread (a CPM convention other than the one declared), biased beyond its bounds or lying
//! breaks both: strips are rejected, and its objects turn up near others' road users without
//! meeting them. Either share past its threshold over the window makes the sender suspect;
//! it is cleared once both fall below half their thresholds (so it does not flap).

use std::collections::{BTreeMap, VecDeque};

use serde::Serialize;
use tracing::{info, warn};
use v2xgw_frames::trial::{FieldReport, TrialNews};
use v2xgw_frames::{
    ConventionTrial, CpmCandidates, CpmConventions, MeasurementTimeSign, SenderReadings,
};

/// Most senders watched at once (a flood of station ids cannot grow the table beyond it).
const MAX_SENDERS: usize = 4096;
/// A sender not heard for this long is forgotten (pseudonyms change), ms.
const FORGET_AFTER_MS: f64 = 300_000.0;
/// A CPM v1 sender's readings are tested on one of its messages at most this often, ms.
pub const TEST_EVERY_MS: f64 = 150.0;
/// A sender still suspect is reported again at most this often, ms.
const WARN_EVERY_MS: f64 = 10_000.0;

v2xgw_its::named_enum! {
    /// What the pipeline does with a suspect sender's tracks.
    #[derive(Default)]
    pub enum SuspectPolicy {
        /// Fuse them as any other (the objects are flagged).
        Fuse = "fuse",
        /// Publish them as road users of their own, never fused with another source's
        /// (flagged).
        #[default]
        Apart = "apart",
        /// Do not publish them.
        Drop = "drop",
    }
}

/// When a sender is suspect, and what follows: the `[suspects]` table of the configuration
/// (every key optional).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SuspectSettings {
    /// The window the shares are taken over, s of the receive clock (> 0, <= 60).
    pub window_s: f64,
    /// Largest share of a sender's strips that may be rejected as inconsistent, and of its
    /// objects with a nonzero measurement time that may read as measured after their message
    /// was generated.
    pub max_rejected_share: f64,
    /// Largest share of a sender's contested object-steps (another source's road user near)
    /// that may conflict (meet none of those near).
    pub max_conflict_share: f64,
    /// Least evidence (strips, or object-steps) in the window for its share to count.
    pub min_evidence: u64,
    /// How near (m, between the position boxes) another source's road user must be for a
    /// set that meets none to count as a conflict.
    pub near_m: f64,
    /// What happens to a suspect sender's tracks.
    pub policy: SuspectPolicy,
}

impl Default for SuspectSettings {
    fn default() -> Self {
        Self {
            window_s: 2.0,
            max_rejected_share: 0.05,
            max_conflict_share: 0.25,
            min_evidence: 10,
            near_m: 5.0,
            policy: SuspectPolicy::Apart,
        }
    }
}

/// Counts of evidence about one sender.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Evidence {
    /// Strips of its measurements that reached a track.
    pub strips: u64,
    /// Of those, rejected as inconsistent with the track.
    pub rejected_strips: u64,
    /// Its tracks at publication steps (object-steps).
    pub object_steps: u64,
    /// Of those, with another source's track (or the ego's own) near.
    pub contested: u64,
    /// Of those, meeting none of those near sets.
    pub conflicts: u64,
    /// Its objects with a measurement time other than zero.
    pub timed_objects: u64,
    /// Of those, measured after their message was generated, as the sign applied reads them
    /// (impossible: the sign declared is wrong, or the sender mixes signs).
    pub future_objects: u64,
}

impl Evidence {
    fn add(&mut self, other: &Evidence) {
        self.strips += other.strips;
        self.rejected_strips += other.rejected_strips;
        self.object_steps += other.object_steps;
        self.contested += other.contested;
        self.conflicts += other.conflicts;
        self.timed_objects += other.timed_objects;
        self.future_objects += other.future_objects;
    }

    /// The share of rejected strips, if there are enough strips to tell.
    fn rejected_share(&self, min: u64) -> Option<f64> {
        (self.strips >= min.max(1)).then(|| self.rejected_strips as f64 / self.strips as f64)
    }

    /// The share of timed objects measured after generation, if there are enough to tell.
    fn future_share(&self, min: u64) -> Option<f64> {
        (self.timed_objects >= min.max(1))
            .then(|| self.future_objects as f64 / self.timed_objects as f64)
    }

    /// The share of contested object-steps in conflict, if there are enough to tell.
    fn conflict_share(&self, min: u64) -> Option<f64> {
        (self.contested >= min.max(1)).then(|| self.conflicts as f64 / self.contested as f64)
    }
}

/// A convention decided from a sender's data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConventionDecision {
    /// The reading chosen (its configuration name).
    pub reading: &'static str,
    /// Receive time (TimestampIts ms) it was decided.
    pub decided_its_ms: f64,
    /// The reported value that decided it.
    pub evidence_ms: i16,
    /// Later values the reading makes impossible (a sender that mixes signs), counted.
    pub contradicted: u64,
}

/// The trial of a CPM v1 sender's readings, as the summary and `v2xgw status` show it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadingsReport {
    /// Each field's readings left, allowed and failed.
    pub fields: BTreeMap<&'static str, FieldReport>,
    /// Receive time (TimestampIts ms) each field decided by the data was decided.
    pub decided_its_ms: BTreeMap<&'static str, f64>,
    /// The fields whose sets still cover more than one reading.
    pub pending: Vec<&'static str>,
    /// Reports no combination of readings explains (a bias, or bounds too tight).
    pub unexplained_reports: u64,
}

/// One sender as the summary and `v2xgw status` show it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SenderReport {
    /// The sign of its measurement times, once decided from its data (`auto`).
    pub measurement_time: Option<ConventionDecision>,
    /// Its CPM v1 readings, once it sent a CPM v1 object.
    pub readings: Option<ReadingsReport>,
    /// Whether it is suspect now.
    pub suspect: bool,
    /// Receive time (TimestampIts ms) it last became suspect, if ever.
    pub suspect_since_its_ms: Option<f64>,
    /// How often it became suspect.
    pub times_suspected: u64,
    /// The evidence in the current window.
    pub window: Evidence,
    /// All evidence since it was first heard.
    pub total: Evidence,
}

#[derive(Debug, Clone, Default)]
struct Health {
    /// (receive time ms, evidence) in time order.
    window: VecDeque<(f64, Evidence)>,
    total: Evidence,
    suspect: bool,
    suspect_since_ms: Option<f64>,
    times_suspected: u64,
    warned_ms: Option<f64>,
    measurement_time: Option<(MeasurementTimeSign, ConventionDecision)>,
    readings: Option<Trial>,
    /// Receive time of its latest evidence or measurement time, ms.
    heard_ms: f64,
}

/// The trial of a CPM v1 sender's readings under the configuration that set it up.
#[derive(Debug, Clone)]
struct Trial {
    readings: SenderReadings,
    rsu: bool,
    trial: ConventionTrial,
    decided_its_ms: BTreeMap<&'static str, f64>,
    /// Receive time of the latest message whose objects were tested, ms.
    tested_ms: Option<f64>,
}

impl Trial {
    fn report(&self) -> ReadingsReport {
        ReadingsReport {
            fields: self.trial.report(),
            decided_its_ms: self.decided_its_ms.clone(),
            pending: self.trial.candidates().pending(),
            unexplained_reports: self.trial.unexplained(),
        }
    }
}

impl Health {
    fn windowed(&self) -> Evidence {
        let mut sum = Evidence::default();
        for (_, e) in &self.window {
            sum.add(e);
        }
        sum
    }
}

/// The evidence about every sender, and the suspects.
#[derive(Debug, Clone, Default)]
pub struct Senders {
    settings: SuspectSettings,
    health: BTreeMap<u32, Health>,
}

impl Senders {
    /// Watching with `settings`.
    pub fn new(settings: SuspectSettings) -> Self {
        Self {
            settings,
            health: BTreeMap::new(),
        }
    }

    /// The settings.
    pub fn settings(&self) -> &SuspectSettings {
        &self.settings
    }

    /// New settings (a reloaded configuration); the evidence stays.
    pub fn set_settings(&mut self, settings: SuspectSettings) {
        self.settings = settings;
    }

    /// The entry of `station_id`, heard at `now_ms` (made if there is room for it).
    fn heard(&mut self, station_id: u32, now_ms: f64) -> Option<&mut Health> {
        if self.health.len() >= MAX_SENDERS && !self.health.contains_key(&station_id) {
            return None;
        }
        let health = self.health.entry(station_id).or_default();
        health.heard_ms = health.heard_ms.max(now_ms);
        Some(health)
    }

    /// Records evidence about `station_id` at receive time `now_ms`.
    pub fn record(&mut self, station_id: u32, now_ms: f64, evidence: Evidence) {
        let Some(health) = self.heard(station_id, now_ms) else {
            return;
        };
        health.total.add(&evidence);
        health.window.push_back((now_ms, evidence));
    }

    /// The measurement-time sign of `station_id`, whose sign is `auto`, for an object reporting
    /// `reported_ms` at receive time `now_ms`: the sign decided by its first nonzero time
    /// (deciding it now, logged once, if this is that time), or the literal reading while
    /// every time was zero (where both readings agree).
    pub fn measurement_time(
        &mut self,
        station_id: u32,
        reported_ms: i16,
        now_ms: f64,
    ) -> MeasurementTimeSign {
        let possible = MeasurementTimeSign::of_nonzero(reported_ms);
        let Some(health) = self.heard(station_id, now_ms) else {
            // Beyond the table: decided per object, which the sign itself settles.
            return possible.unwrap_or_default();
        };
        match (&mut health.measurement_time, possible) {
            (Some((sign, decision)), possible) => {
                if possible.is_some_and(|p| p != *sign) {
                    decision.contradicted += 1;
                }
                *sign
            }
            (None, Some(sign)) => {
                info!(
                    station_id,
                    reading = sign.name(),
                    reported_ms,
                    "measurement-time sign decided: read the other way, this object would have \
                     been measured after its message was generated"
                );
                health.measurement_time = Some((
                    sign,
                    ConventionDecision {
                        reading: sign.name(),
                        decided_its_ms: now_ms,
                        evidence_ms: reported_ms,
                        contradicted: 0,
                    },
                ));
                sign
            }
            (None, None) => MeasurementTimeSign::default(),
        }
    }

    /// The readings still possible for CPM v1 sender `station_id`, read as `readings` says,
    /// heard at `now_ms`; its trial starts (or starts over, the configuration changed) here.
    pub fn candidates(
        &mut self,
        station_id: u32,
        readings: &SenderReadings,
        rsu: bool,
        now_ms: f64,
    ) -> CpmCandidates {
        let Some(health) = self.heard(station_id, now_ms) else {
            // Beyond the table: every reading, untried.
            return CpmCandidates::of(readings, rsu);
        };
        let trial = match &mut health.readings {
            Some(trial) if trial.readings == *readings && trial.rsu == rsu => trial,
            slot => slot.insert(Trial {
                readings: *readings,
                rsu,
                trial: ConventionTrial::new(readings, rsu),
                decided_its_ms: BTreeMap::new(),
                tested_ms: None,
            }),
        };
        trial.trial.candidates()
    }

    /// The trial of `station_id`'s readings, once it sent a CPM v1 object.
    fn trial_mut(&mut self, station_id: u32) -> Option<&mut Trial> {
        self.health
            .get_mut(&station_id)
            .and_then(|h| h.readings.as_mut())
    }

    /// Whether the objects of `station_id`'s message received at `now_ms` are to be tested:
    /// one message in every [`TEST_EVERY_MS`] (each test predicts every track near), and only
    /// while some field is pending.
    pub fn test_due(&mut self, station_id: u32, now_ms: f64) -> bool {
        let Some(trial) = self.trial_mut(station_id) else {
            return false;
        };
        let due = !trial.trial.candidates().decided()
            && trial
                .tested_ms
                .is_none_or(|t| now_ms - t >= TEST_EVERY_MS || now_ms < t);
        if due {
            trial.tested_ms = Some(now_ms);
        }
        due
    }

    /// Counts one report's tests of `station_id`'s readings (see
    /// [`ConventionTrial::record`]) at `now_ms`, logging each field decided.
    pub fn record_tests(
        &mut self,
        station_id: u32,
        results: &[(CpmConventions, bool)],
        now_ms: f64,
    ) {
        let Some(trial) = self.trial_mut(station_id) else {
            return;
        };
        for news in trial.trial.record(results) {
            log_news(station_id, &news);
            if news.reading.is_some() {
                trial.decided_its_ms.insert(news.field, now_ms);
            }
        }
    }

    /// The readings of `station_id`'s CPM v1 fields still possible, once it sent a CPM v1
    /// object.
    pub fn candidates_of(&self, station_id: u32) -> Option<CpmCandidates> {
        self.health
            .get(&station_id)
            .and_then(|h| h.readings.as_ref())
            .map(|t| t.trial.candidates())
    }

    /// Whether `station_id` is suspect.
    pub fn is_suspect(&self, station_id: u32) -> bool {
        self.health.get(&station_id).is_some_and(|h| h.suspect)
    }

    /// Forgets senders not heard for five minutes, drops evidence older than the window at
    /// `now_ms`, decides who is suspect (at most one
    /// new suspect each time: the one furthest past its thresholds, whereupon the others'
    /// conflicts so far are forgotten), and logs each change (and, at most every ten seconds,
    /// that a sender is still suspect).
    pub fn review(&mut self, now_ms: f64) {
        let s = self.settings;
        self.health
            .retain(|_, health| now_ms - health.heard_ms < FORGET_AFTER_MS);
        // At most one new suspect per review, the one furthest past its threshold: while a
        // faulty sender goes unflagged, the senders it contradicts gather conflicts too.
        let mut worst: Option<(u32, f64)> = None;
        for (station_id, health) in &mut self.health {
            while health
                .window
                .front()
                .is_some_and(|(t, _)| *t < now_ms - 1000.0 * s.window_s)
            {
                health.window.pop_front();
            }
            let e = health.windowed();
            // Objects measured in the future count as rejected strips do.
            let rejected = [
                e.rejected_share(s.min_evidence),
                e.future_share(s.min_evidence),
            ]
            .into_iter()
            .flatten()
            .reduce(f64::max);
            let conflicts = e.conflict_share(s.min_evidence);
            // How far past the thresholds (above 1: over one of them).
            let excess = (rejected.unwrap_or(0.0) / s.max_rejected_share)
                .max(conflicts.unwrap_or(0.0) / s.max_conflict_share);
            let under = rejected.is_none_or(|r| r < 0.5 * s.max_rejected_share)
                && conflicts.is_none_or(|c| c < 0.5 * s.max_conflict_share);
            if !health.suspect && excess > 1.0 && worst.is_none_or(|(_, w)| excess > w) {
                worst = Some((*station_id, excess));
            } else if health.suspect && under {
                health.suspect = false;
                health.warned_ms = None;
                info!(
                    station_id,
                    rejected_strips = e.rejected_strips,
                    strips = e.strips,
                    conflicts = e.conflicts,
                    contested = e.contested,
                    "sender no longer suspect"
                );
            }
        }
        if let Some((suspect_id, _)) = worst {
            for (station_id, health) in &mut self.health {
                if *station_id == suspect_id {
                    health.suspect = true;
                    health.suspect_since_ms = Some(now_ms);
                    health.times_suspected += 1;
                } else if !health.suspect {
                    // Their conflicts so far may be the new suspect's doing: start over.
                    for (_, e) in &mut health.window {
                        e.contested = 0;
                        e.conflicts = 0;
                    }
                }
            }
        }
        for (station_id, health) in &mut self.health {
            if health.suspect && health.warned_ms.is_none_or(|t| now_ms - t >= WARN_EVERY_MS) {
                health.warned_ms = Some(now_ms);
                let e = health.windowed();
                warn!(
                    station_id,
                    rejected_strips = e.rejected_strips,
                    strips = e.strips,
                    conflicts = e.conflicts,
                    contested = e.contested,
                    future_objects = e.future_objects,
                    timed_objects = e.timed_objects,
                    window_s = s.window_s,
                    policy = s.policy.name(),
                    "suspect sender: its sets contradict its own tracks or the other sources \
                     (a CPM convention other than the one declared, or a bias beyond its bounds)"
                );
            }
        }
    }

    /// Every sender heard, by station id.
    pub fn report(&self) -> BTreeMap<u32, SenderReport> {
        self.health
            .iter()
            .map(|(id, h)| {
                (
                    *id,
                    SenderReport {
                        measurement_time: h.measurement_time.map(|(_, d)| d),
                        readings: h.readings.as_ref().map(Trial::report),
                        suspect: h.suspect,
                        suspect_since_its_ms: h.suspect_since_ms,
                        times_suspected: h.times_suspected,
                        window: h.windowed(),
                        total: h.total,
                    },
                )
            })
            .collect()
    }
}

/// Logs a field decided, or found to fit no reading, for `station_id`.
fn log_news(station_id: u32, news: &TrialNews) {
    let ruled_out = news.ruled_out.join(",");
    match news.reading {
        Some(reading) => info!(
            station_id,
            field = news.field,
            reading,
            ruled_out,
            "CPM convention decided: the sender's data contradict every other reading"
        ),
        None => warn!(
            station_id,
            field = news.field,
            ruled_out,
            "no CPM convention fits the sender's data: every reading is kept"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strips(strips: u64, rejected_strips: u64) -> Evidence {
        Evidence {
            strips,
            rejected_strips,
            ..Evidence::default()
        }
    }

    fn objects(contested: u64, conflicts: u64) -> Evidence {
        Evidence {
            object_steps: contested,
            contested,
            conflicts,
            ..Evidence::default()
        }
    }

    #[test]
    fn objects_measured_after_their_message_count_as_rejected_strips() {
        let mut senders = Senders::new(SuspectSettings::default());
        let timed = |future| Evidence {
            timed_objects: 1,
            future_objects: u64::from(future),
            ..Evidence::default()
        };
        // One in 25 (4 %): under the 5 % threshold.
        for i in 0..25 {
            senders.record(3, f64::from(i), timed(i == 0));
        }
        senders.review(30.0);
        assert!(!senders.is_suspect(3));
        senders.record(3, 40.0, timed(true));
        senders.review(40.0);
        assert!(senders.is_suspect(3), "2 of 26");
        assert_eq!(senders.report()[&3].window.future_objects, 2);
    }

    #[test]
    fn a_sender_is_suspect_past_a_threshold_and_cleared_below_half_of_it() {
        let mut senders = Senders::new(SuspectSettings::default());
        // 5 contested object-steps a step, 3 of them in conflict: suspect once 10 are in the
        // window.
        senders.record(7, 0.0, objects(5, 3));
        senders.review(0.0);
        assert!(!senders.is_suspect(7), "too little evidence to tell");
        senders.record(7, 100.0, objects(5, 3));
        senders.review(100.0);
        assert!(senders.is_suspect(7));
        assert_eq!(senders.report()[&7].suspect_since_its_ms, Some(100.0));
        // Conflicts at 20 % (below the threshold, above half of it): still suspect.
        for step in 2..40 {
            let t = 100.0 * f64::from(step);
            senders.record(7, t, objects(10, 2));
            senders.review(t);
        }
        assert!(senders.is_suspect(7), "no flapping between 12.5 % and 25 %");
        for step in 40..70 {
            let t = 100.0 * f64::from(step);
            senders.record(7, t, objects(10, 1));
            senders.review(t);
        }
        assert!(!senders.is_suspect(7));
        assert_eq!(senders.report()[&7].times_suspected, 1);
        assert_eq!(senders.report()[&7].total.object_steps, 10 + 380 + 300);
    }

    #[test]
    fn rejected_strips_beyond_their_share_make_a_sender_suspect() {
        let mut senders = Senders::new(SuspectSettings::default());
        senders.record(9, 0.0, strips(60, 2));
        senders.review(0.0);
        assert!(!senders.is_suspect(9), "3 % rejected");
        senders.record(9, 100.0, strips(60, 6));
        senders.review(100.0);
        assert!(senders.is_suspect(9), "8 of 120 rejected");
        assert!(!senders.is_suspect(10), "never heard of");
    }

    #[test]
    fn the_first_nonzero_measurement_time_decides_its_sender_s_sign() {
        let mut senders = Senders::default();
        let literal = MeasurementTimeSign::MeasuredMinusGenerated;
        let reverse = MeasurementTimeSign::GeneratedMinusMeasured;
        assert_eq!(senders.measurement_time(4, 0, 0.0), literal);
        assert_eq!(senders.report()[&4].measurement_time, None);
        assert_eq!(senders.measurement_time(4, 19, 100.0), reverse);
        assert_eq!(senders.measurement_time(4, 0, 200.0), reverse);
        assert_eq!(senders.measurement_time(4, -5, 300.0), reverse);
        let decision = senders.report()[&4].measurement_time.unwrap();
        assert_eq!(
            (
                decision.reading,
                decision.decided_its_ms,
                decision.evidence_ms
            ),
            ("generated_minus_measured", 100.0, 19)
        );
        assert_eq!(decision.contradicted, 1);
        assert_eq!(senders.measurement_time(8, -80, 0.0), literal);
    }

    #[test]
    fn a_sender_not_heard_for_five_minutes_is_forgotten() {
        let mut senders = Senders::default();
        senders.record(3, 0.0, objects(20, 20));
        senders.review(100.0);
        assert!(senders.is_suspect(3));
        senders.review(299_000.0);
        assert!(senders.report().contains_key(&3));
        senders.review(300_000.0);
        assert!(!senders.report().contains_key(&3) && !senders.is_suspect(3));
    }

    #[test]
    fn old_evidence_leaves_the_window() {
        let mut senders = Senders::new(SuspectSettings::default());
        senders.record(3, 0.0, objects(20, 20));
        senders.review(3000.0);
        assert!(
            !senders.is_suspect(3),
            "the conflicts are 3 s old, the window 2 s"
        );
        assert_eq!(senders.report()[&3].window, Evidence::default());
    }
}
