//! [`ObstacleIndex`]: which obstacles may touch a box. Their bounding boxes, sorted by left
//! edge, are searched by bisection, so that validating every leg of every mover's patrol
//! against the obstacles costs the few obstacles near the leg, not all of them: a world of 256
//! movers of 1,024 points among 10,000 obstacles took over 120 s to load with the exact test
//! run against every obstacle.

use rapier2d::parry::math::Pose;
use rapier2d::parry::shape::SharedShape;

use super::Obstacle;

/// An axis-aligned box: `(min_x, min_y, max_x, max_y)`.
pub type Bounds = (f32, f32, f32, f32);

/// The obstacles' shapes and bounding boxes, by left edge.
pub struct ObstacleIndex {
    shapes: Vec<(Pose, SharedShape)>,
    /// `(bounds, obstacle index)`, sorted by `min_x`.
    sorted: Vec<(Bounds, usize)>,
    /// The widest obstacle's width: no obstacle starting further left reaches a box.
    widest: f32,
}

impl ObstacleIndex {
    /// The index of `obstacles`.
    pub fn new(obstacles: &[Obstacle]) -> ObstacleIndex {
        let shapes: Vec<(Pose, SharedShape)> = obstacles.iter().map(Obstacle::shape).collect();
        let mut sorted: Vec<(Bounds, usize)> = shapes
            .iter()
            .enumerate()
            .map(|(k, (pose, shape))| {
                let b = shape.compute_aabb(pose);
                ((b.mins.x, b.mins.y, b.maxs.x, b.maxs.y), k)
            })
            .collect();
        sorted.sort_by(|a, b| a.0.0.total_cmp(&b.0.0));
        let widest = sorted.iter().map(|(b, _)| b.2 - b.0).fold(0.0, f32::max);
        ObstacleIndex {
            shapes,
            sorted,
            widest,
        }
    }

    /// The obstacles whose bounding boxes touch `area`, in ascending index, with their shapes.
    pub fn near(&self, area: Bounds) -> Vec<(usize, &(Pose, SharedShape))> {
        let from = self
            .sorted
            .partition_point(|(b, _)| b.0 < area.0 - self.widest);
        let mut found: Vec<usize> = self.sorted[from..]
            .iter()
            .take_while(|(b, _)| b.0 <= area.2)
            .filter(|(b, _)| b.2 >= area.0 && b.1 <= area.3 && b.3 >= area.1)
            .map(|(_, k)| *k)
            .collect();
        found.sort_unstable();
        found.into_iter().map(|k| (k, &self.shapes[k])).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;

    /// Every obstacle whose box touches a probe is found, and no other: checked against a
    /// plain scan over a bundled world's obstacles.
    #[test]
    fn near_finds_exactly_the_obstacles_a_scan_finds() {
        let world = World::resolve("complex.ron").unwrap();
        let index = ObstacleIndex::new(&world.obstacles);
        for i in 0..40 {
            let (x, y) = ((i * 7 % 30) as f32, (i * 11 % 30) as f32);
            let area = (x, y, x + 1.0 + (i % 5) as f32, y + 0.5);
            let scan: Vec<usize> = world
                .obstacles
                .iter()
                .enumerate()
                .filter(|(_, o)| {
                    let (pose, shape) = o.shape();
                    let b = shape.compute_aabb(&pose);
                    b.maxs.x >= area.0
                        && b.mins.x <= area.2
                        && b.maxs.y >= area.1
                        && b.mins.y <= area.3
                })
                .map(|(k, _)| k)
                .collect();
            let near: Vec<usize> = index.near(area).into_iter().map(|(k, _)| k).collect();
            assert_eq!(near, scan, "area {area:?}");
        }
    }
}
