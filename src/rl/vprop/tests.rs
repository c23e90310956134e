use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

/// A random grid of `cols` x `rows` with about `density` of its cells blocked.
fn random_grid(rng: &mut ChaCha8Rng, cols: usize, rows: usize, density: f64) -> OccupancyGrid {
    let blocked = (0..cols * rows).map(|_| rng.random_bool(density)).collect();
    OccupancyGrid::from_blocked(cols, rows, 1.0, blocked)
}

/// A free cell of `grid`, at random.
fn free_cell(rng: &mut ChaCha8Rng, grid: &OccupancyGrid) -> Cell {
    loop {
        let i = rng.random_range(0..grid.cols() * grid.rows());
        let cell = grid.cell_of_index(i);
        if !grid.is_blocked(cell) {
            return cell;
        }
    }
}

/// Parameters that make the network value iteration of the grid task with the `steps`
/// reward (-0.05 a move, +1 at the goal) and the discount 0.95: the log reward 0 at the goal
/// and -40 elsewhere, the log propagation ln 0.95 on free cells and about -80 on blocked
/// ones (the propagation kernel's centre), the read-out's scale 1 + 0.05 / 0.05 and offset
/// -1.
fn value_iteration() -> VProp {
    let mut params = vec![0.0; PARAMETERS];
    // Reward: -40 everywhere, +40 at the goal (ln σ(40) rounds to 0).
    params[1] = 80.0;
    params[REWARD - 1] = -40.0;
    // Propagation: logit(0.95), far below zero on blocked cells (the kernel's centre).
    params[REWARD + 4] = -80.0;
    params[ALPHA - 1] = (0.95f32 / 0.05).ln();
    params[ALPHA] = 2.0f32.ln();
    params[ALPHA + 1] = -1.0;
    VProp::from_params(params).unwrap()
}

/// The optimal Q-value of entering a cell `d` moves from the goal under `value_iteration`'s
/// reward and discount.
fn optimal_q(d: u32) -> f32 {
    let gamma = 0.95f32;
    (0..d).fold(1.0, |q, _| -0.05 + gamma * q)
}

#[test]
fn with_value_iteration_parameters_the_greedy_moves_are_shortest_paths_and_q_optimal() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let (cols, rows) = (rng.random_range(3..20), rng.random_range(3..20));
        let grid = random_grid(&mut rng, cols, rows, 0.3);
        let goal = free_cell(&mut rng, &grid);
        let input = MapInput::new(&grid, goal).unwrap();
        let mut trace = Trace::default();
        value_iteration().forward(&input, rounds_for(&grid, goal), false, &mut trace);
        let distance = distances_from(&grid, goal);
        for i in 0..cols * rows {
            let cell = grid.cell_of_index(i);
            if grid.is_blocked(cell) || cell == goal || distance[i] == u32::MAX {
                continue;
            }
            let action = trace.greedy(&input, cell).unwrap();
            let (dc, dr) = action.delta();
            let next = Cell::new(
                (i32::from(cell.col) + dc) as u16,
                (i32::from(cell.row) + dr) as u16,
            );
            assert_eq!(
                distance[grid.index(next)] + 1,
                distance[i],
                "{cell:?} -> {next:?} ({cols} x {rows})"
            );
            let q = trace.q(&input, cell, action);
            let exact = optimal_q(distance[grid.index(next)]);
            assert!((q - exact).abs() < 1e-4, "{cell:?}: Q {q}, optimal {exact}");
        }
    }
}

#[test]
fn the_gradient_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (mut kinks, mut checked) = (0, 0);
    for round in 0..6 {
        let grid = random_grid(&mut rng, 6, 5, 0.25);
        let goal = free_cell(&mut rng, &grid);
        let input = MapInput::new(&grid, goal).unwrap();
        let mut net = VProp::new(&mut rng);
        for p in net.params_mut() {
            *p += rng.random_range(-0.5f32..0.5);
        }
        // A loss sum_j w_j Q_j over some moves.
        let dq: Vec<(Cell, Action, f32)> = (0..6)
            .map(|_| {
                let cell = free_cell(&mut rng, &grid);
                let action = Action::from_index(rng.random_range(0..4));
                (cell, action, rng.random_range(-1.0f32..1.0))
            })
            .collect();
        let iterations = 7;
        let loss = |net: &VProp| -> f64 {
            let mut trace = Trace::default();
            net.forward(&input, iterations, false, &mut trace);
            dq.iter()
                .map(|&(c, a, w)| f64::from(w) * f64::from(trace.q(&input, c, a)))
                .sum()
        };
        let mut trace = Trace::default();
        net.forward(&input, iterations, true, &mut trace);
        let mut grads = vec![0.0; PARAMETERS];
        net.backward(&input, &trace, &dq, &mut grads);
        // A max switching within the step makes a kink there: the two step sizes then
        // disagree and the parameter is not judged (most are).
        let numeric = |k: usize, h: f32| {
            let (mut up, mut down) = (net.clone(), net.clone());
            up.params_mut()[k] += h;
            down.params_mut()[k] -= h;
            (loss(&up) - loss(&down)) / (2.0 * f64::from(h))
        };
        // Away from a kink the pass is linear in the log reward and propagation, so the
        // differences are exact but for the 32-bit values' rounding (about 1e-4 here).
        for (k, &backward) in grads.iter().enumerate() {
            let (coarse, fine) = (numeric(k, 2e-3), numeric(k, 1e-3));
            if (coarse - fine).abs() > 1e-3 + 1e-3 * fine.abs() {
                kinks += 1;
                continue;
            }
            let analytic = f64::from(backward);
            assert!(
                (fine - analytic).abs() <= 1e-3 + 1e-2 * fine.abs(),
                "round {round}, parameter {k}: numeric {fine}, backward {analytic}"
            );
            checked += usize::from(fine.abs() > 1e-2);
        }
    }
    assert!(kinks <= 6 * PARAMETERS / 10, "{kinks} parameters at a kink");
    // Enough of them with a gradient that a wrong term would show.
    assert!(
        checked >= 6 * PARAMETERS / 3,
        "{checked} parameters checked"
    );
}

/// `pattern` (rows top first, `#` blocked, `G` the goal) placed with its lower left corner at
/// (`col`, `row`) of a grid of `cols` x `rows` that is blocked everywhere else.
fn embedded(
    pattern: &[&str],
    cols: usize,
    rows: usize,
    col: usize,
    row: usize,
) -> (OccupancyGrid, Cell) {
    let mut blocked = vec![true; cols * rows];
    let mut goal = Cell::new(0, 0);
    for (k, line) in pattern.iter().enumerate() {
        let r = row + pattern.len() - 1 - k;
        for (c, ch) in line.bytes().enumerate() {
            blocked[r * cols + col + c] = ch == b'#';
            if ch == b'G' {
                goal = Cell::new((col + c) as u16, r as u16);
            }
        }
    }
    (OccupancyGrid::from_blocked(cols, rows, 1.0, blocked), goal)
}

#[test]
fn the_q_map_is_the_same_wherever_the_same_surroundings_lie() {
    let pattern = ["..#..", ".#..G", "...#.", "#....", "..#.."];
    let iterations = 7;
    // Margins of more than the iterations of blocked cells round the pattern in both grids.
    let (small, goal_small) = embedded(&pattern, 25, 25, 10, 10);
    let (large, goal_large) = embedded(&pattern, 40, 33, 21, 14);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    // Random parameters, the goal's reward raised so that its value spreads.
    let mut params: Vec<f32> = (0..PARAMETERS)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    params[1] = 3.0;
    let net = VProp::from_params(params).unwrap();
    let q_map = |grid: &OccupancyGrid, goal: Cell, col: usize, row: usize| {
        let input = MapInput::new(grid, goal).unwrap();
        let mut trace = Trace::default();
        net.forward(&input, iterations, false, &mut trace);
        let mut values = Vec::new();
        for r in 0..5 {
            for c in 0..5 {
                values.push(trace.q_row(&input, Cell::new((col + c) as u16, (row + r) as u16)));
            }
        }
        values
    };
    let a = q_map(&small, goal_small, 10, 10);
    let b = q_map(&large, goal_large, 21, 14);
    assert_eq!(a, b);
    // And the map is not constant: the goal's neighbours differ from the far corner.
    assert_ne!(a[0], a[9]);
}

#[test]
fn a_grid_larger_than_the_planner_takes_is_a_clear_error() {
    let grid = OccupancyGrid::from_blocked(65, 10, 1.0, vec![false; 650]);
    let err = MapInput::new(&grid, Cell::new(0, 0)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the whole-map planner takes grids of at most 64 x 64 cells; this one is 65 x 10"
    );
    let fits = OccupancyGrid::from_blocked(64, 64, 1.0, vec![false; 64 * 64]);
    assert!(MapInput::new(&fits, Cell::new(0, 0)).is_ok());
}

mod training {
    use std::ops::ControlFlow;
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;

    use super::super::train_whole_map;
    use crate::env::Encoding;
    use crate::generate::{GenKind, GenOptions, generate};
    use crate::grid::Task;
    use crate::rl::{Algo, LearnerConfig, Policy, SetDraw, SetSummary, TaskScore, score};

    fn tiny(kind: GenKind, seeds: std::ops::Range<u64>) -> Vec<Task> {
        let options = GenOptions {
            size: (11.0, 11.0),
            cells: (11, 11),
            ..GenOptions::default()
        };
        seeds
            .map(|s| Task::new(&generate(kind, s, &options).unwrap().world).unwrap())
            .collect()
    }

    /// The scores of `net`'s greedy rollouts, as the held-out benchmark judges a policy.
    fn summary(net: &super::VProp, tasks: &[Task]) -> SetSummary {
        let policy = Policy::whole_map(config(), net.clone());
        let scores: Vec<TaskScore> = tasks.iter().map(|t| score(&policy, t)).collect();
        SetSummary::of(&scores)
    }

    /// DDQN on the whole map, with a small budget for tiny mazes.
    fn config() -> LearnerConfig {
        let base = LearnerConfig {
            encoding: Encoding::WholeMap,
            ..Algo::Ddqn.config().for_world_set()
        };
        LearnerConfig {
            episodes: 600,
            learning_starts: 200,
            train_frequency: 4,
            target_period: 100,
            ..base.for_whole_map(|_| false)
        }
    }

    /// A small DDQN run on 30 tiny mazes solves mazes it never saw, which the untrained
    /// network does not (29 of 30, every success but two optimal; IDDQN with the same
    /// settings solved 24 of 30, stopping next to the goal).
    #[test]
    fn trained_on_tiny_mazes_it_solves_unseen_ones() {
        let train = tiny(GenKind::Maze, 0..30);
        let test = tiny(GenKind::Maze, 1_000_000..1_000_030);
        let config = config();
        config.validate().unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let outcome = train_whole_map(&train, &config, SetDraw::default(), 1, stop, |_| {
            ControlFlow::Continue(())
        });
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        let untrained = summary(&super::VProp::new(&mut rng), &test);
        let trained = summary(&outcome.net, &test);
        // The rollout itself is sound: the value-iteration parameters solve every test maze.
        let exact = summary(&super::value_iteration(), &test);
        assert_eq!(exact.successes, test.len(), "{exact:?}");
        eprintln!(
            "untrained {untrained:?}\ntrained {trained:?}\n{} gradient steps, {} forwards, {:.1} s, params {:?}",
            outcome.gradient_steps,
            outcome.forwards,
            outcome.train_seconds,
            outcome.net.params()
        );
        assert!(trained.success_rate >= 0.9, "{trained:?}");
        assert!(untrained.success_rate <= 0.5, "{untrained:?}");
        assert!(trained.mean_ratio.is_some_and(|r| r <= 1.1), "{trained:?}");
    }
}
