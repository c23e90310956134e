//! The control loop: drive waypoints in the physics world with a `WaypointController` until
//! the rover arrives, touches something static, or runs out of time, recording a `Trajectory`
//! (poses, wheel speeds and commands, cross-track error, contacts, the movers) and its
//! figures. Blind, the rover follows its first waypoints; with a [`Navigator`] the same loop
//! senses, guards and repairs the plan each step.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::controller::WaypointController;
use super::movers::MoverPose;
use super::navigator::{Guard, Navigator, Perception};
use super::physics::{ContactEvent, Physics, PhysicsConfig};
use super::rover::{RoverState, WheelCommand};
use super::waypoints::Waypoints;
use crate::grid::{Cell, OccupancyGrid};
use crate::world::World;

/// How a drive is run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExecuteOptions {
    /// The physics world's constants.
    pub physics: PhysicsConfig,
    /// Simulated time after which the drive ends as a timeout, s.
    pub max_sim_seconds: f64,
    /// End the drive at the first contact with a wall or static obstacle
    /// (`Outcome::Collided`). When false the rover keeps driving (pushed around by what it
    /// hits) and every contact is counted. Contacts with movers never end the drive: each is
    /// counted and the rover goes on.
    pub stop_on_contact: bool,
    /// Seed of the movers' random parts and the lidar's noise.
    #[serde(default)]
    pub seed: u64,
}

impl Default for ExecuteOptions {
    fn default() -> Self {
        Self {
            physics: PhysicsConfig::default(),
            max_sim_seconds: 600.0,
            stop_on_contact: true,
            seed: 0,
        }
    }
}

/// How a drive ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Within the controller's goal tolerance of the last waypoint.
    Reached,
    /// Stopped at the first contact with an obstacle or wall (`stop_on_contact`).
    Collided,
    /// `max_sim_seconds` passed first.
    Timeout,
    /// A pilot's last path ended short of the goal, and the rover stopped there.
    Stranded,
}

impl Outcome {
    /// `reached`, `collided`, `timeout` or `stranded`, as in the JSON report.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Collided => "collided",
            Outcome::Timeout => "timeout",
            Outcome::Stranded => "stranded",
        }
    }
}

/// The rover at one physics step, taken before the step's command is applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Simulated time, s.
    pub t: f64,
    /// Position, m.
    pub x: f32,
    /// Position, m.
    pub y: f32,
    /// Heading, rad, in (-pi, pi].
    pub heading: f32,
    /// Actual left wheel rim speed, m/s.
    pub left_wheel: f32,
    /// Actual right wheel rim speed, m/s.
    pub right_wheel: f32,
    /// Left wheel speed the controller commanded at this sample, m/s.
    pub left_command: f32,
    /// Right wheel speed the controller commanded at this sample, m/s.
    pub right_command: f32,
    /// Distance from the waypoint polyline, m.
    pub cross_track: f32,
    /// Index of the waypoint segment being followed.
    pub segment: usize,
    /// Forward speed over the ground, m/s.
    pub speed: f32,
    /// Slip ratio of the wheels' mean rim speed against the forward speed
    /// ([`RoverState::slip_ratio`]).
    pub slip: f32,
}

impl Sample {
    /// The sample at time `t` of the rover in `state` under `command`, `cross_track` off the
    /// path on `segment`.
    fn of(
        t: f64,
        state: &RoverState,
        command: WheelCommand,
        cross_track: f32,
        segment: usize,
    ) -> Sample {
        Sample {
            t,
            x: state.x,
            y: state.y,
            heading: state.heading,
            left_wheel: state.wheels.left,
            right_wheel: state.wheels.right,
            left_command: command.left,
            right_command: command.right,
            cross_track,
            segment,
            speed: state.forward_speed,
            slip: state.slip_ratio(),
        }
    }
}

/// A whole drive, as plain data: one sample per physics step (the last one where it ended),
/// the contacts, and how it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The physics step, s.
    pub dt: f32,
    /// The rover at every step, in time order.
    pub samples: Vec<Sample>,
    /// Every contact that began, in time order.
    pub contacts: Vec<ContactEvent>,
    /// How the drive ended.
    pub outcome: Outcome,
    /// Wall-clock time of the simulation, s (the only field that differs between runs).
    pub wall_seconds: f64,
    /// The movers at every sample (empty rows in a world without movers).
    pub movers: Vec<Vec<MoverPose>>,
    /// The smallest distance between the rover's footprint and a mover's over the drive, m
    /// (`None` without movers).
    pub min_mover_clearance_m: Option<f32>,
    /// What the closed loop sensed and decided (empty for a blind drive).
    pub perception: Perception,
}

/// Drives `waypoints` in `world` with `controller`: builds the physics world, then per step
/// reads the rover's state, records it, asks the controller for wheel speeds, and steps.
///
/// ```
/// use rover_sim::sim::{execute, ExecuteOptions, Outcome, WaypointController, Waypoints};
/// let world = rover_sim::world::World::resolve("tiny.ron").unwrap();
/// let task = rover_sim::grid::Task::new(&world).unwrap();
/// let path = Waypoints::for_world(&world, &task.grid, &task.shortest);
/// let drive = execute(&world, &path, &WaypointController::default(), &ExecuteOptions::default());
/// assert_eq!(drive.outcome, Outcome::Reached);
/// assert_eq!(drive.collisions(), 0);
/// ```
pub fn execute(
    world: &World,
    waypoints: &Waypoints,
    controller: &WaypointController,
    options: &ExecuteOptions,
) -> Trajectory {
    drive_loop(world, waypoints, controller, options, None, None)
}

/// What picks the path as the rover goes: called before every physics step, it returns new
/// waypoints (followed from their start) when it has decided anew.
pub type Pilot<'a> = dyn FnMut(&Physics) -> Option<Waypoints> + 'a;

/// Drives like [`execute`], with `pilot` choosing the way as the rover goes (a policy
/// deciding at each cell the rover enters).
/// The drive is `Reached` only when the rover ends in `goal`'s cell of `grid`; a last path
/// that ends short of it leaves the rover `Stranded`.
pub fn execute_piloted(
    world: &World,
    grid: &OccupancyGrid,
    goal: Cell,
    waypoints: &Waypoints,
    controller: &WaypointController,
    options: &ExecuteOptions,
    pilot: &mut Pilot<'_>,
) -> Trajectory {
    let mut trajectory = drive_loop(world, waypoints, controller, options, None, Some(pilot));
    let at_goal = trajectory
        .samples
        .last()
        .is_some_and(|s| grid.cell_at(s.x, s.y) == goal);
    if trajectory.outcome == Outcome::Reached && !at_goal {
        trajectory.outcome = Outcome::Stranded;
    }
    trajectory
}

/// Drives like [`execute`], with `navigator` in the loop: before each step it may scan,
/// repair the plan (the controller then follows the new waypoints from their start) and hold
/// or slow the rover.
pub fn execute_closed_loop(
    world: &World,
    waypoints: &Waypoints,
    controller: &WaypointController,
    options: &ExecuteOptions,
    navigator: Navigator<'_>,
) -> Trajectory {
    drive_loop(world, waypoints, controller, options, Some(navigator), None)
}

fn drive_loop(
    world: &World,
    waypoints: &Waypoints,
    controller: &WaypointController,
    options: &ExecuteOptions,
    mut navigator: Option<Navigator<'_>>,
    mut pilot: Option<&mut Pilot<'_>>,
) -> Trajectory {
    let clock = Instant::now();
    let mut physics = Physics::new(world, &options.physics, options.seed);
    let expected_steps = (options.max_sim_seconds / options.physics.dt as f64).min(1e6) as usize;
    let mut samples = Vec::with_capacity(expected_steps.min(1 << 16));
    let mut movers = Vec::with_capacity(if physics.has_movers() {
        expected_steps.min(1 << 16)
    } else {
        0
    });
    let mut clearance: Option<f32> = None;
    let mut contacts: Vec<ContactEvent> = Vec::new();
    let mut waypoints = waypoints.clone();
    let mut segment = 0;
    let outcome = loop {
        let mut guard = Guard::Go;
        if let Some(nav) = &mut navigator {
            let (repaired, now) = nav.tick(&physics, &waypoints, segment);
            if let Some(repaired) = repaired {
                waypoints = repaired;
                segment = 0;
            }
            guard = now;
        }
        if let Some(decided) = pilot.as_mut().and_then(|p| p(&physics)) {
            waypoints = decided;
            segment = 0;
        }
        let state = physics.rover_state();
        // Getting out of a mover's way, the rover may back up rather than turn round.
        let escaping = navigator.as_ref().is_some_and(|n| !n.heading_for_goal());
        let steer_with = WaypointController {
            allow_reverse: controller.allow_reverse || escaping,
            ..*controller
        };
        let mut steering = steer_with.steer(&world.rover, &waypoints, segment, &state);
        segment = steering.segment;
        match guard {
            Guard::Go => {}
            Guard::Slow => {
                let f = navigator.as_ref().map_or(1.0, |n| n.slow_factor());
                steering.wheels.left *= f;
                steering.wheels.right *= f;
            }
            Guard::Stop => steering.wheels = super::WheelCommand::STOP,
        }
        if physics.has_movers() {
            movers.push(physics.mover_poses().collect());
            if let Some(c) = physics.mover_clearance() {
                clearance = Some(clearance.map_or(c, |m| m.min(c)));
            }
        }
        samples.push(Sample::of(
            physics.time(),
            &state,
            steering.wheels,
            waypoints.distance_to(state.position()),
            segment,
        ));
        if steering.arrived {
            match &navigator {
                // At the end of an escape: stand and wait for the next repair.
                Some(nav) if !nav.heading_for_goal() => steering.wheels = super::WheelCommand::STOP,
                _ => break Outcome::Reached,
            }
        }
        if options.stop_on_contact && contacts.iter().any(|c| c.mover.is_none()) {
            break Outcome::Collided;
        }
        if physics.time() >= options.max_sim_seconds {
            break Outcome::Timeout;
        }
        if let Some(nav) = &mut navigator {
            nav.account(physics.dt());
        }
        contacts.extend(physics.step(steering.wheels));
    };
    Trajectory {
        dt: options.physics.dt,
        samples,
        contacts,
        outcome,
        wall_seconds: clock.elapsed().as_secs_f64(),
        movers,
        min_mover_clearance_m: clearance,
        perception: navigator.map(|n| n.perception).unwrap_or_default(),
    }
}

impl Trajectory {
    /// Ended within the goal tolerance.
    pub fn reached(&self) -> bool {
        self.outcome == Outcome::Reached
    }

    /// Contacts that began between the rover and an obstacle or wall.
    pub fn collisions(&self) -> usize {
        self.contacts.iter().filter(|c| c.mover.is_none()).count()
    }

    /// Contacts that began between the rover and a mover, whoever moved into whom.
    pub fn mover_collisions(&self) -> usize {
        self.contacts.iter().filter(|c| c.mover.is_some()).count()
    }

    /// Simulated seconds from start to end.
    pub fn sim_seconds(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.t)
    }

    /// Distance driven, m (the sum of the steps' displacements).
    pub fn distance_m(&self) -> f64 {
        self.samples
            .windows(2)
            .map(|w| ((w[1].x - w[0].x) as f64).hypot((w[1].y - w[0].y) as f64))
            .sum()
    }

    /// Largest distance from the waypoint polyline, m.
    pub fn max_cross_track_m(&self) -> f64 {
        self.samples
            .iter()
            .map(|s| s.cross_track as f64)
            .fold(0.0, f64::max)
    }

    /// Root mean square distance from the waypoint polyline over all samples, m.
    pub fn rms_cross_track_m(&self) -> f64 {
        if self.samples.is_empty() {
            return 0.0;
        }
        let sum: f64 = self
            .samples
            .iter()
            .map(|s| (s.cross_track as f64).powi(2))
            .sum();
        (sum / self.samples.len() as f64).sqrt()
    }

    /// Simulated seconds per wall-clock second.
    pub fn speed_up(&self) -> f64 {
        self.sim_seconds() / self.wall_seconds.max(1e-9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Obstacle;
    use rapier2d::prelude::Vector;

    fn field(obstacles: Vec<Obstacle>) -> World {
        World {
            obstacles,
            ..World::open_field((12, 6), (1.5, 3.5), (10.5, 3.5))
        }
    }

    fn straight() -> Waypoints {
        Waypoints::from_points([Vector::new(1.5, 3.5), Vector::new(10.5, 3.5)])
    }

    #[test]
    fn figures_of_a_straight_drive() {
        let world = field(vec![]);
        let drive = execute(
            &world,
            &straight(),
            &WaypointController::default(),
            &ExecuteOptions::default(),
        );
        assert_eq!(drive.outcome, Outcome::Reached);
        assert_eq!(drive.outcome.as_str(), "reached");
        let (distance, max_ct, rms_ct) = (
            drive.distance_m(),
            drive.max_cross_track_m(),
            drive.rms_cross_track_m(),
        );
        assert!((distance - 9.0).abs() < 0.06, "{distance}");
        assert!(max_ct < 1e-3, "{max_ct}");
        assert!(rms_ct <= max_ct);
        // 9 m at 1 m/s plus accelerating and braking.
        let seconds = drive.sim_seconds();
        assert!(seconds > 9.0 && seconds < 12.0, "{seconds}");
        let steps = seconds / drive.dt as f64;
        assert!((steps - (drive.samples.len() - 1) as f64).abs() < 1e-6);
    }

    #[test]
    fn times_out_when_blocked_without_stopping_on_contact() {
        let world = field(vec![Obstacle::Box {
            center: (6.0, 3.0),
            half_extents: (0.5, 3.0),
            angle: 0.0,
        }]);
        let options = ExecuteOptions {
            max_sim_seconds: 20.0,
            stop_on_contact: false,
            ..Default::default()
        };
        let drive = execute(
            &world,
            &straight(),
            &WaypointController::default(),
            &options,
        );
        assert_eq!(drive.outcome, Outcome::Timeout);
        assert!(drive.collisions() >= 1);
        assert_eq!(drive.contacts[0].obstacle, Some(0));
        // Pressed against the wall's face at x = 5.5, never through it.
        assert!(
            drive.samples.iter().all(|s| s.x < 5.5 - 0.28),
            "went through"
        );
    }
}
