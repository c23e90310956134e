//! Worlds that move, through the public API: the lidar against hand-placed shapes, a drive
//! that the seed fixes bit for bit, and a mover crossing the path that a blind rover runs
//! into and a closed-loop rover avoids.

use rover_sim::grid::Task;
use rover_sim::plan::{DriveSettings, drive_with};
use rover_sim::sim::{Lidar, Physics, PhysicsConfig};
use rover_sim::world::{Behaviour, Cycle, LidarSpec, Mover, MoverShape, Obstacle, World};

mod common;
use common::open_world;

fn field(obstacles: Vec<Obstacle>, movers: Vec<Mover>) -> World {
    World {
        obstacles,
        movers,
        ..open_world("field", (12.0, 7.0), (12, 7), (1.5, 3.5), (10.5, 3.5))
    }
}

#[test]
fn the_lidar_measures_a_box_and_a_circle_within_its_noise() {
    // Four beams all round, the rover facing 45 degrees: beams point S, E, N and W.
    let mut world = field(
        vec![
            // East: a box whose west face is at x = 5.0, 3.5 m from the rover.
            Obstacle::Box {
                center: (5.5, 3.5),
                half_extents: (0.5, 0.5),
                angle: 0.0,
            },
            // North: a disc whose south edge is at y = 5.5, 2.0 m from the rover.
            Obstacle::Circle {
                center: (1.5, 6.0),
                radius: 0.5,
            },
        ],
        vec![],
    );
    world.start_heading = std::f32::consts::FRAC_PI_4;
    world.rover.lidar = LidarSpec {
        beams: 4,
        range: 3.0,
        ..LidarSpec::default()
    };
    let physics = Physics::new(&world, &PhysicsConfig::default(), 0);
    let mut lidar = Lidar::new(world.rover.lidar, 7);
    let tolerance = 4.0 * world.rover.lidar.noise_std;
    for _ in 0..20 {
        let scan = lidar.scan(&physics);
        let [south, east, north, west] = [0, 1, 2, 3].map(|i| scan.beams[i]);
        let deg = |a: f32| a.to_degrees().round();
        assert_eq!(
            [deg(south.angle), deg(east.angle), deg(north.angle)],
            [-90.0, 0.0, 90.0]
        );
        // South: the arena wall at y = 0, 3.5 m away, beyond the 3 m range: a miss.
        assert!(!south.hit && south.range == 3.0, "{south:?}");
        // East: the box is 3.5 m away, out of range too.
        assert!(!east.hit, "{east:?}");
        assert!(
            north.hit && (north.range - 2.0).abs() < tolerance,
            "{north:?}"
        );
        // West: the arena wall at x = 0, 1.5 m away.
        assert!(west.hit && (west.range - 1.5).abs() < tolerance, "{west:?}");
    }
    // With a longer range the box is seen at 3.5 m.
    world.rover.lidar.range = 6.0;
    let physics = Physics::new(&world, &PhysicsConfig::default(), 0);
    let mut lidar = Lidar::new(world.rover.lidar, 7);
    let east = lidar.scan(&physics).beams[1];
    assert!(east.hit && (east.range - 3.5).abs() < tolerance, "{east:?}");
}

/// A walker pacing across the straight way from start to goal.
fn crossing_walker(speed: f32) -> Mover {
    Mover {
        shape: MoverShape::Circle { radius: 0.35 },
        start: None,
        behaviour: Behaviour::Patrol {
            points: vec![(6.0, 0.6), (6.0, 6.4)],
            speed,
            cycle: Cycle::PingPong,
        },
    }
}

#[test]
fn the_seed_fixes_the_whole_drive() {
    let world = World::resolve("crossing.ron").unwrap();
    let task = Task::new(&world).unwrap();
    let settings = |seed| DriveSettings {
        replan: true,
        seed,
        ..DriveSettings::default()
    };
    let a = drive_with(&world, &task, &task.shortest, &settings(3), None).trajectory;
    let b = drive_with(&world, &task, &task.shortest, &settings(3), None).trajectory;
    let c = drive_with(&world, &task, &task.shortest, &settings(4), None).trajectory;
    let strip = |mut t: rover_sim::sim::Trajectory| {
        t.wall_seconds = 0.0;
        t
    };
    assert!(!a.perception.scans.is_empty());
    assert_eq!(strip(a.clone()), strip(b), "same seed, same drive");
    assert_ne!(a.samples, c.samples, "another seed, other movers' phases");
}

#[test]
fn blind_a_star_runs_into_a_crossing_walker_and_the_closed_loop_does_not() {
    let world = field(vec![], vec![crossing_walker(0.8)]);
    let task = Task::new(&world).unwrap();
    let mut blind_hits = 0;
    for seed in 1..=10 {
        let drive = |replan| {
            let settings = DriveSettings {
                replan,
                seed,
                ..DriveSettings::default()
            };
            drive_with(&world, &task, &task.shortest, &settings, None).trajectory
        };
        let blind = drive(false);
        assert_eq!(blind.collisions(), 0, "seed {seed}: nothing static to hit");
        blind_hits += usize::from(blind.mover_collisions() > 0);
        let closed = drive(true);
        assert!(closed.reached(), "seed {seed}: {:?}", closed.outcome);
        assert_eq!(
            (closed.mover_collisions(), closed.collisions()),
            (0, 0),
            "seed {seed}: the closed loop touched something"
        );
        assert!(closed.min_mover_clearance_m.unwrap() > 0.0);
    }
    assert!(
        blind_hits >= 2,
        "the walker should meet the blind rover in some seeds, met it in {blind_hits} of 10"
    );
}

#[test]
fn a_bouncing_mover_turns_back_at_the_arena_wall_in_the_physics_world() {
    let world = field(
        vec![],
        vec![Mover {
            shape: MoverShape::Circle { radius: 0.3 },
            start: Some((9.0, 3.5)),
            behaviour: Behaviour::Bounce {
                velocity: (1.0, 0.0),
            },
        }],
    );
    let mut physics = Physics::new(&world, &PhysicsConfig::default(), 0);
    let mut max_x = 0.0f32;
    // 4 s: 2.7 s to the wall at x = 12 (the disc's centre stops at 11.7), then 1.3 s back.
    for _ in 0..240 {
        physics.step(rover_sim::sim::WheelCommand::STOP);
        max_x = max_x.max(physics.mover_poses().next().unwrap().x);
    }
    let p = physics.mover_poses().next().unwrap();
    assert!(max_x <= 11.7 + 0.02, "went into the wall: {max_x}");
    assert!((p.x - 10.4).abs() < 0.05, "{p:?}");
    assert!((p.y - 3.5).abs() < 1e-4, "{p:?}");
}
