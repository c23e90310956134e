//! rover-sim: world files, occupancy grids, DQN-family planners, rapier2d execution and Rerun logs.
//!
//! Each module imports only the ones before it in this order (`scripts/check-imports.py`
//! checks it, and that no two files of one folder import each other both ways):
//! [`error`], [`digest`], [`input_file`] (how inputs are read), [`atomic_write`] and [`out_lock`] (how
//! outputs are written) and [`world`] (RON files) -> [`grid`] (occupancy, A*, the [`grid::Task`]) ->
//! [`generate`] (seeded worlds and every world name) and [`sim`] (rapier2d, the lidar, the
//! closed loop, the grid task's movers) -> [`env`] (the grid task as an environment) ->
//! [`rl`] (the planners) -> [`report`], [`plan`] (paths, the drive pipeline) and [`rundir`]
//! -> [`gym`] (the Gymnasium-shaped environments of the Python package) -> [`viz`] (Rerun)
//! -> [`eval`] (sweeps) -> [`cli`] (the command line). Nothing imports `cli`.
#![warn(missing_docs)]

pub mod atomic_write;
pub mod cli;
pub mod digest;
pub mod env;
pub mod error;
pub mod eval;
pub mod generate;
pub mod grid;
pub mod gym;
pub mod input_file;
pub mod out_lock;
pub mod palette;
pub mod plan;
pub mod report;
pub mod rl;
pub mod rundir;
pub mod sim;
pub mod viz;
pub mod world;
