//! Behaviour tests through the real `rover-sim` binary and the public API.

mod bad_input;
mod eval;
mod failures;
mod generalise;
mod grid_figures;
mod hostile;
mod planners;
mod rerun_logs;
mod whole_map;

#[path = "../common/mod.rs"]
mod common;
pub use common::*;
