//! ENU sets into the ego frame (x forward, y left, origin at the ego box centre).

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{DMatrix, DVector, Matrix2xX, Rotation2, Vector2};
use proptest::prelude::*;
use v2xgw_estimator::Zonotope;
use v2xgw_frames::{
    EgoPose, FramesError, Geodetic, HeadingInterval, LocalTangentFrame, PositionConfidence,
    SenderFrame, StationBounds, StationPose, StationType,
};

/// `<c, g>` in the ego frame, as centre and generators.
fn to_ego(
    ego: &EgoPose,
    c: &DVector<f64>,
    g: &DMatrix<f64>,
) -> Result<(DVector<f64>, DMatrix<f64>), FramesError> {
    let z = ego.to_ego(&Zonotope::new(c.clone(), g.clone())?)?;
    Ok((z.center().clone(), z.generators().clone()))
}

#[test]
fn exact_ego_facing_north_maps_north_to_forward_and_west_to_left() {
    let ego = EgoPose::exact(Vector2::new(10.0, 5.0), FRAC_PI_2);
    let c = DVector::from_vec(vec![10.0, 15.0, 3.0]);
    let g = DMatrix::from_column_slice(3, 2, &[1.0, 0.0, 0.0, 0.0, 2.0, 0.5]);
    let (c2, g2) = to_ego(&ego, &c, &g).unwrap();
    assert!((c2[0] - 10.0).abs() < 1e-12 && c2[1].abs() < 1e-12 && c2[2] == 3.0);
    // East (1, 0) is to the right (y = -1); north (0, 2) is forward (x = 2); speed untouched.
    assert!((g2[(0, 0)]).abs() < 1e-12 && (g2[(1, 0)] + 1.0).abs() < 1e-12);
    assert!((g2[(0, 1)] - 2.0).abs() < 1e-12 && g2[(1, 1)].abs() < 1e-12 && g2[(2, 1)] == 0.5);
    assert_eq!(g2.ncols(), 2);
    let (c3, _) = to_ego(
        &ego,
        &DVector::from_vec(vec![0.0, 5.0]),
        &DMatrix::zeros(2, 0),
    )
    .unwrap();
    assert!(
        c3[0].abs() < 1e-12 && (c3[1] - 10.0).abs() < 1e-12,
        "{c3:?}"
    );
}

#[test]
fn ego_box_centre_is_half_a_length_behind_its_front() {
    let frame = LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 40.0).unwrap()).unwrap();
    let mut pose = StationPose::at(StationType::HeavyTruck, frame.origin());
    pose.heading_deg = Some(0.0);
    pose.heading_confidence_deg = Some(0.0);
    pose.length_m = Some(12.0);
    pose.position_confidence = Some(PositionConfidence {
        semi_major_m: 0.5,
        semi_minor_m: 0.2,
        semi_major_orientation_deg: Some(90.0),
    });
    let b = StationBounds {
        size_error_m: 0.0,
        ..StationBounds::vehicle_default()
    };
    let ego = EgoPose::from_station(&SenderFrame::resolve(&pose, &frame, &b).unwrap());
    assert!(
        (ego.centre_enu_m - Vector2::new(0.0, -6.0)).norm() < 1e-6,
        "{ego:?}"
    );
    assert!((ego.yaw_rad - FRAC_PI_2).abs() < 1e-12);
    // Ellipse bounding box: 1 m (2 x 0.5) along east, 0.4 m along north.
    let g = &ego.position_generators_m;
    let east: f64 = g.row(0).iter().map(|v| v.abs()).sum();
    let north: f64 = g.row(1).iter().map(|v| v.abs()).sum();
    // (Plus micro-metres from the meridian-convergence bound rotating the 6 m offset.)
    assert!(
        (east - 1.0).abs() < 1e-5 && (north - 0.4).abs() < 1e-5,
        "{g}"
    );
}

#[test]
fn mismatched_or_non_finite_sets_are_errors() {
    let ego = EgoPose::exact(Vector2::zeros(), 0.0);
    let line = Zonotope::new(DVector::from_vec(vec![1.0]), DMatrix::zeros(1, 1)).unwrap();
    assert!(matches!(
        ego.to_ego(&line),
        Err(FramesError::Dimension { .. })
    ));
    // Sets that do not fit together or hold a NaN are no zonotopes to begin with.
    let c = DVector::from_vec(vec![1.0, 2.0, 3.0]);
    assert!(matches!(
        to_ego(&ego, &c, &DMatrix::zeros(2, 1)),
        Err(FramesError::Estimator(_))
    ));
    let c = DVector::from_vec(vec![1.0, f64::NAN, 3.0]);
    assert!(matches!(
        to_ego(&ego, &c, &DMatrix::zeros(3, 1)),
        Err(FramesError::Estimator(_))
    ));
    // A non-finite ego pose is an error too, not a NaN set.
    let bad = EgoPose::exact(Vector2::new(f64::INFINITY, 0.0), 0.0);
    let c = DVector::from_vec(vec![1.0, 2.0, 3.0]);
    assert!(matches!(
        to_ego(&bad, &c, &DMatrix::zeros(3, 1)),
        Err(FramesError::NonFinite {
            field: "ego pose",
            ..
        })
    ));
}

#[test]
fn heading_interval_turns_with_the_ego_and_widens_by_its_bound() {
    let mut ego = EgoPose::exact(Vector2::zeros(), FRAC_PI_2);
    ego.yaw_bound_rad = 0.01;
    let h = ego.heading_to_ego(&HeadingInterval::clamped(PI, 0.02));
    assert!((h.theta() - FRAC_PI_2).abs() < 1e-12 && (h.half_width() - 0.03).abs() < 1e-12);
}

/// Whether `x` may lie in `<c, g>`: no sampled direction separates it (a necessary condition;
/// a violation proves `x` is outside).
fn not_separated(x: &Vector2<f64>, c: &DVector<f64>, g: &DMatrix<f64>) -> Result<(), String> {
    for k in 0..720 {
        let a = k as f64 * PI / 360.0;
        let l = Vector2::new(a.cos(), a.sin());
        let support = l.x * c[0]
            + l.y * c[1]
            + (0..g.ncols())
                .map(|j| (l.x * g[(0, j)] + l.y * g[(1, j)]).abs())
                .sum::<f64>();
        let v = l.dot(x);
        if v > support + 1e-9 {
            return Err(format!("direction {a}: {v} > {support}"));
        }
    }
    Ok(())
}

/// Unit draws in [-1, 1] that hit both extremes often (the corners of the sets).
fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(-1.0), 1 => Just(1.0), 2 => -1.0..=1.0f64]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn uncertain_ego_pose_is_added_soundly(
        ce in -500.0..500.0f64, cn in -500.0..500.0f64, yaw in -PI..PI,
        yaw_bound in 0.0..0.1f64, yaw_u in unit(),
        ego_g in prop::collection::vec(-2.0..2.0f64, 4), ego_b in prop::collection::vec(unit(), 2),
        pe in -100.0..100.0f64, pn in -100.0..100.0f64,
        set_g in prop::collection::vec(-3.0..3.0f64, 9), set_b in prop::collection::vec(unit(), 3),
    ) {
        let ego = EgoPose {
            centre_enu_m: Vector2::new(ce, cn),
            yaw_rad: yaw,
            yaw_bound_rad: yaw_bound,
            position_generators_m: Matrix2xX::from_column_slice(&ego_g),
        };
        let c = DVector::from_vec(vec![ce + pe, cn + pn, 4.0]);
        let g = DMatrix::from_column_slice(3, 3, &set_g);
        // A true state in the set, and a true ego pose in the ego's bounds.
        let x = &c + &g * DVector::from_column_slice(&set_b);
        let true_centre = ego.centre_enu_m
            + &ego.position_generators_m * DVector::from_column_slice(&ego_b);
        let true_yaw = yaw + yaw_u * yaw_bound;
        let p = Vector2::new(x[0], x[1]) - Vector2::new(true_centre[0], true_centre[1]);
        let x_ego = Rotation2::new(-true_yaw) * p;
        let (c2, g2) = to_ego(&ego, &c, &g).unwrap();
        prop_assert!(not_separated(&x_ego, &c2, &g2).is_ok(), "{:?}", not_separated(&x_ego, &c2, &g2));
        // Speed row: untouched.
        prop_assert_eq!(c2[2], 4.0);
    }
}

#[test]
fn ego_centre_zonotope_holds_the_true_centre_far_from_the_origin() {
    // An ego 14 km from the origin, heading north-east, exactly known heading and length, its
    // reported position off by the end of a degenerate 2 x 3 m ellipse and by the full
    // altitude bound: the local vertical there leans ~2e-3 out of the origin's, so the altitude
    // error moves the reported position by centimetres in the origin's east/north plane.
    use v2xgw_frames::geodesy::{ecef_to_enu_rotation, ecef_to_geodetic, geodetic_to_ecef};
    let frame = LocalTangentFrame::new(Geodetic::new(59.17, 17.63, 40.0).unwrap()).unwrap();
    let b = StationBounds {
        size_error_m: 0.0,
        vertical_offset_m: 10.0,
        ..StationBounds::vehicle_default()
    };
    for (e, n) in [(14_000.0, 0.0), (0.0, -14_000.0), (9_900.0, 9_900.0)] {
        for (end, alt_u) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
            let true_ref = frame.geodetic_from_enu(&nalgebra::Vector3::new(e, n, 0.0));
            let r_local = ecef_to_enu_rotation(&true_ref);
            let (s45, c45) = std::f64::consts::FRAC_PI_4.sin_cos();
            let err = Vector2::new(s45, c45) * (end * 6.0);
            let reported = ecef_to_geodetic(
                &(geodetic_to_ecef(&true_ref)
                    + r_local.transpose() * nalgebra::Vector3::new(err.x, err.y, alt_u * 10.0)),
            );
            let mut pose = StationPose::at(StationType::HeavyTruck, reported);
            pose.heading_deg = Some(45.0);
            pose.heading_confidence_deg = Some(0.0);
            pose.length_m = Some(12.0);
            pose.position_confidence = Some(PositionConfidence {
                semi_major_m: 3.0,
                semi_minor_m: 0.0,
                semi_major_orientation_deg: Some(45.0),
            });
            let ego = EgoPose::from_station(&SenderFrame::resolve(&pose, &frame, &b).unwrap());
            // True box centre: 6 m behind the true reference point along the true heading
            // (south-west), in the true local axes.
            let back = Vector2::new(-s45, -c45) * 6.0;
            let centre_ecef = geodetic_to_ecef(&true_ref)
                + r_local.transpose() * nalgebra::Vector3::new(back.x, back.y, 0.0);
            let truth = frame.enu_from_ecef(&centre_ecef);
            let c = DVector::from_vec(vec![ego.centre_enu_m.x, ego.centre_enu_m.y]);
            let g = DMatrix::from_iterator(
                2,
                ego.position_generators_m.ncols(),
                ego.position_generators_m.iter().copied(),
            );
            let r = not_separated(&Vector2::new(truth.x, truth.y), &c, &g);
            assert!(r.is_ok(), "({e}, {n}) end {end} alt {alt_u}: {r:?}");
        }
    }
}
