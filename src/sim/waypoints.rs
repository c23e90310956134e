//! Waypoints: the metric polyline the rover follows. Built from a cell path (cell centres,
//! repeated and collinear points merged), optionally smoothed any-angle with every shortcut
//! proven free by a parry shape cast of the rover's footprint, and measured (length,
//! cross-track distance).

use rapier2d::parry::query::{self, ShapeCastOptions};
use rapier2d::parry::shape::Ball;
use rapier2d::prelude::{Pose, Vector};

use super::physics::arena_walls;
use crate::grid::{Cell, OccupancyGrid};
use crate::world::World;

/// Points closer than this (m) are one point.
const SAME_POINT: f32 = 1e-4;

/// A polyline of metric waypoints, first point where the rover starts.
///
/// No two consecutive points coincide and no interior point lies on the straight line
/// through its neighbours in the same direction.
///
/// ```
/// use rover_sim::sim::Waypoints;
/// use rapier2d::prelude::Vector;
/// let w = Waypoints::from_points([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 1.0)]
///     .map(|(x, y)| Vector::new(x, y)));
/// assert_eq!(w.points().len(), 3);
/// assert_eq!(w.length(), 3.0);
/// assert_eq!(w.distance_to(Vector::new(1.0, 0.25)), 0.25);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoints {
    points: Vec<Vector>,
}

impl Waypoints {
    /// Waypoints through `points` in order, repeats and collinear interior points dropped.
    pub fn from_points(points: impl IntoIterator<Item = Vector>) -> Waypoints {
        let mut out: Vec<Vector> = Vec::new();
        for p in points {
            if out.last().is_some_and(|q| q.distance(p) < SAME_POINT) {
                continue;
            }
            // Merge while the last point is a straight pass-through (not a reversal).
            while out.len() >= 2 {
                let (a, b) = (out[out.len() - 2], out[out.len() - 1]);
                let (ab, bp) = (b - a, p - b);
                let straight =
                    ab.perp_dot(bp).abs() <= 1e-5 * ab.length() * bp.length() && ab.dot(bp) > 0.0;
                if !straight {
                    break;
                }
                out.pop();
            }
            out.push(p);
        }
        Waypoints { points: out }
    }

    /// The centres of a cell path, merged.
    pub fn from_cells(grid: &OccupancyGrid, cells: &[Cell]) -> Waypoints {
        Waypoints::from_points(cells.iter().map(|c| {
            let (x, y) = grid.cell_center(*c);
            Vector::new(x, y)
        }))
    }

    /// The waypoints for driving a cell path in `world`: from the world's start point through
    /// the cell centres to its goal point. Start and goal lie anywhere in their cells; the
    /// rover first drives to the start cell's centre and ends at the goal point, so between
    /// the two it stays on the centre lines the grid's clearance was computed for.
    pub fn for_world(world: &World, grid: &OccupancyGrid, cells: &[Cell]) -> Waypoints {
        let start = Vector::new(world.start.0, world.start.1);
        let goal = Vector::new(world.goal.0, world.goal.1);
        let centres = cells.iter().map(|c| {
            let (x, y) = grid.cell_center(*c);
            Vector::new(x, y)
        });
        Waypoints::from_points(std::iter::once(start).chain(centres).chain([goal]))
    }

    /// The points, in driving order.
    pub fn points(&self) -> &[Vector] {
        &self.points
    }

    /// The last point, where the drive ends.
    pub fn goal(&self) -> Option<Vector> {
        self.points.last().copied()
    }

    /// Polyline length in metres.
    pub fn length(&self) -> f32 {
        self.points.windows(2).map(|w| w[0].distance(w[1])).sum()
    }

    /// Distance from `p` to the nearest point of the polyline (the cross-track error), m.
    pub fn distance_to(&self, p: Vector) -> f32 {
        match self.points.as_slice() {
            [] => f32::INFINITY,
            [only] => only.distance(p),
            points => points
                .windows(2)
                .map(|w| distance_to_segment(p, w[0], w[1]))
                .fold(f32::INFINITY, f32::min),
        }
    }

    /// Any-angle smoothing: from each kept point, skip ahead to the last point of the
    /// run that the rover's footprint grown by its margin (`radius + margin`) can reach in a
    /// straight line without touching an obstacle or an arena wall, as proven by a parry shape
    /// cast. A segment of the original path is always kept when no shortcut is free, so the
    /// result never cuts a corner the rover cannot pass.
    pub fn smoothed(&self, world: &World) -> Waypoints {
        let footprint = Ball::new(world.rover.radius + world.rover.margin);
        let mut shapes: Vec<_> = world.obstacles.iter().map(|o| o.shape()).collect();
        shapes.extend(arena_walls(world, 1.0));
        let free = |a: Vector, b: Vector| {
            let motion = b - a;
            let swept_min = a.min(b) - Vector::splat(footprint.radius);
            let swept_max = a.max(b) + Vector::splat(footprint.radius);
            shapes.iter().all(|(pose, shape)| {
                let aabb = shape.compute_aabb(pose);
                let apart = aabb.maxs.x < swept_min.x
                    || aabb.maxs.y < swept_min.y
                    || aabb.mins.x > swept_max.x
                    || aabb.mins.y > swept_max.y;
                apart
                    || matches!(
                        query::cast_shapes(
                            &Pose::from_translation(a),
                            motion,
                            &footprint,
                            pose,
                            Vector::ZERO,
                            &**shape,
                            ShapeCastOptions::with_max_time_of_impact(1.0),
                        ),
                        // Unsupported pairs cannot occur (ball against cuboid, ball or convex
                        // polygon); if one did, not shortcutting is the safe answer.
                        Ok(None)
                    )
            })
        };
        let p = &self.points;
        if p.len() < 3 {
            return self.clone();
        }
        let mut out = vec![p[0]];
        let mut i = 0;
        while i + 1 < p.len() {
            let mut j = i + 1;
            while j + 1 < p.len() && free(p[i], p[j + 1]) {
                j += 1;
            }
            out.push(p[j]);
            i = j;
        }
        Waypoints::from_points(out)
    }
}

/// Distance from `p` to the segment `a`-`b`.
fn distance_to_segment(p: Vector, a: Vector, b: Vector) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::shortest_path;
    use crate::world::Obstacle;

    fn v(x: f32, y: f32) -> Vector {
        Vector::new(x, y)
    }

    #[test]
    fn merges_repeats_and_collinear_points_but_keeps_reversals() {
        let w = Waypoints::from_points([
            v(0.0, 0.0),
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(2.0, 0.0),
            v(2.0, 1.0),
            v(2.0, 3.0),
            v(2.0, 2.0),
        ]);
        assert_eq!(
            w.points(),
            &[v(0.0, 0.0), v(2.0, 0.0), v(2.0, 3.0), v(2.0, 2.0)]
        );
    }

    #[test]
    fn cross_track_is_the_distance_to_the_nearest_segment() {
        let w = Waypoints::from_points([v(0.0, 0.0), v(4.0, 0.0), v(4.0, 4.0)]);
        assert!((w.distance_to(v(2.0, 0.3)) - 0.3).abs() < 1e-6);
        assert!((w.distance_to(v(4.5, 2.0)) - 0.5).abs() < 1e-6);
        assert!((w.distance_to(v(5.0, -1.0)) - 2f32.sqrt()).abs() < 1e-6);
        assert_eq!(w.length(), 8.0);
    }

    fn world_with(obstacles: Vec<Obstacle>) -> World {
        World {
            obstacles,
            ..World::open_field((10, 10), (0.5, 0.5), (9.5, 9.5))
        }
    }

    #[test]
    fn smoothing_an_open_field_gives_one_straight_line() {
        let world = world_with(vec![]);
        let grid = OccupancyGrid::from_world(&world);
        let cells = shortest_path(&grid, grid.cell_at(0.5, 0.5), grid.cell_at(9.5, 9.5)).unwrap();
        let path = Waypoints::for_world(&world, &grid, &cells);
        assert!(path.points().len() >= 3);
        let smooth = path.smoothed(&world);
        assert_eq!(smooth.points(), &[v(0.5, 0.5), v(9.5, 9.5)]);
    }

    #[test]
    fn smoothing_never_cuts_an_obstacle_corner() {
        // A wall from x = 2 to 8 at y = 4.5..5.5; the path must go round its end.
        let world = world_with(vec![Obstacle::Box {
            center: (4.0, 5.0),
            half_extents: (4.0, 0.5),
            angle: 0.0,
        }]);
        let grid = OccupancyGrid::from_world(&world);
        let cells = shortest_path(&grid, grid.cell_at(0.5, 0.5), grid.cell_at(0.5, 9.5)).unwrap();
        let path = Waypoints::from_cells(&grid, &cells);
        let smooth = path.smoothed(&world);
        assert!(smooth.length() < path.length(), "{smooth:?}");
        let footprint = world.rover.radius + world.rover.margin;
        let (pose, shape) = world.obstacles[0].shape();
        // Sample every shortcut finely: the footprint plus margin never touches the wall.
        for seg in smooth.points().windows(2) {
            for k in 0..=200 {
                let p = seg[0].lerp(seg[1], k as f32 / 200.0);
                let d = shape.distance_to_point(&pose, p, true);
                assert!(d >= footprint - 1e-3, "{p:?} is {d} from the wall");
            }
        }
    }
}
