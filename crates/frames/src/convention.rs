//! How a sender fills the CPM fields that public implementations write differently, so that
//! each sender's objects are read the way it meant them.
//!
//! Each field is read as declared ([`Reading::Declared`]) or decided from the sender's data
//! ([`Reading::Auto`], the default; see [`crate::trial`]). The literal readings are TR 103 562's
//! for CPM v1 and the CDD's for the measurement time of both versions; what implementations
//! write instead, as checked in their public sources (see `config/README.md`,
//! `[cpm_conventions]`):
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
use v2xgw_its::{Named, StationType};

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

/// How one CPM field of a sender is read: as declared, or decided from its data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reading<T> {
    /// As declared.
    Declared(T),
    /// Decided from the sender's data: every reading still possible is applied together
    /// until the data rule all but one out (see [`crate::trial`]).
    #[default]
    Auto,
}

impl<T: Named> Reading<T> {
    /// The configuration value of [`Reading::Auto`].
    pub const AUTO: &'static str = "auto";

    /// Its configuration value.
    pub fn name(self) -> &'static str {
        match self {
            Reading::Declared(value) => value.name(),
            Reading::Auto => Self::AUTO,
        }
    }

    /// Every configuration value: the readings' names, then `auto`.
    pub fn names() -> Vec<&'static str> {
        T::ALL
            .iter()
            .map(|value| value.name())
            .chain([Self::AUTO])
            .collect()
    }
}

impl<T: Named> Serialize for Reading<T> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de, T: Named> Deserialize<'de> for Reading<T> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        if name == Self::AUTO {
            return Ok(Reading::Auto);
        }
        T::named(&name).map(Reading::Declared).ok_or_else(|| {
            let names = Self::names();
            let expected = names.join("`, `");
            serde::de::Error::custom(format!(
                "unknown variant `{name}`, expected one of `{expected}`"
            ))
        })
    }
}

/// How each CPM field of a sender is read. The default: every one `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SenderReadings {
    /// See [`CpmConventions::velocity`].
    pub velocity: Reading<VelocityConvention>,
    /// See [`CpmConventions::dimensions`].
    pub dimensions: Reading<DimensionOrder>,
    /// See [`CpmConventions::measurement_time`].
    pub measurement_time: Reading<MeasurementTimeSign>,
    /// See [`CpmConventions::yaw`].
    pub yaw: Reading<YawConvention>,
    /// See [`CpmConventions::reference_point`].
    pub reference_point: Reading<ReferencePointPolicy>,
}

/// Some of a sender's readings (a configuration table): each one given replaces the one it
/// applies over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConventionOverrides {
    /// See [`CpmConventions::velocity`].
    pub velocity: Option<Reading<VelocityConvention>>,
    /// See [`CpmConventions::dimensions`].
    pub dimensions: Option<Reading<DimensionOrder>>,
    /// See [`CpmConventions::measurement_time`].
    pub measurement_time: Option<Reading<MeasurementTimeSign>>,
    /// See [`CpmConventions::yaw`].
    pub yaw: Option<Reading<YawConvention>>,
    /// See [`CpmConventions::reference_point`].
    pub reference_point: Option<Reading<ReferencePointPolicy>>,
}

impl ConventionOverrides {
    /// `base` with every reading given here replacing its own.
    pub fn over(&self, base: SenderReadings) -> SenderReadings {
        SenderReadings {
            velocity: self.velocity.unwrap_or(base.velocity),
            dimensions: self.dimensions.unwrap_or(base.dimensions),
            measurement_time: self.measurement_time.unwrap_or(base.measurement_time),
            yaw: self.yaw.unwrap_or(base.yaw),
            reference_point: self.reference_point.unwrap_or(base.reference_point),
        }
    }
}

/// The readings of every sender: `auto`, overridden for all senders, then per station type,
/// then per station id (each override replacing only what it gives).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SenderConventions {
    /// Over `auto`, for every sender.
    pub default: ConventionOverrides,
    /// Over `default`, per station type.
    pub station_types: HashMap<StationType, ConventionOverrides>,
    /// Over its type's, per station id.
    pub stations: HashMap<u32, ConventionOverrides>,
}

impl SenderConventions {
    /// How station `station_id` of type `station_type` (a reserved code: as `Unknown`) is read.
    pub fn for_sender(&self, station_id: u32, station_type: StationType) -> SenderReadings {
        let levels = [
            Some(&self.default),
            self.station_types.get(&station_type.configured_as()),
            self.stations.get(&station_id),
        ];
        levels
            .into_iter()
            .flatten()
            .fold(SenderReadings::default(), |readings, overrides| {
                overrides.over(readings)
            })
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

    fn declared<T>(value: T) -> Option<Reading<T>> {
        Some(Reading::Declared(value))
    }

    #[test]
    fn a_station_id_overrides_its_type_which_overrides_the_default_key_by_key() {
        let conventions = SenderConventions {
            default: ConventionOverrides {
                dimensions: declared(DimensionOrder::LengthWidth),
                ..Default::default()
            },
            station_types: HashMap::from([(
                StationType::PassengerCar,
                ConventionOverrides {
                    velocity: declared(VelocityConvention::GroundBody),
                    yaw: declared(YawConvention::Clockwise),
                    ..Default::default()
                },
            )]),
            stations: HashMap::from([(
                1003,
                ConventionOverrides {
                    yaw: declared(YawConvention::EastCounterClockwise),
                    reference_point: Some(Reading::Auto),
                    ..Default::default()
                },
            )]),
        };
        let car = conventions.for_sender(1003, StationType::PassengerCar);
        assert_eq!(
            car.dimensions,
            Reading::Declared(DimensionOrder::LengthWidth)
        );
        assert_eq!(
            car.velocity,
            Reading::Declared(VelocityConvention::GroundBody)
        );
        assert_eq!(
            car.yaw,
            Reading::Declared(YawConvention::EastCounterClockwise)
        );
        assert_eq!(car.reference_point, Reading::Auto);
        assert_eq!(car.measurement_time, Reading::Auto);
        let other_car = conventions.for_sender(1004, StationType::PassengerCar);
        assert_eq!(other_car.yaw, Reading::Declared(YawConvention::Clockwise));
        // The id's table applies whatever type the station turns out to be.
        let as_truck = conventions.for_sender(1003, StationType::HeavyTruck);
        assert_eq!(as_truck.velocity, Reading::Auto);
        assert_eq!(
            as_truck.yaw,
            Reading::Declared(YawConvention::EastCounterClockwise)
        );
        assert_eq!(
            SenderConventions::default().for_sender(1, StationType::Other(200)),
            SenderReadings::default()
        );
    }

    #[test]
    fn every_reading_is_auto_unless_declared_and_auto_can_be_declared_again() {
        assert_eq!(
            SenderReadings::default(),
            SenderReadings {
                velocity: Reading::Auto,
                dimensions: Reading::Auto,
                measurement_time: Reading::Auto,
                yaw: Reading::Auto,
                reference_point: Reading::Auto,
            }
        );
        let conventions = SenderConventions {
            default: ConventionOverrides {
                measurement_time: declared(MeasurementTimeSign::GeneratedMinusMeasured),
                ..Default::default()
            },
            station_types: HashMap::new(),
            stations: HashMap::from([(
                5,
                ConventionOverrides {
                    measurement_time: Some(Reading::Auto),
                    ..Default::default()
                },
            )]),
        };
        assert_eq!(
            conventions.for_sender(4, StationType::Bus).measurement_time,
            Reading::Declared(MeasurementTimeSign::GeneratedMinusMeasured)
        );
        assert_eq!(
            conventions.for_sender(5, StationType::Bus).measurement_time,
            Reading::Auto
        );
        let parsed: ConventionOverrides =
            serde_json::from_str(r#"{"measurement_time": "auto", "yaw": "clockwise"}"#).unwrap();
        assert_eq!(parsed.measurement_time, Some(Reading::Auto));
        assert_eq!(parsed.yaw, declared(YawConvention::Clockwise));
        let error = serde_json::from_str::<ConventionOverrides>(r#"{"measurement_time": "x"}"#)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("`measured_minus_generated`, `generated_minus_measured`, `auto`"),
            "{error}"
        );
        assert!(serde_json::from_str::<ConventionOverrides>(r#"{"speed": "auto"}"#).is_err());
        assert_eq!(
            Reading::<VelocityConvention>::names(),
            ["relative", "ground_body", "ground_east_north", "auto"]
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
