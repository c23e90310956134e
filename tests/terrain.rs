//! Terrain through the public API: the physics against the ground model's own formulas
//! (top acceleration mu g, coast-down C_rr g, the ratio of two grounds' cruise speeds), the
//! cell costs of a hand-made world worked out by hand, the cost-aware A* against exhaustive
//! search on small random grids, and the bundled terrain world's two A* paths.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rover_sim::grid::{Cell, CellCosts, OccupancyGrid, Task, fastest_path};
use rover_sim::sim::{
    ExecuteOptions, Physics, PhysicsConfig, WaypointController, Waypoints, WheelCommand, execute,
};
use rover_sim::world::{Ground, Obstacle, World, Zone};

const G: f32 = 9.81;

/// An open 40 x 10 m field of 1 m cells on one ground, the rover at (2, 5) facing east.
fn field_of(ground: Ground) -> World {
    let text = "World(name: \"field\", size: (40.0, 10.0), grid: (cols: 40, rows: 10), \
                start: (2.5, 5.5), goal: (37.5, 5.5))";
    let mut world = World::from_ron(text, std::path::Path::new("field")).unwrap();
    world.ground = Some(ground);
    world
}

/// Forward speed after `steps` steps of full throttle, from rest.
fn speed_after(physics: &mut Physics, steps: usize) -> f32 {
    let full = WheelCommand {
        left: 10.0,
        right: 10.0,
    };
    for _ in 0..steps {
        physics.step(full);
    }
    physics.rover_state().forward_speed
}

#[test]
fn top_acceleration_on_flat_ground_is_about_mu_g() {
    // A ground of little grip: the wheels spin up at 3 m/s^2 and the slip curve saturates,
    // so the body gains (mu - C_rr) g per second at most and close to it.
    let (mu, crr) = (0.15, 0.0);
    let world = field_of(Ground::Custom(mu, crr, 5.0, 0.02));
    let mut physics = Physics::new(&world, &PhysicsConfig::default(), 1);
    let dt = physics.dt();
    let v1 = speed_after(&mut physics, 30);
    let v2 = speed_after(&mut physics, 30);
    let accel = (v2 - v1) / (30.0 * dt);
    let expected = (mu - crr) * G;
    assert!(
        (accel - expected).abs() < 0.05 * expected,
        "acceleration {accel:.3} m/s^2, mu g = {expected:.3}"
    );
}

#[test]
fn a_coasting_rover_decelerates_at_about_crr_g() {
    let crr = 0.1;
    let world = field_of(Ground::Custom(0.6, crr, 5.0, 0.05));
    let mut physics = Physics::new(&world, &PhysicsConfig::default(), 1);
    let v0 = speed_after(&mut physics, 120);
    assert!(v0 > 1.2, "the run-up reached {v0}");
    physics.set_coasting(true);
    let dt = physics.dt();
    let steps = 30;
    for _ in 0..steps {
        physics.step(WheelCommand::STOP);
    }
    let v1 = physics.rover_state().forward_speed;
    let decel = (v0 - v1) / (steps as f32 * dt);
    assert!(
        (decel - crr * G).abs() < 0.05 * crr * G,
        "deceleration {decel:.3} m/s^2, C_rr g = {:.3}",
        crr * G
    );
}

#[test]
fn the_same_path_over_mud_takes_longer_by_the_ratio_of_the_grounds_speeds() {
    let straight = Waypoints::from_points([
        rapier2d::prelude::Vector::new(2.5, 5.5),
        rapier2d::prelude::Vector::new(32.5, 5.5),
    ]);
    let drive = |ground: Ground| {
        let world = field_of(ground);
        let t = execute(
            &world,
            &straight,
            &WaypointController::default(),
            &ExecuteOptions::default(),
        );
        assert!(t.reached(), "{ground:?}");
        t.sim_seconds()
    };
    let (gravel, mud) = (drive(Ground::Gravel), drive(Ground::Mud));
    // The speeds the grounds allow under the default 1.0 m/s cruise.
    let cruise = WaypointController::default().cruise_speed;
    let speed = |g: Ground| g.props().speed(cruise);
    let expected = f64::from(speed(Ground::Gravel) / speed(Ground::Mud));
    let measured = mud / gravel;
    // Starting and braking take a few seconds of the 30 m on either ground: 10%.
    assert!(
        (measured - expected).abs() < 0.10 * expected,
        "mud {mud:.1} s, gravel {gravel:.1} s: ratio {measured:.2}, the grounds' {expected:.2}"
    );
}

#[test]
fn cell_costs_of_a_hand_made_world() {
    // 4 x 2 cells of 1 m: grass by default, the right half mud, a 0.5 m wide gravel strip
    // over the left half of cell (1, 0) only.
    let mut world = World::from_ron(
        "World(name: \"costs\", size: (4.0, 2.0), grid: (cols: 4, rows: 2), \
         start: (0.5, 0.5), goal: (3.5, 0.5), rover: (radius: 0.2, margin: 0.0))",
        std::path::Path::new("costs"),
    )
    .unwrap();
    world.ground = Some(Ground::Grass);
    world.terrain = vec![
        Zone {
            shape: Obstacle::Box {
                center: (3.0, 1.0),
                half_extents: (1.0, 1.0),
                angle: 0.0,
            },
            ground: Ground::Mud,
        },
        Zone {
            shape: Obstacle::Box {
                center: (1.25, 0.5),
                half_extents: (0.25, 0.5),
                angle: 0.0,
            },
            ground: Ground::Gravel,
        },
    ];
    let task = Task::new(&world).unwrap();
    let costs = &task.terrain.as_ref().unwrap().costs;
    let top = world.rover.max_wheel_speed;
    let pace = |g: Ground| 1.0 / g.props().speed(top);
    // By hand: grass 1 / (0.8 (1 - s*)), s* = -0.1 ln(1 - 0.06 / 0.2) = 0.035667.
    let grass = 1.0 / (0.8 * (1.0 + 0.1 * (1.0f32 - 0.3).ln()));
    assert!((pace(Ground::Grass) - grass).abs() < 1e-5);
    let close = |a: f32, b: f32| (a - b).abs() < 1e-4 * b;
    assert!(close(costs.seconds_per_metre(0), grass), "cell (0, 0)");
    // Half gravel (4 of 8 sample columns), half grass.
    let half = 0.5 * (pace(Ground::Gravel) + grass);
    assert!(close(costs.seconds_per_metre(1), half), "cell (1, 0)");
    assert!(
        close(costs.seconds_per_metre(2), pace(Ground::Mud)),
        "cell (2, 0)"
    );
    assert!(
        close(costs.seconds_per_metre(7), pace(Ground::Mud)),
        "cell (3, 1)"
    );
    assert_eq!(costs.ground(2), Some(Ground::Mud));
}

/// The least seconds from `start` to `goal` by trying every simple path (small grids only).
fn exhaustive(grid: &OccupancyGrid, costs: &CellCosts, start: Cell, goal: Cell) -> Option<f64> {
    fn go(
        grid: &OccupancyGrid,
        costs: &CellCosts,
        at: Cell,
        goal: Cell,
        seen: &mut Vec<bool>,
        so_far: f64,
        best: &mut Option<f64>,
    ) {
        if at == goal {
            *best = Some(best.map_or(so_far, |b| b.min(so_far)));
            return;
        }
        for next in grid.free_neighbours(at).collect::<Vec<_>>() {
            let i = grid.index(next);
            if !seen[i] {
                seen[i] = true;
                let step = f64::from(costs.move_seconds(at, next, i));
                go(grid, costs, next, goal, seen, so_far + step, best);
                seen[i] = false;
            }
        }
    }
    let mut seen = vec![false; grid.cols() * grid.rows()];
    seen[grid.index(start)] = true;
    let mut best = None;
    go(grid, costs, start, goal, &mut seen, 0.0, &mut best);
    best
}

#[test]
fn cost_aware_astar_matches_exhaustive_search_on_small_random_grids() {
    let grounds = [Ground::Gravel, Ground::Grass, Ground::Mud, Ground::Sand];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for case in 0..60 {
        let mut world = World::from_ron(
            "World(name: \"r\", size: (4.0, 4.0), grid: (cols: 4, rows: 4), \
             start: (0.5, 0.5), goal: (3.5, 3.5), rover: (radius: 0.2, margin: 0.0))",
            std::path::Path::new("r"),
        )
        .unwrap();
        world.ground = Some(Ground::Asphalt);
        for _ in 0..rng.random_range(0..6) {
            let (x, y) = (rng.random_range(0..4), rng.random_range(0..4));
            let zone = Obstacle::Box {
                center: (x as f32 + 0.5, y as f32 + 0.5),
                half_extents: (0.5, 0.5),
                angle: 0.0,
            };
            if rng.random_bool(0.2) && (x, y) != (0, 0) && (x, y) != (3, 3) {
                world.obstacles.push(zone);
            } else {
                let ground = grounds[rng.random_range(0..grounds.len())];
                world.terrain.push(Zone {
                    shape: zone,
                    ground,
                });
            }
        }
        let Ok(task) = Task::new(&world) else {
            continue; // walled off
        };
        let plan = task.terrain.as_ref().unwrap();
        let found = fastest_path(&task.grid, &plan.costs, task.start, task.goal).unwrap();
        let best = exhaustive(&task.grid, &plan.costs, task.start, task.goal).unwrap();
        let seconds = plan.costs.path_seconds(&task.grid, &found);
        assert!(
            (seconds - best).abs() < 1e-4 * best,
            "case {case}: A* {seconds}, exhaustive {best}"
        );
        assert!(task.is_optimal(&found));
    }
}

#[test]
fn on_the_meadow_the_fastest_path_is_longer_and_quicker() {
    let world = World::resolve("meadow.ron").unwrap();
    let task = Task::new(&world).unwrap();
    let plan = task.terrain.as_ref().expect("the meadow has terrain");
    let moves_seconds = task.path_seconds(&task.shortest).unwrap();
    assert!(plan.fastest.len() > task.shortest.len());
    assert!(
        plan.seconds < 0.8 * moves_seconds,
        "{} vs {moves_seconds}",
        plan.seconds
    );
    assert!(task.is_optimal(&plan.fastest) && !task.is_optimal(&task.shortest));
}

#[test]
fn generated_terrain_keeps_the_layout_and_is_the_same_for_the_same_seed() {
    use rover_sim::generate::{GenKind, GenOptions, generate, to_ron};
    let with = GenOptions {
        terrain: true,
        ..GenOptions::default()
    };
    for kind in [GenKind::Rocks, GenKind::Maze, GenKind::Open] {
        for seed in 0..5 {
            let plain = generate(kind, seed, &GenOptions::default()).unwrap().world;
            let grown = generate(kind, seed, &with).unwrap().world;
            assert_eq!(grown.obstacles, plain.obstacles, "{kind} {seed}");
            assert_eq!(grown.ground, Some(Ground::Grass));
            assert!(
                grown.terrain.len() >= 4,
                "{kind} {seed}: {:?}",
                grown.terrain
            );
            grown.validate().unwrap();
            let task = Task::new(&grown).unwrap();
            assert!(task.terrain.is_some());
            let again = generate(kind, seed, &with).unwrap();
            assert_eq!(again.world, grown);
            // The printed world reads back as the same world.
            let text = to_ron(&again, kind, seed, &with);
            assert!(text.contains("--terrain"), "{text}");
            let read = World::from_ron(&text, std::path::Path::new("gen")).unwrap();
            assert_eq!(read, grown);
        }
    }
}
