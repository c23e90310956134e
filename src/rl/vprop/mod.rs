//! The whole-map planner's network: value propagation in log space (after MVProp, Nardelli
//! et al. 2019, and Value Iteration Networks, Tamar et al. 2016). It sees the whole grid, not
//! a window, and gives the Q-values of every cell and move in one pass.
//!
//! Each cell c of the grid, padded by one ring of blocked cells, gets the log of a reward
//! `ρ_c = ln σ(·)` for ending there, from the cell's own channels (blocked, goal), and the
//! log of a propagation `π_c = ln σ(·)` through it, from a 3 x 3 convolution of the blocked
//! channel; both are below 0. Then rounds of
//! max-plus value iteration, every cell at once, and an affine read-out:
//!
//! ```text
//! l⁰_c = ρ_c,    lᵏ_c = max(ρ_c, π_c + max over the 4-neighbours n of c of lᵏ⁻¹_n),
//! Q(s, a) = exp(α + l_{s+a}) + β.
//! ```
//!
//! `l_c` is the log of the best over walks from c of the reward at the walk's end times the
//! propagations on the way. With `ρ = 0` at the goal and far below 0 elsewhere, `π = ln γ` on
//! free cells and far below 0 on blocked ones, `l_c = d_c ln γ` for the moves `d_c` from c
//! to the goal, and a reward of `-c` per move and `G` at the goal gives exactly
//! `Q = (G + c / (1 - γ)) γ^d - c / (1 - γ)`: that is the read-out with `α = ln(G + c / (1 -
//! γ))`, `β = -c / (1 - γ)`. The network can therefore represent the grid task's optimal
//! Q-values on every map, and it has to learn them from rewards.
//!
//! Why this form and not VProp's `v = r + p · max v` (the first version here): there the
//! value of a cell far from the goal is a sum close to its limit `r / (1 - p)`, and the goal's
//! part shrinks by `p` per move, so along a long corridor neighbours differ by less than a
//! 32-bit float resolves and the walk loops. In log space the neighbours differ by `π`, a
//! fixed amount, at any distance; the greedy move compares log values, which the positive
//! scale orders as the Q-values. Measured in `docs/whole-map.md`.
//!
//! The values only rise from round to round, and a round that changes nothing ends the pass.
//! Values travel one cell per round, so the budget must reach the farthest cell from the
//! goal; [`rounds_for`] gives one. The convolution is the same everywhere, so a cell's
//! Q-values depend only on the cells within the rounds of it, the same wherever those lie
//! and whatever the grid's size; the network has 15 parameters. The reward sees only its cell
//! and the propagation never sees the goal: a first version with 3 x 3 convolutions of both
//! channels for both learned to flatten the values round the goal (propagation 1 there), so
//! cells beside it tied with it and the walk stopped next to it.
//!
//! Backward follows each derivative along the chain of cells its value came from (the
//! subgradient of a max goes to its argmax): the rounds times the moves with an error, not
//! times the cells. Written here, not taken from a tensor crate, because the work is rounds
//! of a 4-neighbour max over a few thousand cells, which is a loop and not a convolution a
//! library speeds up. Measured on a 30 x 30 maze (the training size), this pass is 2.3 times
//! faster than the same network in candle 0.11 and 5.9 times faster than in burn 0.22 (a
//! Q-map in 0.52 ms), and 16 and 9.6 times with the backward
//! (`docs/benchmarks/2026-12-25-whole-map-net-deps.txt`).

use rand::Rng;

use crate::env::Action;
use crate::error::MapTooLarge;
use crate::grid::{Cell, OccupancyGrid, distances_from};

mod learner;

pub use learner::{WholeMapOutcome, train_whole_map};

/// The largest grid side the planner takes (cells).
pub const MAX_SIDE: usize = 64;
/// Input channels per cell: blocked (the padding ring too), goal.
pub const CHANNELS: usize = 2;
/// The reward's parameters: a weight per channel of the cell itself, and a bias.
const REWARD: usize = CHANNELS + 1;
/// The propagation's parameters: a 3 x 3 convolution of the blocked channel, and a bias.
const PROPAGATION: usize = 9 + 1;
/// The index of the read-out's scale (its log); the offset follows it.
const ALPHA: usize = REWARD + PROPAGATION;
/// All parameters: the reward's, the propagation's, the read-out's scale and offset.
pub const PARAMETERS: usize = ALPHA + 2;

/// Whether the planner takes `grid`: at most [`MAX_SIDE`] cells a side.
pub fn check_size(grid: &OccupancyGrid) -> Result<(), MapTooLarge> {
    let (cols, rows) = (grid.cols(), grid.rows());
    if cols > MAX_SIDE || rows > MAX_SIDE {
        return Err(MapTooLarge {
            cols,
            rows,
            max: MAX_SIDE,
        });
    }
    Ok(())
}

/// The network's input: a grid and its goal, padded by one ring of blocked cells.
#[derive(Clone, Debug, PartialEq)]
pub struct MapInput {
    /// Padded columns and rows (the grid's plus two).
    cols: usize,
    rows: usize,
    /// Per padded cell (row-major), the channels.
    channels: Vec<[f32; CHANNELS]>,
}

impl MapInput {
    /// The input of `grid` with the goal at `goal`.
    pub fn new(grid: &OccupancyGrid, goal: Cell) -> Result<MapInput, MapTooLarge> {
        check_size(grid)?;
        let (cols, rows) = (grid.cols(), grid.rows());
        let (pc, pr) = (cols + 2, rows + 2);
        let mut channels = vec![[1.0, 0.0]; pc * pr];
        for row in 0..rows {
            for col in 0..cols {
                let cell = Cell::new(col as u16, row as u16);
                let blocked = f32::from(u8::from(grid.is_blocked(cell)));
                let goal = f32::from(u8::from(cell == goal));
                channels[(row + 1) * pc + col + 1] = [blocked, goal];
            }
        }
        Ok(MapInput {
            cols: pc,
            rows: pr,
            channels,
        })
    }

    /// The padded index of a grid cell.
    fn index(&self, cell: Cell) -> usize {
        (usize::from(cell.row) + 1) * self.cols + usize::from(cell.col) + 1
    }

    /// Cells of the padded grid.
    fn len(&self) -> usize {
        self.cols * self.rows
    }

    /// The padded indices of the in-bounds 4-neighbours of padded index `i`, in action order
    /// (up, down, left, right); `usize::MAX` where the neighbour would be off the padding.
    fn neighbours(&self, i: usize) -> [usize; 4] {
        let (col, row) = (i % self.cols, i / self.cols);
        [
            if row + 1 < self.rows {
                i + self.cols
            } else {
                usize::MAX
            },
            if row > 0 { i - self.cols } else { usize::MAX },
            if col > 0 { i - 1 } else { usize::MAX },
            if col + 1 < self.cols {
                i + 1
            } else {
                usize::MAX
            },
        ]
    }

    /// Whether the move `action` from the grid cell `cell` enters a free cell.
    pub fn free_move(&self, cell: Cell, action: Action) -> bool {
        self.channels[self.entered(cell, action)][0] == 0.0
    }

    /// The padded index the move `action` from `cell` enters (the padding ring beyond an edge).
    fn entered(&self, cell: Cell, action: Action) -> usize {
        let (dc, dr) = action.delta();
        let i = self.index(cell) as isize;
        (i + dr as isize * self.cols as isize + dc as isize) as usize
    }
}

/// The rounds of a pass on `grid` toward `goal`: enough for the goal's value to reach
/// every cell that can reach the goal, the most moves from the goal to one of them, plus two
/// (the move into the goal, and the blocked cells beside the farthest). A compute budget
/// only: the network never sees the distances.
pub fn rounds_for(grid: &OccupancyGrid, goal: Cell) -> usize {
    let farthest = distances_from(grid, goal)
        .into_iter()
        .filter(|d| *d != u32::MAX)
        .max()
        .unwrap_or(0);
    farthest as usize + 2
}

/// What a forward pass keeps for the Q-values and the backward pass.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Per padded cell: the log reward of ending there, the log propagation.
    rho: Vec<f32>,
    pi: Vec<f32>,
    /// The log values after the last round.
    l: Vec<f32>,
    /// The value's scale (log) and offset.
    alpha: f32,
    beta: f32,
    /// Per round and padded cell, where its value came from: the padded index of the
    /// neighbour it propagated, or [`OWN`] for its own reward; kept only when recording.
    argmax: Vec<u32>,
    /// Rounds run (the budget, or fewer once a round changed nothing).
    rounds: usize,
    recorded: bool,
}

/// In a recorded round, a value that is the cell's own reward.
const OWN: u32 = u32::MAX;

impl Trace {
    /// The log value of entering the padded index `i`.
    fn log_value(&self, i: usize) -> f32 {
        self.l[i]
    }

    /// The Q-value of moving from the grid cell `cell` by `action`.
    pub fn q(&self, input: &MapInput, cell: Cell, action: Action) -> f32 {
        (self.alpha + self.log_value(input.entered(cell, action))).exp() + self.beta
    }

    /// The four Q-values of `cell`, in action order.
    pub fn q_row(&self, input: &MapInput, cell: Cell) -> [f32; 4] {
        Action::ALL.map(|a| self.q(input, cell, a))
    }

    /// The rounds the pass ran.
    pub fn rounds(&self) -> usize {
        self.rounds
    }

    /// The move from `cell` into a free cell with the largest Q-value (the first of equals),
    /// `None` when every neighbour is blocked. It compares the log values, which order the
    /// moves as the Q-values do (the scale is positive) without the rounding of the offset.
    pub fn greedy(&self, input: &MapInput, cell: Cell) -> Option<Action> {
        let mut best: Option<(Action, f32)> = None;
        for action in Action::ALL {
            let l = self.log_value(input.entered(cell, action));
            if input.free_move(cell, action) && best.is_none_or(|(_, b)| l > b) {
                best = Some((action, l));
            }
        }
        best.map(|(a, _)| a)
    }
}

/// The value-propagation network's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct VProp {
    params: Vec<f32>,
}

/// `ln σ(z)`, without overflow.
fn log_sigmoid(z: f32) -> f32 {
    z.min(0.0) - (-z.abs()).exp().ln_1p()
}

impl VProp {
    /// The same reward on every cell (weights 0, bias -1: nothing singled out yet, and every
    /// value starts as its cell's own, so every reward weight gets a gradient; a max-plus pass
    /// gives none to a reward no value comes from), a small random propagation kernel with
    /// its bias near 0.95; scale 1, offset 0.
    pub fn new(rng: &mut impl Rng) -> VProp {
        let mut params: Vec<f32> = (0..PARAMETERS)
            .map(|_| rng.random_range(-0.1f32..0.1))
            .collect();
        params[..REWARD].copy_from_slice(&[0.0, 0.0, -1.0]);
        params[ALPHA - 1] = 3.0;
        params[ALPHA] = 0.0;
        params[ALPHA + 1] = 0.0;
        VProp { params }
    }

    /// The network with its read-out set to span `walk` (the value of moving forever
    /// without reaching the goal) to `goal` (the value of entering the goal): a log value of
    /// 0 reads `goal`, a very low one `walk`. The learner starts from the reward's values, as
    /// an output layer starts from the targets' scale; they are learned from there.
    pub fn with_read_out(mut self, walk: f32, goal: f32) -> VProp {
        self.params[ALPHA] = (goal - walk).abs().max(0.1).ln();
        self.params[ALPHA + 1] = walk;
        self
    }

    /// The parameters: the reward's (blocked, goal, bias), the propagation's (3 x 3 weights
    /// of the blocked channel, row below first, then the bias), the scale's log, the offset.
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// The parameters, to update.
    pub fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    /// The parameters given (`PARAMETERS` of them, as [`VProp::params`] orders them).
    pub fn from_params(params: Vec<f32>) -> Option<VProp> {
        (params.len() == PARAMETERS && params.iter().all(|p| p.is_finite()))
            .then_some(VProp { params })
    }

    /// The logit of the reward of ending at padded index `i`: the cell's own channels.
    fn reward_logit(&self, input: &MapInput, i: usize) -> f32 {
        let w = &self.params[..REWARD];
        let [blocked, goal] = input.channels[i];
        w[0] * blocked + w[1] * goal + w[2]
    }

    /// The logit of the propagation through padded index `i`: a 3 x 3 convolution of the
    /// blocked channel, the padding's padding counted as blocked.
    fn propagation_logit(&self, input: &MapInput, i: usize) -> f32 {
        let w = &self.params[REWARD..ALPHA];
        let mut z = w[9];
        for_patch(input, i, |k, x| z += w[k] * x[0]);
        z
    }

    /// The forward pass over `input` with at most `rounds` rounds of propagation, into
    /// `trace`; with `record`, what the backward pass needs is kept. The values only rise
    /// from round to round, so a round that changes nothing ends the pass: more rounds would
    /// give the same values and the same gradient.
    pub fn forward(&self, input: &MapInput, rounds: usize, record: bool, trace: &mut Trace) {
        let n = input.len();
        trace.rho = (0..n)
            .map(|i| log_sigmoid(self.reward_logit(input, i)))
            .collect();
        trace.pi = (0..n)
            .map(|i| log_sigmoid(self.propagation_logit(input, i)))
            .collect();
        trace.l.clone_from(&trace.rho);
        (trace.alpha, trace.beta) = (self.params[ALPHA], self.params[ALPHA + 1]);
        trace.recorded = record;
        trace.argmax.clear();
        trace.rounds = 0;
        let mut next = vec![0.0; n];
        while trace.rounds < rounds {
            let mut changed = false;
            for (i, slot) in next.iter_mut().enumerate() {
                let (mut best, mut at) = (f32::NEG_INFINITY, OWN);
                for j in input.neighbours(i) {
                    if j != usize::MAX && trace.l[j] > best {
                        (best, at) = (trace.l[j], j as u32);
                    }
                }
                let moved = trace.pi[i] + best;
                if moved > trace.rho[i] {
                    *slot = moved;
                } else {
                    (*slot, at) = (trace.rho[i], OWN);
                }
                changed |= *slot != trace.l[i];
                if record {
                    trace.argmax.push(at);
                }
            }
            if !changed {
                trace.argmax.truncate(trace.rounds * n);
                break;
            }
            std::mem::swap(&mut trace.l, &mut next);
            trace.rounds += 1;
        }
    }

    /// The Q-map of `grid` with the goal at `goal`: its input and an unrecorded pass with the
    /// rounds the goal needs ([`rounds_for`]).
    pub fn q_map(
        &self,
        grid: &OccupancyGrid,
        goal: Cell,
    ) -> Result<(MapInput, Trace), MapTooLarge> {
        let input = MapInput::new(grid, goal)?;
        let mut trace = Trace::default();
        self.forward(&input, rounds_for(grid, goal), false, &mut trace);
        Ok((input, trace))
    }

    /// Adds to `grads` (`PARAMETERS` of them) the gradient of a loss whose derivatives with
    /// respect to Q-values are `dq` (cell, move, dL/dQ), through a recorded forward `trace`.
    /// Each value came from one place, so a derivative follows one chain back through the
    /// rounds: the work is the rounds times the moves in `dq`, not times the cells.
    pub fn backward(
        &self,
        input: &MapInput,
        trace: &Trace,
        dq: &[(Cell, Action, f32)],
        grads: &mut [f32],
    ) {
        assert!(trace.recorded, "backward needs a recorded forward pass");
        let n = input.len();
        let (mut drho, mut dpi) = (vec![0.0f32; n], vec![0.0f32; n]);
        // (padded index, dL/dl) chains, walked from the last round to the first.
        let mut chains: Vec<(usize, f32)> = Vec::with_capacity(dq.len());
        for &(cell, action, d) in dq {
            let j = input.entered(cell, action);
            let e = (trace.alpha + trace.l[j]).exp();
            grads[ALPHA] += d * e;
            grads[ALPHA + 1] += d;
            chains.push((j, d * e));
        }
        for k in (0..trace.rounds).rev() {
            let argmax = &trace.argmax[k * n..(k + 1) * n];
            for (i, d) in &mut chains {
                if *d == 0.0 {
                    continue;
                }
                match argmax[*i] {
                    OWN => {
                        drho[*i] += *d;
                        *d = 0.0;
                    }
                    from => {
                        dpi[*i] += *d;
                        *i = from as usize;
                    }
                }
            }
        }
        // Round 0 is the rewards.
        for (i, d) in chains {
            drho[i] += d;
        }
        let (gr, rest) = grads.split_at_mut(REWARD);
        let gp = &mut rest[..PROPAGATION];
        // d ln σ(z) / dz = 1 - σ(z) = 1 - exp(ln σ(z)).
        for i in 0..n {
            let a = drho[i] * (1.0 - trace.rho[i].exp());
            if a != 0.0 {
                let [blocked, goal] = input.channels[i];
                gr[0] += a * blocked;
                gr[1] += a * goal;
                gr[2] += a;
            }
            let b = dpi[i] * (1.0 - trace.pi[i].exp());
            if b != 0.0 {
                for_patch(input, i, |k, x| gp[k] += b * x[0]);
                gp[9] += b;
            }
        }
    }
}

/// Calls `f(k, channels)` for the 3 x 3 patch around padded index `i` (k = 3 * dy + dx, row
/// below first), cells beyond the padding blocked.
fn for_patch(input: &MapInput, i: usize, mut f: impl FnMut(usize, &[f32; CHANNELS])) {
    const OUTSIDE: [f32; CHANNELS] = [1.0, 0.0];
    let (col, row) = ((i % input.cols) as isize, (i / input.cols) as isize);
    for dy in -1..=1isize {
        for dx in -1..=1isize {
            let (c, r) = (col + dx, row + dy);
            let k = (3 * (dy + 1) + dx + 1) as usize;
            if c < 0 || r < 0 || c >= input.cols as isize || r >= input.rows as isize {
                f(k, &OUTSIDE);
            } else {
                f(k, &input.channels[r as usize * input.cols + c as usize]);
            }
        }
    }
}

#[cfg(test)]
mod tests;
