//! `WaypointController`: heading + distance control along the waypoint polyline, as a pure
//! function from the rover's state (and how far along the path it is) to a wheel command.
//! It steers toward a carrot a lookahead ahead on the current segment, turns in place when
//! the heading is far off, brakes into sharp corners and the goal, and stops within tolerance.

use rapier2d::prelude::Vector;
use serde::{Deserialize, Serialize};

use super::rover::{RoverState, WheelCommand};
use super::waypoints::Waypoints;
use crate::world::RoverSpec;

/// Gains and limits of the waypoint follower; the defaults keep the rover within a few
/// centimetres of a grid path with 90 degree corners.
///
/// ```
/// use rover_sim::sim::WaypointController;
/// let c = WaypointController { cruise_speed: 0.5, ..Default::default() };
/// assert_eq!(c.goal_tolerance, 0.05);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaypointController {
    /// Forward speed on straight runs, m/s (capped by the rover's `max_wheel_speed`).
    pub cruise_speed: f32,
    /// Slowest forward speed while not turning in place, m/s, so braking profiles that end at
    /// zero still arrive.
    pub creep_speed: f32,
    /// Distance of the steering carrot ahead of the rover's projection on the current
    /// segment, m. Lateral error decays over about this distance.
    pub lookahead: f32,
    /// Yaw rate commanded per radian of heading error, 1/s.
    pub heading_gain: f32,
    /// Largest commanded yaw rate, rad/s.
    pub max_turn_rate: f32,
    /// Heading error at and above which the rover stops and turns in place, rad. Below it the
    /// forward speed fades in as the heading error closes.
    pub rotate_in_place_above: f32,
    /// Fraction of the wheel acceleration limit the speed profiles plan to brake with (the
    /// rest absorbs the wheels' lag), 1.
    pub braking_fraction: f32,
    /// Along-track distance before a corner at which the next segment takes over, m.
    pub corner_tolerance: f32,
    /// Distance to the last waypoint that counts as arrived, m.
    pub goal_tolerance: f32,
    /// Drive backward toward a carrot more than `reverse_above` behind the heading instead of
    /// turning round first (the closed loop sets it while getting out of a mover's way).
    #[serde(default)]
    pub allow_reverse: bool,
    /// Heading error beyond which a reversing controller backs up, rad.
    #[serde(default = "default_reverse_above")]
    pub reverse_above: f32,
}

fn default_reverse_above() -> f32 {
    2.0
}

impl Default for WaypointController {
    fn default() -> Self {
        Self {
            cruise_speed: 1.0,
            creep_speed: 0.05,
            lookahead: 0.3,
            heading_gain: 4.0,
            max_turn_rate: 2.0,
            rotate_in_place_above: 0.3,
            braking_fraction: 0.5,
            corner_tolerance: 0.02,
            goal_tolerance: 0.05,
            allow_reverse: false,
            reverse_above: default_reverse_above(),
        }
    }
}

/// One control decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steering {
    /// Wheel speeds to command, m/s (within `max_wheel_speed`; the rover limits acceleration).
    pub wheels: WheelCommand,
    /// The segment being followed (from waypoint `segment` to `segment + 1`); pass it back in
    /// the next call.
    pub segment: usize,
    /// Within `goal_tolerance` of the last waypoint: the drive is over.
    pub arrived: bool,
}

impl WaypointController {
    /// The wheel command for `state` on `path`, having last followed segment `segment`
    /// (0 at the start). Pure: the same inputs always give the same steering.
    pub fn steer(
        &self,
        rover: &RoverSpec,
        path: &Waypoints,
        segment: usize,
        state: &RoverState,
    ) -> Steering {
        let pos = state.position();
        let stop = |segment| Steering {
            wheels: WheelCommand::STOP,
            segment,
            arrived: true,
        };
        let points = path.points();
        let Some(goal) = path.goal() else {
            return stop(0);
        };
        if pos.distance(goal) <= self.goal_tolerance {
            return stop(points.len().saturating_sub(2));
        }
        // A one-point path is a segment from wherever the rover is.
        let (seg, a, b, next) = if points.len() < 2 {
            (0, pos, goal, None)
        } else {
            let last = points.len() - 2;
            let mut seg = segment.min(last);
            while seg < last {
                let (a, b) = (points[seg], points[seg + 1]);
                let dir = (b - a).normalize();
                if a.distance(b) - (pos - a).dot(dir) > self.corner_tolerance {
                    break;
                }
                seg += 1;
            }
            let next = (seg < last).then(|| points[seg + 2]);
            (seg, points[seg], points[seg + 1], next)
        };
        let length = a.distance(b);
        let dir = (b - a) / length.max(f32::MIN_POSITIVE);
        let along = (pos - a).dot(dir);
        let remaining = (length - along).max(0.0);

        // Steer at a carrot on the segment's line a lookahead ahead; it runs on past
        // intermediate corners (so the heading stays calm while closing in on one), but the last
        // one stops at the goal.
        let carrot = match next {
            Some(_) => a + dir * (along + self.lookahead),
            None if remaining > self.lookahead => a + dir * (along + self.lookahead),
            None => b,
        };
        let to_carrot = carrot - pos;
        let mut heading_error = wrap(to_carrot.y.atan2(to_carrot.x) - state.heading);
        // Backing up: steer the rear toward the carrot and drive with negative speed.
        let backward = self.allow_reverse && heading_error.abs() > self.reverse_above;
        if backward {
            heading_error = wrap(heading_error - std::f32::consts::PI);
        }

        // Speed: brake so as to reach the segment end at the speed its corner allows.
        let cruise = self.cruise_speed.min(rover.max_wheel_speed);
        let corner_speed = next.map_or(0.0, |c| {
            let turn = angle_between(dir, c - b);
            cruise * self.alignment(turn)
        });
        let brake = self.braking_fraction * rover.max_wheel_accel;
        let profile = (corner_speed * corner_speed + 2.0 * brake * remaining)
            .sqrt()
            .min(cruise)
            .max(self.creep_speed);
        let mut v = profile * self.alignment(heading_error);

        // Yaw rate: proportional, capped, and never faster than can be braked to zero at the
        // target heading (the wheels' acceleration limit applies to turning too).
        let turn_brake = self.braking_fraction * 2.0 * rover.max_wheel_accel / rover.wheel_base;
        let omega_cap = self
            .max_turn_rate
            .min(2.0 * rover.max_wheel_speed / rover.wheel_base)
            .min((2.0 * turn_brake * heading_error.abs()).sqrt());
        let omega = (self.heading_gain * heading_error).clamp(-omega_cap, omega_cap);

        // Keep both wheels within their speed limit, giving up forward speed before turning.
        let spin = 0.5 * omega.abs() * rover.wheel_base;
        v = v.min((rover.max_wheel_speed - spin).max(0.0));
        if backward {
            v = -v;
        }
        Steering {
            wheels: WheelCommand::from_twist(v, omega, rover.wheel_base),
            segment: seg,
            arrived: false,
        }
    }

    /// Share of the speed allowed with heading error `error`: 1 when aligned, falling smoothly
    /// to 0 at `rotate_in_place_above` and beyond.
    fn alignment(&self, error: f32) -> f32 {
        let edge = self.rotate_in_place_above.cos();
        ((error.cos() - edge) / (1.0 - edge)).clamp(0.0, 1.0)
    }
}

/// An angle wrapped to (-pi, pi].
fn wrap(angle: f32) -> f32 {
    let a = angle.sin().atan2(angle.cos());
    if a <= -std::f32::consts::PI {
        a + std::f32::consts::TAU
    } else {
        a
    }
}

/// Unsigned angle between two directions, rad.
fn angle_between(u: Vector, w: Vector) -> f32 {
    u.perp_dot(w).atan2(u.dot(w)).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f32, y: f32, heading: f32) -> RoverState {
        RoverState {
            x,
            y,
            heading,
            forward_speed: 0.0,
            lateral_speed: 0.0,
            yaw_rate: 0.0,
            wheels: WheelCommand::STOP,
        }
    }

    fn line() -> Waypoints {
        Waypoints::from_points([Vector::new(0.0, 0.0), Vector::new(5.0, 0.0)])
    }

    #[test]
    fn aligned_rover_drives_straight_at_cruise_speed() {
        let c = WaypointController::default();
        let s = c.steer(&RoverSpec::default(), &line(), 0, &at(1.0, 0.0, 0.0));
        assert!(!s.arrived);
        assert_eq!(s.wheels.left, s.wheels.right);
        assert!((s.wheels.left - c.cruise_speed).abs() < 1e-6);
    }

    #[test]
    fn large_heading_error_turns_in_place() {
        let c = WaypointController::default();
        let s = c.steer(&RoverSpec::default(), &line(), 0, &at(1.0, 0.0, 1.5));
        let (v, omega) = s.wheels.twist(RoverSpec::default().wheel_base);
        assert_eq!(v, 0.0);
        assert!(omega < 0.0, "must turn clockwise toward +x, got {omega}");
    }

    #[test]
    fn slows_down_on_the_final_approach_and_stops_in_tolerance() {
        let c = WaypointController::default();
        let spec = RoverSpec::default();
        let far = c.steer(&spec, &line(), 0, &at(1.0, 0.0, 0.0)).wheels.left;
        let near = c.steer(&spec, &line(), 0, &at(4.95, 0.0, 0.0)).wheels.left;
        assert!(near < 0.5 * far, "{near} vs {far}");
        let done = c.steer(&spec, &line(), 0, &at(4.97, 0.01, 0.0));
        assert!(done.arrived);
        assert_eq!(done.wheels, WheelCommand::STOP);
    }

    #[test]
    fn steers_back_toward_the_line() {
        let c = WaypointController::default();
        let spec = RoverSpec::default();
        let left_of_line = c.steer(&spec, &line(), 0, &at(2.0, 0.05, 0.0)).wheels;
        assert!(left_of_line.right < left_of_line.left, "{left_of_line:?}");
    }

    #[test]
    fn takes_the_next_segment_at_a_corner() {
        let c = WaypointController::default();
        let path = Waypoints::from_points([
            Vector::new(0.0, 0.0),
            Vector::new(2.0, 0.0),
            Vector::new(2.0, 2.0),
        ]);
        let s = c.steer(&RoverSpec::default(), &path, 0, &at(1.99, 0.0, 0.0));
        assert_eq!(s.segment, 1);
        let (v, omega) = s.wheels.twist(0.5);
        assert_eq!(v, 0.0);
        assert!(omega > 0.0);
    }

    #[test]
    fn wheel_speeds_stay_within_the_limit() {
        let c = WaypointController {
            cruise_speed: 10.0,
            max_turn_rate: 100.0,
            ..Default::default()
        };
        let spec = RoverSpec::default();
        for k in 0..64 {
            let heading = k as f32 * 0.1;
            let s = c.steer(&spec, &line(), 0, &at(1.0, 0.2, heading));
            assert!(s.wheels.left.abs() <= spec.max_wheel_speed + 1e-5, "{s:?}");
            assert!(s.wheels.right.abs() <= spec.max_wheel_speed + 1e-5, "{s:?}");
        }
    }

    #[test]
    fn wrap_stays_in_range() {
        use std::f32::consts::{PI, TAU};
        for k in -50..50 {
            let raw = k as f32 * 0.7;
            let a = wrap(raw);
            assert!(a > -PI - 1e-6 && a <= PI + 1e-6);
            // The same direction: a differs from raw by a whole number of turns.
            let turns = (raw - a) / TAU;
            assert!((turns - turns.round()).abs() < 1e-4, "{raw} -> {a}");
        }
        assert!((wrap(1.5 * PI) + 0.5 * PI).abs() < 1e-5);
        assert!((wrap(-1.5 * PI) - 0.5 * PI).abs() < 1e-5);
        assert!((wrap(0.5) - 0.5).abs() < 1e-7);
    }
}
