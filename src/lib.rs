//! rover-sim: world files, occupancy grids, DQN-family planners, rapier2d execution and Rerun logs.
//!
//! The data flows down the modules: [`world`] (RON files) -> [`grid`] (occupancy, A*, the
//! [`grid::Task`]) -> [`env`] (the grid task as an environment) -> [`rl`] (the planners) ->
//! [`plan`] (paths, the drive pipeline) -> [`sim`] (rapier2d). [`report`], [`rundir`] and
//! [`viz`] turn their data into JSON, run folders and Rerun logs; [`eval`] runs sweeps and
//! [`cli`] is the command line. Nothing imports `cli`.
#![warn(missing_docs)]

pub mod atomic_write;
pub mod cli;
pub mod env;
pub mod error;
pub mod eval;
pub mod generate;
pub mod grid;
pub mod gym;
pub mod palette;
pub mod plan;
pub mod report;
pub mod rl;
pub mod rundir;
pub mod sim;
pub mod viz;
pub mod world;
