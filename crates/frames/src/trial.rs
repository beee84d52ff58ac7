//! `auto`: deciding from a sender's CPM v1 objects how it writes the fields that
//! implementations write differently ([`crate::convention`]).
//!
//! Until a field is decided, every reading still possible is applied at once: an object is
//! read under every combination of them ([`crate::read_object`]) and measured by their hull,
//! so the sets hold the truth whichever combination the sender follows. Each report is then
//! tested under every combination; a reading fails a report when every combination with it
//! fails, which the sender's true combination never does while the bounds hold. A reading is
//! ruled out after [`RULED_OUT_AFTER`] failed reports, and the field is decided when one
//! reading is left. Tests compare what the readings make of the same report, so readings a
//! sender's data cannot tell apart (an RSU's, a sender standing still, an object straight
//! ahead) stay together exactly where they give the same sets.
//!
//! - Course ([`self_test`]): a vehicle moving faster than [`COURSE_MIN_SPEED_MPS`] heads where
//!   it goes, within [`SLIP_RAD`] (the estimator's motion model assumes as much: a heading
//!   that misses the course breaks the track as surely). This tells yaw readings apart, and
//!   velocity readings where they turn the course.
//! - Shape ([`self_test`]): a vehicle is longer than it is wide (where it is at least
//!   [`VEHICLE_MIN_LENGTH_M`] long under the other reading).
//! - Other sources (the pipeline's): a combination whose set meets none of the other
//!   sources' road users of the class near it, where another combination meets one, fails.
//!   This tells velocity readings apart on the objects others see too (a parked car read as
//!   moving at the sender's speed), and is the only test of the reference point: nothing in a
//!   sender's own data tells a front point labelled `mid` from a centre.
//!
//! `unknown` holds every set `trust` gives, so no test can rule it out and none can confirm
//! `trust`: a reference point left `auto` is measured as some point of the box (`unknown`)
//! from the start, and the trial only says whether `trust` was contradicted. Declare `trust`
//! for senders known to label their points right.
//!
//! An RSU reports in east/north axes and stands still: its three velocity readings are the
//! same, as are the counter-clockwise yaws from its x axis and from east, so its trial starts
//! with one of each.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::marker::PhantomData;

use crate::strip::Observation;

use serde::Serialize;
use v2xgw_estimator::HeadingInterval;
use v2xgw_its::Named;

use crate::convention::{
    CpmConventions, DimensionOrder, MeasurementTimeSign, Reading, ReferencePointPolicy,
    SenderReadings, VelocityConvention, YawConvention,
};

/// Failed tests that rule a reading out.
pub const RULED_OUT_AFTER: u32 = 3;
/// Least speed (the lower bound, m/s) at which a vehicle's heading is tested against its
/// course.
pub const COURSE_MIN_SPEED_MPS: f64 = 3.0;
/// Largest angle between a moving vehicle's heading and its course, rad (15 deg).
pub const SLIP_RAD: f64 = 15.0 * PI / 180.0;
/// Least length (m) a vehicle's box has: a reading that makes a vehicle wider than long fails
/// only where the other reading's length, its width here, reaches it (a stack reporting the
/// visible part of a car seen from behind may report it shorter than wide).
pub const VEHICLE_MIN_LENGTH_M: f64 = 2.5;
/// A set of readings of one field (a subset of `T::ALL`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadingSet<T> {
    mask: u8,
    kind: PhantomData<T>,
}

impl<T: Named> ReadingSet<T> {
    /// Every reading of the field.
    pub fn all() -> Self {
        Self::from_mask((1u8 << T::ALL.len()) - 1)
    }

    /// The reading declared, or every reading for `auto`.
    pub fn of(reading: Reading<T>) -> Self {
        match reading {
            Reading::Declared(value) => Self::from_mask(Self::bit(value)),
            Reading::Auto => Self::all(),
        }
    }

    fn from_mask(mask: u8) -> Self {
        Self {
            mask,
            kind: PhantomData,
        }
    }

    fn bit(value: T) -> u8 {
        T::ALL
            .iter()
            .position(|v| *v == value)
            .map_or(0, |i| 1 << i)
    }

    /// Whether `value` is in the set.
    pub fn contains(self, value: T) -> bool {
        self.mask & Self::bit(value) != 0
    }

    /// The set less `value`.
    pub fn without(self, value: T) -> Self {
        Self::from_mask(self.mask & !Self::bit(value))
    }

    /// The readings in the set, in declaration order.
    pub fn iter(self) -> impl Iterator<Item = T> {
        T::ALL
            .iter()
            .enumerate()
            .filter(move |(i, _)| self.mask & (1 << i) != 0)
            .map(|(_, v)| *v)
    }

    /// How many readings are in the set.
    pub fn len(self) -> usize {
        self.mask.count_ones() as usize
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.mask == 0
    }

    /// The one reading, if the set holds exactly one.
    pub fn only(self) -> Option<T> {
        (self.len() == 1).then(|| self.iter().next()).flatten()
    }

    /// The names of its readings.
    pub fn names(self) -> Vec<&'static str> {
        self.iter().map(|v| v.name()).collect()
    }
}

/// The readings of a sender's CPM v1 fields still possible.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpmCandidates {
    /// `xSpeed`/`ySpeed`.
    pub velocity: ReadingSet<VelocityConvention>,
    /// `planarObjectDimension1`/`2`.
    pub dimensions: ReadingSet<DimensionOrder>,
    /// `yawAngle`.
    pub yaw: ReadingSet<YawConvention>,
    /// `objectRefPoint`.
    pub reference_point: ReadingSet<ReferencePointPolicy>,
}

impl CpmCandidates {
    /// The readings `readings` allows (the measurement time aside), for an RSU or a vehicle.
    pub fn of(readings: &SenderReadings, rsu: bool) -> Self {
        let mut candidates = CpmCandidates {
            velocity: ReadingSet::of(readings.velocity),
            dimensions: ReadingSet::of(readings.dimensions),
            yaw: ReadingSet::of(readings.yaw),
            reference_point: ReadingSet::of(readings.reference_point),
        };
        if rsu {
            // The same sets under each: keep one (see the module documentation).
            if let Reading::Auto = readings.velocity {
                candidates.velocity =
                    ReadingSet::of(Reading::Declared(VelocityConvention::Relative));
            }
            if let Reading::Auto = readings.yaw {
                candidates.yaw = candidates.yaw.without(YawConvention::EastCounterClockwise);
            }
        }
        candidates
    }

    /// Every combination of the candidates, each with the measurement-time sign `time`.
    pub fn combinations(&self, time: MeasurementTimeSign) -> Vec<CpmConventions> {
        let mut all = Vec::new();
        for velocity in self.velocity.iter() {
            for dimensions in self.dimensions.iter() {
                for yaw in self.yaw.iter() {
                    for reference_point in self.reference_point.iter() {
                        all.push(CpmConventions {
                            velocity,
                            dimensions,
                            measurement_time: time,
                            yaw,
                            reference_point,
                        });
                    }
                }
            }
        }
        all
    }

    /// The readings each field is measured under, by configuration name: those left, but
    /// only `unknown` for a reference point where it is left (it holds `trust`'s sets).
    pub fn applied(&self) -> BTreeMap<&'static str, Vec<&'static str>> {
        let reference_point = if self.reference_point.contains(ReferencePointPolicy::Unknown) {
            vec![ReferencePointPolicy::Unknown.name()]
        } else {
            self.reference_point.names()
        };
        BTreeMap::from([
            ("velocity", self.velocity.names()),
            ("dimensions", self.dimensions.names()),
            ("yaw", self.yaw.names()),
            ("reference_point", reference_point),
        ])
    }

    /// The candidates to measure by: these, but only `unknown` for a reference point with
    /// both policies left once no field is pending (testing `trust` further could only rule
    /// it out, which leaves the sets as they are).
    pub fn to_measure(&self) -> CpmCandidates {
        if self.decided() && self.reference_point.contains(ReferencePointPolicy::Unknown) {
            CpmCandidates {
                reference_point: ReadingSet::of(Reading::Declared(ReferencePointPolicy::Unknown)),
                ..*self
            }
        } else {
            *self
        }
    }

    /// Whether no field is pending.
    pub fn decided(&self) -> bool {
        self.pending().is_empty()
    }

    /// The names of the fields whose sets are still wider than one reading's because more
    /// than one is left. The reference point is never among them: with `trust` and
    /// `unknown` both left the position is measured as some point of the box, which is what
    /// `unknown` alone gives, and no data can confirm `trust` (it can only rule it out).
    pub fn pending(&self) -> Vec<&'static str> {
        [
            ("velocity", self.velocity.len()),
            ("dimensions", self.dimensions.len()),
            ("yaw", self.yaw.len()),
        ]
        .into_iter()
        .filter(|(_, n)| *n > 1)
        .map(|(name, _)| name)
        .collect()
    }
}

/// One field's trial: the readings allowed and the failed tests of each.
#[derive(Debug, Clone)]
struct FieldTrial<T> {
    /// The field's configuration name.
    name: &'static str,
    /// The field's reading in a combination.
    of: fn(&CpmConventions) -> T,
    allowed: ReadingSet<T>,
    failures: [u32; 4],
}

impl<T: Named> FieldTrial<T> {
    fn new(name: &'static str, of: fn(&CpmConventions) -> T, allowed: ReadingSet<T>) -> Self {
        Self {
            name,
            of,
            allowed,
            failures: [0; 4],
        }
    }

    fn index(value: T) -> usize {
        T::ALL.iter().position(|v| *v == value).unwrap_or(0)
    }

    /// The allowed readings that failed often enough to be ruled out.
    fn ruled_out(&self) -> ReadingSet<T> {
        self.allowed
            .iter()
            .filter(|v| self.failures[Self::index(*v)] < RULED_OUT_AFTER)
            .fold(self.allowed, ReadingSet::without)
    }

    /// Whether the data ruled out every allowed reading.
    fn none_fits(&self) -> bool {
        !self.allowed.is_empty() && self.ruled_out() == self.allowed
    }

    /// Whether the field is no longer tried: one reading left, or none fits.
    fn settled(&self) -> bool {
        self.allowed.len() - self.ruled_out().len() <= 1
    }

    /// The readings not ruled out, or every allowed one if all are (the data fit none).
    fn remaining(&self) -> ReadingSet<T> {
        if self.none_fits() {
            self.allowed
        } else {
            self.ruled_out()
                .iter()
                .fold(self.allowed, ReadingSet::without)
        }
    }

    /// Counts the readings left that fail `results` (every combination with them fails);
    /// the field's news.
    fn test(&mut self, results: &[(CpmConventions, bool)]) -> Vec<TrialNews> {
        let failing: Vec<T> = self
            .remaining()
            .iter()
            .filter(|value| {
                let mut with = results
                    .iter()
                    .filter(|(c, _)| (self.of)(c) == *value)
                    .peekable();
                with.peek().is_some() && with.all(|(_, failed)| *failed)
            })
            .collect();
        failing.into_iter().filter_map(|v| self.fail(v)).collect()
    }

    /// Counts a failed test of `value`; the field's news, if this decides it or shows no
    /// reading fits.
    fn fail(&mut self, value: T) -> Option<TrialNews> {
        if self.settled() || !self.allowed.contains(value) {
            return None;
        }
        self.failures[Self::index(value)] += 1;
        if !self.settled() {
            return None;
        }
        let reading = if self.none_fits() {
            None
        } else {
            self.remaining().only().map(|v| v.name())
        };
        Some(TrialNews {
            field: self.name,
            reading,
            ruled_out: self.ruled_out().names(),
        })
    }

    fn report(&self) -> (&'static str, FieldReport) {
        let report = FieldReport {
            remaining: self.remaining().names(),
            allowed: self.allowed.names(),
            failures: self
                .allowed
                .iter()
                .map(|v| (v.name(), self.failures[Self::index(v)]))
                .collect(),
            none_fits: self.none_fits(),
        };
        (self.name, report)
    }
}

/// A field decided (or found to fit no reading) by a sender's data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialNews {
    /// The field's configuration name.
    pub field: &'static str,
    /// The reading chosen; `None` when the data ruled out every one (all are kept then).
    pub reading: Option<&'static str>,
    /// The readings ruled out.
    pub ruled_out: Vec<&'static str>,
}

/// One field of a sender's trial, as `v2xgw status` and the summary show it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldReport {
    /// The readings still applied.
    pub remaining: Vec<&'static str>,
    /// The readings the configuration allows.
    pub allowed: Vec<&'static str>,
    /// Failed tests per allowed reading.
    pub failures: BTreeMap<&'static str, u32>,
    /// Whether the data ruled out every reading.
    pub none_fits: bool,
}

/// The trial of one CPM v1 sender's readings.
#[derive(Debug, Clone)]
pub struct ConventionTrial {
    velocity: FieldTrial<VelocityConvention>,
    dimensions: FieldTrial<DimensionOrder>,
    yaw: FieldTrial<YawConvention>,
    reference_point: FieldTrial<ReferencePointPolicy>,
    unexplained: u64,
}

impl ConventionTrial {
    /// A trial of the readings `readings` allows, for an RSU or a vehicle.
    pub fn new(readings: &SenderReadings, rsu: bool) -> Self {
        let candidates = CpmCandidates::of(readings, rsu);
        Self {
            velocity: FieldTrial::new("velocity", |c| c.velocity, candidates.velocity),
            dimensions: FieldTrial::new("dimensions", |c| c.dimensions, candidates.dimensions),
            yaw: FieldTrial::new("yaw", |c| c.yaw, candidates.yaw),
            reference_point: FieldTrial::new(
                "reference_point",
                |c| c.reference_point,
                candidates.reference_point,
            ),
            unexplained: 0,
        }
    }

    /// The readings still applied.
    pub fn candidates(&self) -> CpmCandidates {
        CpmCandidates {
            velocity: self.velocity.remaining(),
            dimensions: self.dimensions.remaining(),
            yaw: self.yaw.remaining(),
            reference_point: self.reference_point.remaining(),
        }
    }

    /// Reports that failed under every combination of readings.
    pub fn unexplained(&self) -> u64 {
        self.unexplained
    }

    /// Each field's state, by configuration name.
    pub fn report(&self) -> BTreeMap<&'static str, FieldReport> {
        BTreeMap::from([
            self.velocity.report(),
            self.dimensions.report(),
            self.yaw.report(),
            self.reference_point.report(),
        ])
    }

    /// Counts one report's tests: `results` holds every combination of the candidates
    /// (as [`CpmCandidates::combinations`] gives them) and whether it failed. A reading fails
    /// when every combination with it does. The fields this decides.
    /// A report that fails under every combination tells nothing about the readings (the
    /// sender, or its bounds, is wrong whichever it follows): it is only counted.
    pub fn record(&mut self, results: &[(CpmConventions, bool)]) -> Vec<TrialNews> {
        if !results.is_empty() && results.iter().all(|(_, failed)| *failed) {
            self.unexplained += 1;
            return Vec::new();
        }
        [
            self.velocity.test(results),
            self.dimensions.test(results),
            self.yaw.test(results),
            self.reference_point.test(results),
        ]
        .concat()
    }
}

/// An object read under one combination of readings.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadAs {
    /// The combination.
    pub conventions: CpmConventions,
    /// The object's observation under it.
    pub observation: Observation,
    /// Its course (direction of motion, ENU) under it, if it moves faster than
    /// [`COURSE_MIN_SPEED_MPS`] whatever the errors.
    pub course: Option<HeadingInterval>,
}

/// The tests on a sender's own report (see the module documentation) under each reading of
/// it: whether each combination fails. A `vehicle` only; anything else passes.
pub fn self_test(readings: &[ReadAs], vehicle: bool) -> Vec<(CpmConventions, bool)> {
    readings
        .iter()
        .map(|read| {
            let o = &read.observation;
            let heads_off_course = read.course.is_some_and(|course| {
                let heading = o.heading;
                HeadingInterval::clamped(heading.theta(), heading.half_width() + SLIP_RAD)
                    .intersect(&course)
                    .is_none()
            });
            let width = o.footprint.width;
            let wider_than_long =
                width.lo_m > o.footprint.length.hi_m && width.lo_m >= VEHICLE_MIN_LENGTH_M;
            (
                read.conventions,
                vehicle && (heads_off_course || wider_than_long),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn results(
        trial: &ConventionTrial,
        fails: impl Fn(&CpmConventions) -> bool,
    ) -> Vec<(CpmConventions, bool)> {
        trial
            .candidates()
            .combinations(MeasurementTimeSign::default())
            .into_iter()
            .map(|c| (c, fails(&c)))
            .collect()
    }

    #[test]
    fn a_reading_is_ruled_out_when_every_combination_with_it_fails_often_enough() {
        let mut trial = ConventionTrial::new(&SenderReadings::default(), false);
        assert_eq!(
            trial.candidates().combinations(Default::default()).len(),
            36
        );
        assert_eq!(
            trial.candidates().pending(),
            ["velocity", "dimensions", "yaw"]
        );
        // Clockwise fails only together with width-first: no yaw reading fails.
        let one_combination = |c: &CpmConventions| {
            c.yaw == YawConvention::Clockwise && c.dimensions == DimensionOrder::WidthLength
        };
        for _ in 0..RULED_OUT_AFTER {
            let news = trial.record(&results(&trial, one_combination));
            assert!(news.is_empty());
        }
        assert_eq!(trial.candidates().yaw.len(), 3);
        // Width-first fails in every combination: ruled out after the third report.
        let width_first = |c: &CpmConventions| c.dimensions == DimensionOrder::WidthLength;
        for report in 1..=RULED_OUT_AFTER {
            let news = trial.record(&results(&trial, width_first));
            if report < RULED_OUT_AFTER {
                assert!(news.is_empty());
            } else {
                assert_eq!(
                    news,
                    [TrialNews {
                        field: "dimensions",
                        reading: Some("length_width"),
                        ruled_out: vec!["width_length"],
                    }]
                );
            }
        }
        assert_eq!(
            trial.candidates().dimensions.only(),
            Some(DimensionOrder::LengthWidth)
        );
        assert_eq!(trial.report()["dimensions"].remaining, ["length_width"]);
        assert_eq!(trial.report()["dimensions"].failures["width_length"], 3);
        assert_eq!(
            trial.candidates().combinations(Default::default()).len(),
            18
        );
    }

    #[test]
    fn data_that_fit_no_reading_keep_every_reading() {
        let mut trial = ConventionTrial::new(&SenderReadings::default(), false);
        // A report no combination explains rules nothing out.
        assert!(trial.record(&results(&trial, |_| true)).is_empty());
        assert_eq!(trial.unexplained(), 1);
        assert_eq!(trial.candidates().velocity.len(), 3);
        // Trust fails three reports, then unknown three others: neither is left.
        let mut news = Vec::new();
        for policy in [ReferencePointPolicy::Trust, ReferencePointPolicy::Unknown] {
            for _ in 0..RULED_OUT_AFTER {
                news.extend(trial.record(&results(&trial, |c| c.reference_point == policy)));
            }
        }
        assert_eq!(
            news,
            [TrialNews {
                field: "reference_point",
                reading: Some("unknown"),
                ruled_out: vec!["trust"],
            },]
        );
        // Decided, the field is no longer tried.
        assert_eq!(trial.candidates().reference_point.len(), 1);
        assert!(!trial.report()["reference_point"].none_fits);
    }

    #[test]
    fn declared_readings_are_not_tried_and_an_rsu_tries_only_readings_that_differ_for_it() {
        let readings = SenderReadings {
            velocity: Reading::Declared(VelocityConvention::GroundBody),
            ..Default::default()
        };
        let trial = ConventionTrial::new(&readings, false);
        assert_eq!(
            trial.candidates().velocity.only(),
            Some(VelocityConvention::GroundBody)
        );
        let rsu = CpmCandidates::of(&SenderReadings::default(), true);
        assert_eq!(rsu.velocity.len(), 1);
        assert_eq!(rsu.yaw.names(), ["counter_clockwise", "clockwise"]);
        assert_eq!(rsu.pending(), ["dimensions", "yaw"]);
        let declared = SenderReadings {
            velocity: Reading::Declared(VelocityConvention::Relative),
            dimensions: Reading::Declared(DimensionOrder::WidthLength),
            measurement_time: Reading::Auto,
            yaw: Reading::Declared(YawConvention::CounterClockwise),
            reference_point: Reading::Declared(ReferencePointPolicy::Trust),
        };
        assert!(CpmCandidates::of(&declared, false).decided());
        let settled = CpmCandidates {
            reference_point: ReadingSet::all(),
            ..CpmCandidates::of(&declared, false)
        };
        assert_eq!(settled.combinations(Default::default()).len(), 2);
        assert_eq!(
            settled.to_measure().combinations(Default::default()).len(),
            1
        );
        let undecided = CpmCandidates::of(&SenderReadings::default(), true);
        assert_eq!(undecided.to_measure(), undecided);
        let applied = CpmCandidates::of(&SenderReadings::default(), true).applied();
        assert_eq!(applied["reference_point"], ["unknown"]);
        assert_eq!(applied["yaw"], ["counter_clockwise", "clockwise"]);
        assert_eq!(
            CpmCandidates::of(&declared, false).applied()["reference_point"],
            ["trust"]
        );
    }
}
