//! `GridEnv`: the paper's grid task (section III) as a Gymnasium-style environment.
//! Owns the reward presets (docs/metrics.md), the cut-off rule as truncation, visited-cell
//! tracking, the world's movers when it is trained with them (a collision with one ends the
//! episode), and the observation encodings the planners choose from. A step is a few array
//! look-ups and never allocates (with movers: once their cells for that move are computed).
//!
//! The files: `actions` (moves, events, steps), `rewards` (the presets), `grid_env` (the
//! environment), `encoding` (the network inputs).

mod actions;
mod encoding;
#[cfg(test)]
pub(crate) mod fixtures;
mod grid_env;
mod pace;
mod rewards;

pub use actions::{Action, MoveEvent, Step};
pub use encoding::{Encoding, MAX_COARSE, MAX_PATCH_SIDE};
#[cfg(test)]
pub(crate) use fixtures::pacing_field;
pub use grid_env::{GridEnv, path_return, random_endpoints};
pub use rewards::{RewardPreset, RewardTable};
