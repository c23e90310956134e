//! The observation encodings the planners choose from: how the agent's situation in a
//! `GridEnv` becomes the network's input vector, with each encoding's size and limits.

use serde::{Deserialize, Serialize};

use crate::grid::Cell;

use super::actions::{Action, MoveEvent};
use super::grid_env::GridEnv;
use super::pace::encode_pace;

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
        /// One more k x k layer, last: the ground's pace of each cell, the quickest cell's
        /// seconds per metre over its own (1 on the fastest ground, less on slower, 0 where
        /// blocked or off the grid; 1 on every free cell of a world without terrain): k^2 more
        /// inputs.
        #[serde(default, skip_serializing_if = "is_false")]
        terrain: bool,
    },
    /// `Egocentric` plus the first move of a shortest path to the goal, one-hot (4 more
    /// inputs): an A*-guided policy, a different claim from an unguided one.
    EgocentricGuided {
        /// Patch side in cells (odd).
        k: usize,
    },
    /// The whole map, read by the whole-map planner's value-propagation network (not an
    /// MLP): it gives the Q-values of every cell in one pass, on any grid of at most 64 x 64
    /// cells. As an input vector: three cols x rows layers, blocked, the goal and the agent
    /// (0/1).
    WholeMap,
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
                | Encoding::WholeMap
        )
    }

    /// Whether the input shows, for each move, whether it leads into a cell visited this
    /// episode: then the `shortest` reward's revisit penalty is no hidden state to it. A
    /// one-hot or coordinate input does not show it.
    pub fn shows_visited(self) -> bool {
        !matches!(
            self,
            Encoding::OneHot | Encoding::Coordinates | Encoding::WholeMap
        )
    }

    /// Whether the input has the same size and meaning on every grid, so that a policy
    /// trained on some worlds can plan on others of any size.
    pub fn size_independent(self) -> bool {
        matches!(
            self,
            Encoding::Egocentric { .. } | Encoding::EgocentricGuided { .. } | Encoding::WholeMap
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
                k,
                coarse,
                movers,
                terrain,
                ..
            } => {
                let layers = 3 + 2 * usize::from(movers) + usize::from(terrain);
                layers * k * k + 12 + 2 * coarse * coarse
            }
            Encoding::EgocentricGuided { k } => 3 * k * k + 16,
            Encoding::WholeMap => 3 * cols * rows,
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
                terrain,
            } => {
                encode_egocentric(env, k, counts, out);
                let base = 3 * k * k + 12;
                if coarse > 0 {
                    encode_coarse(env, k, coarse, &mut out[base..]);
                }
                let mut at = base + 2 * coarse * coarse;
                if movers {
                    encode_movers(env, k, &mut out[at..at + 2 * k * k]);
                    at += 2 * k * k;
                }
                if terrain {
                    encode_pace(env, k, &mut out[at..at + k * k]);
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
            Encoding::WholeMap => {
                out.fill(0.0);
                let n = cols * rows;
                for (i, &blocked) in grid.blocked_flags().iter().enumerate() {
                    out[i] = f32::from(u8::from(blocked));
                }
                out[n + grid.index(g)] = 1.0;
                out[2 * n + grid.index(a)] = 1.0;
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
    let (seen, visits, episode) = env.visit_arrays();
    let blocked = grid.blocked_flags();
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
            .zip(&visits[from..from + width]);
        for (o, (s, v)) in visits_out[window].iter_mut().zip(cells) {
            let value = if counts > 0 {
                f32::from((*v).min(counts)) / f32::from(counts)
            } else {
                1.0
            };
            // A mask, not a branch: which cells were visited is what a branch mispredicts.
            let mask = u32::from(*s == episode).wrapping_neg();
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
mod tests;
