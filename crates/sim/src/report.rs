//! Noisy reports in raw ETSI units: a station's report about itself (shared by its CAM, its
//! CPM's management and originating containers, its GN position vector and, for the ego, the
//! C2P fix and NAV record of the step), and its reports about perceived objects.
//!
//! Each confidence is drawn from the scenario's range and rounded to its wire unit first; the
//! hard bound is then `confidence_scale x` that rounded confidence, as the daemon computes it,
//! and the value's error after rounding stays within `bound_fraction` of it
//! ([`super::noise`]).

use anyhow::{bail, ensure, Context};
use nalgebra::{Matrix2, Vector2, Vector3};
use v2xgw_frames::{Geodetic, LocalTangentFrame, ObjectRefPoint, PositionConfidence, StationType};

use super::geometry::{ExactObservation, StationGeometry};
use super::noise::{Noise, WireUnit};
use super::scenario::{ConfidenceRange, Confidences, CpmVersion};

const fn unit(per_unit: f64, min: i64, max: i64) -> WireUnit {
    WireUnit { per_unit, min, max }
}

/// Latitude / longitude, 0.1 micro-degree.
pub const LATITUDE: WireUnit = unit(1e7, -900_000_000, 900_000_000);
/// Longitude, 0.1 micro-degree.
pub const LONGITUDE: WireUnit = unit(1e7, -1_800_000_000, 1_800_000_000);
/// AltitudeValue, 0.01 m (800001 unavailable).
pub const ALTITUDE: WireUnit = unit(100.0, -100_000, 800_000);
/// SemiAxisLength, 0.01 m (4094 out of range, 4095 unavailable).
pub const SEMI_AXIS: WireUnit = unit(100.0, 1, 4093);
/// HeadingValue / Wgs84AngleValue / CartesianAngleValue, 0.1 deg (3600 unused, 3601
/// unavailable).
pub const ANGLE: WireUnit = unit(10.0, 0, 3599);
/// HeadingConfidence / AngleConfidence, 0.1 deg (126 out of range, 127 unavailable).
pub const ANGLE_CONFIDENCE: WireUnit = unit(10.0, 1, 125);
/// SpeedValue, 0.01 m/s (16382 out of range, 16383 unavailable).
pub const SPEED: WireUnit = unit(100.0, 0, 16_381);
/// SpeedConfidence, 0.01 m/s (126 out of range, 127 unavailable).
pub const SPEED_CONFIDENCE: WireUnit = unit(100.0, 1, 125);
/// VehicleLengthValue, 0.1 m (1022 out of range, 1023 unavailable).
pub const VEHICLE_LENGTH: WireUnit = unit(10.0, 1, 1021);
/// VehicleWidth, 0.1 m (61 out of range, 62 unavailable).
pub const VEHICLE_WIDTH: WireUnit = unit(10.0, 1, 60);

/// The wire units of one CPM version's perceived-object fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectUnits {
    /// Position (v1 DistanceValue, v2 CartesianCoordinateLarge).
    pub position: WireUnit,
    /// Position confidence (v1 DistanceConfidence, v2 CoordinateConfidence).
    pub position_confidence: WireUnit,
    /// Velocity component (v1 SpeedValueExtended, v2 VelocityComponentValue).
    pub velocity: WireUnit,
    /// Velocity confidence (SpeedConfidence).
    pub velocity_confidence: WireUnit,
    /// Dimension (ObjectDimensionValue).
    pub dimension: WireUnit,
    /// Dimension confidence (ObjectDimensionConfidence).
    pub dimension_confidence: WireUnit,
}

impl ObjectUnits {
    /// The units of `version`'s perceived objects.
    pub const fn of(version: CpmVersion) -> Self {
        match version {
            // TR 103 562: DistanceValue 0.01 m, DistanceConfidence 0.01 m (101 out of range,
            // 102 unavailable), SpeedValueExtended 0.01 m/s (16383 unavailable),
            // ObjectDimensionValue 0.1 m, ObjectDimensionConfidence 0.01 m (101, 102).
            CpmVersion::V1 => Self {
                position: unit(100.0, -132_768, 132_767),
                position_confidence: unit(100.0, 1, 100),
                velocity: unit(100.0, -16_383, 16_382),
                velocity_confidence: SPEED_CONFIDENCE,
                dimension: unit(10.0, 0, 1023),
                dimension_confidence: unit(100.0, 1, 100),
            },
            // CDD V2.1.1: CartesianCoordinateLarge 0.01 m (both ends out of range),
            // CoordinateConfidence 0.01 m (4095 out of range, 4096 unavailable),
            // VelocityComponentValue 0.01 m/s (-16383, 16382 out of range, 16383
            // unavailable), ObjectDimensionValue 0.1 m (255, 256), ObjectDimensionConfidence
            // 0.1 m (31, 32).
            CpmVersion::V2 => Self {
                position: unit(100.0, -131_071, 131_070),
                position_confidence: unit(100.0, 1, 4094),
                velocity: unit(100.0, -16_382, 16_381),
                velocity_confidence: SPEED_CONFIDENCE,
                dimension: unit(10.0, 1, 254),
                dimension_confidence: unit(10.0, 1, 30),
            },
        }
    }
}

/// A raw value with its raw confidence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reported {
    /// The value, in its field's unit.
    pub value: i64,
    /// The 95 % confidence, in its field's unit.
    pub confidence: i64,
}

/// What a station reports about itself in one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SelfReport {
    /// Latitude, 0.1 micro-degree.
    pub latitude: i32,
    /// Longitude, 0.1 micro-degree.
    pub longitude: i32,
    /// Altitude, 0.01 m.
    pub altitude: i32,
    /// Semi-major axis of the confidence ellipse, 0.01 m.
    pub semi_major: u16,
    /// Semi-minor axis, 0.01 m.
    pub semi_minor: u16,
    /// Orientation of the semi-major axis, 0.1 deg clockwise from north.
    pub semi_major_orientation: u16,
    /// Heading (0.1 deg) and its confidence (0.1 deg); vehicles only.
    pub heading: Option<Reported>,
    /// Speed (0.01 m/s) and its confidence (0.01 m/s); vehicles only.
    pub speed: Option<Reported>,
    /// Vehicle length, 0.1 m; vehicles only.
    pub length: Option<u16>,
    /// Vehicle width, 0.1 m; vehicles only.
    pub width: Option<u8>,
}

impl SelfReport {
    /// Latitude in degrees, as decoded.
    pub fn latitude_deg(&self) -> f64 {
        LATITUDE.decode(i64::from(self.latitude))
    }

    /// Longitude in degrees, as decoded.
    pub fn longitude_deg(&self) -> f64 {
        LONGITUDE.decode(i64::from(self.longitude))
    }

    /// Heading in degrees, as decoded.
    pub fn heading_deg(&self) -> Option<f64> {
        self.heading.map(|h| ANGLE.decode(h.value))
    }

    /// Speed in m/s, as decoded.
    pub fn speed_mps(&self) -> Option<f64> {
        self.speed.map(|s| SPEED.decode(s.value))
    }
}

/// The sizes of a station's own box, for its reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnSize {
    /// Length, m.
    pub length_m: f64,
    /// Width, m.
    pub width_m: f64,
    /// The daemon's bound on a reported size error (`size_error_m`), m.
    pub size_error_m: f64,
}

/// How many ellipse draws to try before giving up (rounding at the ellipse's edge).
const MAX_POSITION_DRAWS: usize = 64;

/// Draws the self report of a station whose true pose is `geometry`. `size` is `None` for a
/// road-side unit (no heading, speed or size); `scale` is the confidence scale its reports
/// are bounded with.
pub fn self_report(
    noise: &mut Noise,
    frame: &LocalTangentFrame,
    geometry: &StationGeometry,
    confidences: &Confidences,
    size: Option<OwnSize>,
    scale: f64,
) -> anyhow::Result<SelfReport> {
    let major = noise.confidence(confidences.position_semi_major_m, SEMI_AXIS);
    let minor_range = [
        confidences.position_semi_minor_m[0].min(SEMI_AXIS.decode(major)),
        confidences.position_semi_minor_m[1].min(SEMI_AXIS.decode(major)),
    ];
    let minor = noise.confidence(minor_range, SEMI_AXIS).min(major);
    // The orientation carries no bound of its own: any value in the range will do.
    let [lo, hi] = confidences.position_orientation_deg;
    let orientation = ANGLE.nearest(noise.uniform(lo, hi));
    let ellipse = PositionConfidence {
        semi_major_m: SEMI_AXIS.decode(major),
        semi_minor_m: SEMI_AXIS.decode(minor),
        semi_major_orientation_deg: Some(ANGLE.decode(orientation)),
    };
    let (latitude, longitude, altitude) = position(noise, frame, geometry, &ellipse, scale)?;

    let (mut heading, mut speed, mut length, mut width) = (None, None, None, None);
    if let Some(size) = size {
        let range = confidences
            .heading_deg
            .context("a vehicle needs confidence.heading_deg")?;
        let confidence = noise.confidence(range, ANGLE_CONFIDENCE);
        let bound = scale * ANGLE_CONFIDENCE.decode(confidence);
        let value = noise.angle(geometry.local_heading_deg(), bound, ANGLE)?;
        heading = Some(Reported { value, confidence });

        let range = confidences
            .speed_mps
            .context("a vehicle needs confidence.speed_mps")?;
        let confidence = noise.confidence(range, SPEED_CONFIDENCE);
        let bound = scale * SPEED_CONFIDENCE.decode(confidence);
        let value = noise.value(geometry.speed_mps, bound, SPEED)?;
        speed = Some(Reported { value, confidence });

        length = Some(u16::try_from(exact_size(
            size.length_m,
            &size,
            VEHICLE_LENGTH,
            noise,
        )?)?);
        width = Some(u8::try_from(exact_size(
            size.width_m,
            &size,
            VEHICLE_WIDTH,
            noise,
        )?)?);
    }
    Ok(SelfReport {
        latitude,
        longitude,
        altitude,
        semi_major: u16::try_from(major)?,
        semi_minor: u16::try_from(minor)?,
        semi_major_orientation: u16::try_from(orientation)?,
        heading,
        speed,
        length,
        width,
    })
}

/// A CAM size (no confidence on the wire): the nearest raw value, which must be within the
/// daemon's `size_error_m`.
fn exact_size(value_m: f64, size: &OwnSize, unit: WireUnit, noise: &Noise) -> anyhow::Result<i64> {
    let raw = unit.nearest(value_m);
    ensure!(
        (unit.decode(raw) - value_m).abs() <= noise.bound_fraction * size.size_error_m,
        "a size of {value_m} m is not within size_error_m of a multiple of {} m",
        1.0 / unit.per_unit
    );
    Ok(raw)
}

/// Reported latitude, longitude and altitude (raw) of the reference point: the truth plus an
/// error inside the hard ellipse (`scale x` the reported one, times `bound_fraction`), checked
/// after rounding the way frames bounds it: in the origin's east/north, through the local
/// axes at the *reported* position.
fn position(
    noise: &mut Noise,
    frame: &LocalTangentFrame,
    geometry: &StationGeometry,
    ellipse: &PositionConfidence,
    scale: f64,
) -> anyhow::Result<(i32, i32, i32)> {
    let shape = ellipse.shape_matrix(scale);
    let orientation = ellipse
        .semi_major_orientation_deg
        .unwrap_or(0.0)
        .to_radians();
    let major_axis = Vector2::new(orientation.sin(), orientation.cos());
    let minor_axis = Vector2::new(orientation.cos(), -orientation.sin());
    let limit = noise.bound_fraction * noise.bound_fraction;
    for _ in 0..MAX_POSITION_DRAWS {
        let [u, v] = noise.in_ellipse(scale * ellipse.semi_major_m, scale * ellipse.semi_minor_m);
        let error_local = major_axis * u + minor_axis * v;
        let point = geometry.reference_enu_m + geometry.local_to_enu * error_local;
        let g = frame.geodetic_from_enu(&Vector3::new(point.x, point.y, 0.0));
        let latitude = LATITUDE.nearest(g.lat_deg);
        let longitude = LONGITUDE.nearest(g.lon_deg);
        let altitude = ALTITUDE.nearest(g.alt_m);
        let reported = Geodetic::new(
            LATITUDE.decode(latitude),
            LONGITUDE.decode(longitude),
            ALTITUDE.decode(altitude),
        )?;
        let enu = frame.enu_from_geodetic(&reported);
        let error = Vector2::new(enu.x, enu.y) - geometry.reference_enu_m;
        let axes = frame.local_axes_at(&reported).east_north;
        let hard: Matrix2<f64> = axes * shape * axes.transpose();
        let inside = hard
            .try_inverse()
            .map(|inverse| error.dot(&(inverse * error)) <= limit)
            .unwrap_or(false);
        if inside {
            return Ok((
                i32::try_from(latitude)?,
                i32::try_from(longitude)?,
                i32::try_from(altitude)?,
            ));
        }
    }
    bail!(
        "no reported position within the ellipse {ellipse:?} (x {scale}) of {:?}",
        geometry.reference
    )
}

/// What a CPM says about one perceived object (raw values of its version's units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectReport {
    /// The sender's object id.
    pub object_id: u16,
    /// The object's class (for the classification).
    pub class: StationType,
    /// Position along the frame's x axis.
    pub x: Reported,
    /// Position along the frame's y axis.
    pub y: Reported,
    /// Velocity along x.
    pub vx: Reported,
    /// Velocity along y.
    pub vy: Reported,
    /// Yaw of the box (0.1 deg counter-clockwise from x).
    pub yaw: Reported,
    /// Length (along the yaw).
    pub length: Reported,
    /// Width.
    pub width: Reported,
    /// The box point the position gives (CPM v1).
    pub reference_point: ObjectRefPoint,
    /// The measurement time field, ms (its sign as the sender writes it).
    pub measurement_delta_ms: i16,
}

/// The true size of a perceived road user, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectSize {
    /// Length along its heading, m.
    pub length_m: f64,
    /// Width, m.
    pub width_m: f64,
}

/// A perceived road user as it truly is, seen from one sender.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectTruth {
    /// The sender's id for it.
    pub object_id: u16,
    /// Its class.
    pub class: StationType,
    /// What the sender would write without error.
    pub exact: ExactObservation,
    /// The box point `exact` gives.
    pub reference_point: ObjectRefPoint,
    /// The measurement time field, ms.
    pub measurement_delta_ms: i16,
    /// Its true size.
    pub size: ObjectSize,
}

/// Draws the report of `truth` in `version`'s units, bounded with `scale`.
pub fn object_report(
    noise: &mut Noise,
    confidences: &Confidences,
    version: CpmVersion,
    scale: f64,
    truth: &ObjectTruth,
) -> anyhow::Result<ObjectReport> {
    let (exact, size) = (&truth.exact, truth.size);
    let units = ObjectUnits::of(version);
    let need = |range: Option<ConfidenceRange>, key: &str| {
        range.with_context(|| format!("a CPM sender needs confidence.{key}"))
    };
    let distance = need(confidences.object_distance_m, "object_distance_m")?;
    let speed = need(confidences.object_speed_mps, "object_speed_mps")?;
    let yaw = need(confidences.object_yaw_deg, "object_yaw_deg")?;
    let dimension = need(confidences.object_dimension_m, "object_dimension_m")?;
    let mut draw = |truth: f64, range: ConfidenceRange, value: WireUnit, confidence: WireUnit| {
        let c = noise.confidence(range, confidence);
        let bound = scale * confidence.decode(c);
        noise.value(truth, bound, value).map(|v| Reported {
            value: v,
            confidence: c,
        })
    };
    // In this order (x, y, vx, vy): the noise draws are a sequence.
    let [x, y] = [0, 1].map(|i| {
        draw(
            exact.position_m[i],
            distance,
            units.position,
            units.position_confidence,
        )
    });
    let (x, y) = (x?, y?);
    let [vx, vy] = [0, 1].map(|i| {
        draw(
            exact.velocity_mps[i],
            speed,
            units.velocity,
            units.velocity_confidence,
        )
    });
    let (vx, vy) = (vx?, vy?);
    let length = draw(
        size.length_m,
        dimension,
        units.dimension,
        units.dimension_confidence,
    )?;
    let width = draw(
        size.width_m,
        dimension,
        units.dimension,
        units.dimension_confidence,
    )?;
    let yaw_confidence = noise.confidence(yaw, ANGLE_CONFIDENCE);
    let yaw_bound = scale * ANGLE_CONFIDENCE.decode(yaw_confidence);
    let yaw = Reported {
        value: noise.angle(exact.yaw_deg, yaw_bound, ANGLE)?,
        confidence: yaw_confidence,
    };
    Ok(ObjectReport {
        object_id: truth.object_id,
        class: truth.class,
        x,
        y,
        vx,
        vy,
        yaw,
        length,
        width,
        reference_point: truth.reference_point,
        measurement_delta_ms: truth.measurement_delta_ms,
    })
}
