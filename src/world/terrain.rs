//! `TerrainMap`: a world's terrain zones as placed parry shapes, for the question asked
//! many times a second: which ground is at a point (the last zone containing it, else the
//! world's default ground, else none: the rover's ideal ground). The grounds themselves and
//! their model are in `ground.rs`.

use rapier2d::parry::math::{Pose, Vector};
use rapier2d::parry::shape::SharedShape;

use super::ground::{Ground, GroundProps};
use super::spec::World;

/// The terrain of a world as placed parry shapes, for the questions asked many times a
/// second: which ground is at a point.
#[derive(Clone)]
pub struct TerrainMap {
    zones: Vec<(Pose, SharedShape, Ground)>,
    default: Option<Ground>,
}

impl TerrainMap {
    /// The world's zones and default ground.
    pub fn new(world: &World) -> TerrainMap {
        TerrainMap {
            zones: world
                .terrain
                .iter()
                .map(|z| {
                    let (pose, shape) = z.shape.shape();
                    (pose, shape, z.ground)
                })
                .collect(),
            default: world.ground,
        }
    }

    /// Whether the world has any terrain (a default ground or a zone).
    pub fn is_some(&self) -> bool {
        self.default.is_some() || !self.zones.is_empty()
    }

    /// The ground at `(x, y)`: the last zone containing it, else the default; `None`: the
    /// rover's ideal ground.
    pub fn ground_at(&self, x: f32, y: f32) -> Option<Ground> {
        let point = Vector::new(x, y);
        self.zones
            .iter()
            .rev()
            .find(|(pose, shape, _)| shape.contains_point(pose, point))
            .map(|(_, _, g)| *g)
            .or(self.default)
    }

    /// The numbers of the ground at `(x, y)`, with `ideal` where the world has none.
    pub fn props_at(&self, x: f32, y: f32, ideal: GroundProps) -> GroundProps {
        self.ground_at(x, y).map_or(ideal, Ground::props)
    }
}

impl std::fmt::Debug for TerrainMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TerrainMap")
            .field("zones", &self.zones.len())
            .field("default", &self.default)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Obstacle, Zone};

    #[test]
    fn later_zones_win_and_the_default_fills_the_rest() {
        let mut world = World::open_field((10, 10), (1.5, 1.5), (8.5, 8.5));
        world.ground = Some(Ground::Grass);
        world.terrain = vec![
            Zone {
                shape: Obstacle::Box {
                    center: (5.0, 5.0),
                    half_extents: (2.0, 2.0),
                    angle: 0.0,
                },
                ground: Ground::Mud,
            },
            Zone {
                shape: Obstacle::Circle {
                    center: (5.0, 5.0),
                    radius: 1.0,
                },
                ground: Ground::Gravel,
            },
        ];
        let map = TerrainMap::new(&world);
        assert_eq!(map.ground_at(5.0, 5.0), Some(Ground::Gravel));
        assert_eq!(map.ground_at(3.5, 5.0), Some(Ground::Mud));
        assert_eq!(map.ground_at(0.5, 0.5), Some(Ground::Grass));
        world.ground = None;
        assert_eq!(TerrainMap::new(&world).ground_at(0.5, 0.5), None);
    }
}
