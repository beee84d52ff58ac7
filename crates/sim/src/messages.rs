//! CAM (EN 302 637-2 V1.4.1), CPM v1 (TR 103 562 V2.1.1) and CPM v2 (TS 103 324 V2.1.1)
//! built from raw reports with the codec's rasn bindings.

use anyhow::Context;
use v2xgw_codec::asn1::cdd_v2::{
    cpm_originating_station_containers as osc, cpm_pdu_descriptions as pdu2,
    cpm_perceived_object_container as poc, etsi_its_cdd as cdd,
};
use v2xgw_codec::asn1::its_v2::{
    cam_pdu_descriptions as cam, cpm_pdu_descriptions as cpm1, its_container as its,
};
use v2xgw_codec::cpm_v2::{CpmContainer, CpmV2};
use v2xgw_codec::ItsMessage;
use v2xgw_frames::{DimensionOrder, StationType};

use super::motion::MotionState;
use super::report::{ObjectReport, Reported, SelfReport};

/// ItsPduHeader messageID / messageId of a CAM.
const MESSAGE_ID_CAM: u8 = 2;
/// ItsPduHeader messageID / messageId of a CPM.
const MESSAGE_ID_CPM: u8 = 14;

/// Who sends a message and when it was generated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Originator {
    /// ETSI StationID.
    pub station_id: u32,
    /// Station type.
    pub station_type: StationType,
    /// Generation time: TimestampIts, ms since 2004-01-01T00:00:00Z with leap seconds.
    pub timestamp_its_ms: u64,
}

impl Originator {
    /// generationDeltaTime: TimestampIts mod 65536.
    pub fn generation_delta_time(&self) -> u16 {
        (self.timestamp_its_ms % 65_536) as u16
    }
}

/// The `ReferencePosition` of a self report in ASN.1 module `$m`: ITS-Container v2 (`its`)
/// and CDD v2 (`cdd`) define it alike, as distinct types.
macro_rules! reference_position {
    ($m:ident, $me:expr) => {{
        let me: &SelfReport = $me;
        $m::ReferencePosition::new(
            $m::Latitude(me.latitude),
            $m::Longitude(me.longitude),
            $m::PosConfidenceEllipse::new(
                $m::SemiAxisLength(me.semi_major),
                $m::SemiAxisLength(me.semi_minor),
                $m::HeadingValue(me.semi_major_orientation),
            ),
            $m::Altitude::new(
                $m::AltitudeValue(me.altitude),
                $m::AltitudeConfidence::alt_001_00,
            ),
        )
    }};
}

/// A vehicle's heading and speed, which a vehicle's self report always has.
fn heading_speed(me: &SelfReport) -> anyhow::Result<(Reported, Reported)> {
    Ok((
        me.heading.context("a vehicle report without heading")?,
        me.speed.context("a vehicle report without speed")?,
    ))
}

/// An ASN.1 `{value, confidence}` pair made from a [`Reported`] one, each integer converted
/// to its field's type (an error where it does not fit).
trait FromReported: Sized {
    fn from_reported(r: Reported) -> anyhow::Result<Self>;
}

/// Implements [`FromReported`] for each `Pair => Value, Confidence;`.
macro_rules! from_reported {
    ($($pair:ty => $value:path, $confidence:path;)+) => {$(
        impl FromReported for $pair {
            fn from_reported(r: Reported) -> anyhow::Result<Self> {
                Ok(<$pair>::new($value(r.value.try_into()?), $confidence(r.confidence.try_into()?)))
            }
        }
    )+};
}

from_reported! {
    its::Heading => its::HeadingValue, its::HeadingConfidence;
    its::Speed => its::SpeedValue, its::SpeedConfidence;
    cpm1::ObjectDistanceWithConfidence => cpm1::DistanceValue, cpm1::DistanceConfidence;
    cpm1::SpeedExtended => cpm1::SpeedValueExtended, its::SpeedConfidence;
    cpm1::ObjectDimension => cpm1::ObjectDimensionValue, cpm1::ObjectDimensionConfidence;
    cpm1::CartesianAngle => cpm1::CartesianAngleValue, cpm1::AngleConfidence;
    cdd::CartesianCoordinateWithConfidence => cdd::CartesianCoordinateLarge, cdd::CoordinateConfidence;
    cdd::VelocityComponent => cdd::VelocityComponentValue, cdd::SpeedConfidence;
    cdd::ObjectDimension => cdd::ObjectDimensionValue, cdd::ObjectDimensionConfidence;
    cdd::CartesianAngle => cdd::CartesianAngleValue, cdd::AngleConfidence;
    cdd::Wgs84Angle => cdd::Wgs84AngleValue, cdd::Wgs84AngleConfidence;
}

/// The pair of type `T` (inferred where it is used) for a reported one.
fn reported<T: FromReported>(r: Reported) -> anyhow::Result<T> {
    T::from_reported(r)
}

/// The CAM of a vehicle: basic container and high-frequency container. Acceleration, yaw
/// rate and curvature (which the daemon does not bound) are the truth rounded to their units,
/// with a confidence of at least one unit.
pub fn cam(
    origin: &Originator,
    me: &SelfReport,
    motion: &MotionState,
) -> anyhow::Result<ItsMessage> {
    let (heading, speed) = heading_speed(me)?;
    // LongitudinalAccelerationValue: 0.1 m/s^2, -160..160 (161 unavailable).
    let acceleration = (motion.acceleration_mps2 * 10.0)
        .round()
        .clamp(-160.0, 160.0) as i16;
    // YawRateValue: 0.01 deg/s counter-clockwise (left) positive, -32766..32766.
    let yaw_rate_degps = -motion.heading_rate_degps;
    let yaw_rate = (yaw_rate_degps * 100.0).round().clamp(-32_766.0, 32_766.0) as i16;
    // CurvatureValue: 1/10000 per metre, left positive, -1023..1022 (1023 unavailable).
    let curvature = if motion.speed_mps > 0.0 {
        (yaw_rate_degps.to_radians() / motion.speed_mps * 10_000.0)
            .round()
            .clamp(-1023.0, 1022.0) as i16
    } else {
        0
    };
    let high_frequency = cam::BasicVehicleContainerHighFrequency::new(
        reported(heading)?,
        reported(speed)?,
        its::DriveDirection::forward,
        its::VehicleLength::new(
            its::VehicleLengthValue(me.length.context("a vehicle report without length")?),
            its::VehicleLengthConfidenceIndication::noTrailerPresent,
        ),
        its::VehicleWidth(me.width.context("a vehicle report without width")?),
        its::LongitudinalAcceleration::new(
            its::LongitudinalAccelerationValue(acceleration),
            its::AccelerationConfidence(1),
        ),
        its::Curvature::new(
            its::CurvatureValue(curvature),
            its::CurvatureConfidence::onePerMeter_0_0001,
        ),
        its::CurvatureCalculationMode::yawRateUsed,
        its::YawRate::new(
            its::YawRateValue(yaw_rate),
            its::YawRateConfidence::degSec_000_01,
        ),
        None,
        None,
        None,
        None,
        None,
        None,
        None,
    );
    let parameters = cam::CamParameters::new(
        cam::BasicContainer::new(
            its::StationType(origin.station_type.code()),
            reference_position!(its, me),
        ),
        cam::HighFrequencyContainer::basicVehicleContainerHighFrequency(high_frequency),
        None,
        None,
    );
    Ok(ItsMessage::Cam(Box::new(cam::CAM::new(
        its::ItsPduHeader::new(2, MESSAGE_ID_CAM, its::StationID(origin.station_id)),
        cam::CoopAwareness::new(
            cam::GenerationDeltaTime(origin.generation_delta_time()),
            parameters,
        ),
    ))))
}

/// TR 103 562 classification of a road user of `class`.
fn v1_class(class: StationType) -> cpm1::ObjectClassClass {
    use StationType::*;
    let vehicle = |code| {
        cpm1::ObjectClassClass::vehicle(cpm1::VehicleSubclass::new(
            cpm1::VehicleSubclassType(code),
            cpm1::ClassConfidence(90),
        ))
    };
    let person = |code| {
        cpm1::ObjectClassClass::person(cpm1::PersonSubclass::new(
            cpm1::PersonSubclassType(code),
            cpm1::ClassConfidence(90),
        ))
    };
    // VehicleSubclassType and PersonSubclassType codes (TR 103 562), not StationType's.
    match class {
        Pedestrian => person(1),
        Cyclist | LightVruVehicle => person(3),
        Moped => vehicle(1),
        Motorcycle => vehicle(2),
        PassengerCar => vehicle(3),
        Bus => vehicle(4),
        LightTruck => vehicle(5),
        HeavyTruck => vehicle(6),
        Trailer => vehicle(7),
        SpecialVehicle => vehicle(8),
        Tram => vehicle(9),
        Agricultural => vehicle(11),
        Animal => cpm1::ObjectClassClass::animal(cpm1::AnimalSubclass::new(
            cpm1::AnimalSubclassType(0),
            cpm1::ClassConfidence(90),
        )),
        Unknown | RoadSideUnit | Other(_) => vehicle(0),
    }
}

fn v1_object(
    o: &ObjectReport,
    dimensions: DimensionOrder,
) -> anyhow::Result<cpm1::PerceivedObject> {
    // planarObjectDimension1 is the width (across the yaw), dimension2 the length, as the TR
    // says; some senders write them the other way round.
    let (dimension1, dimension2) = match dimensions {
        DimensionOrder::WidthLength => (o.width, o.length),
        DimensionOrder::LengthWidth => (o.length, o.width),
    };
    Ok(cpm1::PerceivedObject::new(
        cpm1::Identifier(u8::try_from(o.object_id)?),
        None,
        cpm1::TimeOfMeasurement(o.measurement_delta_ms),
        None,
        cpm1::ObjectConfidence(90),
        reported(o.x)?,
        reported(o.y)?,
        None,
        reported(o.vx)?,
        reported(o.vy)?,
        None,
        None,
        None,
        None,
        Some(reported(o.yaw)?),
        Some(reported(dimension1)?),
        Some(reported(dimension2)?),
        None,
        cpm1::ObjectRefPoint(o.reference_point.code()),
        None,
        Some(cpm1::ObjectClassDescription(vec![cpm1::ObjectClass::new(
            cpm1::ClassConfidence(90),
            v1_class(o.class),
        )])),
        None,
    ))
}

/// A CPM v1: management container, the originating vehicle container (vehicles), and the
/// perceived objects (none: no container), their planar dimensions in `dimensions` order.
pub fn cpm_v1(
    origin: &Originator,
    me: &SelfReport,
    objects: &[ObjectReport],
    dimensions: DimensionOrder,
) -> anyhow::Result<ItsMessage> {
    let station_data = if origin.station_type.is_rsu() {
        None
    } else {
        let (heading, speed) = heading_speed(me)?;
        Some(cpm1::StationDataContainer::originatingVehicleContainer(
            cpm1::OriginatingVehicleContainer::new(
                reported(heading)?,
                reported(speed)?,
                None,
                its::DriveDirection::forward,
                None,
                None,
                None,
                None,
                None,
                None,
                me.length.map(|l| {
                    its::VehicleLength::new(
                        its::VehicleLengthValue(l),
                        its::VehicleLengthConfidenceIndication::noTrailerPresent,
                    )
                }),
                me.width.map(its::VehicleWidth),
                None,
                None,
            ),
        ))
    };
    let perceived = objects
        .iter()
        .map(|o| v1_object(o, dimensions))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let count = u8::try_from(perceived.len()).context("more than 255 objects")?;
    let parameters = cpm1::CpmParameters::new(
        cpm1::CpmManagementContainer::new(
            its::StationType(origin.station_type.code()),
            None,
            reference_position!(its, me),
        ),
        station_data,
        None,
        (!perceived.is_empty()).then_some(cpm1::PerceivedObjectContainer(perceived)),
        None,
        cpm1::NumberOfPerceivedObjects(count),
    );
    Ok(ItsMessage::CpmV1(Box::new(cpm1::CPM::new(
        its::ItsPduHeader::new(1, MESSAGE_ID_CPM, its::StationID(origin.station_id)),
        cpm1::CollectivePerceptionMessage::new(
            cam::GenerationDeltaTime(origin.generation_delta_time()),
            parameters,
        ),
    ))))
}

/// CDD V2 classification of a road user of `class`: vulnerable road users (and animals) by
/// their VRU profile, vehicles by their TrafficParticipantType (the StationType code), which
/// `vehicleSubClass` allows for unknown, passengerCar to tram, and agricultural only; any
/// other type is sent as unknown. A moped goes as a motorcyclist of subprofile moped, which
/// v2xgw reads as `motorcycle`.
fn v2_class(class: StationType) -> cdd::ObjectClass {
    use cdd::VruProfileAndSubprofile as Vru;
    use StationType::*;
    let vru = |profile| cdd::ObjectClass::vruSubClass(profile);
    match class {
        Pedestrian => vru(Vru::pedestrian(
            cdd::VruSubProfilePedestrian::ordinary_pedestrian,
        )),
        Cyclist => vru(Vru::bicyclistAndLightVruVehicle(
            cdd::VruSubProfileBicyclist::bicyclist,
        )),
        LightVruVehicle => vru(Vru::bicyclistAndLightVruVehicle(
            cdd::VruSubProfileBicyclist::unavailable,
        )),
        Moped => vru(Vru::motorcyclist(cdd::VruSubProfileMotorcyclist::moped)),
        Motorcycle => vru(Vru::motorcyclist(
            cdd::VruSubProfileMotorcyclist::motorcycle,
        )),
        Animal => vru(Vru::animal(cdd::VruSubProfileAnimal::unavailable)),
        PassengerCar | Bus | LightTruck | HeavyTruck | Trailer | SpecialVehicle | Tram
        | Agricultural => {
            cdd::ObjectClass::vehicleSubClass(cdd::TrafficParticipantType(class.code()))
        }
        Unknown | RoadSideUnit | Other(_) => {
            cdd::ObjectClass::vehicleSubClass(cdd::TrafficParticipantType(0))
        }
    }
}

fn v2_object(o: &ObjectReport) -> anyhow::Result<cdd::PerceivedObject> {
    Ok(cdd::PerceivedObject::new(
        Some(cdd::Identifier2B(o.object_id)),
        cdd::DeltaTimeMilliSecondSigned(o.measurement_delta_ms),
        cdd::CartesianPosition3dWithConfidence::new(reported(o.x)?, reported(o.y)?, None),
        Some(cdd::Velocity3dWithConfidence::cartesianVelocity(
            cdd::VelocityCartesian::new(reported(o.vx)?, reported(o.vy)?, None),
        )),
        None,
        Some(cdd::EulerAnglesWithConfidence::new(
            reported(o.yaw)?,
            None,
            None,
        )),
        None,
        None,
        None,
        // objectDimensionY is the width, objectDimensionX the length (along the zAngle).
        Some(reported(o.width)?),
        Some(reported(o.length)?),
        None,
        None,
        None,
        Some(cdd::ObjectClassDescription(vec![
            cdd::ObjectClassWithConfidence::new(v2_class(o.class), cdd::ConfidenceLevel(90)),
        ])),
        None,
    ))
}

/// A CPM v2: management container (full reference time), the originating vehicle or RSU
/// container, and the perceived object container (omitted without objects).
pub fn cpm_v2(
    origin: &Originator,
    me: &SelfReport,
    objects: &[ObjectReport],
) -> anyhow::Result<ItsMessage> {
    let originating = if origin.station_type.is_rsu() {
        CpmContainer::OriginatingRsuContainer(osc::OriginatingRsuContainer::new(None))
    } else {
        let (heading, _) = heading_speed(me)?;
        CpmContainer::OriginatingVehicleContainer(osc::OriginatingVehicleContainer::new(
            reported(heading)?,
            None,
            None,
            None,
        ))
    };
    let mut containers = vec![originating];
    if !objects.is_empty() {
        let perceived = objects
            .iter()
            .map(v2_object)
            .collect::<anyhow::Result<Vec<_>>>()?;
        containers.push(CpmContainer::PerceivedObjectContainer(
            poc::PerceivedObjectContainer::new(
                cdd::CardinalNumber1B(u8::try_from(perceived.len())?),
                poc::PerceivedObjects(perceived),
            ),
        ));
    }
    Ok(ItsMessage::CpmV2(Box::new(CpmV2 {
        header: cdd::ItsPduHeader::new(
            cdd::OrdinalNumber1B(2),
            cdd::MessageId(MESSAGE_ID_CPM),
            cdd::StationId(origin.station_id),
        ),
        management: pdu2::ManagementContainer::new(
            cdd::TimestampIts(origin.timestamp_its_ms),
            reference_position!(cdd, me),
            None,
            None,
        ),
        containers,
    })))
}
