//! The movers as the grid task sees them: after k agent moves a mover is in the cell that
//! holds its centre at time k x (cell size / the rover's top speed), with its motion read
//! from the physics world's own mover clock ([`MoverClock`]: same fixed step, same sweeps
//! against the static geometry, same seeded randomness as a drive). Owns the timelines of
//! one environment: computed lazily, one move ahead of the agent, and kept for the next
//! episodes, so that training pays for each variant's motion once.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{MoverClock, PhysicsConfig};
use crate::grid::{Cell, OccupancyGrid};
use crate::world::World;

/// How many mover variants (drive seeds) a training environment draws its episodes from.
pub const TRAINING_VARIANTS: u64 = 16;

/// The first drive seed of the training variants: training seed s uses seeds
/// `TRAINING_SEEDS_FROM + 16 s .. + 16`, far from the drive seeds a user evaluates with.
pub const TRAINING_SEEDS_FROM: u64 = 1_000_000;

/// Which movers an environment's episodes meet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoverDraw {
    /// Every episode meets the movers of this drive seed (plans, scores).
    Fixed(u64),
    /// Each episode meets one of `TRAINING_VARIANTS` drive seeds of the training seed,
    /// drawn from a stream of that seed.
    Training(u64),
}

/// One variant's motion: its clock and the mover cells of every move computed so far.
struct Timeline {
    seed: u64,
    clock: Option<MoverClock>,
    /// `cells[k * movers + m]`: mover m's cell after k agent moves.
    cells: Vec<Cell>,
}

/// The movers of a world on its grid, for [`crate::env::GridEnv`].
pub struct GridMovers {
    world: Arc<World>,
    grid: OccupancyGrid,
    /// Simulated seconds per agent move: cell size over the rover's top speed.
    move_seconds: f64,
    variants: Vec<Timeline>,
    current: usize,
    draw: Option<ChaCha8Rng>,
    /// The seed the greedy evaluations of this environment's training use.
    evaluation_seed: u64,
}

impl GridMovers {
    /// The movers of `world` (rasterised to `grid`) as `draw` chooses them.
    pub fn new(world: Arc<World>, grid: &OccupancyGrid, draw: MoverDraw) -> GridMovers {
        let (cw, ch) = grid.cell_size();
        let move_seconds = (0.5 * (cw + ch) / world.rover.max_wheel_speed) as f64;
        let (MoverDraw::Fixed(evaluation_seed) | MoverDraw::Training(evaluation_seed)) = draw;
        let (seeds, rng): (Vec<u64>, _) = match draw {
            MoverDraw::Fixed(seed) => (vec![seed], None),
            MoverDraw::Training(seed) => {
                let first = TRAINING_SEEDS_FROM + TRAINING_VARIANTS * seed;
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(0x6d6f_7665);
                ((first..first + TRAINING_VARIANTS).collect(), Some(rng))
            }
        };
        GridMovers {
            variants: seeds
                .into_iter()
                .map(|seed| Timeline {
                    seed,
                    clock: None,
                    cells: Vec::new(),
                })
                .collect(),
            grid: grid.clone(),
            move_seconds,
            world,
            current: 0,
            draw: rng,
            evaluation_seed,
        }
    }

    /// The movers the greedy evaluations of a training run meet: those of the run's own seed
    /// (a drive seed outside the training variants), the same every time.
    pub fn for_evaluation(&self) -> GridMovers {
        GridMovers::new(
            self.world.clone(),
            &self.grid,
            MoverDraw::Fixed(self.evaluation_seed),
        )
    }

    /// Number of movers.
    pub fn count(&self) -> usize {
        self.world.movers.len()
    }

    /// Simulated seconds per agent move.
    pub fn move_seconds(&self) -> f64 {
        self.move_seconds
    }

    /// The drive seed of the current episode's movers.
    pub fn seed(&self) -> u64 {
        self.variants[self.current].seed
    }

    /// Starts an episode: draws its variant (training) and makes moves 0 and 1 ready.
    pub fn reset(&mut self) {
        if let Some(rng) = &mut self.draw {
            self.current = rng.random_range(0..self.variants.len());
        }
        self.ensure(1);
    }

    /// Computes the current variant's cells up to move `k`.
    pub fn ensure(&mut self, k: usize) {
        let n = self.world.movers.len();
        let line = &mut self.variants[self.current];
        while line.cells.len() < (k + 1) * n {
            let move_k = line.cells.len() / n;
            let clock = line.clock.get_or_insert_with(|| {
                MoverClock::new(&self.world, &PhysicsConfig::default(), line.seed)
            });
            clock.run_until(move_k as f64 * self.move_seconds);
            line.cells
                .extend(clock.poses().map(|p| self.grid.cell_at(p.x, p.y)));
        }
    }

    /// The movers' cells after `k` moves (computed by [`GridMovers::ensure`]; an episode
    /// longer than that sees the last computed ones).
    pub fn cells_at(&self, k: usize) -> &[Cell] {
        let n = self.world.movers.len();
        let cells = &self.variants[self.current].cells;
        let last = (cells.len() / n.max(1)).saturating_sub(1);
        let k = k.min(last);
        &cells[k * n..(k + 1) * n]
    }
}

impl Clone for GridMovers {
    /// The copy keeps the cells computed so far; its clocks are rebuilt (and stepped from 0)
    /// only when it needs moves beyond them.
    fn clone(&self) -> GridMovers {
        GridMovers {
            world: self.world.clone(),
            grid: self.grid.clone(),
            move_seconds: self.move_seconds,
            variants: self
                .variants
                .iter()
                .map(|v| Timeline {
                    seed: v.seed,
                    clock: None,
                    cells: v.cells.clone(),
                })
                .collect(),
            current: self.current,
            draw: self.draw.clone(),
            evaluation_seed: self.evaluation_seed,
        }
    }
}

impl std::fmt::Debug for GridMovers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GridMovers")
            .field("movers", &self.world.movers.len())
            .field("move_seconds", &self.move_seconds)
            .field(
                "seeds",
                &self.variants.iter().map(|v| v.seed).collect::<Vec<_>>(),
            )
            .field("current", &self.current)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Physics, WheelCommand};

    #[test]
    fn a_movers_cell_after_k_moves_is_its_physics_cell_at_k_move_times() {
        let world = Arc::new(World::resolve("complex-dynamic.ron").unwrap());
        let grid = OccupancyGrid::from_world(&world);
        let mut movers = GridMovers::new(world.clone(), &grid, MoverDraw::Fixed(7));
        movers.reset();
        movers.ensure(60);
        let mut physics = Physics::new(&world, &PhysicsConfig::default(), 7);
        let per_move = (movers.move_seconds() / physics.dt() as f64).round() as usize;
        assert!(
            (per_move as f64 * physics.dt() as f64 - movers.move_seconds()).abs() < 1e-5,
            "the world's move time is a whole number of steps"
        );
        let mut moved = 0;
        for k in 0..=60 {
            let cells: Vec<Cell> = physics
                .mover_poses()
                .map(|p| grid.cell_at(p.x, p.y))
                .collect();
            assert_eq!(movers.cells_at(k), cells.as_slice(), "move {k}");
            if k > 0 && movers.cells_at(k) != movers.cells_at(k - 1) {
                moved += 1;
            }
            for _ in 0..per_move {
                physics.step(WheelCommand::default());
            }
        }
        assert!(
            moved > 30,
            "the movers move: {moved} of 60 moves changed a cell"
        );
    }

    #[test]
    fn training_draws_among_sixteen_seeds_and_a_clone_sees_the_same_cells() {
        let world = Arc::new(World::resolve("crossing.ron").unwrap());
        let grid = OccupancyGrid::from_world(&world);
        let mut movers = GridMovers::new(world, &grid, MoverDraw::Training(3));
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..64 {
            movers.reset();
            seen.insert(movers.seed());
        }
        assert!(seen.len() > 8, "{seen:?}");
        assert!(seen.iter().all(|s| (1_000_048..1_000_064).contains(s)));
        movers.ensure(20);
        let mut copy = movers.clone();
        copy.ensure(40);
        movers.ensure(40);
        assert_eq!(copy.cells_at(40), movers.cells_at(40));
        assert_eq!(copy.cells_at(10), movers.cells_at(10));
    }
}
