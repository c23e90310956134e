//! The guard: stop or slow the rover for a dynamic return of the last scan right ahead of it
//! (within `ahead_half_angle` of the way to its next waypoint, within `stop_distance` or
//! `slow_distance` of its edge).

use rapier2d::prelude::Vector;

use super::config::NavigatorConfig;
use super::perception::Guard;

/// Stop or slow for the dynamic returns `points` ahead of a rover of radius `rover_radius` at
/// `position` (toward `toward`; no target: go).
pub(super) fn guard_for(
    config: &NavigatorConfig,
    points: &[Vector],
    rover_radius: f32,
    position: Vector,
    toward: Option<Vector>,
) -> Guard {
    let Some(toward) = toward else {
        return Guard::Go;
    };
    let d = (toward - position).normalize_or_zero();
    if d == Vector::ZERO {
        return Guard::Go;
    }
    let cos_limit = config.ahead_half_angle.cos();
    let mut guard = Guard::Go;
    for q in points {
        let v = *q - position;
        let distance = v.length();
        if v.dot(d) < distance * cos_limit {
            continue;
        }
        let gap = distance - rover_radius;
        if gap < config.stop_distance {
            return Guard::Stop;
        }
        if gap < config.slow_distance {
            guard = Guard::Slow;
        }
    }
    guard
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The guard of a rover of radius 0.3 m at the origin heading for (5, 0), with the
    /// default distances (stop 0.7 m, slow 1.5 m from its edge) and half-angle (0.8 rad).
    fn guard(points: &[Vector]) -> Guard {
        let config = NavigatorConfig::default();
        let toward = Some(Vector::new(5.0, 0.0));
        guard_for(&config, points, 0.3, Vector::ZERO, toward)
    }

    #[test]
    fn a_return_straight_ahead_stops_within_stop_distance_and_slows_within_slow_distance() {
        // 0.9 m ahead: 0.6 m from the rover's edge.
        assert_eq!(guard(&[Vector::new(0.9, 0.0)]), Guard::Stop);
        // 1.5 m ahead: 1.2 m from its edge.
        assert_eq!(guard(&[Vector::new(1.5, 0.0)]), Guard::Slow);
        // 2.0 m ahead: 1.7 m from its edge.
        assert_eq!(guard(&[Vector::new(2.0, 0.0)]), Guard::Go);
        // The closest decides, whatever the order.
        let both = [Vector::new(1.5, 0.0), Vector::new(0.9, 0.0)];
        assert_eq!(guard(&both), Guard::Stop);
        assert_eq!(guard(&[both[1], both[0]]), Guard::Stop);
        assert_eq!(guard(&[]), Guard::Go);
    }

    #[test]
    fn a_return_outside_the_half_angle_or_behind_is_ignored() {
        let at = |angle: f32| Vector::new(angle.cos(), angle.sin()) * 0.9;
        assert_eq!(guard(&[at(0.7)]), Guard::Stop);
        assert_eq!(guard(&[at(-0.7)]), Guard::Stop);
        assert_eq!(guard(&[at(0.9)]), Guard::Go);
        assert_eq!(guard(&[at(-0.9)]), Guard::Go);
        assert_eq!(guard(&[Vector::new(-0.9, 0.0)]), Guard::Go);
    }

    #[test]
    fn without_a_target_the_rover_goes() {
        let config = NavigatorConfig::default();
        let close = [Vector::new(0.5, 0.0)];
        assert_eq!(
            guard_for(&config, &close, 0.3, Vector::ZERO, None),
            Guard::Go
        );
        // A target where the rover already is gives no direction either.
        let here = Some(Vector::ZERO);
        assert_eq!(
            guard_for(&config, &close, 0.3, Vector::ZERO, here),
            Guard::Go
        );
    }
}
