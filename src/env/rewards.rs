//! The reward presets and their tables (docs/metrics.md): what each `MoveEvent` pays.

use serde::{Deserialize, Serialize};

use super::actions::MoveEvent;

/// Net reward per event (the paper's +0.25 / -0.05 / ... already added up).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RewardTable {
    /// Entering a fresh free cell.
    pub fresh: f32,
    /// Entering a free cell visited before.
    pub revisit: f32,
    /// Moving into an obstacle.
    pub blocked: f32,
    /// Moving off the grid.
    pub off_grid: f32,
    /// Entering the goal.
    pub goal: f32,
}

impl RewardTable {
    /// The reward of one event.
    #[inline]
    pub fn reward(&self, event: MoveEvent) -> f32 {
        match event {
            MoveEvent::Fresh => self.fresh,
            MoveEvent::Revisit => self.revisit,
            MoveEvent::Blocked => self.blocked,
            MoveEvent::OffGrid => self.off_grid,
            MoveEvent::Goal => self.goal,
            MoveEvent::MoverHit => self.blocked,
        }
    }
}

/// The reward presets (docs/metrics.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum RewardPreset {
    /// The paper's rules: +0.20 fresh, -0.30 revisit, -0.75 blocked or off-grid, +0.70 goal.
    /// A longer self-avoiding path earns more under it.
    Paper,
    /// -0.05 fresh, -0.30 revisit, -0.75 blocked or off-grid, +1.0 goal: the shortest path
    /// is the optimal policy for any discount.
    Shortest,
    /// -0.05 per move (fresh or revisit), -0.75 blocked or off-grid, +1.0 goal: the shortest
    /// path is optimal, and the reward depends only on the cell and the move, so a one-hot
    /// input sees all it needs (a revisit penalty depends on the episode's history).
    Steps,
    /// The time a move takes: on a world with terrain each move costs -0.05 per quickest
    /// move's time it takes to cross the cell entered (the seconds over those of the fastest
    /// cell); -0.75 blocked or off-grid, +1.0 goal. The fastest path is then optimal; without
    /// terrain it is `steps`.
    Time,
}

impl RewardPreset {
    /// The net reward table of the preset.
    pub fn table(self) -> RewardTable {
        match self {
            RewardPreset::Paper => RewardTable {
                fresh: 0.20,
                revisit: -0.30,
                blocked: -0.75,
                off_grid: -0.75,
                goal: 0.70,
            },
            RewardPreset::Shortest => RewardTable {
                fresh: -0.05,
                revisit: -0.30,
                blocked: -0.75,
                off_grid: -0.75,
                goal: 1.0,
            },
            RewardPreset::Steps | RewardPreset::Time => RewardTable {
                fresh: -0.05,
                revisit: -0.05,
                blocked: -0.75,
                off_grid: -0.75,
                goal: 1.0,
            },
        }
    }

    /// Lower-case name as used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            RewardPreset::Paper => "paper",
            RewardPreset::Shortest => "shortest",
            RewardPreset::Steps => "steps",
            RewardPreset::Time => "time",
        }
    }
}
