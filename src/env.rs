//! `GridEnv`: the paper's grid task (section III) as a Gymnasium-style environment.
//! Owns the reward presets (docs/metrics.md), the cut-off rule as truncation, visited-cell
//! tracking, the world's movers when it is trained with them (a collision with one ends the
//! episode), and the observation encodings the planners choose from. A step is a few array
//! look-ups and never allocates (with movers: once their cells for that move are computed).

use serde::{Deserialize, Serialize};

use crate::grid::{Cell, OccupancyGrid, Task};
use crate::sim::{GridMovers, MoverDraw};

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
            RewardPreset::Steps => RewardTable {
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
        }
    }
}

/// The result of one `step`, as Gymnasium returns it. The observation is the agent's cell;
/// the network input is built from the environment by an [`Encoding`].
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

    /// The environment of a task: its grid, start and goal.
    pub fn for_task(task: &Task, preset: RewardPreset) -> GridEnv {
        GridEnv::new(task.grid.clone(), task.start, task.goal, preset)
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
        self.agent = next;
        self.mark_visit(self.grid.index(next));
        let reward = self.rewards.reward(event);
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

/// How the agent's situation becomes the network's input vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Encoding {
    /// Agent and goal (col, row), each scaled to [0, 1]: 4 inputs.
    Coordinates,
    /// One-hot of the agent's cell: cols x rows inputs, one of them 1.
    OneHot,
    /// One-hot of the agent's cell plus, for each of the four moves, whether it is blocked
    /// (obstacle or grid edge) and whether it leads into a cell visited this episode:
    /// cols x rows + 8 inputs. The neighbour flags let one lesson about walls and revisits
    /// serve every cell, so a greedy policy does not get stuck in two-cell loops.
    OneHotNeighbours,
    /// A k x k patch around the agent (blocked or off-grid, and visited, as 0/1), the goal
    /// direction (dx, dy scaled by the grid size) and the agent's scaled coordinates.
    LocalPatch {
        /// Patch side in cells (odd).
        k: usize,
    },
    /// The whole grid: -1 blocked, 0.5 visited, 1 agent, 0 free: cols x rows inputs.
    WholeGrid,
    /// What the agent sees from where it stands, whatever the grid's size or its place on
    /// it: a k x k patch around it in three layers (blocked or off-grid; visited this
    /// episode, as 0/1 or graded by `counts`; the goal), the goal's direction as a unit
    /// vector, its straight-line distance d as d / (d + k), whether the goal lies inside the
    /// patch, and the last two moves one-hot (they let a greedy policy tell a step back from a
    /// step on): 3 k^2 + 12 inputs.
    /// A policy with this input plans on worlds it never saw.
    Egocentric {
        /// Patch side in cells (odd).
        k: usize,
        /// A wider, coarser view as well (0: none): `coarse` x `coarse` blocks of k x k cells
        /// centred on the agent (the fine patch is the middle block), each as the share of
        /// its cells blocked or off-grid and the share visited: 2 coarse^2 more inputs.
        #[serde(default, skip_serializing_if = "is_zero")]
        coarse: usize,
        /// Two more k x k layers (after the coarse view): the movers' cells now and one move
        /// ago, so that a policy trained with movers sees them and where they go: 2 k^2 more
        /// inputs.
        #[serde(default, skip_serializing_if = "is_false")]
        movers: bool,
        /// The visited layer counts up to this many visits (0: it marks visited cells 1):
        /// min(visits, counts) / counts for a cell the agent has been on this episode (after
        /// a step, a move into a wall included). A greedy policy that comes round again then
        /// sees a different input, where with 0/1 marks the same surroundings and last moves
        /// repeat: the loops where the plain input fails on unseen mazes
        /// (docs/generalisation.md).
        #[serde(default, skip_serializing_if = "is_zero")]
        counts: u8,
    },
    /// `Egocentric` plus the first move of a shortest path to the goal, one-hot (4 more
    /// inputs): an A*-guided policy, a different claim from an unguided one.
    EgocentricGuided {
        /// Patch side in cells (odd).
        k: usize,
    },
}

/// The largest patch side of a patch encoding.
pub const MAX_PATCH_SIDE: usize = 63;
/// The largest coarse view of [`Encoding::Egocentric`] (blocks per side).
pub const MAX_COARSE: usize = 15;

impl Encoding {
    /// Whether the input shows the grid's blocked cells around the agent, so that a policy
    /// reacts to cells blocked after training (the closed loop's observed cells). A one-hot
    /// or coordinate input knows the map only through its training.
    pub fn sees_grid(self) -> bool {
        matches!(
            self,
            Encoding::OneHotNeighbours
                | Encoding::LocalPatch { .. }
                | Encoding::WholeGrid
                | Encoding::Egocentric { .. }
                | Encoding::EgocentricGuided { .. }
        )
    }

    /// Whether the input shows, for each move, whether it leads into a cell visited this
    /// episode: then the `shortest` reward's revisit penalty is no hidden state to it. A
    /// one-hot or coordinate input does not show it.
    pub fn shows_visited(self) -> bool {
        !matches!(self, Encoding::OneHot | Encoding::Coordinates)
    }

    /// Whether the input has the same size and meaning on every grid, so that a policy
    /// trained on some worlds can plan on others of any size.
    pub fn size_independent(self) -> bool {
        matches!(
            self,
            Encoding::Egocentric { .. } | Encoding::EgocentricGuided { .. }
        )
    }

    /// The patch side of a patch encoding.
    pub fn patch_side(self) -> Option<usize> {
        match self {
            Encoding::LocalPatch { k }
            | Encoding::Egocentric { k, .. }
            | Encoding::EgocentricGuided { k } => Some(k),
            _ => None,
        }
    }

    /// What is wrong with this encoding's sizes, if anything, as (field, rule): a patch side
    /// must be odd and at most [`MAX_PATCH_SIDE`], a coarse view 0 or odd and at most
    /// [`MAX_COARSE`] (an even one has no middle block; a huge one no memory to fit in).
    pub fn problem(self) -> Option<(&'static str, String)> {
        if let Some(k) = self.patch_side()
            && (k % 2 == 0 || k > MAX_PATCH_SIDE)
        {
            let rule = format!("must be odd and at most {MAX_PATCH_SIDE}, got {k}");
            return Some(("encoding.k", rule));
        }
        if let Encoding::Egocentric { coarse, .. } = self
            && ((coarse % 2 == 0 && coarse != 0) || coarse > MAX_COARSE)
        {
            let rule = format!("must be 0 or odd and at most {MAX_COARSE}, got {coarse}");
            return Some(("encoding.coarse", rule));
        }
        None
    }

    /// Number of inputs for a grid of `cols x rows`.
    pub fn dim(self, cols: usize, rows: usize) -> usize {
        match self {
            Encoding::Coordinates => 4,
            Encoding::OneHot | Encoding::WholeGrid => cols * rows,
            Encoding::OneHotNeighbours => cols * rows + 8,
            Encoding::LocalPatch { k } => 2 * k * k + 4,
            Encoding::Egocentric {
                k, coarse, movers, ..
            } => 3 * k * k + 12 + 2 * coarse * coarse + if movers { 2 * k * k } else { 0 },
            Encoding::EgocentricGuided { k } => 3 * k * k + 16,
        }
    }

    /// Most non-zero inputs an encoding can produce (the replay stores states sparse).
    pub fn max_nonzeros(self, cols: usize, rows: usize) -> usize {
        match self {
            Encoding::OneHot => 1,
            Encoding::OneHotNeighbours => 9,
            other => other.dim(cols, rows),
        }
    }

    /// Writes the input for the environment's current situation into `out` (length `dim`).
    pub fn encode(self, env: &GridEnv, out: &mut [f32]) {
        let grid = env.grid();
        let (cols, rows) = (grid.cols(), grid.rows());
        let (a, g) = (env.agent(), env.goal());
        let sx = 1.0 / (cols.max(2) - 1) as f32;
        let sy = 1.0 / (rows.max(2) - 1) as f32;
        match self {
            Encoding::Coordinates => {
                out[0] = a.col as f32 * sx;
                out[1] = a.row as f32 * sy;
                out[2] = g.col as f32 * sx;
                out[3] = g.row as f32 * sy;
            }
            Encoding::OneHot => {
                out.fill(0.0);
                out[grid.index(a)] = 1.0;
            }
            Encoding::OneHotNeighbours => {
                out.fill(0.0);
                out[grid.index(a)] = 1.0;
                let base = cols * rows;
                for (i, action) in Action::ALL.into_iter().enumerate() {
                    match env.peek(action).0 {
                        MoveEvent::Blocked | MoveEvent::OffGrid => out[base + 2 * i] = 1.0,
                        MoveEvent::Revisit => out[base + 2 * i + 1] = 1.0,
                        MoveEvent::Fresh | MoveEvent::Goal | MoveEvent::MoverHit => {}
                    }
                }
            }
            Encoding::LocalPatch { k } => {
                let half = (k / 2) as i32;
                let mut i = 0;
                for dr in -half..=half {
                    for dc in -half..=half {
                        let (c, r) = (a.col as i32 + dc, a.row as i32 + dr);
                        let (blocked, visited) = if grid.contains(c, r) {
                            let cell = Cell::new(c as u16, r as u16);
                            (grid.is_blocked(cell), env.is_visited(cell))
                        } else {
                            (true, false)
                        };
                        out[i] = blocked as u8 as f32;
                        out[k * k + i] = visited as u8 as f32;
                        i += 1;
                    }
                }
                let base = 2 * k * k;
                out[base] = (g.col as f32 - a.col as f32) * sx;
                out[base + 1] = (g.row as f32 - a.row as f32) * sy;
                out[base + 2] = a.col as f32 * sx;
                out[base + 3] = a.row as f32 * sy;
            }
            Encoding::Egocentric {
                k,
                coarse,
                movers,
                counts,
            } => {
                encode_egocentric(env, k, counts, out);
                let base = 3 * k * k + 12;
                if coarse > 0 {
                    encode_coarse(env, k, coarse, &mut out[base..]);
                }
                if movers {
                    let at = base + 2 * coarse * coarse;
                    encode_movers(env, k, &mut out[at..at + 2 * k * k]);
                }
            }
            Encoding::EgocentricGuided { k } => {
                encode_egocentric(env, k, 0, out);
                if let Encoding::EgocentricGuided { .. } = self {
                    let base = 3 * k * k + 12;
                    out[base..base + 4].fill(0.0);
                    if let Some(a) = env.shortest_next_move() {
                        out[base + a as usize] = 1.0;
                    }
                }
            }
            Encoding::WholeGrid => {
                for (i, o) in out.iter_mut().enumerate() {
                    let cell = grid.cell_of_index(i);
                    *o = if grid.blocked_flags()[i] {
                        -1.0
                    } else if env.is_visited(cell) {
                        0.5
                    } else {
                        0.0
                    };
                }
                out[grid.index(a)] = 1.0;
            }
        }
    }
}

fn is_zero<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

fn is_false(v: &bool) -> bool {
    !*v
}

/// The mover layers of [`Encoding::Egocentric`]: 1 where a mover is in the k x k patch now,
/// and in the next layer where one was a move ago.
fn encode_movers(env: &GridEnv, k: usize, out: &mut [f32]) {
    out.fill(0.0);
    let a = env.agent();
    let half = (k / 2) as i32;
    for (layer, cells) in [env.mover_cells(), env.mover_cells_before()]
        .into_iter()
        .enumerate()
    {
        for m in cells {
            let (dc, dr) = (m.col as i32 - a.col as i32, m.row as i32 - a.row as i32);
            if dc.abs() <= half && dr.abs() <= half {
                let i = ((dr + half) as usize) * k + (dc + half) as usize;
                out[layer * k * k + i] = 1.0;
            }
        }
    }
}

/// The coarse view of [`Encoding::Egocentric`]: per block of k x k cells, the share blocked
/// (off-grid counts as blocked) and the share visited.
fn encode_coarse(env: &GridEnv, k: usize, coarse: usize, out: &mut [f32]) {
    let grid = env.grid();
    let a = env.agent();
    let (half, span) = ((coarse / 2) as i32, k as i32);
    let per_cell = 1.0 / (k * k) as f32;
    let mut i = 0;
    for br in -half..=half {
        for bc in -half..=half {
            let (c0, r0) = (
                a.col as i32 + bc * span - span / 2,
                a.row as i32 + br * span - span / 2,
            );
            let (mut blocked, mut visited) = (0.0, 0.0);
            for r in r0..r0 + span {
                for c in c0..c0 + span {
                    if !grid.contains(c, r) {
                        blocked += per_cell;
                        continue;
                    }
                    let cell = Cell::new(c as u16, r as u16);
                    if grid.is_blocked(cell) {
                        blocked += per_cell;
                    } else if env.is_visited(cell) {
                        visited += per_cell;
                    }
                }
            }
            out[i] = blocked;
            out[coarse * coarse + i] = visited;
            i += 1;
        }
    }
}

/// The first 3 k^2 + 12 inputs of [`Encoding::Egocentric`].
fn encode_egocentric(env: &GridEnv, k: usize, counts: u8, out: &mut [f32]) {
    let grid = env.grid();
    let (a, g) = (env.agent(), env.goal());
    let half = (k / 2) as i32;
    let layer = k * k;
    let (cols, rows) = (grid.cols() as i32, grid.rows() as i32);
    let (blocked, seen) = (grid.blocked_flags(), &env.visited);
    // Row by row over the flat arrays: cells off the grid read as blocked and unvisited.
    let (outer, rest) = out.split_at_mut(layer);
    let (visits_out, goals_out) = rest.split_at_mut(layer);
    outer.fill(1.0);
    visits_out.fill(0.0);
    goals_out.fill(0.0);
    let (a_col, a_row) = (a.col as i32, a.row as i32);
    let (c0, c1) = ((a_col - half).max(0), (a_col + half).min(cols - 1));
    let width = (c1 - c0 + 1).max(0) as usize;
    for (wr, r) in (a_row - half..=a_row + half).enumerate() {
        if r < 0 || r >= rows || width == 0 {
            continue;
        }
        // Whole rows as slices, so that the compiler drops the bounds checks and vectorises.
        let from = r as usize * cols as usize + c0 as usize;
        let w0 = wr * k + (c0 - (a_col - half)) as usize;
        let window = w0..w0 + width;
        for (o, b) in outer[window.clone()]
            .iter_mut()
            .zip(&blocked[from..from + width])
        {
            *o = *b as u8 as f32;
        }
        let cells = seen[from..from + width]
            .iter()
            .zip(&env.visits[from..from + width]);
        for (o, (s, v)) in visits_out[window].iter_mut().zip(cells) {
            let value = if counts > 0 {
                f32::from((*v).min(counts)) / f32::from(counts)
            } else {
                1.0
            };
            // A mask, not a branch: which cells were visited is what a branch mispredicts.
            let mask = u32::from(*s == env.episode).wrapping_neg();
            *o = f32::from_bits(value.to_bits() & mask);
        }
    }
    let (gc, gr) = (g.col as i32 - (a_col - half), g.row as i32 - (a_row - half));
    if (0..k as i32).contains(&gc) && (0..k as i32).contains(&gr) {
        goals_out[gr as usize * k + gc as usize] = 1.0;
    }
    let base = 3 * layer;
    let (dx, dy) = (g.col as f32 - a.col as f32, g.row as f32 - a.row as f32);
    let d = dx.hypot(dy);
    let (ux, uy) = if d > 0.0 {
        (dx / d, dy / d)
    } else {
        (0.0, 0.0)
    };
    out[base] = ux;
    out[base + 1] = uy;
    out[base + 2] = d / (d + k as f32);
    out[base + 3] = (dx.abs() <= half as f32 && dy.abs() <= half as f32) as u8 as f32;
    out[base + 4..base + 12].fill(0.0);
    for (slot, last) in env.last_moves().into_iter().enumerate() {
        if let Some(m) = last {
            out[base + 4 + 4 * slot + m as usize] = 1.0;
        }
    }
}

#[cfg(test)]
/// A 12 x 3 field of 1 m cells, start (0, 1), goal (11, 1), and a mover pacing 0.2 m
/// inside cell (6, 1): it never leaves that cell, so walking the middle row meets it.
pub(crate) fn pacing_field() -> Task {
    field_with_patrol("[(6.4, 1.5), (6.6, 1.5)]", 0.05)
}

#[cfg(test)]
/// The 12 x 3 field of [`pacing_field`] with one mover (a disc of 0.3 m) patrolling `points`
/// back and forth at `speed`.
fn field_with_patrol(points: &str, speed: f32) -> Task {
    let text = format!(
        r#"World(
        name: "field",
        size: (12.0, 3.0),
        grid: (cols: 12, rows: 3),
        start: (0.5, 1.5),
        goal: (11.5, 1.5),
        obstacles: [],
        movers: [Mover(
            shape: Circle(radius: 0.3),
            behaviour: Patrol(points: {points}, speed: {speed}, cycle: PingPong),
        )],
    )"#
    );
    let world = crate::world::World::from_ron(&text, std::path::Path::new("field.ron")).unwrap();
    Task::new(&world).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 4 x 3 grid, row 0 at the bottom; `#` at (1, 1). Start (0, 0), goal (3, 2).
    fn small_env(preset: RewardPreset) -> GridEnv {
        let mut blocked = vec![false; 12];
        blocked[4 + 1] = true;
        let grid = OccupancyGrid::from_blocked(4, 3, 1.0, blocked);
        GridEnv::new(grid, Cell::new(0, 0), Cell::new(3, 2), preset)
    }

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
    fn encodings_have_their_dimension_and_mark_the_agent() {
        let mut env = small_env(RewardPreset::Paper);
        env.step(Action::Right);
        for enc in [
            Encoding::Coordinates,
            Encoding::OneHot,
            Encoding::LocalPatch { k: 3 },
            Encoding::WholeGrid,
        ] {
            let mut buf = vec![f32::NAN; enc.dim(4, 3)];
            enc.encode(&env, &mut buf);
            assert!(buf.iter().all(|v| v.is_finite()), "{enc:?}");
        }
        // The sizes written out by hand for this 4 x 3 grid (not from `dim` itself).
        let dims: Vec<usize> = [
            Encoding::Coordinates,
            Encoding::OneHot,
            Encoding::OneHotNeighbours,
            Encoding::LocalPatch { k: 3 },
            Encoding::WholeGrid,
        ]
        .iter()
        .map(|e| e.dim(4, 3))
        .collect();
        assert_eq!(dims, [4, 12, 20, 22, 12]);
        let mut one_hot = vec![0.0; 12];
        Encoding::OneHot.encode(&env, &mut one_hot);
        assert_eq!(one_hot.iter().position(|v| *v == 1.0), Some(1));
        let mut flags = vec![0.0; 20];
        Encoding::OneHotNeighbours.encode(&env, &mut flags);
        // Agent at (1,0): up is the obstacle, down the grid edge, left the visited start.
        assert_eq!(&flags[12..], &[1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let mut patch = vec![0.0; 22];
        Encoding::LocalPatch { k: 3 }.encode(&env, &mut patch);
        // Agent at (1,0): the row below is off-grid (blocked), the cell above (1,1) is an obstacle.
        assert_eq!(&patch[0..3], &[1.0, 1.0, 1.0]);
        assert_eq!(patch[7], 1.0, "obstacle above the agent");
        assert_eq!(patch[9 + 3], 1.0, "start cell (left of agent) visited");
    }

    /// The egocentric window, cell by cell from the environment's own queries, on random
    /// walks that reach the grid's edges: blocked (off-grid too), visits and the goal.
    #[test]
    fn the_egocentric_window_matches_the_cells_it_covers() {
        use rand::{Rng, SeedableRng};
        let (_, task) = crate::generate::resolve("tiny.ron").unwrap();
        let mut env = GridEnv::for_task(&task, RewardPreset::Steps);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for (k, counts) in [(5, 0), (7, 3), (9, 0)] {
            let mut out = vec![0.0; 3 * k * k + 12];
            env.reset(None);
            for _ in 0..200 {
                env.step(Action::from_index(rng.random_range(0..4)));
                encode_egocentric(&env, k, counts, &mut out);
                let (a, half, layer) = (env.agent(), (k / 2) as i32, k * k);
                for (i, (dr, dc)) in (-half..=half)
                    .flat_map(|dr| (-half..=half).map(move |dc| (dr, dc)))
                    .enumerate()
                {
                    let (c, r) = (a.col as i32 + dc, a.row as i32 + dr);
                    let inside = env.grid().contains(c, r);
                    let cell = Cell::new(c.max(0) as u16, r.max(0) as u16);
                    let blocked = !inside || env.grid().is_blocked(cell);
                    let visits = if !inside {
                        0.0
                    } else if counts > 0 {
                        f32::from(env.visits(cell).min(counts)) / f32::from(counts)
                    } else {
                        env.is_visited(cell) as u8 as f32
                    };
                    let goal = inside && cell == env.goal();
                    assert_eq!(out[i], blocked as u8 as f32, "blocked at {dc},{dr}");
                    assert_eq!(out[layer + i], visits, "visits at {dc},{dr}");
                    assert_eq!(out[2 * layer + i], goal as u8 as f32, "goal at {dc},{dr}");
                }
            }
        }
    }

    /// The same 5 x 5 surroundings (a wall, a rock, the goal three cells up and one right)
    /// on a 9 x 7 grid and on a 30 x 22 grid, at different places: the same input.
    #[test]
    fn the_egocentric_input_depends_only_on_the_surroundings() {
        let env_on = |cols: usize, rows: usize, at: (u16, u16)| {
            let mut blocked = vec![false; cols * rows];
            let mut block = |dc: i32, dr: i32| {
                let (c, r) = (at.0 as i32 + dc, at.1 as i32 + dr);
                blocked[r as usize * cols + c as usize] = true;
            };
            for dr in -2..=2 {
                block(-2, dr);
            }
            block(1, 1);
            let grid = OccupancyGrid::from_blocked(cols, rows, 1.0, blocked);
            let start = Cell::new(at.0, at.1);
            GridEnv::new(
                grid,
                start,
                Cell::new(at.0 + 1, at.1 + 3),
                RewardPreset::Shortest,
            )
        };
        for encoding in [
            Encoding::Egocentric {
                k: 5,
                coarse: 0,
                movers: false,
                counts: 0,
            },
            Encoding::EgocentricGuided { k: 5 },
        ] {
            let (mut small, mut large) = (env_on(9, 7, (3, 2)), env_on(30, 22, (17, 11)));
            let dim = encoding.dim(9, 7);
            assert_eq!(dim, encoding.dim(30, 22), "{encoding:?}");
            let (mut a, mut b) = (vec![0.0; dim], vec![0.0; dim]);
            for action in [Action::Up, Action::Left] {
                small.step(action);
                large.step(action);
                encoding.encode(&small, &mut a);
                encoding.encode(&large, &mut b);
                assert_eq!(a, b, "{encoding:?} after {action:?}");
            }
            // ... and it does see them: the wall, the rock, the last moves, the goal's direction.
            assert_eq!(a[1], 1.0, "wall one left, two down");
            assert_eq!(a[2 * 5 + 4], 1.0, "rock two right");
            assert_eq!(a[25 + 2 * 5 + 2], 1.0, "own cell visited");
            assert_eq!(
                a[3 * 25 + 4 + Action::Left as usize],
                1.0,
                "last move: left"
            );
            assert_eq!(a[3 * 25 + 8 + Action::Up as usize], 1.0, "move before: up");
            let (ux, uy) = (a[75], a[76]);
            let half = std::f32::consts::FRAC_1_SQRT_2;
            assert!(
                (ux - half).abs() < 1e-6 && (uy - half).abs() < 1e-6,
                "goal up-right: {ux} {uy}"
            );
            assert_eq!(a[78], 1.0, "goal inside the patch");
        }
        // The guided input shows the first move of a shortest path: up (right meets the rock).
        let env = env_on(9, 7, (3, 2));
        assert_eq!(env.shortest_next_move(), Some(Action::Up));
        let mut guided = vec![0.0; Encoding::EgocentricGuided { k: 5 }.dim(9, 7)];
        Encoding::EgocentricGuided { k: 5 }.encode(&env, &mut guided);
        let next = env.shortest_next_move().expect("the goal is reachable");
        assert_eq!(env.goal_distance(env.agent()), Some(4));
        let (_, cell) = env.peek(next);
        assert_eq!(env.goal_distance(cell), Some(3));
        assert_eq!(guided[87 + next as usize], 1.0);
        assert_eq!(guided[87..91].iter().sum::<f32>(), 1.0);
    }

    /// With `counts` 3 the visited layer grades the visits (a move into a wall counts as one on
    /// the cell the agent stays on); without it every visited cell is 1.
    #[test]
    fn the_counted_visited_layer_grades_visits_up_to_three() {
        let mut blocked = vec![false; 5 * 5];
        blocked[2 * 5 + 3] = true;
        let grid = OccupancyGrid::from_blocked(5, 5, 1.0, blocked);
        let mut env = GridEnv::new(
            grid,
            Cell::new(2, 2),
            Cell::new(4, 4),
            RewardPreset::Shortest,
        );
        let encoding = |counts: u8| Encoding::Egocentric {
            k: 3,
            coarse: 0,
            movers: false,
            counts,
        };
        let visited_layer = |env: &GridEnv, counts: u8| {
            let mut out = vec![0.0; encoding(counts).dim(5, 5)];
            encoding(counts).encode(env, &mut out);
            out[9..18].to_vec()
        };
        // Patch index: (row + 1) * 3 + (col + 1) around the agent; Up is a row up.
        let (centre, above) = (4, 7);
        env.step(Action::Up);
        env.step(Action::Down);
        assert_eq!(env.visits(Cell::new(2, 2)), 2);
        let graded = visited_layer(&env, 3);
        assert_eq!((graded[centre], graded[above]), (2.0 / 3.0, 1.0 / 3.0));
        let plain = visited_layer(&env, 0);
        assert_eq!((plain[centre], plain[above]), (1.0, 1.0));
        env.step(Action::Right); // into the rock at (3, 2): stays, a third time on (2, 2)
        env.step(Action::Right);
        assert_eq!(env.visits(Cell::new(2, 2)), 4);
        assert_eq!(visited_layer(&env, 3)[centre], 1.0, "capped at three");
        assert_eq!(visited_layer(&env, 3)[3], 0.0, "(1, 2) never visited");
        env.reset(None);
        assert_eq!(
            env.visits(Cell::new(2, 2)),
            1,
            "a new episode starts the counts again"
        );
        assert_eq!(env.visits(Cell::new(2, 3)), 0);
        // Old policy files (no field) read as the 0/1 layer, and it is left out when false.
        let old: Encoding = serde_json::from_str(r#"{"kind":"egocentric","k":3}"#).unwrap();
        assert_eq!(old, encoding(0));
        assert!(!serde_json::to_string(&old).unwrap().contains("counts"));
        let new: Encoding =
            serde_json::from_str(r#"{"kind":"egocentric","k":3,"counts":3}"#).unwrap();
        assert_eq!(new, encoding(3));
    }

    /// The coarse view: blocks of k x k cells around the agent, share blocked (off-grid counts)
    /// and share visited, left to right from the bottom row of blocks.
    #[test]
    fn the_coarse_view_counts_blocked_and_visited_shares_per_block() {
        let mut blocked = vec![false; 9 * 9];
        // Two cells of the block right of the centre block (cols 5..8, rows 3..6).
        blocked[4 * 9 + 6] = true;
        blocked[5 * 9 + 7] = true;
        let grid = OccupancyGrid::from_blocked(9, 9, 1.0, blocked);
        let mut env = GridEnv::new(
            grid,
            Cell::new(4, 4),
            Cell::new(8, 8),
            RewardPreset::Shortest,
        );
        env.step(Action::Up);
        env.step(Action::Down);
        let encoding = Encoding::Egocentric {
            k: 3,
            coarse: 3,
            movers: false,
            counts: 0,
        };
        assert_eq!(encoding.dim(9, 9), 3 * 9 + 12 + 18);
        let mut out = vec![0.0; encoding.dim(9, 9)];
        encoding.encode(&env, &mut out);
        let (blocked, visited) = (&out[39..48], &out[48..57]);
        assert!((blocked[5] - 2.0 / 9.0).abs() < 1e-6, "{blocked:?}");
        assert_eq!(
            blocked.iter().filter(|b| **b > 0.0).count(),
            1,
            "{blocked:?}"
        );
        // The agent's cell (4, 4) and (4, 5) are in the centre block.
        assert!((visited[4] - 2.0 / 9.0).abs() < 1e-6, "{visited:?}");
        // Off the grid counts as blocked: from (1, 1) the lower-left block is all outside.
        let mut corner = GridEnv::new(
            OccupancyGrid::from_blocked(9, 9, 1.0, vec![false; 81]),
            Cell::new(1, 1),
            Cell::new(8, 8),
            RewardPreset::Shortest,
        );
        corner.step(Action::Right);
        corner.step(Action::Left);
        encoding.encode(&corner, &mut out);
        assert_eq!(out[39], 1.0, "lower-left block off the grid");
        assert_eq!(out[39 + 4], 0.0, "centre block inside the grid and free");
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

    #[test]
    fn the_mover_layers_show_the_movers_around_the_agent() {
        let task = pacing_field();
        let mut env = GridEnv::for_task(&task, RewardPreset::Shortest)
            .with_task_movers(&task, MoverDraw::Fixed(1));
        let encoding = Encoding::Egocentric {
            k: 5,
            coarse: 0,
            movers: true,
            counts: 0,
        };
        assert_eq!(encoding.dim(12, 3), 5 * 25 + 12);
        let mut out = vec![0.0; encoding.dim(12, 3)];
        encoding.encode(&env, &mut out);
        let layers = 3 * 25 + 12;
        assert!(
            out[layers..].iter().all(|v| *v == 0.0),
            "mover 6 cells away"
        );
        for _ in 0..4 {
            env.step(Action::Right);
        }
        encoding.encode(&env, &mut out);
        // Agent (4, 1), mover (6, 1): row +0, col +2 in the patch; now and a move ago.
        let i = 2 * 5 + 4;
        assert_eq!(out[layers + i], 1.0);
        assert_eq!(out[layers + 25 + i], 1.0);
        assert_eq!(out[layers..].iter().filter(|v| **v > 0.0).count(), 2);
        // Without the layers the input does not change with the movers.
        let plain = Encoding::Egocentric {
            k: 5,
            coarse: 0,
            movers: false,
            counts: 0,
        };
        assert_eq!(plain.dim(12, 3), 3 * 25 + 12);
    }
}
