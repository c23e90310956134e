//! The differential-drive rover: wheel commands, the rover's state, and how two wheel speeds
//! drive a dynamic rapier body. Wheel speeds obey the world's speed and acceleration limits
//! and the speed cap of the ground under each wheel; the ground acts on the body only through
//! the two wheel hubs, each with a friction-bounded grip (`traction.rs` gives the model), so
//! the rover stays a dynamic body that is stopped by whatever it runs into.

use rapier2d::prelude::{
    ActiveEvents, ColliderBuilder, ColliderHandle, ColliderSet, RigidBodyBuilder, RigidBodyHandle,
    RigidBodySet,
};
use rapier2d::prelude::{Pose, Vector};

use super::traction::{HubDemand, Load, hub_impulse};
use crate::world::{GroundProps, RoverSpec, TerrainMap, World};

/// Left and right wheel rim speeds in m/s; positive drives forward.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelCommand {
    /// Left wheel rim speed, m/s.
    pub left: f32,
    /// Right wheel rim speed, m/s.
    pub right: f32,
}

impl WheelCommand {
    /// Both wheels at rest.
    pub const STOP: WheelCommand = WheelCommand {
        left: 0.0,
        right: 0.0,
    };

    /// The wheel speeds that give forward speed `v` (m/s) and yaw rate `omega` (rad/s,
    /// counter-clockwise) on wheels `wheel_base` metres apart.
    ///
    /// ```
    /// use rover_sim::sim::WheelCommand;
    /// let turn = WheelCommand::from_twist(0.0, 2.0, 0.5);
    /// assert_eq!((turn.left, turn.right), (-0.5, 0.5));
    /// ```
    pub fn from_twist(v: f32, omega: f32, wheel_base: f32) -> WheelCommand {
        let half = 0.5 * omega * wheel_base;
        WheelCommand {
            left: v - half,
            right: v + half,
        }
    }

    /// Forward speed (m/s) and yaw rate (rad/s) of these wheel speeds.
    pub fn twist(self, wheel_base: f32) -> (f32, f32) {
        (
            0.5 * (self.left + self.right),
            (self.right - self.left) / wheel_base,
        )
    }

    /// What the wheels can actually do within one step of `dt` seconds from `current`: each
    /// speed clamped to `max_wheel_speed` and to the speed cap of the ground under it
    /// (`ground_caps`, left and right; infinite: none), then moved toward it by at most
    /// `max_wheel_accel * dt`. Non-finite commands are treated as a stop, so a bad controller
    /// cannot poison the body.
    pub fn limited(
        self,
        current: WheelCommand,
        spec: &RoverSpec,
        dt: f32,
        ground_caps: (f32, f32),
    ) -> WheelCommand {
        let step = spec.max_wheel_accel * dt;
        let one = |want: f32, now: f32, cap: f32| {
            let want = if want.is_finite() { want } else { 0.0 };
            let top = spec.max_wheel_speed.min(cap);
            let want = want.clamp(-top, top);
            now + (want - now).clamp(-step, step)
        };
        WheelCommand {
            left: one(self.left, current.left, ground_caps.0),
            right: one(self.right, current.right, ground_caps.1),
        }
    }
}

/// A snapshot of the rover: pose, body velocities (in the rover's frame) and wheel speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoverState {
    /// Position of the axle centre (the body's centre of mass), metres.
    pub x: f32,
    /// Position of the axle centre, metres.
    pub y: f32,
    /// Heading in radians, counter-clockwise from +x, in (-pi, pi].
    pub heading: f32,
    /// Body velocity along the heading, m/s.
    pub forward_speed: f32,
    /// Body velocity to the rover's left; zero while the wheels grip, m/s.
    pub lateral_speed: f32,
    /// Yaw rate, rad/s, counter-clockwise.
    pub yaw_rate: f32,
    /// The wheels' actual rim speeds (the last command after the wheel limits), m/s.
    pub wheels: WheelCommand,
}

impl RoverState {
    /// The position as a vector.
    pub fn position(&self) -> Vector {
        Vector::new(self.x, self.y)
    }

    /// The slip ratio of the wheels' mean rim speed r against the forward speed v,
    /// (r - v) / max(|r|, |v|, 0.05 m/s): 0 while the wheels grip, toward 1 as they spin.
    pub fn slip_ratio(&self) -> f32 {
        let rim = 0.5 * (self.wheels.left + self.wheels.right);
        let v = self.forward_speed;
        (rim - v) / rim.abs().max(v.abs()).max(0.05)
    }
}

/// The rover in a rapier world: its body and collider handles, its limits and its wheels.
///
/// The drive model: each step the two wheel rim speeds are limited (speed, acceleration, the
/// ground's cap), then each hub receives the ground impulse that would make the hub's velocity
/// match its wheel: along the heading the rim speed, sideways zero (lateral grip), bounded by
/// the ground's slip curve and friction circle and less its rolling resistance (`traction.rs`).
/// A rover pushing into an obstacle spins its wheels instead of driving through it: the
/// contact solver has the last word.
#[derive(Clone, Debug)]
pub struct DiffDrive {
    spec: RoverSpec,
    body: RigidBodyHandle,
    collider: ColliderHandle,
    wheels: WheelCommand,
    /// The rover's weight on its wheels.
    load: Load,
    /// The world's grounds, and the ideal ground where it has none.
    terrain: TerrainMap,
    ideal: GroundProps,
    /// The grounds under the left and right hub at the last step.
    under: [GroundProps; 2],
    /// Whether the next steps let the wheels roll freely (no drive torque).
    coasting: bool,
}

impl DiffDrive {
    /// Adds the rover to the sets at the world's start pose, at rest. `traction` is the
    /// tyre-ground friction coefficient and `gravity` (m/s^2) sets the wheels' normal load;
    /// the physics world itself has no gravity because it is seen from above.
    pub(crate) fn spawn(
        world: &World,
        traction: f32,
        gravity: f32,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> DiffDrive {
        let spec = world.rover;
        let body = bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(Pose::new(
                    Vector::new(world.start.0, world.start.1),
                    world.start_heading,
                ))
                // A rover waiting to turn must not be put to sleep by the island manager.
                .can_sleep(false),
        );
        let collider = colliders.insert_with_parent(
            ColliderBuilder::ball(spec.radius)
                .mass(spec.mass)
                .friction(0.5)
                .restitution(0.0)
                .active_events(ActiveEvents::COLLISION_EVENTS),
            body,
            bodies,
        );
        // Mass properties are otherwise only computed inside the first step, and the first
        // wheel impulses are applied before it.
        bodies[body].recompute_mass_properties_from_colliders(colliders);
        let ideal = GroundProps::ideal(traction);
        DiffDrive {
            spec,
            body,
            collider,
            wheels: WheelCommand::STOP,
            load: Load {
                mass: spec.mass,
                gravity,
            },
            terrain: TerrainMap::new(world),
            ideal,
            under: [ideal; 2],
            coasting: false,
        }
    }

    /// The rover's limits and body.
    pub fn spec(&self) -> &RoverSpec {
        &self.spec
    }

    /// The rapier body.
    pub fn body(&self) -> RigidBodyHandle {
        self.body
    }

    /// The rapier collider (the disc footprint), the one with collision events.
    pub fn collider(&self) -> ColliderHandle {
        self.collider
    }

    /// The rover's current state.
    pub fn state(&self, bodies: &RigidBodySet) -> RoverState {
        let body = &bodies[self.body];
        let rot = body.rotation();
        let forward = Vector::new(rot.cos(), rot.sin());
        let v = body.linvel();
        let p = body.translation();
        RoverState {
            x: p.x,
            y: p.y,
            heading: rot.angle(),
            forward_speed: v.dot(forward),
            lateral_speed: v.dot(forward.perp()),
            yaw_rate: body.angvel(),
            wheels: self.wheels,
        }
    }

    /// The grounds under the left and the right wheel hub at the last step.
    pub fn grounds_under(&self) -> [GroundProps; 2] {
        self.under
    }

    /// Lets the wheels roll freely from the next step on (`true`: no drive torque, only
    /// lateral grip and rolling resistance act), or drives them again (`false`).
    pub fn set_coasting(&mut self, coasting: bool) {
        self.coasting = coasting;
    }

    /// Applies one step of `dt` seconds of wheel drive for `command`: limits the wheel speeds,
    /// then gives each hub its ground impulse. Call once before each physics step.
    pub(crate) fn drive(&mut self, command: WheelCommand, bodies: &mut RigidBodySet, dt: f32) {
        let body = &mut bodies[self.body];
        let rot = *body.rotation();
        let forward = Vector::new(rot.cos(), rot.sin());
        let left = forward.perp();
        let centre = body.center_of_mass();
        let b = self.spec.wheel_base;
        let half = 0.5 * b;
        let hubs = [centre + left * half, centre - left * half];
        if self.terrain.is_some() {
            self.under = hubs.map(|p| self.terrain.props_at(p.x, p.y, self.ideal));
        }
        let caps = (self.under[0].max_speed, self.under[1].max_speed);
        let v = body.linvel();
        let omega = body.angvel();
        // Ground speeds of the hubs along the heading.
        let ground = [v.dot(forward) - omega * half, v.dot(forward) + omega * half];
        self.wheels = match self.coasting {
            true => WheelCommand {
                left: ground[0],
                right: ground[1],
            },
            false => command.limited(self.wheels, &self.spec, dt, caps),
        };
        let mass = body.mass();
        let inertia = body.mass_properties().local_mprops.principal_inertia();

        // Longitudinal slip at each hub: rim speed minus the hub's ground speed along the heading.
        let slip_left = self.wheels.left - ground[0];
        let slip_right = self.wheels.right - ground[1];
        // Impulses that cancel both slips at once: their sum changes the forward speed, their
        // difference (at lever arm b/2) the yaw rate.
        let sum = mass * 0.5 * (slip_left + slip_right);
        let diff = 2.0 * inertia * (slip_right - slip_left) / (b * b);
        // The hubs sit on the axle through the centre of mass, so both see the body's lateral
        // velocity and sideways impulses there add no torque.
        let lateral = -0.5 * mass * v.dot(left);
        let demand = |along: f32, side: usize| HubDemand {
            along,
            lateral,
            rim: [self.wheels.left, self.wheels.right][side],
            ground_speed: ground[side],
            coasting: self.coasting,
        };
        let impulse_left = hub_impulse(
            demand(0.5 * (sum - diff), 0),
            &self.under[0],
            self.load,
            dt,
            forward,
        );
        let impulse_right = hub_impulse(
            demand(0.5 * (sum + diff), 1),
            &self.under[1],
            self.load,
            dt,
            forward,
        );
        body.apply_impulse_at_point(impulse_left, hubs[0], true);
        body.apply_impulse_at_point(impulse_right, hubs[1], true);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> RoverSpec {
        RoverSpec::default()
    }

    #[test]
    fn twist_round_trips() {
        let w = WheelCommand::from_twist(0.7, -1.3, 0.5);
        let (v, omega) = w.twist(0.5);
        assert!((v - 0.7).abs() < 1e-6 && (omega + 1.3).abs() < 1e-6);
    }

    #[test]
    fn limits_cap_speed_and_acceleration() {
        let s = spec();
        let dt = 1.0 / 60.0;
        let mut now = WheelCommand::STOP;
        for _ in 0..200 {
            let next = WheelCommand {
                left: 10.0,
                right: -10.0,
            }
            .limited(now, &s, dt, (f32::INFINITY, f32::INFINITY));
            assert!((next.left - now.left).abs() <= s.max_wheel_accel * dt + 1e-6);
            assert!((next.right - now.right).abs() <= s.max_wheel_accel * dt + 1e-6);
            assert!(next.left.abs() <= s.max_wheel_speed && next.right.abs() <= s.max_wheel_speed);
            now = next;
        }
        assert_eq!(now.left, s.max_wheel_speed);
        assert_eq!(now.right, -s.max_wheel_speed);
    }

    #[test]
    fn non_finite_command_brakes() {
        let s = spec();
        let now = WheelCommand {
            left: 1.0,
            right: 1.0,
        };
        let next = WheelCommand {
            left: f32::NAN,
            right: f32::INFINITY,
        }
        .limited(now, &s, 0.1, (f32::INFINITY, f32::INFINITY));
        assert!((next.left - 0.7).abs() < 1e-6, "{next:?}");
        assert!((next.right - 0.7).abs() < 1e-6, "{next:?}");
    }
}
