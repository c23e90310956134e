//! rover-sim: world files, occupancy grids, DQN-family planners, rapier2d execution and Rerun logs.
//!
//! The data flows down the modules: [`world`] (RON files) -> [`grid`] (occupancy, A*) ->
//! [`env`] (the grid task) -> planners -> waypoints and physics ([`sim`]) -> [`report`],
//! with [`viz`] logging every stage to Rerun and [`run`] chaining them as the main job.
#![warn(missing_docs)]

pub mod cli;
pub mod env;
pub mod error;
pub mod eval;
pub mod grid;
pub mod palette;
pub mod report;
pub mod rl;
pub mod run;
pub mod sim;
pub mod viz;
pub mod world;
