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
mod tests {
    use super::*;
    use crate::env::fixtures::{pacing_field, small_env};
    use crate::env::{Action, RewardPreset};
    use crate::grid::OccupancyGrid;
    use crate::sim::MoverDraw;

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
                terrain: false,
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
            terrain: false,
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
            terrain: false,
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

    fn the_mover_layers_show_the_movers_around_the_agent() {
        let task = pacing_field();
        let mut env = GridEnv::for_task(&task, RewardPreset::Shortest)
            .with_task_movers(&task, MoverDraw::Fixed(1));
        let encoding = Encoding::Egocentric {
            k: 5,
            coarse: 0,
            movers: true,
            counts: 0,
            terrain: false,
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
            terrain: false,
        };
        assert_eq!(plain.dim(12, 3), 3 * 25 + 12);
    }
}
