//! `GridEnv`: one episode of the grid task. Owns the agent's cell, the cut-off rule as
//! truncation, visited-cell tracking, the goal distances, and the world's movers when it is
//! trained with them (a collision with one ends the episode). A step is a few array look-ups
//! and never allocates (with movers: once their cells for that move are computed).

use std::sync::Arc;

use crate::grid::{Cell, CellCosts, OccupancyGrid, Task};
use crate::sim::{GridMovers, MoverDraw};

use super::actions::{Action, MoveEvent, Step};
use super::rewards::{RewardPreset, RewardTable};

/// The grid task: fixed start and goal on an occupancy grid.
#[derive(Clone, Debug)]
pub struct GridEnv {
    grid: OccupancyGrid,
    start: Cell,
    goal: Cell,
    rewards: RewardTable,
    /// Truncate when the episode's total reward falls below this (-0.5 x cells).
    reward_floor: f32,
    /// Truncate after this many steps (0: no limit beyond the reward floor).
    max_steps: u32,
    agent: Cell,
    /// `visited[i] == episode` marks cell i visited in the current episode (O(1) reset).
    visited: Vec<u32>,
    /// Times the agent has been on cell i after a step this episode, valid where `visited`
    /// marks it (saturating).
    visits: Vec<u8>,
    episode: u32,
    total_reward: f32,
    steps: u32,
    /// The episode's last two actions, newest first (`NO_MOVE` before there were any).
    last_moves: [u8; 2],
    /// Moves from each cell to the goal over free cells (`u32::MAX`: cut off from it).
    goal_distance: Vec<u32>,
    /// The world's movers, when the task is trained with them.
    movers: Option<GridMovers>,
    /// On terrain: the cell costs (the egocentric input's terrain layer shows them).
    costs: Option<Arc<CellCosts>>,
    /// Under the `time` reward on terrain, each move's reward is weighted by its seconds.
    time_reward: bool,
}

/// `last_moves` entry for "no move yet".
const NO_MOVE: u8 = 4;

impl GridEnv {
    /// An environment on a grid with the given reward preset.
    pub fn new(grid: OccupancyGrid, start: Cell, goal: Cell, preset: RewardPreset) -> GridEnv {
        let cells = grid.cols() * grid.rows();
        let mut env = GridEnv {
            reward_floor: -0.5 * cells as f32,
            max_steps: 0,
            rewards: preset.table(),
            visited: vec![0; cells],
            visits: vec![0; cells],
            episode: 0,
            agent: start,
            total_reward: 0.0,
            steps: 0,
            last_moves: [NO_MOVE; 2],
            goal_distance: Vec::new(),
            movers: None,
            costs: None,
            time_reward: false,
            grid,
            start,
            goal,
        };
        env.goal_distance = crate::grid::distances_from(&env.grid, goal);
        env.reset(None);
        env
    }

    /// Moves the start and the goal (a world set's training draws endpoints per episode);
    /// the next `reset` starts from the new start.
    pub fn set_endpoints(&mut self, start: Cell, goal: Cell) {
        self.start = start;
        if goal != self.goal || self.goal_distance.is_empty() {
            self.goal = goal;
            self.goal_distance = crate::grid::distances_from(&self.grid, goal);
        }
    }

    /// Moves from `cell` to the goal over free cells; `None` when the goal cannot be reached.
    #[inline]
    pub fn goal_distance(&self, cell: Cell) -> Option<u32> {
        Some(self.goal_distance[self.grid.index(cell)]).filter(|d| *d != u32::MAX)
    }

    /// The first move of a shortest path from the agent to the goal (`None` at the goal or
    /// when it cannot be reached): what an A*-guided encoding shows.
    pub fn shortest_next_move(&self) -> Option<Action> {
        let here = self.goal_distance(self.agent)?;
        Action::ALL
            .into_iter()
            .filter_map(|a| {
                let (event, next) = self.peek(a);
                let moved = !matches!(event, MoveEvent::Blocked | MoveEvent::OffGrid);
                moved
                    .then(|| Some((self.goal_distance(next)?, a)))
                    .flatten()
            })
            .filter(|(d, _)| *d < here)
            .min_by_key(|(d, _)| *d)
            .map(|(_, a)| a)
    }

    /// The episode's last two actions, newest first (`None` before there were any).
    pub fn last_moves(&self) -> [Option<Action>; 2] {
        self.last_moves
            .map(|m| (m != NO_MOVE).then(|| Action::from_index(m as usize)))
    }

    /// The environment of a task: its grid, start and goal (and under the `time` reward,
    /// its terrain's cell costs).
    pub fn for_task(task: &Task, preset: RewardPreset) -> GridEnv {
        let mut env = GridEnv::new(task.grid.clone(), task.start, task.goal, preset);
        env.costs = task.terrain.as_ref().map(|t| t.costs.clone());
        env.time_reward = preset == RewardPreset::Time && env.costs.is_some();
        env
    }

    /// Adds the task's movers (none when its world has none), as `draw` chooses them: each
    /// move then steps them too, and meeting one ends the episode.
    pub fn with_task_movers(mut self, task: &Task, draw: MoverDraw) -> GridEnv {
        self.set_task_movers(task, draw);
        self
    }

    /// [`GridEnv::with_task_movers`] in place; the episode restarts.
    pub fn set_task_movers(&mut self, task: &Task, draw: MoverDraw) {
        self.movers = task
            .movers_of
            .as_ref()
            .map(|world| GridMovers::new(world.clone(), &self.grid, draw));
        self.reset(None);
    }

    /// A copy for greedy evaluations during training: the same task, and with movers those
    /// of the run's own seed every episode instead of the drawn training variants.
    pub fn for_evaluation(&self) -> GridEnv {
        let mut env = self.clone();
        env.movers = self.movers.as_ref().map(GridMovers::for_evaluation);
        env.reset(None);
        env
    }

    /// Whether the episodes meet movers.
    pub fn has_movers(&self) -> bool {
        self.movers.is_some()
    }

    /// The movers' cells now (after `steps` moves); empty without movers.
    pub fn mover_cells(&self) -> &[Cell] {
        self.movers
            .as_ref()
            .map_or(&[], |m| m.cells_at(self.steps as usize))
    }

    /// The movers' cells one move ago (at the episode's start: where they are now).
    pub fn mover_cells_before(&self) -> &[Cell] {
        self.movers
            .as_ref()
            .map_or(&[], |m| m.cells_at((self.steps as usize).saturating_sub(1)))
    }

    /// The drive seed of the movers this episode meets.
    pub fn mover_seed(&self) -> Option<u64> {
        self.movers.as_ref().map(GridMovers::seed)
    }

    /// Also truncate episodes after `max_steps` steps (0 removes the limit).
    pub fn with_max_steps(mut self, max_steps: u32) -> GridEnv {
        self.max_steps = max_steps;
        self
    }

    /// [`GridEnv::with_max_steps`] in place, for the next episodes.
    pub fn set_max_steps(&mut self, max_steps: u32) {
        self.max_steps = max_steps;
    }

    /// Starts an episode at the start cell, which counts as visited. The task itself has no
    /// randomness (fixed start and goal); the seed is accepted for Gymnasium parity.
    pub fn reset(&mut self, _seed: Option<u64>) -> Cell {
        self.episode = self.episode.wrapping_add(1);
        if self.episode == 0 {
            self.visited.fill(0);
            self.episode = 1;
        }
        self.agent = self.start;
        self.total_reward = 0.0;
        self.steps = 0;
        self.last_moves = [NO_MOVE; 2];
        self.mark_visit(self.grid.index(self.start));
        if let Some(movers) = &mut self.movers {
            movers.reset();
        }
        self.agent
    }

    /// Starts an episode with the agent on `cell` instead of the start: only `cell` counts as
    /// visited. This is how a Q-map values every cell as the agent's first arrival there.
    pub fn place_agent(&mut self, cell: Cell) -> Cell {
        self.reset(None);
        let start = self.grid.index(self.start);
        self.visited[start] = 0;
        self.agent = cell;
        self.mark_visit(self.grid.index(cell));
        self.agent
    }

    /// Puts the agent on `cell` within the episode, as if it had moved there (the cell counts
    /// as visited; no reward, no step): where a driven rover actually is.
    pub fn enter(&mut self, cell: Cell) {
        if let Some(action) = Action::between(self.agent, cell) {
            self.last_moves = [action as u8, self.last_moves[0]];
        }
        self.agent = cell;
        self.mark_visit(self.grid.index(cell));
    }

    /// Counts a visit of cell `i` this episode (the first one marks it visited).
    #[inline]
    fn mark_visit(&mut self, i: usize) {
        self.visits[i] = if self.visited[i] == self.episode {
            self.visits[i].saturating_add(1)
        } else {
            1
        };
        self.visited[i] = self.episode;
    }

    /// What `action` would do from the current cell, without doing it.
    #[inline]
    pub fn peek(&self, action: Action) -> (MoveEvent, Cell) {
        let (dc, dr) = action.delta();
        let (c, r) = (self.agent.col as i32 + dc, self.agent.row as i32 + dr);
        if !self.grid.contains(c, r) {
            return (MoveEvent::OffGrid, self.agent);
        }
        let next = Cell::new(c as u16, r as u16);
        let i = self.grid.index(next);
        if self.grid.blocked_flags()[i] {
            (MoveEvent::Blocked, self.agent)
        } else if next == self.goal {
            (MoveEvent::Goal, next)
        } else if self.visited[i] == self.episode {
            (MoveEvent::Revisit, next)
        } else {
            (MoveEvent::Fresh, next)
        }
    }

    /// Applies one move.
    #[inline]
    pub fn step(&mut self, action: Action) -> Step {
        let (mut event, mut next) = self.peek(action);
        if let Some(movers) = &mut self.movers {
            let k = self.steps as usize;
            movers.ensure(k + 1);
            let (before, after) = (movers.cells_at(k), movers.cells_at(k + 1));
            let entered = after.contains(&next);
            let swapped = next != self.agent
                && before
                    .iter()
                    .zip(after)
                    .any(|(b, a)| *b == next && *a == self.agent);
            if entered || swapped {
                // Met on the way: the agent is not counted as having arrived.
                event = MoveEvent::MoverHit;
                next = self.agent;
            }
        }
        let from = self.agent;
        self.agent = next;
        self.mark_visit(self.grid.index(next));
        let mut reward = self.rewards.reward(event);
        if let (true, Some(costs), MoveEvent::Fresh | MoveEvent::Revisit) =
            (self.time_reward, &self.costs, event)
        {
            let seconds = costs.move_seconds(from, next, self.grid.index(next));
            reward *= seconds / costs.quickest_move_seconds();
        }
        self.total_reward += reward;
        self.steps += 1;
        self.last_moves = [action as u8, self.last_moves[0]];
        let terminated = event == MoveEvent::Goal;
        // A mover hit ends the episode as a cut-off, not as a terminal state: the learner
        // bootstraps past it, so under step costs meeting a mover never looks cheaper than
        // the way still to go (docs/dynamic-worlds.md).
        let truncated = !terminated
            && (event == MoveEvent::MoverHit
                || self.total_reward < self.reward_floor
                || (self.max_steps > 0 && self.steps >= self.max_steps));
        Step {
            obs: next,
            reward,
            event,
            terminated,
            truncated,
        }
    }

    /// The flat visit arrays for the encodings' row-by-row reads: the episode mark of each
    /// cell (visited this episode where it equals the third value) and its visit count.
    pub(super) fn visit_arrays(&self) -> (&[u32], &[u8], u32) {
        (&self.visited, &self.visits, self.episode)
    }

    /// Whether a cell was visited in the current episode.
    #[inline]
    pub fn is_visited(&self, cell: Cell) -> bool {
        self.visited[self.grid.index(cell)] == self.episode
    }

    /// Times the agent has been on `cell` after a step this episode (the start counts once;
    /// 0: not visited; at most 255).
    #[inline]
    pub fn visits(&self, cell: Cell) -> u8 {
        let i = self.grid.index(cell);
        if self.visited[i] == self.episode {
            self.visits[i]
        } else {
            0
        }
    }

    /// Whether `action` leads into a cell visited this episode (the tabu rule of TLS-DQN).
    #[inline]
    pub fn leads_to_visited(&self, action: Action) -> bool {
        matches!(self.peek(action).0, MoveEvent::Revisit)
    }

    /// The agent's cell.
    pub fn agent(&self) -> Cell {
        self.agent
    }

    /// The start cell.
    pub fn start(&self) -> Cell {
        self.start
    }

    /// The goal cell.
    pub fn goal(&self) -> Cell {
        self.goal
    }

    /// The grid.
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The cell costs of the task's terrain (`None`: it has none).
    pub fn costs(&self) -> Option<&CellCosts> {
        self.costs.as_deref()
    }

    /// The reward table in use.
    pub fn rewards(&self) -> RewardTable {
        self.rewards
    }

    /// Total reward of the current episode.
    pub fn total_reward(&self) -> f32 {
        self.total_reward
    }

    /// Steps taken in the current episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// What walking a cell path (from the agent's start, 4-neighbour steps) costs under this
    /// environment's reward: its moves, or on terrain under `time` its seconds on the cell
    /// costs.
    pub fn path_cost(&self, path: &[Cell]) -> f64 {
        match (&self.costs, self.time_reward) {
            (Some(costs), true) => costs.path_seconds(&self.grid, path),
            _ => path.len().saturating_sub(1) as f64,
        }
    }

    /// The reward floor below which an episode is cut off.
    pub fn reward_floor(&self) -> f32 {
        self.reward_floor
    }
}

/// The return of walking `path` (a cell path from the task's start, each cell a 4-neighbour
/// of the one before) under `preset`: what the environment pays for it, step by step.
pub fn path_return(task: &Task, preset: RewardPreset, path: &[Cell]) -> f32 {
    let mut env = GridEnv::for_task(task, preset);
    path.windows(2)
        .filter_map(|pair| Action::between(pair[0], pair[1]))
        .map(|action| env.step(action).reward)
        .sum()
}

/// A random free goal and a random free start that reaches it (at least one move away);
/// `None` after eight goals from which no other cell is reachable.
pub fn random_endpoints(env: &mut GridEnv, rng: &mut impl rand::Rng) -> Option<(Cell, Cell)> {
    let cells = env.grid().cols() * env.grid().rows();
    for _ in 0..8 {
        let goal = env.grid().cell_of_index(rng.random_range(0..cells));
        if env.grid().is_blocked(goal) {
            continue;
        }
        env.set_endpoints(env.start(), goal);
        let grid = env.grid();
        let reachable: Vec<Cell> = (0..cells)
            .map(|j| grid.cell_of_index(j))
            .filter(|c| env.goal_distance(*c).is_some_and(|d| d > 0))
            .collect();
        if !reachable.is_empty() {
            return Some((reachable[rng.random_range(0..reachable.len())], goal));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::fixtures::{field_with_patrol, pacing_field, small_env};

    #[test]
    fn every_row_of_the_paper_reward_table() {
        let mut env = small_env(RewardPreset::Paper);
        let s = env.step(Action::Right);
        assert_eq!(
            (s.event, s.reward, s.obs),
            (MoveEvent::Fresh, 0.20, Cell::new(1, 0))
        );
        let s = env.step(Action::Left);
        assert_eq!(
            (s.event, s.reward, s.obs),
            (MoveEvent::Revisit, -0.30, Cell::new(0, 0)),
            "start counts as visited"
        );
        let s = env.step(Action::Down);
        assert_eq!(
            (s.event, s.reward, s.obs),
            (MoveEvent::OffGrid, -0.75, Cell::new(0, 0))
        );
        env.step(Action::Right);
        let s = env.step(Action::Up);
        assert_eq!(
            (s.event, s.reward, s.obs),
            (MoveEvent::Blocked, -0.75, Cell::new(1, 0)),
            "a blocked move stays put"
        );
        for a in [Action::Right, Action::Right, Action::Up] {
            assert!(!env.step(a).terminated);
        }
        let s = env.step(Action::Up);
        assert_eq!(
            (s.event, s.reward, s.terminated, s.truncated),
            (MoveEvent::Goal, 0.70, true, false)
        );
    }

    /// The events and rewards of five scripted moves from the start of a `small_env`: fresh,
    /// the start again (visited), off the grid, (1, 0) again (revisit), the obstacle.
    fn preset_rewards(env: &mut GridEnv) -> Vec<(MoveEvent, f32)> {
        [
            Action::Right, // (1, 0): fresh
            Action::Left,  // (0, 0): the start, visited
            Action::Down,  // off the grid
            Action::Right, // (1, 0) again: revisit
            Action::Up,    // (1, 1) is the obstacle
        ]
        .into_iter()
        .map(|a| {
            let s = env.step(a);
            (s.event, s.reward)
        })
        .collect()
    }

    #[test]
    fn shortest_preset_rewards() {
        // Stepped, as for the paper table: fresh, revisit, blocked, off-grid, goal.
        let mut env = small_env(RewardPreset::Shortest);
        assert_eq!(
            preset_rewards(&mut env),
            [
                (MoveEvent::Fresh, -0.05),
                (MoveEvent::Revisit, -0.30),
                (MoveEvent::OffGrid, -0.75),
                (MoveEvent::Revisit, -0.30),
                (MoveEvent::Blocked, -0.75),
            ]
        );
        // Into the goal from (3, 1): +1, terminal.
        for a in [Action::Right, Action::Right] {
            env.step(a);
        }
        let s = env.step(Action::Up);
        assert_eq!(env.agent(), Cell::new(3, 1));
        let s2 = env.step(Action::Up);
        assert!(!s.terminated && s2.terminated);
        assert_eq!((s2.event, s2.reward), (MoveEvent::Goal, 1.0));
    }

    #[test]
    fn steps_preset_charges_a_revisit_as_a_fresh_move() {
        let mut env = small_env(RewardPreset::Steps);
        assert_eq!(
            preset_rewards(&mut env),
            [
                (MoveEvent::Fresh, -0.05),
                (MoveEvent::Revisit, -0.05),
                (MoveEvent::OffGrid, -0.75),
                (MoveEvent::Revisit, -0.05),
                (MoveEvent::Blocked, -0.75),
            ]
        );
        assert_eq!(RewardPreset::Steps.table().goal, 1.0);
        assert_eq!(RewardPreset::Steps.name(), "steps");
    }

    #[test]
    fn cut_off_truncates_below_half_the_cell_count() {
        let mut env = small_env(RewardPreset::Paper);
        assert_eq!(env.reward_floor(), -6.0);
        // -0.75 per bump: after 8 bumps the total is -6.0 (not below), the 9th cuts off.
        for k in 1..=8 {
            let s = env.step(Action::Down);
            assert!(!s.truncated, "bump {k}");
        }
        let s = env.step(Action::Down);
        assert!(s.truncated && !s.terminated);
        env.reset(None);
        assert_eq!(env.total_reward(), 0.0);
        assert_eq!(env.agent(), Cell::new(0, 0));
    }

    #[test]
    fn step_limit_truncates() {
        let mut env = small_env(RewardPreset::Shortest).with_max_steps(3);
        assert!(!env.step(Action::Right).truncated);
        assert!(!env.step(Action::Left).truncated);
        assert!(env.step(Action::Right).truncated);
    }

    #[test]
    fn reset_forgets_visited_cells() {
        let mut env = small_env(RewardPreset::Paper);
        env.step(Action::Right);
        env.reset(Some(3));
        assert_eq!(env.step(Action::Right).event, MoveEvent::Fresh);
    }

    #[test]
    fn moving_into_a_movers_cell_ends_the_episode_with_the_blocked_reward() {
        let task = pacing_field();
        let mut env = GridEnv::for_task(&task, RewardPreset::Paper)
            .with_task_movers(&task, MoverDraw::Fixed(1));
        assert_eq!(env.mover_cells(), &[Cell::new(6, 1)]);
        for _ in 0..5 {
            let s = env.step(Action::Right);
            assert_eq!(s.event, MoveEvent::Fresh);
        }
        let s = env.step(Action::Right);
        assert_eq!(
            (s.event, s.reward, s.terminated, s.truncated, s.obs),
            (MoveEvent::MoverHit, -0.75, false, true, Cell::new(5, 1)),
            "met on the way: the agent stays where it was"
        );
        // Without the movers the same move is a fresh cell.
        let mut still = GridEnv::for_task(&task, RewardPreset::Paper);
        for _ in 0..5 {
            still.step(Action::Right);
        }
        assert_eq!(still.step(Action::Right).event, MoveEvent::Fresh);
    }

    #[test]
    fn a_mover_met_head_on_is_a_hit_even_when_the_two_swap_cells() {
        // A mover pacing the middle row between columns 3 and 11 at one cell per move: an agent
        // walking that row toward the goal must meet it, in the same cell or by swapping cells.
        let task = field_with_patrol("[(3.5, 1.5), (11.5, 1.5)]", 1.5);
        let mut swaps = 0;
        for seed in 1..=40 {
            let mut env = GridEnv::for_task(&task, RewardPreset::Shortest)
                .with_task_movers(&task, MoverDraw::Fixed(seed));
            let hit = loop {
                let (here, ahead) = (env.agent(), Cell::new(env.agent().col + 1, 1));
                let before = env.mover_cells()[0];
                let step = env.step(Action::Right);
                assert_ne!(step.event, MoveEvent::Goal, "seed {seed}: passed the mover");
                if step.event == MoveEvent::MoverHit {
                    break (here, ahead, before, env.mover_cells()[0]);
                }
            };
            let (here, ahead, before, after) = hit;
            assert!(after == ahead || after == here, "seed {seed}: {hit:?}");
            if before == ahead && after == here {
                swaps += 1;
            }
        }
        assert!(swaps > 0, "some seeds meet the mover by swapping cells");
    }
}
