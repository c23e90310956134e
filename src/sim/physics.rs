//! The rapier2d world built from a `World`: fixed colliders with the obstacles' own parry
//! shapes (not grid cells) and the arena's four walls, zero gravity (seen from above), a fixed
//! step, the rover, and the movers as kinematic bodies that push the rover. Owns stepping,
//! turning rapier's collision events into contacts, and the scene queries (lidar rays, the
//! rover's clearance to the movers).

use std::sync::mpsc::{Receiver, channel};

use serde::{Deserialize, Serialize};

use rapier2d::parry::query::{self, ShapeCastOptions};
use rapier2d::parry::shape::Ball;
use rapier2d::prelude::{
    ChannelEventCollector, ColliderBuilder, CollisionEvent, ContactForceEvent, PhysicsWorld,
    QueryFilter, Ray, RigidBodyBuilder, RigidBodyHandle, SharedShape, SoftBodyTearEvent,
};
use rapier2d::prelude::{Pose, Vector};

use super::movers::{MoverMotion, MoverPose, SweepHit};
use super::rover::{DiffDrive, RoverState, WheelCommand};
use crate::world::{Mover, World};

/// Physical constants of the execution, with their defaults in units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhysicsConfig {
    /// Fixed time step, s (1/60).
    pub dt: f32,
    /// Tyre-ground friction coefficient: caps each wheel's ground force at
    /// `traction * m g / 2`. 0.8 is rubber on dry dirt; it exceeds what `max_wheel_accel`
    /// asks for, so the wheels only slip when the rover pushes against something.
    pub traction: f32,
    /// Gravity for the wheels' normal load, m/s^2. The rapier world has none (top-down).
    pub gravity: f32,
    /// Rapier's contact prediction distance, m: a collision event fires once the rover is this
    /// close to a collider, or will touch it within the next step. Rapier's default is 0.02;
    /// 0.01 keeps a near miss a few millimetres wide from counting as a collision while
    /// staying twice the solver's allowed penetration.
    pub contact_distance: f32,
    /// Thickness of the arena walls outside the arena, m.
    pub wall_thickness: f32,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            dt: 1.0 / 60.0,
            traction: 0.8,
            gravity: 9.81,
            contact_distance: 0.01,
            wall_thickness: 1.0,
        }
    }
}

/// A contact that began between the rover and a fixed collider.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactEvent {
    /// Simulated time at the end of the step that detected it, s.
    pub t: f64,
    /// Contact point on the obstacle's surface (or the rover's centre if rapier gave none), m.
    pub x: f32,
    /// Contact point, m.
    pub y: f32,
    /// Index of the obstacle in `World::obstacles`, or `None` for an arena wall or a mover.
    pub obstacle: Option<usize>,
    /// Index of the mover in `World::movers`, when the rover touched a mover.
    pub mover: Option<usize>,
}

impl ContactEvent {
    /// What was touched: `obstacle I`, `mover I` or `the arena wall`.
    pub fn what(&self) -> String {
        match (self.obstacle, self.mover) {
            (Some(i), _) => format!("obstacle {i}"),
            (None, Some(i)) => format!("mover {i}"),
            (None, None) => "the arena wall".to_string(),
        }
    }
}

/// The four arena walls as parry shapes outside `[0, width] x [0, height]`, `thickness` thick,
/// overlapping at the corners: left, right, bottom, top.
pub fn arena_walls(world: &World, thickness: f32) -> [(Pose, SharedShape); 4] {
    let (w, h) = world.size;
    let t = 0.5 * thickness;
    let upright = SharedShape::cuboid(t, 0.5 * h + thickness);
    let flat = SharedShape::cuboid(0.5 * w + thickness, t);
    [
        (Pose::translation(-t, 0.5 * h), upright.clone()),
        (Pose::translation(w + t, 0.5 * h), upright),
        (Pose::translation(0.5 * w, -t), flat.clone()),
        (Pose::translation(0.5 * w, h + t), flat),
    ]
}

/// A collider a lidar beam may hit (see [`Physics::lidar_candidates`]).
pub struct LidarTarget<'a> {
    /// Where it is.
    pub pose: &'a Pose,
    /// Its shape.
    pub shape: &'a dyn rapier2d::parry::shape::Shape,
    /// A wall or static obstacle (not a mover).
    pub on_static: bool,
}

/// Collider user data marking an arena wall; obstacles carry their index.
const WALL: u128 = u128::MAX;
/// Collider user data of a mover: this bit plus the mover's index.
const MOVER: u128 = 1 << 64;

/// A mover in the rapier world: its kinematic body, footprint and motion.
struct MoverBody {
    body: RigidBodyHandle,
    shape: SharedShape,
    motion: MoverMotion,
    pose: MoverPose,
}

/// The simulated world: rapier's state, the rover, and the collision-event channel.
///
/// A step runs, in order: the rover's wheel drive (limits, hub impulses), rapier's step
/// (collision detection, contact solver, integration), then the collision events of the
/// rover's collider are drained into [`ContactEvent`]s.
pub struct Physics {
    rapier: PhysicsWorld,
    rover: DiffDrive,
    events: ChannelEventCollector,
    collisions: Receiver<CollisionEvent>,
    // Kept so the collector's other channels stay open; rapier sends nothing on them here.
    _forces: Receiver<ContactForceEvent>,
    _tears: Receiver<SoftBodyTearEvent>,
    movers: Vec<MoverBody>,
    steps: u64,
    dt: f32,
}

impl Physics {
    /// The physics world of a validated `World`, with the rover at rest at its start pose and
    /// the movers where `seed` puts them (`seed` sets every mover's random part).
    pub fn new(world: &World, config: &PhysicsConfig, seed: u64) -> Physics {
        let mut rapier = fixed_world(world, config);
        rapier.integration_parameters.normalized_prediction_distance =
            config.contact_distance / rapier.integration_parameters.length_unit;
        let rover = DiffDrive::spawn(
            world,
            config.traction,
            config.gravity,
            &mut rapier.bodies,
            &mut rapier.colliders,
        );
        let movers = world
            .movers
            .iter()
            .enumerate()
            .map(|(index, mover)| spawn_mover(&mut rapier, mover, index, seed))
            .collect();
        let (collision_tx, collisions) = channel();
        let (force_tx, forces) = channel();
        let (tear_tx, tears) = channel();
        let events = ChannelEventCollector::new(collision_tx, force_tx, tear_tx);
        // The broad phase is otherwise built inside the first step: a scene query (a lidar
        // scan) at time 0 would see nothing. A contact at the start pose is reported by the
        // first step, like any other.
        rapier.detect_collisions(&(), &events);
        Physics {
            rapier,
            rover,
            events,
            collisions,
            _forces: forces,
            _tears: tears,
            movers,
            steps: 0,
            dt: config.dt,
        }
    }

    /// Simulated time, s (steps times dt, counted in whole steps so it never drifts).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt as f64
    }

    /// The fixed step, s.
    pub fn dt(&self) -> f32 {
        self.dt
    }

    /// The rover's current state.
    pub fn rover_state(&self) -> RoverState {
        self.rover.state(&self.rapier.bodies)
    }

    /// The rover.
    pub fn rover(&self) -> &DiffDrive {
        &self.rover
    }

    /// Lets the rover's wheels roll freely from the next step on, or drives them again
    /// ([`DiffDrive::set_coasting`]): how a coast-down test measures rolling resistance.
    pub fn set_coasting(&mut self, coasting: bool) {
        self.rover.set_coasting(coasting);
    }

    /// Advances one fixed step with the wheels commanded to `command`, and returns the
    /// contacts of the rover that began during it.
    pub fn step(&mut self, command: WheelCommand) -> Vec<ContactEvent> {
        self.move_movers();
        self.rover.drive(command, &mut self.rapier.bodies, self.dt);
        self.rapier.step_with_events(&(), &self.events);
        self.steps += 1;
        let t = self.time();
        let mut contacts = Vec::new();
        while let Ok(event) = self.collisions.try_recv() {
            if let CollisionEvent::Started(a, b, _) = event {
                let rover = self.rover.collider();
                let (other, other_is_first) = if a == rover { (b, false) } else { (a, true) };
                let Some(collider) = self.rapier.colliders.get(other) else {
                    continue;
                };
                let (obstacle, mover) = match collider.user_data {
                    WALL => (None, None),
                    data if data & MOVER != 0 => (None, Some((data & !MOVER) as usize)),
                    index => (Some(index as usize), None),
                };
                let at = self.contact_point(a, b, other_is_first);
                contacts.push(ContactEvent {
                    t,
                    x: at.x,
                    y: at.y,
                    obstacle,
                    mover,
                });
            }
        }
        contacts
    }

    /// Sets every mover's next pose (rapier moves kinematic bodies to it during the step, pushing
    /// the rover out of the way).
    fn move_movers(&mut self) {
        let t = self.time();
        let dt = self.dt;
        let world = &self.rapier;
        for mover in &mut self.movers {
            let shape = &mover.shape;
            mover.pose = mover.motion.advance(t, dt, |pose, motion| {
                sweep_fixed(world, shape, pose, motion)
            });
        }
        for mover in &self.movers {
            let p = mover.pose;
            self.rapier.bodies[mover.body]
                .set_next_kinematic_position(Pose::new(Vector::new(p.x, p.y), p.heading));
        }
    }

    /// Where every mover is, in `World::movers` order.
    pub fn mover_poses(&self) -> impl Iterator<Item = MoverPose> + '_ {
        self.movers.iter().map(|m| m.pose)
    }

    /// Whether the world has movers.
    pub fn has_movers(&self) -> bool {
        !self.movers.is_empty()
    }

    /// The smallest distance between the rover's footprint and a mover's, m (0 when touching),
    /// or `None` without movers.
    pub fn mover_clearance(&self) -> Option<f32> {
        let state = self.rover_state();
        let rover = Ball::new(self.rover.spec().radius);
        let at = Pose::translation(state.x, state.y);
        self.movers
            .iter()
            .map(|m| {
                let pose = Pose::new(Vector::new(m.pose.x, m.pose.y), m.pose.heading);
                query::distance(&at, &rover, &pose, &*m.shape).map_or(0.0, |d| d.distance)
            })
            .reduce(f32::min)
    }

    /// Every collider but the rover's whose bounding box (as rapier's broad phase keeps it)
    /// meets the square of half side `range` around `origin`, with its pose, shape and whether
    /// it is a wall or static obstacle: what a lidar scan from `origin` can hit. One broad-phase
    /// query per scan, then each beam is tested against these few shapes only.
    pub fn lidar_candidates(&self, origin: Vector, range: f32) -> Vec<LidarTarget<'_>> {
        let filter = QueryFilter::default().exclude_rigid_body(self.rover.body());
        let aabb = rapier2d::parry::bounding_volume::Aabb::new(
            origin - Vector::splat(range),
            origin + Vector::splat(range),
        );
        self.rapier
            .intersect_aabb_conservative(aabb, filter)
            .map(|(_, co)| LidarTarget {
                pose: co.position(),
                shape: co.shape(),
                on_static: co.parent().is_none(),
            })
            .collect()
    }

    /// The distance along a ray to the first wall or static obstacle within `max`: what the
    /// static map predicts a beam to see.
    pub fn ray_to_static(&self, origin: Vector, dir: Vector, max: f32) -> Option<f32> {
        self.rapier
            .cast_ray(&Ray::new(origin, dir), max, true, QueryFilter::only_fixed())
            .map(|(_, d)| d)
    }

    /// Where the pair touches, on the other collider's surface: its deepest contact point.
    fn contact_point(
        &self,
        a: rapier2d::prelude::ColliderHandle,
        b: rapier2d::prelude::ColliderHandle,
        other_is_first: bool,
    ) -> Vector {
        let state = self.rover_state();
        let fallback = state.position();
        let Some(pair) = self.rapier.narrow_phase.contact_pair(a, b) else {
            return fallback;
        };
        let Some((manifold, contact)) = pair.find_deepest_contact() else {
            return fallback;
        };
        // The pair's own order may differ from the event's.
        let (first, local) = if (pair.collider1 == a) == other_is_first {
            (pair.collider1, (manifold.subshape_pos1(), contact.local_p1))
        } else {
            (pair.collider2, (manifold.subshape_pos2(), contact.local_p2))
        };
        match self.rapier.colliders.get(first) {
            Some(co) => {
                let (sub, p) = local;
                // A sub-shape pose only exists for composite shapes; obstacles are single shapes.
                let p = sub.map_or(p, |pose| pose.transform_point(p));
                co.position().transform_point(p)
            }
            None => fallback,
        }
    }
}

/// A rapier world without gravity (seen from above) at the fixed step, holding the world's
/// static obstacles (user data: their index) and the arena walls (`WALL`) as fixed colliders.
fn fixed_world(world: &World, config: &PhysicsConfig) -> PhysicsWorld {
    let mut rapier = PhysicsWorld::new();
    rapier.gravity = Vector::ZERO;
    rapier.integration_parameters.dt = config.dt;
    for (index, obstacle) in world.obstacles.iter().enumerate() {
        let (pose, shape) = obstacle.shape();
        rapier.colliders.insert(
            ColliderBuilder::new(shape)
                .position(pose)
                .user_data(index as u128),
        );
    }
    for (pose, shape) in arena_walls(world, config.wall_thickness) {
        rapier
            .colliders
            .insert(ColliderBuilder::new(shape).position(pose).user_data(WALL));
    }
    rapier
}

/// The first fixed collider that a mover's footprint at `pose`, swept by `motion`, meets.
fn sweep_fixed(
    world: &PhysicsWorld,
    shape: &SharedShape,
    pose: MoverPose,
    motion: Vector,
) -> Option<SweepHit> {
    let at = Pose::new(Vector::new(pose.x, pose.y), pose.heading);
    let options = ShapeCastOptions {
        max_time_of_impact: 1.0,
        target_distance: 0.0,
        stop_at_penetration: false,
        compute_impact_geometry_on_penetration: true,
    };
    world
        .cast_shape(&at, motion, &**shape, options, QueryFilter::only_fixed())
        .map(|(_, hit)| SweepHit {
            fraction: hit.time_of_impact,
            normal: hit.normal1,
        })
}

/// A world's movers stepped on their own, without the rover: the same fixed step, the same
/// sweeps against the same fixed colliders and the same seeded motion as in [`Physics`]
/// (movers are kinematic, so the rover never changes where they go). This is what the grid
/// task reads its movers' cells from.
pub struct MoverClock {
    fixed: PhysicsWorld,
    movers: Vec<(SharedShape, MoverMotion, MoverPose)>,
    steps: u64,
    dt: f32,
}

impl MoverClock {
    /// The movers of a validated `world` at time 0 of the drive seeded with `seed`.
    pub fn new(world: &World, config: &PhysicsConfig, seed: u64) -> MoverClock {
        let mut fixed = fixed_world(world, config);
        // Builds the broad phase, so that the first sweeps see the colliders.
        fixed.detect_collisions(&(), &());
        let movers = world
            .movers
            .iter()
            .enumerate()
            .map(|(index, mover)| {
                let motion = MoverMotion::new(mover, index, seed);
                let pose = motion.pose();
                (mover.shape.shape(), motion, pose)
            })
            .collect();
        MoverClock {
            fixed,
            movers,
            steps: 0,
            dt: config.dt,
        }
    }

    /// Simulated time, s (whole steps times dt, as [`Physics::time`]).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt as f64
    }

    /// Steps the movers to the whole step nearest `t` (never back).
    pub fn run_until(&mut self, t: f64) {
        let target = (t / self.dt as f64).round() as u64;
        while self.steps < target {
            let now = self.time();
            let (dt, fixed) = (self.dt, &self.fixed);
            for (shape, motion, pose) in &mut self.movers {
                *pose = motion.advance(now, dt, |p, m| sweep_fixed(fixed, shape, p, m));
            }
            self.steps += 1;
        }
    }

    /// Where every mover is now, in `World::movers` order.
    pub fn poses(&self) -> impl Iterator<Item = MoverPose> + '_ {
        self.movers.iter().map(|m| m.2)
    }
}

/// Adds a mover as a kinematic body with its footprint, at its first pose.
fn spawn_mover(rapier: &mut PhysicsWorld, mover: &Mover, index: usize, seed: u64) -> MoverBody {
    let motion = MoverMotion::new(mover, index, seed);
    let pose = motion.pose();
    let shape = mover.shape.shape();
    let body = rapier.bodies.insert(
        RigidBodyBuilder::kinematic_position_based()
            .pose(Pose::new(Vector::new(pose.x, pose.y), pose.heading)),
    );
    rapier.colliders.insert_with_parent(
        ColliderBuilder::new(shape.clone()).user_data(MOVER | index as u128),
        body,
        &mut rapier.bodies,
    );
    MoverBody {
        body,
        shape,
        motion,
        pose,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Obstacle;

    fn open_world() -> World {
        World {
            name: "open".into(),
            size: (10.0, 6.0),
            grid: crate::world::GridSize { cols: 10, rows: 6 },
            start: (2.0, 3.0),
            goal: (8.0, 3.0),
            start_heading: 0.0,
            rover: Default::default(),
            obstacles: vec![Obstacle::Circle {
                center: (5.0, 5.0),
                radius: 0.5,
            }],
            movers: vec![],
            ground: None,
            terrain: vec![],
        }
    }

    #[test]
    fn builds_obstacles_walls_and_rover() {
        let physics = Physics::new(&open_world(), &PhysicsConfig::default(), 0);
        // One obstacle, four walls, the rover.
        assert_eq!(physics.rapier.colliders.len(), 6);
        assert_eq!(physics.rapier.bodies.len(), 1);
        assert_eq!(physics.rapier.gravity, Vector::ZERO);
        let s = physics.rover_state();
        assert_eq!((s.x, s.y, s.heading), (2.0, 3.0, 0.0));
        assert!((physics.rapier.bodies[physics.rover.body()].mass() - 20.0).abs() < 1e-4);
    }

    #[test]
    fn driving_into_a_wall_raises_a_wall_contact() {
        let mut world = open_world();
        world.start = (9.0, 3.0);
        let mut physics = Physics::new(&world, &PhysicsConfig::default(), 0);
        let full = WheelCommand {
            left: 1.5,
            right: 1.5,
        };
        let mut contacts = Vec::new();
        for _ in 0..120 {
            contacts.extend(physics.step(full));
        }
        assert_eq!(contacts.len(), 1, "{contacts:?}");
        let c = contacts[0];
        assert_eq!(c.obstacle, None);
        assert!((c.x - 10.0).abs() < 0.05, "{c:?}");
        // Stopped by the wall: the rover's edge is at the wall, not through it.
        let s = physics.rover_state();
        assert!(s.x < 10.0 - 0.3 + 0.02, "{s:?}");
    }
}
