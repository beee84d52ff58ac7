//! Motion of road users: piecewise constant longitudinal acceleration and heading rate.
//!
//! The state is the box centre in the origin's ENU frame, the speed (never negative: a road
//! user braking to a stop stays stopped) and the ETSI heading (deg clockwise from north, so
//! the direction of travel is `(sin h, cos h)` in east/north). Straight segments are
//! integrated in closed form; turning ones in 1 ms steps with the heading at mid-step.
//! Time is counted in whole milliseconds so that step times are exact.

use v2xgw_frames::wrap_360;

use super::scenario::{RoadUser, Segment};

/// The true state of a road user at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionState {
    /// Box centre, m east of the origin.
    pub east_m: f64,
    /// Box centre, m north of the origin.
    pub north_m: f64,
    /// Speed, m/s (>= 0).
    pub speed_mps: f64,
    /// Heading, deg clockwise from north in the origin's frame, in [0, 360).
    pub heading_deg: f64,
    /// Longitudinal acceleration acting now, m/s^2 (0 once stopped by braking).
    pub acceleration_mps2: f64,
    /// Heading rate acting now, deg/s, clockwise positive.
    pub heading_rate_degps: f64,
}

impl MotionState {
    /// Unit vector of the heading in east/north.
    pub fn direction(&self) -> [f64; 2] {
        let h = self.heading_deg.to_radians();
        [h.sin(), h.cos()]
    }
}

/// Sub-step of the integration of turning segments, ms.
const TURN_STEP_MS: u64 = 1;

/// The state of `user` at `t_ms` milliseconds after step 0.
pub fn state_at(user: &RoadUser, t_ms: u64) -> MotionState {
    let mut state = MotionState {
        east_m: user.east_m,
        north_m: user.north_m,
        speed_mps: user.speed_mps,
        heading_deg: wrap_360(user.heading_deg),
        acceleration_mps2: 0.0,
        heading_rate_degps: 0.0,
    };
    let mut start_ms = 0u64;
    for segment in &user.motion {
        let duration_ms = (segment.duration_s * 1000.0).round() as u64;
        let end_ms = start_ms + duration_ms;
        if t_ms < end_ms {
            advance(&mut state, segment, t_ms - start_ms);
            state.acceleration_mps2 = acting_acceleration(&state, segment.acceleration_mps2);
            state.heading_rate_degps = segment.heading_rate_degps;
            return state;
        }
        advance(&mut state, segment, duration_ms);
        start_ms = end_ms;
    }
    let coast = Segment {
        duration_s: 0.0,
        acceleration_mps2: 0.0,
        heading_rate_degps: 0.0,
    };
    advance(&mut state, &coast, t_ms - start_ms);
    state
}

/// The acceleration that acts on a road user in `state` under `commanded` (none once a
/// braking road user has stopped).
fn acting_acceleration(state: &MotionState, commanded: f64) -> f64 {
    if state.speed_mps <= 0.0 && commanded < 0.0 {
        0.0
    } else {
        commanded
    }
}

/// Advances `state` by `dt_ms` under `segment`'s acceleration and heading rate.
fn advance(state: &mut MotionState, segment: &Segment, dt_ms: u64) {
    if dt_ms == 0 {
        return;
    }
    let a = segment.acceleration_mps2;
    if segment.heading_rate_degps == 0.0 {
        let dt = dt_ms as f64 / 1000.0;
        let v0 = state.speed_mps;
        let (distance_m, v1) = if a < 0.0 && v0 + a * dt <= 0.0 {
            // Stops within the segment: the distance to standstill.
            (v0 * v0 / (-2.0 * a), 0.0)
        } else {
            (v0 * dt + 0.5 * a * dt * dt, v0 + a * dt)
        };
        let [de, dn] = state.direction();
        state.east_m += distance_m * de;
        state.north_m += distance_m * dn;
        state.speed_mps = v1;
        return;
    }
    let dt = TURN_STEP_MS as f64 / 1000.0;
    for _ in 0..dt_ms / TURN_STEP_MS {
        let v0 = state.speed_mps;
        let v1 = (v0 + a * dt).max(0.0);
        let mid_heading = state.heading_deg + 0.5 * segment.heading_rate_degps * dt;
        let h = mid_heading.to_radians();
        let distance_m = 0.5 * (v0 + v1) * dt;
        state.east_m += distance_m * h.sin();
        state.north_m += distance_m * h.cos();
        state.speed_mps = v1;
        state.heading_deg = wrap_360(state.heading_deg + segment.heading_rate_degps * dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use v2xgw_frames::StationType;

    fn user(speed_mps: f64, heading_deg: f64, motion: Vec<Segment>) -> RoadUser {
        RoadUser {
            name: "u".into(),
            class: StationType::PassengerCar,
            length_m: 4.0,
            width_m: 2.0,
            east_m: 1.0,
            north_m: -10.0,
            heading_deg,
            speed_mps,
            motion,
        }
    }

    fn segment(duration_s: f64, acceleration_mps2: f64, heading_rate_degps: f64) -> Segment {
        Segment {
            duration_s,
            acceleration_mps2,
            heading_rate_degps,
        }
    }

    #[test]
    fn braking_north_follows_the_closed_form_and_stops() {
        let u = user(8.0, 0.0, vec![segment(20.0, -0.8, 0.0)]);
        let s = state_at(&u, 5_000);
        assert!((s.speed_mps - 4.0).abs() < 1e-12);
        assert!((s.north_m - (-10.0 + 8.0 * 5.0 - 0.4 * 25.0)).abs() < 1e-12);
        assert!((s.east_m - 1.0).abs() < 1e-12);
        assert_eq!(s.acceleration_mps2, -0.8);
        // Stops after 10 s, 40 m on, and stays there with no acceleration acting.
        let s = state_at(&u, 15_000);
        assert_eq!(s.speed_mps, 0.0);
        assert!((s.north_m - 30.0).abs() < 1e-12);
        assert_eq!(s.acceleration_mps2, 0.0);
    }

    #[test]
    fn waiting_then_walking_west_then_coasting() {
        let u = user(
            0.0,
            270.0,
            vec![segment(2.0, 0.0, 0.0), segment(1.0, 1.2, 0.0)],
        );
        assert_eq!(state_at(&u, 2_000).east_m, 1.0);
        let s = state_at(&u, 5_000);
        assert!((s.speed_mps - 1.2).abs() < 1e-12);
        // 0.6 m while accelerating, then 2 s at 1.2 m/s, westwards.
        assert!((s.east_m - (1.0 - 0.6 - 2.4)).abs() < 1e-9);
        assert!((s.north_m + 10.0).abs() < 1e-9);
        assert_eq!(s.acceleration_mps2, 0.0);
    }

    #[test]
    fn a_quarter_turn_at_constant_speed_ends_on_the_circle() {
        // 90 deg in 9 s at 10 deg/s and 2 m/s: radius 2 / (10 deg/s in rad) = 11.459 m.
        let u = user(2.0, 0.0, vec![segment(9.0, 0.0, 10.0)]);
        let s = state_at(&u, 9_000);
        let r = 2.0 / 10.0_f64.to_radians();
        assert!((s.heading_deg - 90.0).abs() < 1e-9);
        assert!((s.east_m - (1.0 + r)).abs() < 1e-5, "{}", s.east_m);
        assert!((s.north_m - (-10.0 + r)).abs() < 1e-5, "{}", s.north_m);
    }
}
