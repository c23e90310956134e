//! The closed loop of a rover that senses. A `Navigator` scans with the lidar and keeps a
//! local picture of what the static map does not explain: the cells near each dynamic return
//! (grown by the rover's radius and margin, forgotten after `memory_s`), and tracks (clusters
//! of returns followed from scan to scan, with a measured velocity) whose cells are predicted
//! step by step over a horizon. The plan is repaired by space-time A* (`spacetime`) from the
//! rover's cell whenever the plan would meet a predicted cell, and every `replan_every_s`,
//! each step in a cell where movers have been seen costing `traffic_cost` moves more; a
//! repair may wait in place, which stops the rover. A policy whose input shows the observed
//! cells may propose the repair first ([`Repair`]); it is taken when it meets no predicted
//! cell. A guard stops or slows the rover for a dynamic return right ahead, and when no
//! repair exists within the horizon the rover gets out of the way of whatever is coming at
//! it.
//!
//! The files:
//! - `config`: the settings (`NavigatorConfig`), their defaults and ranges;
//! - `perception`: the guard, the repairs' records, what a drive recorded, the `Repair` trait;
//! - `tracking`: the picture (the last scan's dynamic returns, the marked cells, the tracks);
//! - `prediction`: the cells occupied over the horizon, and whether a path meets one;
//! - `guard`: stop or slow for a dynamic return ahead;
//! - `repairs`: the plan being followed, its repairs, the way out of the way;
//! - `closed_loop`: the `Navigator` composing them, tick by tick.

mod closed_loop;
mod config;
mod guard;
mod perception;
mod prediction;
mod repairs;
mod tracking;

pub use closed_loop::Navigator;
pub use config::NavigatorConfig;
pub use perception::{AstarRepair, Guard, Perception, Repair, Replan, ReplanReason};
