//! Soundness and tightness of the strips, by property test.
//!
//! Each case draws a true world (sender pose within 14 km of the origin, its heading and speed,
//! an object's box centre, yaw, size and ground velocity), computes what the sender would
//! report with errors drawn inside the configured hard bounds, and checks that the true object
//! state lies in every strip, its yaw in the heading interval and its size in the footprint.
//! Every error and confidence is drawn at either end of its range half of the time (`unit`,
//! `fraction`), since a bound that is too narrow only shows where the errors reach it.
//! The truth is computed through ECEF with the sender's *true* local axes, independently of the
//! crate's strip code and of its heading conversion.

use std::f64::consts::PI;

use nalgebra::{DVector, Rotation2, Vector2, Vector3};
use proptest::prelude::*;
use v2xgw_frames::geodesy::{ecef_to_enu_rotation, ecef_to_geodetic, geodetic_to_ecef};
use v2xgw_frames::trial::self_test;
use v2xgw_frames::{
    heading_deg_from_yaw_rad, measure_object, measure_object_along, offset_signs,
    station_observation, CpmConventions, DimensionOrder, Geodetic, LocalTangentFrame,
    ObjectRefPoint, ObjectView, Observation, PositionConfidence, SenderFrame, StationBounds,
    StationPose, StationType, Strip, StripAxes,
};
use v2xgw_frames::{
    read_object, CpmCandidates, MeasurementTimeSign, ReferencePointPolicy, SenderReadings,
    VelocityConvention, YawConvention,
};
use v2xgw_its::{Measured, ObjectFrame, ObjectVelocity};

const SCALE: f64 = 2.0;
const VERTICAL_M: f64 = 10.0;
/// Floating-point rounding allowed when a size is drawn exactly at the edge of its bound, m.
const SIZE_ROUNDING_M: f64 = 1e-12;

fn frame() -> LocalTangentFrame {
    LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 40.0).unwrap()).unwrap()
}

fn bounds() -> StationBounds {
    StationBounds {
        confidence_scale: SCALE,
        vertical_offset_m: VERTICAL_M,
        ..StationBounds::vehicle_default()
    }
}

/// A unit draw in [-1, 1] scaled to a bound.
fn within(u: f64, bound: f64) -> f64 {
    u * bound
}

/// Unit draws in [-1, 1] that hit both extremes often: the bounds are only tested where the
/// errors reach them.
fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(-1.0), 1 => Just(1.0), 2 => -1.0..=1.0f64]
}

/// An orientation in degrees, often exactly along a compass axis (where an ellipse's major axis
/// lines up with the strips of an RSU or a CPM v2 object).
fn axis_or_any_deg() -> impl Strategy<Value = f64> {
    prop_oneof![1 => (0u8..4).prop_map(|k| 90.0 * f64::from(k)), 1 => 0.0..360.0f64]
}

/// An angle in radians, often a multiple of pi/2 (the ends of an ellipse's axes).
fn axis_or_any_rad() -> impl Strategy<Value = f64> {
    prop_oneof![1 => (0u8..4).prop_map(|k| 0.5 * PI * f64::from(k)), 1 => 0.0..(2.0 * PI)]
}

/// A fraction in [0, 1] that hits both ends often.
fn fraction() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 1 => Just(1.0), 2 => 0.0..=1.0f64]
}

/// The true sender and what it reports about itself.
#[derive(Debug, Clone)]
struct World {
    rsu: bool,
    true_position: Geodetic,
    true_yaw_local_rad: f64,
    true_speed_mps: f64,
    true_length_m: f64,
    reported: StationPose,
}

prop_compose! {
    fn world()(
        rsu in any::<bool>(),
        e in -14_000.0..14_000.0f64, n in -14_000.0..14_000.0f64, alt in -50.0..500.0f64,
        heading in 0.0..360.0f64, heading_conf_f in fraction(), heading_u in unit(),
        semi_major in 0.0..=3.0f64, minor_frac in fraction(), orient in axis_or_any_deg(),
        rho in fraction(), t in axis_or_any_rad(), alt_u in unit(),
        speed in 0.0..30.0f64, speed_conf_f in fraction(), speed_u in unit(),
        length in 2.0..18.0f64, length_u in unit(),
    ) -> World {
        let (heading_conf, speed_conf) = (2.0 * heading_conf_f, 0.5 * speed_conf_f);
        let f = frame();
        let true_position = f.geodetic_from_enu(&Vector3::new(e, n, alt - 40.0));
        let semi_minor = semi_major * minor_frac;
        // Position error inside the hard ellipse (scaled semi-axes), in true local east/north.
        let (so, co) = orient.to_radians().sin_cos();
        let major = Vector2::new(so, co);
        let minor = Vector2::new(co, -so);
        let err = major * (SCALE * semi_major * rho * t.cos())
            + minor * (SCALE * semi_minor * rho * t.sin());
        let r_local = ecef_to_enu_rotation(&true_position);
        let reported_ecef = geodetic_to_ecef(&true_position)
            + r_local.transpose() * Vector3::new(err.x, err.y, within(alt_u, VERTICAL_M / 2.0));
        let reported_position = ecef_to_geodetic(&reported_ecef);
        let true_speed = if rsu { 0.0 } else { speed };
        let reported = StationPose {
            station_type: if rsu { StationType::RoadSideUnit } else { StationType::PassengerCar },
            position: reported_position,
            position_confidence: Some(PositionConfidence {
                semi_major_m: semi_major,
                semi_minor_m: semi_minor,
                semi_major_orientation_deg: Some(orient),
            }),
            heading_deg: Some(heading + within(heading_u, SCALE * heading_conf)),
            heading_confidence_deg: Some(heading_conf),
            speed_mps: Some(true_speed + within(speed_u, SCALE * speed_conf)),
            speed_confidence_mps: Some(speed_conf),
            // CAM sizes carry no confidence: the error is bounded by `size_error_m`.
            length_m: Some(length + within(length_u, bounds().size_error_m)),
            width_m: Some(1.8),
        };
        World {
            rsu,
            true_position,
            // Independently of the crate's conversion: a heading clockwise from north points
            // along (east, north) = (sin h, cos h).
            true_yaw_local_rad: {
                let (s, c) = heading.to_radians().sin_cos();
                c.atan2(s)
            },
            true_speed_mps: true_speed,
            true_length_m: length,
            reported,
        }
    }
}

/// The true object: box centre offset in the reporting frame's *true* axes, yaw in that frame,
/// size, ground velocity in the sender's true local east/north, height above the tangent plane.
#[derive(Debug, Clone)]
struct Object {
    centre_m: Vector2<f64>,
    yaw_rad: f64,
    length_m: f64,
    width_m: f64,
    velocity_local_mps: Vector2<f64>,
    height_m: f64,
}

prop_compose! {
    fn object()(
        x in -150.0..150.0f64, y in -150.0..150.0f64, yaw in -PI..PI,
        length in 0.3..15.0f64, width in 0.3..3.0f64,
        ve in -20.0..20.0f64, vn in -20.0..20.0f64, h_u in unit(),
    ) -> Object {
        Object {
            centre_m: Vector2::new(x, y),
            yaw_rad: yaw,
            length_m: length,
            width_m: width,
            velocity_local_mps: Vector2::new(ve, vn),
            height_m: within(h_u, VERTICAL_M / 2.0),
        }
    }
}

/// Errors for the object's report, as unit draws in [-1, 1] and confidences.
#[derive(Debug, Clone)]
struct Noise {
    distance_conf_m: Vector2<f64>,
    distance_u: Vector2<f64>,
    speed_conf_mps: Vector2<f64>,
    speed_u: Vector2<f64>,
    yaw_conf_deg: f64,
    yaw_u: f64,
    dim_conf_m: Vector2<f64>,
    dim_u: Vector2<f64>,
    ref_point: u8,
}

prop_compose! {
    fn noise()(
        dc in (fraction(), fraction()), du in (unit(), unit()),
        sc in (fraction(), fraction()), su in (unit(), unit()),
        yaw_conf in fraction(), yaw_u in unit(),
        mc in (fraction(), fraction()), mu in (unit(), unit()),
        ref_point in 0u8..9,
    ) -> Noise {
        // Confidences as fractions of their largest values: 1 m, 0.6 m/s, 6 deg, 0.3 m.
        Noise {
            distance_conf_m: Vector2::new(dc.0, dc.1),
            distance_u: Vector2::new(du.0, du.1),
            speed_conf_mps: Vector2::new(0.6 * sc.0, 0.6 * sc.1),
            speed_u: Vector2::new(su.0, su.1),
            yaw_conf_deg: 6.0 * yaw_conf,
            yaw_u,
            dim_conf_m: Vector2::new(0.3 * mc.0, 0.3 * mc.1),
            dim_u: Vector2::new(mu.0, mu.1),
            ref_point,
        }
    }
}

fn noisy(v: Vector2<f64>, conf: Vector2<f64>, u: Vector2<f64>) -> Vector2<f64> {
    v + Vector2::new(within(u.x, SCALE * conf.x), within(u.y, SCALE * conf.y))
}

/// True object state [east, north, speed] and yaw in the origin's frame. `body` says whether
/// the reporting frame is the sender's body frame (CPM v1 from a vehicle) or its local
/// east/north (RSU, CPM v2).
fn truth(w: &World, o: &Object, body: bool) -> (Vector3<f64>, f64) {
    let f = frame();
    let frame_yaw = if body { w.true_yaw_local_rad } else { 0.0 };
    let rot = Rotation2::new(frame_yaw);
    let c_local = rot * o.centre_m;
    let r_local = ecef_to_enu_rotation(&w.true_position);
    let ecef = geodetic_to_ecef(&w.true_position)
        + r_local.transpose() * Vector3::new(c_local.x, c_local.y, o.height_m);
    let enu = f.enu_from_ecef(&ecef);
    // Object x axis through ECEF axes into the origin's frame (rotations only, so no
    // rounding from differencing Earth-sized coordinates).
    let yaw_local = frame_yaw + o.yaw_rad;
    let axis = ecef_to_enu_rotation(&f.origin())
        * r_local.transpose()
        * Vector3::new(yaw_local.cos(), yaw_local.sin(), 0.0);
    (
        Vector3::new(enu.x, enu.y, o.velocity_local_mps.norm()),
        axis.y.atan2(axis.x),
    )
}

/// A value with its confidence, both available.
fn measured(value: f64, confidence: f64) -> Measured {
    Measured {
        value,
        confidence: Some(confidence),
    }
}

/// Makes an available value's confidence unavailable.
fn drop_confidence(m: &mut Option<Measured>) {
    if let Some(m) = m {
        m.confidence = None;
    }
}

fn v1_report(w: &World, o: &Object, n: &Noise) -> ObjectView {
    v1_report_as(w, o, n, &Writer::default())
}

/// How a CPM v1 sender writes its objects: the conventions it follows, and whether it labels
/// every reported point `mid` (the point itself is the one of `Noise::ref_point`).
#[derive(Debug, Clone, Copy, Default)]
struct Writer {
    conventions: CpmConventions,
    every_point_labelled_mid: bool,
    /// How long before the message's generation every object is measured, ms.
    measured_before_ms: i16,
}

prop_compose! {
    fn writer()(
        velocity in proptest::sample::select(VelocityConvention::ALL),
        dimensions in proptest::sample::select(DimensionOrder::ALL),
        measurement_time in proptest::sample::select(MeasurementTimeSign::ALL),
        yaw in proptest::sample::select(YawConvention::ALL),
        every_point_labelled_mid in any::<bool>(),
    ) -> Writer {
        Writer {
            conventions: CpmConventions {
                velocity,
                dimensions,
                measurement_time,
                yaw,
                reference_point: if every_point_labelled_mid {
                    ReferencePointPolicy::Unknown
                } else {
                    ReferencePointPolicy::Trust
                },
            },
            every_point_labelled_mid,
            measured_before_ms: 80,
        }
    }
}

/// What a CPM v1 sender writing as `writer` reports of `o`.
fn v1_report_as(w: &World, o: &Object, n: &Noise, writer: &Writer) -> ObjectView {
    let c = &writer.conventions;
    let rp = ObjectRefPoint::from_code(n.ref_point).unwrap();
    let (sx, sy) = offset_signs(rp);
    // The reported point on the object, in the reporting frame.
    let point = o.centre_m
        + Rotation2::new(o.yaw_rad) * Vector2::new(sx * 0.5 * o.length_m, sy * 0.5 * o.width_m);
    let d = noisy(point, n.distance_conf_m, n.distance_u);
    // The reporting frame's true yaw in the sender's local plane (RSU: east).
    let frame_yaw = if w.rsu { 0.0 } else { w.true_yaw_local_rad };
    let to_frame = Rotation2::new(-frame_yaw);
    let v_written = match c.velocity {
        // Relative to the sender, in its true body axes (an RSU stands still).
        VelocityConvention::Relative => {
            let own = Vector2::new(frame_yaw.cos(), frame_yaw.sin()) * w.true_speed_mps;
            to_frame * (o.velocity_local_mps - own)
        }
        VelocityConvention::GroundBody => to_frame * o.velocity_local_mps,
        VelocityConvention::GroundEastNorth => o.velocity_local_mps,
    };
    let v = noisy(v_written, n.speed_conf_mps, n.speed_u);
    let yaw_written_rad = match c.yaw {
        YawConvention::CounterClockwise => o.yaw_rad,
        YawConvention::Clockwise => -o.yaw_rad,
        YawConvention::EastCounterClockwise => frame_yaw + o.yaw_rad,
    };
    // (planarObjectDimension1, planarObjectDimension2), which the view reads as (width,
    // length).
    let written = match c.dimensions {
        DimensionOrder::WidthLength => Vector2::new(o.width_m, o.length_m),
        DimensionOrder::LengthWidth => Vector2::new(o.length_m, o.width_m),
    };
    let dims = noisy(written, n.dim_conf_m, n.dim_u);
    let measurement_delta_ms = match c.measurement_time {
        MeasurementTimeSign::MeasuredMinusGenerated => -writer.measured_before_ms,
        MeasurementTimeSign::GeneratedMinusMeasured => writer.measured_before_ms,
    };
    ObjectView {
        object_id: Some(1),
        measurement_delta_ms,
        frame: ObjectFrame::SenderReferencePoint,
        x_m: Some(measured(d.x, n.distance_conf_m.x)),
        y_m: Some(measured(d.y, n.distance_conf_m.y)),
        z_m: None,
        velocity: Some(ObjectVelocity::Cartesian {
            x_mps: measured(v.x, n.speed_conf_mps.x),
            y_mps: measured(v.y, n.speed_conf_mps.y),
        }),
        yaw_deg: Some(measured(
            (yaw_written_rad.to_degrees() + within(n.yaw_u, SCALE * n.yaw_conf_deg))
                .rem_euclid(360.0),
            n.yaw_conf_deg,
        )),
        length_m: Some(measured(dims.y.max(0.0), n.dim_conf_m.y)),
        width_m: Some(measured(dims.x.max(0.0), n.dim_conf_m.x)),
        height_m: None,
        reference_point: if writer.every_point_labelled_mid {
            ObjectRefPoint::Mid
        } else {
            rp
        },
        classification: Vec::new(),
    }
}

fn v2_report(o: &Object, n: &Noise, polar: bool) -> ObjectView {
    let d = noisy(o.centre_m, n.distance_conf_m, n.distance_u);
    let velocity = if polar {
        let s = o.velocity_local_mps.norm();
        let dir = o
            .velocity_local_mps
            .y
            .atan2(o.velocity_local_mps.x)
            .to_degrees();
        ObjectVelocity::Polar {
            speed_mps: measured(
                (s + within(n.speed_u.x, SCALE * n.speed_conf_mps.x)).max(0.0),
                n.speed_conf_mps.x,
            ),
            direction_deg: measured(
                dir + within(n.speed_u.y, SCALE * n.yaw_conf_deg),
                n.yaw_conf_deg,
            ),
        }
    } else {
        let v = noisy(o.velocity_local_mps, n.speed_conf_mps, n.speed_u);
        ObjectVelocity::Cartesian {
            x_mps: measured(v.x, n.speed_conf_mps.x),
            y_mps: measured(v.y, n.speed_conf_mps.y),
        }
    };
    let dims = noisy(Vector2::new(o.length_m, o.width_m), n.dim_conf_m, n.dim_u);
    ObjectView {
        object_id: Some(1),
        measurement_delta_ms: 0,
        frame: ObjectFrame::EastNorthAtReference,
        x_m: Some(measured(d.x, n.distance_conf_m.x)),
        y_m: Some(measured(d.y, n.distance_conf_m.y)),
        z_m: None,
        velocity: Some(velocity),
        yaw_deg: Some(measured(
            o.yaw_rad.to_degrees() + within(n.yaw_u, SCALE * n.yaw_conf_deg),
            n.yaw_conf_deg,
        )),
        // objectDimensionX is the length, objectDimensionY the width.
        length_m: Some(measured(dims.x.max(0.0), n.dim_conf_m.x)),
        width_m: Some(measured(dims.y.max(0.0), n.dim_conf_m.y)),
        height_m: None,
        reference_point: ObjectRefPoint::Mid,
        classification: Vec::new(),
    }
}

/// Whether an RSU reads `c` as it reads `written`: every velocity reading alike, and the yaw
/// counter-clockwise from east as counter-clockwise from its x axis (east).
fn equivalent_for_an_rsu(c: &CpmConventions, written: &CpmConventions) -> bool {
    let ccw = |y| match y {
        YawConvention::EastCounterClockwise => YawConvention::CounterClockwise,
        other => other,
    };
    ccw(c.yaw) == ccw(written.yaw)
}

/// `|h x - y| - r` of a strip at the state `x` (non-positive inside).
fn excess(strip: &Strip, x: &Vector3<f64>) -> f64 {
    strip.excess(&DVector::from_column_slice(x.as_slice()))
}

fn assert_contains(m: &Observation, x: &Vector3<f64>, yaw: Option<f64>, o: &Object) {
    for (i, s) in m.strips.iter().enumerate() {
        assert!(
            excess(s, x) <= 1e-9,
            "strip {i} misses the truth by {} m: {s:?} x={x:?}",
            excess(s, x)
        );
    }
    if let Some(yaw) = yaw {
        assert!(
            m.heading.contains(yaw),
            "heading {:?} misses yaw {yaw}",
            m.heading
        );
    }
    // Sizes are drawn up to exactly the edge of their bounds (`true = reported -/+ bound`), so
    // the containment check allows the rounding of that arithmetic (1e-12 m), nothing more.
    for (iv, truth) in [
        (m.footprint.length, o.length_m),
        (m.footprint.width, o.width_m),
    ] {
        assert!(
            truth >= iv.lo_m - SIZE_ROUNDING_M && truth <= iv.hi_m + SIZE_ROUNDING_M,
            "{:?} misses {truth}",
            m.footprint
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn cpm_v1_strips_contain_the_true_state(w in world(), o in object(), n in noise()) {
        let f = frame();
        let s = SenderFrame::resolve(&w.reported, &f, &bounds()).unwrap();
        let m = measure_object(&v1_report(&w, &o, &n), &s, &CpmConventions::default()).unwrap();
        let (x, yaw) = truth(&w, &o, !w.rsu);
        assert_contains(&m, &x, Some(yaw), &o);
        prop_assert!(!m.fallbacks.any(), "{:?}", m.fallbacks);
    }

    #[test]
    fn cpm_v1_read_with_its_sender_s_conventions_contains_the_true_state(
        w in world(), o in object(), n in noise(), writer in writer(),
    ) {
        let s = SenderFrame::resolve(&w.reported, &frame(), &bounds()).unwrap();
        let report = v1_report_as(&w, &o, &n, &writer);
        let m = measure_object(&report, &s, &writer.conventions).unwrap();
        let (x, yaw) = truth(&w, &o, !w.rsu);
        assert_contains(&m, &x, Some(yaw), &o);
        prop_assert_eq!(m.time_offset_s, -f64::from(writer.measured_before_ms) / 1000.0);
    }

    #[test]
    fn cpm_v1_read_under_every_reading_contains_the_true_state(
        w in world(), o in object(), n in noise(), writer in writer(),
    ) {
        let s = SenderFrame::resolve(&w.reported, &frame(), &bounds()).unwrap();
        let report = v1_report_as(&w, &o, &n, &writer);
        let candidates = CpmCandidates::of(&SenderReadings::default(), w.rsu);
        let time = writer.conventions.measurement_time;
        let read = read_object(&report, &s, &candidates, time, StripAxes::Sender).unwrap();
        let (x, yaw) = truth(&w, &o, !w.rsu);
        assert_contains(&read.cover, &x, Some(yaw), &o);
        prop_assert_eq!(read.readings.len(), candidates.combinations(time).len());
        // Each reading's own set is inside the cover.
        for r in &read.readings {
            for (own, cover) in r.observation.strips.iter().zip(&read.cover.strips) {
                prop_assert!(own.y() - own.r() >= cover.y() - cover.r() - 1e-9);
                prop_assert!(own.y() + own.r() <= cover.y() + cover.r() + 1e-9);
            }
        }
    }

    #[test]
    fn a_vehicle_heading_where_it_goes_never_fails_its_writer_s_reading(
        w in world(), o in object(), n in noise(), writer in writer(), speed in 0.0..20.0f64,
    ) {
        // A vehicle: longer than wide, moving along its yaw.
        let frame_yaw = if w.rsu { 0.0 } else { w.true_yaw_local_rad };
        let heading = frame_yaw + o.yaw_rad;
        let o = Object {
            length_m: o.length_m.max(o.width_m),
            width_m: o.length_m.min(o.width_m),
            velocity_local_mps: speed * Vector2::new(heading.cos(), heading.sin()),
            ..o
        };
        let s = SenderFrame::resolve(&w.reported, &frame(), &bounds()).unwrap();
        let report = v1_report_as(&w, &o, &n, &writer);
        let candidates = CpmCandidates::of(&SenderReadings::default(), w.rsu);
        let time = writer.conventions.measurement_time;
        let read = read_object(&report, &s, &candidates, time, StripAxes::Sender).unwrap();
        let written = writer.conventions;
        for (c, failed) in self_test(&read.readings, true) {
            // An RSU's trial holds one of each set of equivalent readings.
            let as_written = c.dimensions == written.dimensions
                && c.reference_point == written.reference_point
                && if w.rsu {
                    equivalent_for_an_rsu(&c, &written)
                } else {
                    c.velocity == written.velocity && c.yaw == written.yaw
                };
            prop_assert!(!(as_written && failed), "{:?} failed, written {:?}", c, written);
        }
    }

    #[test]
    fn cpm_v1_with_unavailable_inputs_stays_sound(
        w in world(), o in object(), n in noise(), mask in 0u16..32768,
    ) {
        // Errors were drawn inside the confidences, which stay inside the fallback bounds
        // (heading 4 <= 10 deg, speed 1 <= 1 m/s, distance 2 <= 2 m, object speed 1.2 <= 2 m/s,
        // yaw 12 <= 20 deg, size 0.6 <= 1 m), except the position (6 m vs 5 m): only dropped
        // when it fits.
        let bit = |i: u16| mask & (1 << i) != 0;
        let mut w = w;
        let mut o = o;
        if bit(8) {
            w.reported.heading_confidence_deg = None;
        }
        if bit(9) && w.reported.position_confidence.unwrap().semi_major_m <= 2.5 {
            w.reported.position_confidence = None;
        }
        if bit(10) {
            w.reported.speed_confidence_mps = None;
        }
        // Unavailable values: any sender heading, sender speed up to max_speed_mps (40 >= 30),
        // object speed up to max_object_speed_mps (40 >= 20 sqrt 2).
        if bit(12) {
            w.reported.heading_deg = None;
            w.reported.heading_confidence_deg = None;
        }
        if bit(13) {
            w.reported.speed_mps = None;
            w.reported.speed_confidence_mps = None;
        }
        // Without a yaw the heading comes from the velocity: that fallback assumes the road
        // user moves along its box axis, so with bit 11 make that true and check the heading.
        // Otherwise the box points anywhere (e.g. a reversing car): the position strips must
        // still hold the truth, only the heading is not checked.
        let aligned = bit(3) && bit(11);
        if aligned {
            let frame_yaw = if w.rsu { 0.0 } else { w.true_yaw_local_rad };
            let v = o.velocity_local_mps;
            o.yaw_rad = v.y.atan2(v.x) - frame_yaw;
        }
        let mut r = v1_report(&w, &o, &n);
        if bit(0) { drop_confidence(&mut r.x_m); }
        if bit(1) { drop_confidence(&mut r.y_m); }
        if bit(2) {
            if let Some(ObjectVelocity::Cartesian { x_mps, y_mps }) = &mut r.velocity {
                x_mps.confidence = None;
                y_mps.confidence = None;
            }
        }
        if bit(3) { r.yaw_deg = None; }
        if bit(4) { drop_confidence(&mut r.yaw_deg); }
        // Width (planarObjectDimension1), then length (planarObjectDimension2).
        if bit(5) { r.width_m = None; }
        if bit(6) { r.length_m = None; }
        if bit(7) {
            drop_confidence(&mut r.width_m);
            drop_confidence(&mut r.length_m);
        }
        if bit(14) {
            r.velocity = None;
        }
        let s = SenderFrame::resolve(&w.reported, &frame(), &bounds()).unwrap();
        let m = measure_object(&r, &s, &CpmConventions::default()).unwrap();
        let (x, yaw) = truth(&w, &o, !w.rsu);
        assert_contains(&m, &x, (!bit(3) || aligned).then_some(yaw), &o);
        prop_assert_eq!(m.fallbacks.object_yaw, bit(3));
        prop_assert_eq!(m.fallbacks.object_width, bit(5));
        prop_assert_eq!(m.fallbacks.object_distance_confidence, bit(0) || bit(1));
        prop_assert_eq!(m.fallbacks.sender_heading_confidence, bit(8) && !bit(12));
        prop_assert_eq!(m.fallbacks.sender_heading, bit(12) && !w.rsu);
        prop_assert_eq!(m.fallbacks.object_velocity, bit(14));
    }

    #[test]
    fn cpm_v2_strips_contain_the_true_state(
        w in world(), o in object(), n in noise(), polar in any::<bool>(),
    ) {
        let f = frame();
        let s = SenderFrame::resolve(&w.reported, &f, &bounds()).unwrap();
        let m = measure_object(&v2_report(&o, &n, polar), &s, &CpmConventions::default()).unwrap();
        let (x, yaw) = truth(&w, &o, false);
        assert_contains(&m, &x, Some(yaw), &o);
        prop_assert!(!m.fallbacks.any(), "{:?}", m.fallbacks);
    }

    #[test]
    fn station_strips_contain_the_true_box_centre(w in world()) {
        let f = frame();
        let s = SenderFrame::resolve(&w.reported, &f, &bounds()).unwrap();
        let m = station_observation(&s, StripAxes::Sender).unwrap();
        // True centre: half the true length (the reported one is off by up to size_error_m)
        // behind the true reference point along the true heading; RSUs have none.
        let behind = if w.rsu { 0.0 } else { 0.5 * w.true_length_m };
        let o = Object {
            centre_m: Vector2::new(-behind, 0.0),
            yaw_rad: 0.0,
            length_m: w.true_length_m,
            width_m: 1.8,
            velocity_local_mps: Vector2::new(w.true_speed_mps, 0.0),
            height_m: 0.0,
        };
        let (x, yaw) = truth(&w, &o, true);
        for (i, strip) in m.strips.iter().enumerate() {
            prop_assert!(excess(strip, &x) <= 1e-9, "strip {} {:?} x={:?}", i, strip, x);
        }
        if !w.rsu {
            prop_assert!(m.heading.contains(yaw));
        }
    }

    #[test]
    fn sender_axes_are_never_wider_than_the_axis_aligned_box(
        w in world(), o in object(), n in noise(),
    ) {
        let f = frame();
        let s = SenderFrame::resolve(&w.reported, &f, &bounds()).unwrap();
        let report = v1_report(&w, &o, &n);
        let tight = measure_object_along(&report, &s, &CpmConventions::default(), StripAxes::Sender).unwrap();
        let aabb = measure_object_along(&report, &s, &CpmConventions::default(), StripAxes::EastNorth).unwrap();
        let (re, rn) = (aabb.strips[0].r(), aabb.strips[1].r());
        for strip in &tight.strips[..2] {
            // The box's extent along h_i.
            let box_support = re * strip.h()[0].abs() + rn * strip.h()[1].abs();
            prop_assert!(strip.r() <= box_support + 1e-9, "{:?} vs box {} {}", strip, re, rn);
        }
    }

    #[test]
    fn rotated_vehicle_senders_get_strictly_smaller_sets_than_the_axis_aligned_box(
        e in -14_000.0..14_000.0f64, n in -14_000.0..14_000.0f64,
        heading in 0.0..360.0f64, heading_conf in 0.0..0.2f64, semi_major in 0.0..0.2f64,
        conf in (0.5..1.0f64, 0.5..1.0f64), x in -50.0..50.0f64, y in -50.0..50.0f64,
    ) {
        let f = frame();
        let mut pose = StationPose::at(
            StationType::PassengerCar,
            f.geodetic_from_enu(&Vector3::new(e, n, 0.0)),
        );
        pose.position_confidence = Some(PositionConfidence {
            semi_major_m: semi_major,
            semi_minor_m: semi_major,
            semi_major_orientation_deg: None,
        });
        pose.heading_deg = Some(heading);
        pose.heading_confidence_deg = Some(heading_conf);
        let s = SenderFrame::resolve(&pose, &f, &bounds()).unwrap();
        let o = ObjectView {
            x_m: Some(measured(x, conf.0)),
            y_m: Some(measured(y, conf.1)),
            ..bare_v1_object()
        };
        let tight = measure_object_along(&o, &s, &CpmConventions::default(), StripAxes::Sender).unwrap();
        let aabb = measure_object_along(&o, &s, &CpmConventions::default(), StripAxes::EastNorth).unwrap();
        let ratio = area(&tight) / area(&aabb);
        let rotation = (2.0 * s.yaw_enu_rad()).sin().abs();
        // (Near-aligned senders can come out a hair above 1: the heading-error arc is not a
        // box; the per-strip comparison above is the invariant.)
        if rotation >= 0.5 {
            // A box rotated by psi has an axis-aligned hull 1 + |sin 2 psi| times its area;
            // the isotropic parts (sender ellipse, heading) dilute that, but not below 0.9.
            prop_assert!(ratio <= 0.9, "ratio {} at |sin 2 psi| = {}", ratio, rotation);
        }
    }
}

/// Area of the parallelogram cut out by the two position strips, m^2.
fn area(m: &Observation) -> f64 {
    let (a, b) = (&m.strips[0], &m.strips[1]);
    4.0 * a.r() * b.r() / (a.h()[0] * b.h()[1] - a.h()[1] * b.h()[0]).abs()
}

/// A CPM v1 object at the sender's reference point with only its distances available.
fn bare_v1_object() -> ObjectView {
    ObjectView {
        object_id: None,
        measurement_delta_ms: 0,
        frame: ObjectFrame::SenderReferencePoint,
        x_m: Some(Measured {
            value: 0.0,
            confidence: None,
        }),
        y_m: Some(Measured {
            value: 0.0,
            confidence: None,
        }),
        z_m: None,
        velocity: None,
        yaw_deg: None,
        length_m: None,
        width_m: None,
        height_m: None,
        reference_point: ObjectRefPoint::Mid,
        classification: Vec::new(),
    }
}

#[test]
fn rotated_vehicle_strips_are_strictly_narrower_than_the_axis_aligned_box() {
    // A vehicle at the origin, exactly known pose, heading 45 deg; an object 30 m ahead with
    // 1 m confidence per axis (2 m hard bound). The box rotated by 45 deg has an axis-aligned
    // hull of half-width 2 sqrt(2) per axis: twice the area of the strips' square, and each
    // strip is sqrt(2) narrower than the box along it.
    let f = frame();
    let mut pose = StationPose::at(StationType::PassengerCar, f.origin());
    pose.position_confidence = Some(PositionConfidence {
        semi_major_m: 0.0,
        semi_minor_m: 0.0,
        semi_major_orientation_deg: None,
    });
    pose.heading_deg = Some(heading_deg_from_yaw_rad(PI / 4.0));
    pose.heading_confidence_deg = Some(0.0);
    pose.speed_mps = Some(0.0);
    pose.speed_confidence_mps = Some(0.0);
    let b = StationBounds {
        vertical_offset_m: 0.0,
        ..bounds()
    };
    let s = SenderFrame::resolve(&pose, &f, &b).unwrap();
    let o = ObjectView {
        x_m: Some(measured(30.0, 1.0)),
        y_m: Some(measured(0.0, 1.0)),
        ..bare_v1_object()
    };
    let tight =
        measure_object_along(&o, &s, &CpmConventions::default(), StripAxes::Sender).unwrap();
    let aabb =
        measure_object_along(&o, &s, &CpmConventions::default(), StripAxes::EastNorth).unwrap();
    for strip in &tight.strips[..2] {
        assert!((strip.r() - 2.0).abs() < 1e-9, "{strip:?}");
    }
    for strip in &aabb.strips[..2] {
        assert!((strip.r() - 2.0 * 2.0_f64.sqrt()).abs() < 1e-9, "{strip:?}");
    }
    let ratio = area(&tight) / area(&aabb);
    assert!((ratio - 0.5).abs() < 1e-9, "area ratio {ratio}");
}

#[test]
fn position_errors_at_the_ends_of_a_degenerate_ellipse_stay_inside() {
    // The worst case for the sender's ellipse and vertical error: a degenerate ellipse (minor
    // axis 0) along a strip axis, the error at its very end and the altitude error at its bound,
    // 14 km from the origin where the local axes at the true and the reported position differ
    // by micro-radians. The truth is computed in the true local axes, as in `world()`.
    let f = frame();
    let b = bounds();
    let semi_major_m = 3.0;
    for (e, n) in [
        (0.0, 0.0),
        (14_000.0, 0.0),
        (0.0, 14_000.0),
        (-9_900.0, 9_900.0),
    ] {
        let true_position = f.geodetic_from_enu(&Vector3::new(e, n, 0.0));
        let r_local = ecef_to_enu_rotation(&true_position);
        for rsu in [true, false] {
            for orient_deg in [0.0, 90.0, 45.0, 300.0] {
                for end in [-1.0, 1.0] {
                    for alt_u in [-1.0, 1.0] {
                        let (so, co) = f64::to_radians(orient_deg).sin_cos();
                        let err = Vector2::new(so, co) * (end * SCALE * semi_major_m);
                        let reported_ecef = geodetic_to_ecef(&true_position)
                            + r_local.transpose() * Vector3::new(err.x, err.y, alt_u * VERTICAL_M);
                        let mut pose = StationPose::at(
                            if rsu {
                                StationType::RoadSideUnit
                            } else {
                                StationType::Pedestrian
                            },
                            ecef_to_geodetic(&reported_ecef),
                        );
                        pose.position_confidence = Some(PositionConfidence {
                            semi_major_m,
                            semi_minor_m: 0.0,
                            semi_major_orientation_deg: Some(orient_deg),
                        });
                        pose.heading_deg = Some(orient_deg);
                        pose.heading_confidence_deg = Some(0.0);
                        let s = SenderFrame::resolve(&pose, &f, &b).unwrap();
                        let m = station_observation(&s, StripAxes::Sender).unwrap();
                        let truth = f.enu_from_geodetic(&true_position);
                        for strip in &m.strips[..2] {
                            let x = Vector3::new(truth.x, truth.y, 0.0);
                            assert!(
                                excess(strip, &x) <= 1e-9,
                                "misses by {} m at ({e}, {n}), orientation {orient_deg}: {strip:?}",
                                excess(strip, &x)
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn a_car_driving_across_the_sender_fails_the_yaw_and_dimension_readings_it_does_not_write() {
    // A sender heading north at 10 m/s; 20 m ahead a car crossing eastwards at 10 m/s, its
    // yaw written clockwise (90 deg), its dimensions length first (4.5, 1.8), its velocity the
    // ground velocity in the sender's axes ((0, -10): east is the sender's right).
    let f = frame();
    let mut pose = StationPose::at(StationType::PassengerCar, f.origin());
    pose.position_confidence = Some(PositionConfidence {
        semi_major_m: 0.5,
        semi_minor_m: 0.5,
        semi_major_orientation_deg: None,
    });
    pose.heading_deg = Some(0.0);
    pose.heading_confidence_deg = Some(1.0);
    pose.speed_mps = Some(10.0);
    pose.speed_confidence_mps = Some(0.1);
    let s = SenderFrame::resolve(&pose, &f, &bounds()).unwrap();
    let o = ObjectView {
        x_m: Some(measured(20.0, 0.2)),
        y_m: Some(measured(0.0, 0.2)),
        velocity: Some(ObjectVelocity::Cartesian {
            x_mps: measured(0.0, 0.2),
            y_mps: measured(-10.0, 0.2),
        }),
        yaw_deg: Some(measured(90.0, 2.0)),
        // The view reads dimension 1 as the width, 2 as the length.
        width_m: Some(measured(4.5, 0.1)),
        length_m: Some(measured(1.8, 0.1)),
        ..bare_v1_object()
    };
    let candidates = CpmCandidates::of(&SenderReadings::default(), false);
    let time = MeasurementTimeSign::default();
    let read = read_object(&o, &s, &candidates, time, StripAxes::Sender).unwrap();
    let failed = |test: &dyn Fn(&CpmConventions) -> bool| {
        self_test(&read.readings, true)
            .into_iter()
            .filter(|(c, _)| test(c))
            .all(|(_, failed)| failed)
    };
    // Read as width first, the car is wider than long; read counter-clockwise, it heads
    // west (or, from east, north) while it moves east (or north-east, relative).
    assert!(failed(&|c| c.dimensions == DimensionOrder::WidthLength));
    assert!(!failed(&|c| c.dimensions == DimensionOrder::LengthWidth));
    assert!(failed(&|c| c.yaw == YawConvention::CounterClockwise));
    assert!(failed(&|c| c.yaw == YawConvention::EastCounterClockwise));
    assert!(!failed(&|c| c.yaw == YawConvention::Clockwise));
    // Relative, the car's ground velocity is (10, -10) in body axes: south-east, 45 deg off
    // its clockwise heading east; as the ground velocity east/north it moves south.
    let written = |c: &CpmConventions| {
        c.yaw == YawConvention::Clockwise && c.dimensions == DimensionOrder::LengthWidth
    };
    assert!(failed(
        &|c| written(c) && c.velocity == VelocityConvention::Relative
    ));
    assert!(failed(
        &|c| written(c) && c.velocity == VelocityConvention::GroundEastNorth
    ));
    assert!(!failed(
        &|c| written(c) && c.velocity == VelocityConvention::GroundBody
    ));
    // The visible part of a car seen from behind, 1.8 m wide and 1.2 m long, written width
    // first: as (length, width) it would be 1.8 m long, too short to call the reading wrong.
    let rear = ObjectView {
        width_m: Some(measured(1.8, 0.1)),
        length_m: Some(measured(1.2, 0.1)),
        ..o
    };
    let read = read_object(&rear, &s, &candidates, time, StripAxes::Sender).unwrap();
    let as_written = |c: &CpmConventions| {
        c.yaw == YawConvention::Clockwise
            && c.dimensions == DimensionOrder::WidthLength
            && c.velocity == VelocityConvention::GroundBody
    };
    assert!(self_test(&read.readings, true)
        .into_iter()
        .filter(|(c, _)| as_written(c))
        .all(|(_, failed)| !failed));
}
