//! Angle conventions: ETSI heading (degrees clockwise from north) and ENU yaw (radians
//! counter-clockwise from east). Heading intervals and the wrapping of radians are the
//! estimator's (`v2xgw_estimator::HeadingInterval`, `wrap_angle`).
//!
//! ETSI TS 102 894-2 (CDD) `HeadingValue`: "the orientation of the horizontal velocity vector
//! with regards to the WGS84 north", `wgs84North (0), wgs84East (900)`, unit 0.1 deg, so a
//! heading grows clockwise seen from above. ENU yaw grows counter-clockwise from east:
//! `psi = pi/2 - heading`.

use std::f64::consts::PI;

use v2xgw_estimator::wrap_angle;

/// Wraps an angle in degrees into [0, 360).
pub fn wrap_360(angle_deg: f64) -> f64 {
    let a = angle_deg.rem_euclid(360.0);
    // rem_euclid can round up to exactly 360 for tiny negative inputs.
    if a >= 360.0 {
        0.0
    } else {
        a
    }
}

/// ETSI heading (degrees clockwise from north) -> ENU yaw (radians counter-clockwise from
/// east) in (-pi, pi]: `psi = pi/2 - heading`.
pub fn yaw_rad_from_heading_deg(heading_deg: f64) -> f64 {
    wrap_angle(PI / 2.0 - heading_deg.to_radians())
}

/// ENU yaw (radians counter-clockwise from east) -> ETSI heading (degrees clockwise from
/// north) in [0, 360).
pub fn heading_deg_from_yaw_rad(yaw_rad: f64) -> f64 {
    wrap_360(90.0 - yaw_rad.to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn north_heading_is_yaw_pi_over_2() {
        assert!((yaw_rad_from_heading_deg(0.0) - PI / 2.0).abs() < 1e-15);
    }

    #[test]
    fn east_heading_is_yaw_zero() {
        assert!(yaw_rad_from_heading_deg(90.0).abs() < 1e-15);
    }

    #[test]
    fn south_and_west_headings_are_yaw_minus_pi_over_2_and_pi() {
        assert!((yaw_rad_from_heading_deg(180.0) + PI / 2.0).abs() < 1e-15);
        assert!((yaw_rad_from_heading_deg(270.0) - PI).abs() < 1e-12);
    }

    #[test]
    fn headings_wrap_at_360() {
        assert!((yaw_rad_from_heading_deg(360.0) - yaw_rad_from_heading_deg(0.0)).abs() < 1e-12);
        assert!(
            (yaw_rad_from_heading_deg(359.9) - (PI / 2.0 + 0.1_f64.to_radians())).abs() < 1e-12
        );
        assert!((wrap_360(-0.5) - 359.5).abs() < 1e-12);
        assert!((wrap_360(720.25) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn yaw_to_heading_inverts_heading_to_yaw() {
        for h in [0.0, 0.1, 45.0, 89.9, 90.0, 179.95, 180.0, 270.0, 359.9] {
            let back = heading_deg_from_yaw_rad(yaw_rad_from_heading_deg(h));
            assert!((back - h).abs() < 1e-9, "{h} -> {back}");
        }
    }
}
