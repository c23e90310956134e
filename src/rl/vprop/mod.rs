//! The whole-map planner's network: value propagation (after VProp, Nardelli et al. 2019, and
//! Value Iteration Networks, Tamar et al. 2016). It sees the whole grid, not a window, and
//! gives the Q-values of every cell and move in one pass.
//!
//! Each cell c of the grid, padded by one ring of blocked cells, gets from a 3 x 3
//! convolution of the input channels (blocked, goal) a reward `r_c` and, through a sigmoid,
//! a propagation `p_c` in (0, 1). Then `K` steps of value iteration, each cell at once:
//!
//! ```text
//! v⁰_c = r_c,    vᵏ_c = r_c + p_c · max over the 4-neighbours n of c of vᵏ⁻¹_n
//! ```
//!
//! `v_c` is the value of entering c: the reward of the move plus the discounted value of the
//! best move on, so the network has learned the Bellman equation when `r` is the reward of
//! entering a cell and `p` the discount on free cells (0 at the goal, which ends an episode).
//! The Q-value of a move is the value of the cell it enters: `Q(s, a) = v^K_{s + a}`. The
//! planner sees the map, so it never moves into a blocked cell ([`Trace::greedy`] masks
//! them); blocked cells only have to learn to stop values (a low `r`, `p` near 0). Values
//! travel one cell per iteration, so `K` must reach the farthest cell from the goal;
//! [`iterations_for`] gives a bound.
//!
//! The convolution is the same everywhere, so a cell's Q-values depend only on the cells
//! within `K + 1` of it, the same wherever those lie and whatever the grid's size; the
//! network has 38 parameters.
//! Backward runs the iterations in reverse through the recorded maxima (the subgradient of a
//! max goes to its argmax). Written here, not taken from a tensor crate, because the work is
//! K rounds of a 4-neighbour max over a few thousand cells, which is a loop and not a
//! convolution a library speeds up; the measurement is in `docs/benchmarks/`.

use rand::Rng;

use crate::env::Action;
use crate::error::MapTooLarge;
use crate::grid::{Cell, OccupancyGrid, Task, distances_from};
use crate::rl::rollout_cap;

mod learner;

pub use learner::{WholeMapOutcome, train_whole_map, unsupported};

/// The largest grid side the planner takes (cells).
pub const MAX_SIDE: usize = 64;
/// Input channels per cell: blocked (the padding ring too), goal.
pub const CHANNELS: usize = 2;
/// Weights of one 3 x 3 convolution over the channels, and its bias.
const CONV: usize = CHANNELS * 9 + 1;
/// All parameters: the reward convolution, then the propagation convolution.
pub const PARAMETERS: usize = 2 * CONV;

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
        let (cols, rows) = (grid.cols(), grid.rows());
        if cols > MAX_SIDE || rows > MAX_SIDE {
            return Err(MapTooLarge {
                cols,
                rows,
                max: MAX_SIDE,
            });
        }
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

/// The iterations of a pass on `grid` toward `goal`: enough for the goal's value to reach
/// every cell that can reach the goal, the most moves from the goal to one of them, plus two
/// (the move into the goal, and the blocked cells beside the farthest). A compute budget
/// only: the network never sees the distances.
pub fn iterations_for(grid: &OccupancyGrid, goal: Cell) -> usize {
    let farthest = distances_from(grid, goal)
        .into_iter()
        .filter(|d| *d != u32::MAX)
        .max()
        .unwrap_or(0);
    farthest as usize + 2
}

/// The greedy rollout of `net` on `task` from its start: the cells visited, ending at the
/// goal, where every move is blocked, at a cell visited before (the map is static, so the
/// walk would loop), or after [`rollout_cap`] moves.
pub fn greedy_rollout(net: &VProp, task: &Task) -> Result<Vec<Cell>, MapTooLarge> {
    let (input, trace) = net.q_map(&task.grid, task.goal)?;
    let mut path = vec![task.start];
    let mut seen = vec![false; task.grid.cols() * task.grid.rows()];
    seen[task.grid.index(task.start)] = true;
    let mut here = task.start;
    for _ in 0..rollout_cap(task.shortest_moves()) {
        let Some(action) = trace.greedy(&input, here).filter(|_| here != task.goal) else {
            break;
        };
        let (dc, dr) = action.delta();
        here = Cell::new(
            (i32::from(here.col) + dc) as u16,
            (i32::from(here.row) + dr) as u16,
        );
        path.push(here);
        if std::mem::replace(&mut seen[task.grid.index(here)], true) {
            break;
        }
    }
    Ok(path)
}

/// What a forward pass keeps for the Q-values and the backward pass.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Per padded cell: the reward, the propagation.
    r: Vec<f32>,
    p: Vec<f32>,
    /// The values after the last iteration.
    v: Vec<f32>,
    /// Per iteration k >= 1 and padded cell: the neighbours' max of iteration k - 1, and its
    /// argmax (a padded index), kept only when the pass records.
    maxima: Vec<f32>,
    argmax: Vec<u32>,
    iterations: usize,
    recorded: bool,
}

impl Trace {
    /// The Q-value of moving from the grid cell `cell` by `action`.
    pub fn q(&self, input: &MapInput, cell: Cell, action: Action) -> f32 {
        self.v[input.entered(cell, action)]
    }

    /// The four Q-values of `cell`, in action order.
    pub fn q_row(&self, input: &MapInput, cell: Cell) -> [f32; 4] {
        Action::ALL.map(|a| self.q(input, cell, a))
    }

    /// The move from `cell` into a free cell with the largest Q-value (the first of equals),
    /// `None` when every neighbour is blocked.
    pub fn greedy(&self, input: &MapInput, cell: Cell) -> Option<Action> {
        let mut best: Option<(Action, f32)> = None;
        for action in Action::ALL {
            let q = self.q(input, cell, action);
            if input.free_move(cell, action) && best.is_none_or(|(_, b)| q > b) {
                best = Some((action, q));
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

/// The logistic function.
fn sigmoid(z: f32) -> f32 {
    1.0 / (1.0 + (-z).exp())
}

impl VProp {
    /// Small random convolutions, the reward's bias starting at -0.1 and the propagation's
    /// near 0.95: a walk that does not reach the goal starts out losing value.
    pub fn new(rng: &mut impl Rng) -> VProp {
        let mut params: Vec<f32> = (0..PARAMETERS)
            .map(|_| rng.random_range(-0.1f32..0.1))
            .collect();
        params[CONV - 1] = -0.1;
        params[2 * CONV - 1] = 3.0;
        VProp { params }
    }

    /// The parameters: the reward convolution (channel-major 3 x 3 weights, bias), then the
    /// propagation's.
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

    /// The 3 x 3 convolution `w` (of `CONV` weights) at padded index `i`, the padding's
    /// padding counted as blocked.
    fn conv(&self, input: &MapInput, w: &[f32], i: usize) -> f32 {
        let mut z = w[CONV - 1];
        for_patch(input, i, |k, x| {
            for (ch, &value) in x.iter().enumerate() {
                z += w[ch * 9 + k] * value;
            }
        });
        z
    }

    /// The forward pass over `input` with `iterations` rounds of propagation, into `trace`;
    /// with `record`, what the backward pass needs is kept.
    pub fn forward(&self, input: &MapInput, iterations: usize, record: bool, trace: &mut Trace) {
        let n = input.len();
        let (wr, wp) = self.params.split_at(CONV);
        trace.r = (0..n).map(|i| self.conv(input, wr, i)).collect();
        trace.p = (0..n).map(|i| sigmoid(self.conv(input, wp, i))).collect();
        trace.v.clone_from(&trace.r);
        trace.iterations = iterations;
        trace.recorded = record;
        trace.maxima.clear();
        trace.argmax.clear();
        if record {
            trace.maxima.reserve(iterations * n);
            trace.argmax.reserve(iterations * n);
        }
        let mut next = vec![0.0; n];
        for _ in 0..iterations {
            for (i, slot) in next.iter_mut().enumerate() {
                let (mut best, mut at) = (f32::NEG_INFINITY, i);
                for j in input.neighbours(i) {
                    if j != usize::MAX && trace.v[j] > best {
                        (best, at) = (trace.v[j], j);
                    }
                }
                *slot = trace.r[i] + trace.p[i] * best;
                if record {
                    trace.maxima.push(best);
                    trace.argmax.push(at as u32);
                }
            }
            std::mem::swap(&mut trace.v, &mut next);
        }
    }

    /// The Q-map of `grid` with the goal at `goal`: its input and an unrecorded pass with the
    /// iterations the goal needs ([`iterations_for`]).
    pub fn q_map(
        &self,
        grid: &OccupancyGrid,
        goal: Cell,
    ) -> Result<(MapInput, Trace), MapTooLarge> {
        let input = MapInput::new(grid, goal)?;
        let mut trace = Trace::default();
        self.forward(&input, iterations_for(grid, goal), false, &mut trace);
        Ok((input, trace))
    }

    /// Adds to `grads` (`PARAMETERS` of them) the gradient of a loss whose derivatives with
    /// respect to Q-values are `dq` (cell, move, dL/dQ), through a recorded forward `trace`.
    pub fn backward(
        &self,
        input: &MapInput,
        trace: &Trace,
        dq: &[(Cell, Action, f32)],
        grads: &mut [f32],
    ) {
        assert!(trace.recorded, "backward needs a recorded forward pass");
        let n = input.len();
        let mut dv = vec![0.0f32; n];
        for &(cell, action, d) in dq {
            dv[input.entered(cell, action)] += d;
        }
        let (mut dr, mut dp) = (vec![0.0f32; n], vec![0.0f32; n]);
        let mut before = vec![0.0f32; n];
        for k in (0..trace.iterations).rev() {
            before.fill(0.0);
            let (maxima, argmax) = (
                &trace.maxima[k * n..(k + 1) * n],
                &trace.argmax[k * n..(k + 1) * n],
            );
            for i in 0..n {
                let d = dv[i];
                if d != 0.0 {
                    dr[i] += d;
                    dp[i] += d * maxima[i];
                    before[argmax[i] as usize] += d * trace.p[i];
                }
            }
            std::mem::swap(&mut dv, &mut before);
        }
        // v⁰ = r.
        for i in 0..n {
            dr[i] += dv[i];
        }
        let (gr, gp) = grads.split_at_mut(CONV);
        for i in 0..n {
            let dz = dp[i] * trace.p[i] * (1.0 - trace.p[i]);
            let (a, b) = (dr[i], dz);
            if a == 0.0 && b == 0.0 {
                continue;
            }
            for_patch(input, i, |k, x| {
                for (ch, &value) in x.iter().enumerate() {
                    gr[ch * 9 + k] += a * value;
                    gp[ch * 9 + k] += b * value;
                }
            });
            gr[CONV - 1] += a;
            gp[CONV - 1] += b;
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
