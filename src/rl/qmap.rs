//! `QMap`: what a policy makes of every free cell of a task (its largest Q-value and greedy
//! action, as the agent's first arrival there) and its greedy rollout from the start. Plain
//! data: `viz` only draws it.

use super::{GreedyPath, Policy};
use crate::env::{Action, GridEnv};
use crate::grid::{Cell, Task};

/// Q-maps are computed for grids up to this many cells (each free cell costs one forward).
pub const MAX_Q_MAP_CELLS: usize = 64 * 64;

/// One free cell's value under a policy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellValue {
    /// The cell.
    pub cell: Cell,
    /// max over actions of Q(cell, action).
    pub max_q: f32,
    /// The action with that value (the first on ties).
    pub greedy: Action,
}

/// A policy's view of a task: every free cell but the goal, valued, and the greedy rollout.
#[derive(Clone, Debug, PartialEq)]
pub struct QMap {
    /// The free cells, in grid index order.
    pub values: Vec<CellValue>,
    /// The greedy rollout from the start.
    pub rollout: GreedyPath,
}

impl QMap {
    /// The map of `policy` on `task`; `None` above [`MAX_Q_MAP_CELLS`] cells.
    pub fn of(policy: &Policy, task: &Task) -> Option<QMap> {
        let grid = &task.grid;
        if grid.cols() * grid.rows() > MAX_Q_MAP_CELLS {
            return None;
        }
        let mut env = GridEnv::for_task(task, policy.config().reward);
        let mut values = Vec::new();
        for (i, &blocked) in grid.blocked_flags().iter().enumerate() {
            let cell = grid.cell_of_index(i);
            if blocked || cell == task.goal {
                continue;
            }
            env.place_agent(cell);
            let q = policy.q_values(&env);
            let best = super::policy::argmax(q.iter().copied());
            values.push(CellValue {
                cell,
                max_q: q[best],
                greedy: Action::from_index(best),
            });
        }
        Some(QMap {
            values,
            rollout: policy.greedy_on(task),
        })
    }

    /// The smallest and largest `max_q` (for a colour scale).
    pub fn range(&self) -> (f32, f32) {
        self.values
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v.max_q), hi.max(v.max_q))
            })
    }
}
