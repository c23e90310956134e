//! The bundled worlds' figures (regressions) and the rasteriser on each shape kind.

use rover_sim::env::{Action, GridEnv, RewardPreset};
use rover_sim::grid::{Cell, OccupancyGrid, shortest_path};
use rover_sim::world::{Obstacle, World};

use super::{open_world, rover_sim, stdout};

fn figures(world: &str) -> serde_json::Value {
    let out = rover_sim(&["grid", "--world", world, "--json"]);
    assert_eq!(out.status.code(), Some(0));
    serde_json::from_str(&stdout(&out)).unwrap()
}

#[test]
fn simple_has_50_blocked_cells_and_a_42_move_optimum() {
    let f = figures("worlds/simple.ron");
    assert_eq!(
        (f["cols"].as_u64(), f["rows"].as_u64()),
        (Some(25), Some(25))
    );
    assert_eq!(f["blocked"], 50);
    assert_eq!(f["shortest_path"], 42);
    assert_eq!(f["obstacle_ratio"], 0.08);
}

#[test]
fn complex_has_225_blocked_cells_and_a_52_move_optimum() {
    let f = figures("worlds/complex.ron");
    assert_eq!(
        (f["cols"].as_u64(), f["rows"].as_u64()),
        (Some(30), Some(30))
    );
    assert_eq!(f["blocked"], 225);
    assert_eq!(f["shortest_path"], 52);
    assert_eq!(f["obstacle_ratio"], 0.25);
}

#[test]
fn bundled_worlds_load_from_any_folder() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rover-sim"))
        .args(["grid", "--world", "complex.ron", "--json"])
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let keys: Vec<String> =
        serde_json::from_slice::<serde_json::Map<String, serde_json::Value>>(&out.stdout)
            .unwrap()
            .keys()
            .cloned()
            .collect();
    let mut expected = [
        "world",
        "cols",
        "rows",
        "blocked",
        "obstacle_ratio",
        "shortest_path",
        "astar_path",
        "astar_return",
    ]
    .map(String::from)
    .to_vec();
    expected.sort();
    let mut got = keys;
    got.sort();
    assert_eq!(got, expected);
    assert!(stdout(&rover_sim(&["worlds"])).contains("complex.ron"));
}

/// Return of the A* path under the paper's rewards.
fn paper_return_of_shortest_path(world: &str) -> f32 {
    let (_, task) = rover_sim::generate::resolve(world).unwrap();
    let mut env = GridEnv::for_task(&task, RewardPreset::Paper);
    let path = shortest_path(env.grid(), env.start(), env.goal()).unwrap();
    env.reset(None);
    let mut total = 0.0;
    for w in path.windows(2) {
        let step = env.step(Action::between(w[0], w[1]).unwrap());
        total += step.reward;
        assert_eq!(step.terminated, w[1] == env.goal());
    }
    total
}

#[test]
fn shortest_path_returns_match_the_paper() {
    assert!((paper_return_of_shortest_path("worlds/simple.ron") - 8.90).abs() < 1e-4);
    assert!((paper_return_of_shortest_path("worlds/complex.ron") - 10.90).abs() < 1e-4);
}

fn world_with(size: (f32, f32), grid: (usize, usize), obstacles: Vec<Obstacle>) -> World {
    let goal = (size.0 - 0.5, size.1 - 0.5);
    World {
        obstacles,
        ..open_world("shapes", size, grid, (0.5, 0.5), goal)
    }
}

fn blocked_cells(world: &World) -> Vec<(u16, u16)> {
    let grid = OccupancyGrid::from_world(world);
    (0..grid.cols() * grid.rows())
        .map(|i| grid.cell_of_index(i))
        .filter(|c| grid.is_blocked(*c))
        .map(|c| (c.col, c.row))
        .collect()
}

#[test]
fn a_box_covering_whole_cells_blocks_them_and_not_the_cells_it_touches() {
    let w = world_with(
        (6.0, 6.0),
        (6, 6),
        vec![Obstacle::Box {
            center: (2.5, 3.0),
            half_extents: (0.5, 1.0),
            angle: 0.0,
        }],
    );
    assert_eq!(blocked_cells(&w), vec![(2, 2), (2, 3)]);
}

#[test]
fn a_rotated_box_blocks_the_cells_along_its_diagonal() {
    let bar = |angle| {
        world_with(
            (7.0, 7.0),
            (7, 7),
            vec![Obstacle::Box {
                center: (3.5, 3.5),
                half_extents: (1.5, 0.2),
                angle,
            }],
        )
    };
    // Unrotated: x in [2, 5] (touching cells 1 and 5 only), y in [3.3, 3.7].
    assert_eq!(blocked_cells(&bar(0.0)), vec![(2, 3), (3, 3), (4, 3)]);
    // At 45 degrees its centre line runs through the cell corners (3, 3) and (4, 4); 0.2 m of
    // thickness clips the cells on either side of those corners.
    assert_eq!(
        blocked_cells(&bar(std::f32::consts::FRAC_PI_4)),
        vec![(2, 2), (3, 2), (2, 3), (3, 3), (4, 3), (3, 4), (4, 4)]
    );
}

#[test]
fn circles_and_polygons() {
    let w = world_with(
        (6.0, 6.0),
        (6, 6),
        vec![
            Obstacle::Circle {
                center: (1.5, 4.5),
                radius: 0.45,
            },
            Obstacle::Polygon {
                points: vec![(3.2, 1.2), (4.8, 1.2), (4.8, 2.8)],
            },
        ],
    );
    // The triangle's hypotenuse runs from (3.2,1.2) to (4.8,2.8) and clips cell (3,1) and (4,2).
    assert_eq!(blocked_cells(&w), vec![(3, 1), (4, 1), (4, 2), (1, 4)]);
}

#[test]
fn inflation_grows_obstacles_on_half_metre_cells() {
    // 0.5 m cells: h = 0.25, g = 0.3 + 0.1 - 0.25 = 0.15 m.
    let mut w = world_with(
        (4.0, 4.0),
        (8, 8),
        vec![Obstacle::Box {
            center: (2.0, 2.0),
            half_extents: (0.25, 0.25),
            angle: 0.0,
        }],
    );
    let grid = OccupancyGrid::from_world(&w);
    assert!((grid.inflation() - 0.15).abs() < 1e-6);
    // The box spans [1.75, 2.25] on both axes: it overlaps cells 3 and 4; cells 2 and 5 are
    // 0.25 m away, more than g.
    let interior = |cells: Vec<(u16, u16)>| -> Vec<(u16, u16)> {
        cells
            .into_iter()
            .filter(|&(c, r)| c > 0 && r > 0 && c < 7 && r < 7)
            .collect()
    };
    let cells = blocked_cells(&w);
    assert_eq!(
        interior(cells.clone()),
        vec![(3, 3), (4, 3), (3, 4), (4, 4)]
    );
    // The walls are grown too: every border cell is within g of them.
    assert_eq!(cells.len(), 4 + 28);
    // A bigger rover: radius 0.45 -> g = 0.3 reaches cells 2 and 5 (0.25 m away) but not the
    // corner cells, whose squares are 0.354 m from the box's corners.
    w.rover.radius = 0.45;
    let grown = interior(blocked_cells(&w));
    assert_eq!(grown.len(), 12, "{grown:?}");
    assert!(
        grown.contains(&(2, 3))
            && grown.contains(&(5, 4))
            && !grown.contains(&(2, 2))
            && !grown.contains(&(5, 5))
    );
}

#[test]
fn a_non_square_grid_keeps_columns_and_rows_apart() {
    let w = world_with(
        (10.0, 4.0),
        (10, 4),
        vec![Obstacle::Box {
            center: (7.5, 2.5),
            half_extents: (0.5, 0.5),
            angle: 0.0,
        }],
    );
    let grid = OccupancyGrid::from_world(&w);
    assert_eq!((grid.cols(), grid.rows()), (10, 4));
    assert_eq!(blocked_cells(&w), vec![(7, 2)]);
    assert_eq!(grid.cell_at(9.9, 3.9), Cell::new(9, 3));
    assert_eq!(grid.cell_center(Cell::new(9, 3)), (9.5, 3.5));
    let ascii = grid.to_ascii(Cell::new(0, 0), Cell::new(9, 3), &[]);
    let lines: Vec<&str> = ascii.lines().collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[0], ".........G", "row 3 is printed first");
    assert_eq!(lines[1], ".......#..");
    assert_eq!(lines[3], "S.........");
}

#[test]
fn reset_forgets_the_episode_so_the_same_actions_give_the_same_steps() {
    let (_, task) = rover_sim::generate::resolve("worlds/complex.ron").unwrap();
    let mut env = GridEnv::for_task(&task, RewardPreset::Paper);
    let actions: Vec<Action> = (0..500)
        .map(|i| Action::from_index((i * 7 + i / 3) % 4))
        .collect();
    let episode = |env: &mut GridEnv| {
        env.reset(Some(9));
        actions.iter().map(|&a| env.step(a)).collect::<Vec<_>>()
    };
    let first = episode(&mut env);
    // The second episode runs on the same env: every cell visited in the first must count
    // as fresh again, and the reward floor and step count start over.
    let second = episode(&mut env);
    assert_eq!(first, second);
    let fresh = GridEnv::for_task(&task, RewardPreset::Paper);
    assert_eq!(fresh.agent(), task.start);
    assert!(
        first
            .iter()
            .any(|s| s.event == rover_sim::env::MoveEvent::Revisit)
    );
    assert!(
        first
            .iter()
            .any(|s| s.event == rover_sim::env::MoveEvent::Fresh)
    );
}
