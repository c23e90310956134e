//! Physics execution: the rapier2d world, the differential-drive rover, waypoints, the waypoint controller and the control loop that turns a planned path into a `Trajectory`.
pub use controller::{Steering, WaypointController};
pub use execute::{ExecuteOptions, Outcome, Sample, Trajectory, execute};
pub use physics::{ContactEvent, Physics, PhysicsConfig, arena_walls};
pub use rover::{DiffDrive, RoverState, WheelCommand};
pub use waypoints::Waypoints;

mod controller;
mod execute;
mod physics;
mod rover;
mod waypoints;
