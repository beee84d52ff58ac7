//! How a sender fills the CPM fields that public implementations write differently, so that
//! each sender's objects are read the way it meant them.
//!
//! The default of every field is the standards' literal reading (TR 103 562 for CPM v1; the
//! CDD for the measurement time of both versions). What implementations write instead, as
//! checked in their public sources (see `config/README.md`, `[cpm_conventions]`):
//!
//! | field | literal reading | other readings in the field |
//! |---|---|---|
//! | `xSpeed`/`ySpeed` (vehicle) | relative to the sender, body axes | ground velocity in body axes; ground velocity east/north |
//! | `planarObjectDimension1`/`2` | 1 width, 2 length | 1 length, 2 width |
//! | `timeOfMeasurement`, `measurementDeltaTime` | measured minus generated | generated minus measured |
//! | `objectRefPoint` | the named point of the box | front-bumper positions labelled `mid` |
//! | `yawAngle` | counter-clockwise from the frame's x axis | clockwise; counter-clockwise from east |
//!
//! Only CPM v1 objects are affected, except the measurement time, whose sign CPM v2 can get
//! wrong too. An RSU reports CPM v1 in east/north axes and stands still, so the velocity and
//! yaw readings that differ only for a moving, turning body frame coincide for it.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};
use v2xgw_its::StationType;

/// How a sender fills the CPM fields that implementations write differently.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CpmConventions {
    /// What a CPM v1 vehicle's `xSpeed`/`ySpeed` are.
    pub velocity: VelocityConvention,
    /// Which of `planarObjectDimension1`/`2` is the length (CPM v1).
    pub dimensions: DimensionOrder,
    /// The sign of `timeOfMeasurement` (CPM v1) and `measurementDeltaTime` (CPM v2).
    pub measurement_time: MeasurementTimeSign,
    /// What `yawAngle` is measured from, and which way (CPM v1).
    pub yaw: YawConvention,
    /// Whether `objectRefPoint` is trusted (CPM v1).
    pub reference_point: ReferencePointPolicy,
}

v2xgw_its::named_enum! {
    /// What a CPM v1 vehicle sender's `xSpeed`/`ySpeed` are. The TR's reading, `relative`, is
    /// the velocity relative to the moving sender in its body axes (x forward, y left): the
    /// ground velocity adds the sender's own.
    #[derive(Default)]
    pub enum VelocityConvention {
        #[doc = "Relative to the sender, in its body axes (the TR)."] #[default]
        Relative = "relative",
        #[doc = "The ground velocity, in the sender's body axes."] GroundBody = "ground_body",
        #[doc = "The ground velocity, in east/north axes."] GroundEastNorth = "ground_east_north",
    }

    /// Which CPM v1 planar dimension is the object's length. The TR's reading: dimension 1
    /// lies across the yaw (the width), dimension 2 along it (the length).
    #[derive(Default)]
    pub enum DimensionOrder {
        #[doc = "Dimension 1 the width, 2 the length (the TR)."] #[default]
        WidthLength = "width_length",
        #[doc = "Dimension 1 the length, 2 the width."] LengthWidth = "length_width",
    }

    /// The sign of a perceived object's measurement time. The TR's and the CDD's reading:
    /// time of measurement minus the message's reference time, so an object measured before
    /// the message was generated has a negative value.
    #[derive(Default)]
    pub enum MeasurementTimeSign {
        #[doc = "Measured minus generated (the TR, the CDD)."] #[default]
        MeasuredMinusGenerated = "measured_minus_generated",
        #[doc = "Generated minus measured: positive when measured before."]
        GeneratedMinusMeasured = "generated_minus_measured",
    }

    /// What a CPM v1 `yawAngle` is measured from, and which way. The TR's reading:
    /// counter-clockwise from the reporting frame's x axis.
    #[derive(Default)]
    pub enum YawConvention {
        #[doc = "Counter-clockwise from the frame's x axis (the TR)."] #[default]
        CounterClockwise = "counter_clockwise",
        #[doc = "Clockwise from the frame's x axis."] Clockwise = "clockwise",
        #[doc = "Counter-clockwise from east, whatever the frame: a map yaw."]
        EastCounterClockwise = "east_counter_clockwise",
    }

    /// Whether a CPM v1 `objectRefPoint` is trusted. Untrusted, the reported position is some
    /// point of the box whatever the code says: the box centre is then anywhere within half
    /// the largest length and width of it, along the object's axes.
    #[derive(Default)]
    pub enum ReferencePointPolicy {
        #[doc = "The position is the named point of the box."] #[default] Trust = "trust",
        #[doc = "The position is some point of the box."] Unknown = "unknown",
    }
}

/// Some of a sender's conventions (a configuration table): each one given replaces the one
/// it applies over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConventionOverrides {
    /// See [`CpmConventions::velocity`].
    pub velocity: Option<VelocityConvention>,
    /// See [`CpmConventions::dimensions`].
    pub dimensions: Option<DimensionOrder>,
    /// See [`CpmConventions::measurement_time`]; `auto` to decide it from the data.
    pub measurement_time: Option<TimeSignReading>,
    /// See [`CpmConventions::yaw`].
    pub yaw: Option<YawConvention>,
    /// See [`CpmConventions::reference_point`].
    pub reference_point: Option<ReferencePointPolicy>,
}

impl ConventionOverrides {
    /// `base` with every convention given here replacing its own.
    pub fn over(&self, base: CpmConventions) -> CpmConventions {
        CpmConventions {
            velocity: self.velocity.unwrap_or(base.velocity),
            dimensions: self.dimensions.unwrap_or(base.dimensions),
            measurement_time: match self.measurement_time {
                Some(TimeSignReading::Declared(sign)) => sign,
                Some(TimeSignReading::Auto) | None => base.measurement_time,
            },
            yaw: self.yaw.unwrap_or(base.yaw),
            reference_point: self.reference_point.unwrap_or(base.reference_point),
        }
    }
}

/// The conventions of every sender: the literal readings, overridden for all senders, then
/// per station type, then per station id (each override replacing only what it gives).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SenderConventions {
    /// Over the literal readings, for every sender.
    pub default: ConventionOverrides,
    /// Over `default`, per station type.
    pub station_types: HashMap<StationType, ConventionOverrides>,
    /// Over its type's, per station id.
    pub stations: HashMap<u32, ConventionOverrides>,
}

impl SenderConventions {
    /// How station `station_id` of type `station_type` (a reserved code: as `Unknown`) is read.
    /// Its measurement-time sign is decided from its data unless some level declares it.
    pub fn for_sender(&self, station_id: u32, station_type: StationType) -> SenderReading {
        let levels = [
            Some(&self.default),
            self.station_types.get(&station_type.configured_as()),
            self.stations.get(&station_id),
        ];
        let mut reading = SenderReading {
            conventions: CpmConventions::default(),
            measurement_time: TimeSignReading::Auto,
        };
        for overrides in levels.into_iter().flatten() {
            reading.conventions = overrides.over(reading.conventions);
            if let Some(time) = overrides.measurement_time {
                reading.measurement_time = time;
            }
        }
        reading
    }
}

/// How one sender is read: its conventions, and whether the sign of its measurement times is
/// declared (then `conventions.measurement_time` is it) or to be decided from its data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SenderReading {
    /// The conventions (the measurement-time sign only where declared).
    pub conventions: CpmConventions,
    /// The measurement-time sign, declared or `Auto`.
    pub measurement_time: TimeSignReading,
}

/// The sign of a sender's measurement times as configured: declared, or decided from its data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeSignReading {
    /// As declared.
    Declared(MeasurementTimeSign),
    /// Decided by the sender's first measurement time that is not zero: no sensor measures
    /// after the message reporting the measurement is generated, so one of the two readings
    /// of that time is impossible (see [`MeasurementTimeSign::of_nonzero`]).
    Auto,
}

impl TimeSignReading {
    /// The configuration value of [`TimeSignReading::Auto`].
    pub const AUTO: &'static str = "auto";

    /// Every configuration value: the signs' names, then `auto`.
    pub const NAMES: [&'static str; MeasurementTimeSign::ALL.len() + 1] = {
        let mut names = [Self::AUTO; MeasurementTimeSign::ALL.len() + 1];
        let mut i = 0;
        while i < MeasurementTimeSign::ALL.len() {
            names[i] = MeasurementTimeSign::ALL[i].name();
            i += 1;
        }
        names
    };

    /// Its configuration value.
    pub fn name(self) -> &'static str {
        match self {
            TimeSignReading::Declared(sign) => sign.name(),
            TimeSignReading::Auto => Self::AUTO,
        }
    }
}

impl Serialize for TimeSignReading {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for TimeSignReading {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        if name == Self::AUTO {
            return Ok(TimeSignReading::Auto);
        }
        MeasurementTimeSign::ALL
            .iter()
            .find(|sign| sign.name() == name)
            .map(|sign| TimeSignReading::Declared(*sign))
            .ok_or_else(|| serde::de::Error::unknown_variant(&name, &Self::NAMES))
    }
}

impl MeasurementTimeSign {
    /// The only reading under which a reported time `reported_ms` (not zero) is a
    /// measurement before generation.
    pub fn of_nonzero(reported_ms: i16) -> Option<Self> {
        match reported_ms.signum() {
            -1 => Some(MeasurementTimeSign::MeasuredMinusGenerated),
            1 => Some(MeasurementTimeSign::GeneratedMinusMeasured),
            _ => None,
        }
    }

    /// Time of measurement minus the message's reference time, seconds, from the reported
    /// milliseconds.
    pub fn offset_s(self, reported_ms: i16) -> f64 {
        let ms = f64::from(reported_ms);
        match self {
            MeasurementTimeSign::MeasuredMinusGenerated => ms / 1000.0,
            MeasurementTimeSign::GeneratedMinusMeasured => -ms / 1000.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_literal_reading_and_an_empty_table_gives_it() {
        let literal = CpmConventions {
            velocity: VelocityConvention::Relative,
            dimensions: DimensionOrder::WidthLength,
            measurement_time: MeasurementTimeSign::MeasuredMinusGenerated,
            yaw: YawConvention::CounterClockwise,
            reference_point: ReferencePointPolicy::Trust,
        };
        assert_eq!(CpmConventions::default(), literal);
        let parsed: CpmConventions = serde_json::from_str("{}").unwrap();
        assert_eq!(parsed, literal);
        let parsed: CpmConventions =
            serde_json::from_str(r#"{"velocity": "ground_east_north", "yaw": "clockwise"}"#)
                .unwrap();
        assert_eq!(parsed.velocity, VelocityConvention::GroundEastNorth);
        assert_eq!(parsed.yaw, YawConvention::Clockwise);
        assert!(serde_json::from_str::<CpmConventions>(r#"{"speed": "relative"}"#).is_err());
    }

    #[test]
    fn a_station_id_overrides_its_type_which_overrides_the_default_key_by_key() {
        let conventions = SenderConventions {
            default: ConventionOverrides {
                dimensions: Some(DimensionOrder::LengthWidth),
                ..Default::default()
            },
            station_types: HashMap::from([(
                StationType::PassengerCar,
                ConventionOverrides {
                    velocity: Some(VelocityConvention::GroundBody),
                    yaw: Some(YawConvention::Clockwise),
                    ..Default::default()
                },
            )]),
            stations: HashMap::from([(
                1003,
                ConventionOverrides {
                    yaw: Some(YawConvention::EastCounterClockwise),
                    ..Default::default()
                },
            )]),
        };
        let car = conventions
            .for_sender(1003, StationType::PassengerCar)
            .conventions;
        assert_eq!(car.dimensions, DimensionOrder::LengthWidth);
        assert_eq!(car.velocity, VelocityConvention::GroundBody);
        assert_eq!(car.yaw, YawConvention::EastCounterClockwise);
        assert_eq!(car.reference_point, ReferencePointPolicy::Trust);
        let other_car = conventions
            .for_sender(1004, StationType::PassengerCar)
            .conventions;
        assert_eq!(other_car.yaw, YawConvention::Clockwise);
        // The id's table applies whatever type the station turns out to be.
        let as_truck = conventions
            .for_sender(1003, StationType::HeavyTruck)
            .conventions;
        assert_eq!(as_truck.velocity, VelocityConvention::Relative);
        assert_eq!(as_truck.yaw, YawConvention::EastCounterClockwise);
        assert_eq!(
            SenderConventions::default().for_sender(1, StationType::Other(200)),
            SenderReading {
                conventions: CpmConventions::default(),
                measurement_time: TimeSignReading::Auto,
            }
        );
    }

    #[test]
    fn the_measurement_time_sign_is_auto_unless_declared_and_then_the_last_level_s() {
        let declared = |sign| ConventionOverrides {
            measurement_time: Some(TimeSignReading::Declared(sign)),
            ..Default::default()
        };
        let conventions = SenderConventions {
            default: declared(MeasurementTimeSign::GeneratedMinusMeasured),
            station_types: HashMap::new(),
            stations: HashMap::from([(
                5,
                ConventionOverrides {
                    measurement_time: Some(TimeSignReading::Auto),
                    ..Default::default()
                },
            )]),
        };
        let other = conventions.for_sender(4, StationType::Bus);
        assert_eq!(
            other.measurement_time,
            TimeSignReading::Declared(MeasurementTimeSign::GeneratedMinusMeasured)
        );
        assert_eq!(
            other.conventions.measurement_time,
            MeasurementTimeSign::GeneratedMinusMeasured
        );
        assert_eq!(
            conventions.for_sender(5, StationType::Bus).measurement_time,
            TimeSignReading::Auto
        );
        let parsed: ConventionOverrides =
            serde_json::from_str(r#"{"measurement_time": "auto"}"#).unwrap();
        assert_eq!(parsed.measurement_time, Some(TimeSignReading::Auto));
        let error = serde_json::from_str::<ConventionOverrides>(r#"{"measurement_time": "x"}"#)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("`measured_minus_generated`, `generated_minus_measured`, `auto`"),
            "{error}"
        );
        assert_eq!(
            MeasurementTimeSign::of_nonzero(19),
            Some(MeasurementTimeSign::GeneratedMinusMeasured)
        );
        assert_eq!(
            MeasurementTimeSign::of_nonzero(-80),
            Some(MeasurementTimeSign::MeasuredMinusGenerated)
        );
        assert_eq!(MeasurementTimeSign::of_nonzero(0), None);
    }

    #[test]
    fn measured_before_generation_is_a_negative_offset_in_either_sign() {
        assert_eq!(
            MeasurementTimeSign::MeasuredMinusGenerated.offset_s(-80),
            -0.08
        );
        assert_eq!(
            MeasurementTimeSign::GeneratedMinusMeasured.offset_s(80),
            -0.08
        );
    }
}
