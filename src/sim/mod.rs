//! Physics execution: the rapier2d world, the differential-drive rover, the movers, the lidar,
//! waypoints, the waypoint controller, and the control loop (blind, or closed through a
//! `Navigator` that senses and repairs the plan) that turns a planned path into a `Trajectory`;
//! and the grid task's movers, cell by cell from the same mover clock (`GridMovers`).
pub use controller::{Steering, WaypointController};
pub use execute::{
    ExecuteOptions, Outcome, Pilot, Sample, Trajectory, execute, execute_closed_loop,
    execute_piloted,
};
pub use grid_movers::{GridMovers, MoverDraw, TRAINING_SEEDS_FROM, TRAINING_VARIANTS};
pub use lidar::{Beam, Lidar, Scan};
pub use movers::{MoverMotion, MoverPose, SweepHit};
pub use navigator::{
    AstarRepair, Guard, Navigator, NavigatorConfig, Perception, Repair, Replan, ReplanReason,
};
pub use physics::{ContactEvent, MoverClock, Physics, PhysicsConfig, arena_walls};
pub use rover::{DiffDrive, RoverState, WheelCommand};
pub use waypoints::Waypoints;

mod controller;
mod execute;
mod grid_movers;
mod lidar;
mod movers;
mod navigator;
mod physics;
mod rover;
mod spacetime;
mod traction;
mod waypoints;
