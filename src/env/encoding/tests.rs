//! The encodings' tests: each encoding's layout, size and values on small fields.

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
    let new: Encoding = serde_json::from_str(r#"{"kind":"egocentric","k":3,"counts":3}"#).unwrap();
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
