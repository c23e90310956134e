//! The grid task's vocabulary: the four moves, what a move did (`MoveEvent`, the only input
//! of a reward), and the result of one step.

use serde::{Deserialize, Serialize};

use crate::grid::Cell;

/// The four moves. `Up` is +row (toward +y).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    /// +row, toward +y.
    Up = 0,
    /// -row.
    Down = 1,
    /// -col.
    Left = 2,
    /// +col.
    Right = 3,
}

impl Action {
    /// All actions in index order.
    pub const ALL: [Action; 4] = [Action::Up, Action::Down, Action::Left, Action::Right];

    /// The action of an index in `0..4`.
    #[inline]
    pub fn from_index(i: usize) -> Action {
        Action::ALL[i & 3]
    }

    /// (dcol, drow) of the move.
    #[inline]
    pub fn delta(self) -> (i32, i32) {
        match self {
            Action::Up => (0, 1),
            Action::Down => (0, -1),
            Action::Left => (-1, 0),
            Action::Right => (1, 0),
        }
    }

    /// The action that moves from `from` to its 4-neighbour `to`, if they are neighbours.
    pub fn between(from: Cell, to: Cell) -> Option<Action> {
        let d = (
            to.col as i32 - from.col as i32,
            to.row as i32 - from.row as i32,
        );
        Action::ALL.into_iter().find(|a| a.delta() == d)
    }
}

/// What a move did; the reward is a function of this alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MoveEvent {
    /// Entered a free cell not yet visited this episode.
    Fresh,
    /// Entered a free cell visited before this episode.
    Revisit,
    /// Tried to enter an obstacle cell; stayed in place.
    Blocked,
    /// Tried to leave the grid; stayed in place.
    OffGrid,
    /// Entered the goal cell; the episode ends.
    Goal,
    /// Moved into a mover's cell, was moved into by a mover, or swapped cells with one: the
    /// blocked reward, and the episode ends without reaching the goal (cut off).
    MoverHit,
}

/// The result of one `step`, as Gymnasium returns it. The observation is the agent's cell;
/// the network input is built from the environment by an [`Encoding`](super::Encoding).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The agent's cell after the move.
    pub obs: Cell,
    /// Reward under the environment's preset.
    pub reward: f32,
    /// What the move did (to score it under another preset, e.g. `paper` for the tables).
    pub event: MoveEvent,
    /// The goal was reached: no bootstrap past this step.
    pub terminated: bool,
    /// Cut off (total reward below the floor, the step limit, or a mover hit): not terminal.
    pub truncated: bool,
}
