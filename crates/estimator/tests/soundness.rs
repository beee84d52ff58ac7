//! Property tests: every set operation keeps the points it must keep.

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use v2xgw_estimator::{
    correct, correct_with, fuse, intersects, occupancy, predict, Footprint, FusionOptions,
    FusionWeights, Gain, HeadingInterval, LengthInterval, MotionBounds, Strip, Zonotope,
};

/// A random zonotope in `n` dimensions with 1..=max_gens generators, entries in [-2, 2],
/// together with a coefficient vector b in [-1, 1]^e naming one of its points.
fn zonotope_with_point(
    n: usize,
    max_gens: usize,
) -> impl Strategy<Value = (Zonotope, DVector<f64>)> {
    (1..=max_gens).prop_flat_map(move |e| {
        (
            prop::collection::vec(-5.0..5.0f64, n),
            prop::collection::vec(-2.0..2.0f64, n * e),
            prop::collection::vec(-1.0..=1.0f64, e),
        )
            .prop_map(move |(c, g, b)| {
                let z = Zonotope::new(DVector::from_vec(c), DMatrix::from_vec(n, e, g)).unwrap();
                let p = z.center() + z.generators() * DVector::from_vec(b);
                (z, p)
            })
    })
}

/// A zonotope containing the given point: generators random, centre placed so that
/// p = c + G b for a random b.
fn zonotope_around(p: DVector<f64>, max_gens: usize) -> impl Strategy<Value = Zonotope> {
    let n = p.len();
    (1..=max_gens).prop_flat_map(move |e| {
        let p = p.clone();
        (
            prop::collection::vec(-2.0..2.0f64, n * e),
            prop::collection::vec(-1.0..=1.0f64, e),
        )
            .prop_map(move |(g, b)| {
                let g = DMatrix::from_vec(n, e, g);
                let c = &p - &g * DVector::from_vec(b);
                Zonotope::new(c, g).unwrap()
            })
    })
}

proptest! {
    #[test]
    fn linear_map_keeps_mapped_points((z, p) in zonotope_with_point(3, 8),
                                      l in prop::collection::vec(-2.0..2.0f64, 6)) {
        let l = DMatrix::from_vec(2, 3, l);
        let m = z.linear_map(&l).unwrap();
        prop_assert!(m.contains(&(&l * &p)).unwrap());
    }

    #[test]
    fn minkowski_sum_keeps_sums((a, p) in zonotope_with_point(3, 6),
                                (b, q) in zonotope_with_point(3, 6)) {
        let s = a.minkowski_sum(&b).unwrap();
        prop_assert!(s.contains(&(p + q)).unwrap());
    }

    #[test]
    fn girard_reduction_keeps_points((z, p) in zonotope_with_point(3, 20), order in 1usize..4) {
        let r = z.reduce_girard(order).unwrap();
        prop_assert!(r.num_generators() <= 3 * order);
        prop_assert!(r.contains(&p).unwrap());
        prop_assert!(r.volume().unwrap() >= z.volume().unwrap() * (1.0 - 1e-9));
    }

    #[test]
    fn area_matches_the_polygon_of_the_vertices((z, _) in zonotope_with_point(2, 8)) {
        let v = z.vertices_2d().unwrap();
        let k = v.len();
        let shoelace: f64 = (0..k)
            .map(|i| v[i][0] * v[(i + 1) % k][1] - v[(i + 1) % k][0] * v[i][1])
            .sum::<f64>() / 2.0;
        let area = z.area().unwrap();
        prop_assert!((shoelace - area).abs() <= 1e-9 * (1.0 + area), "{} vs {}", shoelace, area);
        for p in v {
            prop_assert!(z.contains(&DVector::from_column_slice(&p)).unwrap());
        }
    }

    #[test]
    fn strip_correction_keeps_points_in_all_strips(
        (z, p) in zonotope_with_point(3, 10),
        rows in prop::collection::vec((prop::collection::vec(-1.0..1.0f64, 3), 0.01..2.0f64, -1.0..=1.0f64), 1..4),
    ) {
        let strips: Vec<Strip> = rows
            .into_iter()
            .filter(|(h, _, _)| h.iter().any(|v| v.abs() > 1e-3))
            .map(|(h, r, u)| {
                let h = DVector::from_vec(h);
                let y = h.dot(&p) + r * u;
                Strip::new(h, y, r).unwrap()
            })
            .collect();
        for gain in [Gain::FRadius, Gain::GeneratorScaled] {
            let out = correct_with(&z, &strips, gain).unwrap();
            prop_assert!(out.set.contains(&p).unwrap());
            // Every strip contains p, so none can be truly inconsistent.
            for inc in &out.inconsistent {
                prop_assert!(inc.gap <= 1e-9, "gap {}", inc.gap);
            }
            // The F-radius gain minimises ||G'||_F over all L, L = 0 included, so it never
            // grows the F-radius (the scaled gain minimises something else).
            if gain == Gain::FRadius {
                prop_assert!(out.set.f_radius() <= z.f_radius() * (1.0 + 1e-9) + 1e-12);
            }
        }
        prop_assert_eq!(correct(&z, &strips).unwrap(), correct_with(&z, &strips, Gain::default()).unwrap());
    }

    #[test]
    fn fusion_keeps_common_points(
        (zs, p) in prop::collection::vec(-5.0..5.0f64, 3)
            .prop_flat_map(|p| {
                let p = DVector::from_vec(p);
                (prop::collection::vec(zonotope_around(p.clone(), 8), 2..4), Just(p))
            }),
        scalar in any::<bool>(),
        order in prop::option::of(2usize..5),
    ) {
        let options = FusionOptions {
            weights: if scalar { FusionWeights::Scalar } else { FusionWeights::default() },
            max_order: order,
        };
        let f = fuse(&zs, &options).unwrap();
        prop_assert!(f.set.contains(&p).unwrap());
        let min_area = zs
            .iter()
            .map(|z| z.project(&[0, 1]).unwrap().area().unwrap())
            .fold(f64::INFINITY, f64::min);
        prop_assert!(f.position_area <= min_area);
    }

    #[test]
    fn sets_sharing_a_point_intersect(
        (zs, _) in prop::collection::vec(-5.0..5.0f64, 3)
            .prop_flat_map(|p| {
                let p = DVector::from_vec(p);
                (prop::collection::vec(zonotope_around(p.clone(), 8), 2), Just(p))
            }),
    ) {
        let r = intersects(&zs[0], &zs[1]).unwrap();
        prop_assert!(r.intersects, "{:?}", r);
    }

    #[test]
    fn prediction_keeps_the_true_next_state(
        (z, x) in zonotope_with_point(3, 6),
        theta in -3.2..3.2f64,
        d in 0.0..0.6f64,
        psi_offset in -1.0..=1.0f64,
        dt in 0.0..2.0f64,
        controls in prop::collection::vec((-1.0..=1.0f64, -1.0..=1.0f64), 1..20),
    ) {
        let bounds = MotionBounds { max_accel: 2.5, max_turn_rate: 0.6 };
        let heading = HeadingInterval::new(theta, d).unwrap();
        let p = predict(&z, &heading, dt, &bounds).unwrap();
        // Forward Euler with piecewise-constant controls inside the bounds; speed may be
        // negative here (the set allows it), which the bilinear term must cover too.
        let (mut e, mut n, mut s, mut psi) = (x[0], x[1], x[2], theta + d * psi_offset);
        let steps = 200;
        let h = dt / steps as f64;
        for k in 0..steps {
            let (a, w) = controls[k * controls.len() / steps];
            e += s * psi.cos() * h;
            n += s * psi.sin() * h;
            s += a * bounds.max_accel * h;
            psi += w * bounds.max_turn_rate * h;
        }
        prop_assert!(p.contains(&DVector::from_vec(vec![e, n, s])).unwrap());
    }

    #[test]
    fn occupancy_covers_the_whole_footprint(
        (z, x) in zonotope_with_point(3, 5),
        theta in -3.2..3.2f64,
        d in 0.0..2.0f64,
        psi_offset in -1.0..=1.0f64,
        size in (0.5..12.0f64, 0.5..3.0f64, 0.0..1.0f64, 0.0..0.5f64),
        fractions in (-1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64),
    ) {
        let (length, width, length_bound, width_bound) = size;
        let fp = Footprint {
            length: LengthInterval::around(length, length_bound),
            width: LengthInterval::around(width, width_bound),
        };
        let heading = HeadingInterval::new(theta, d).unwrap();
        let o = occupancy(&z, &fp, &heading).unwrap();
        let (fl, fw, fa, fb) = fractions;
        let true_l = length + fl * length_bound;
        let true_w = width + fw * width_bound;
        let psi = theta + d * psi_offset;
        let (a, b) = (0.5 * true_l * fa, 0.5 * true_w * fb);
        let point = DVector::from_vec(vec![
            x[0] + a * psi.cos() - b * psi.sin(),
            x[1] + a * psi.sin() + b * psi.cos(),
        ]);
        prop_assert!(o.contains(&point).unwrap());
    }
}
