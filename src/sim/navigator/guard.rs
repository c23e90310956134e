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
