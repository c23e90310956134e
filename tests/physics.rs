//! Behaviour of the physics execution through the public API and the `drive` command:
//! wheel limits, straight runs and turns in place, contact detection, determinism, and every
//! world file (the bundled ones in `worlds/` and the harder ones in `tests/worlds/`) driven
//! along its A* path to the goal without touching anything.

use std::path::{Path, PathBuf};

mod common;
use common::{assert_refused, open_world, rover_sim, stderr, stdout};

use rapier2d::prelude::Vector;
use rover_sim::grid::Task;
use rover_sim::report::ExecutionReport;
use rover_sim::sim::{
    ExecuteOptions, Outcome, Physics, PhysicsConfig, Trajectory, WaypointController, Waypoints,
    WheelCommand, execute,
};
use rover_sim::world::{Obstacle, World};

/// Largest cross-track error allowed on an A* path, m (the target).
const MAX_CROSS_TRACK: f64 = 0.10;

fn open_field(obstacles: Vec<Obstacle>) -> World {
    World {
        obstacles,
        ..open_world("open", (20.0, 10.0), (20, 10), (2.5, 5.5), (17.5, 5.5))
    }
}

/// The world without its movers: these tests drive the static map (the grid's clearance and
/// the controller); drives among movers are tested in tests/dynamic.rs.
fn static_part(mut world: World) -> World {
    world.movers.clear();
    world
}

/// Every world file the product ships and every harder one the tests add.
fn world_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = ["worlds", "tests/worlds"]
        .iter()
        .flat_map(|dir| std::fs::read_dir(root.join(dir)).expect("world folder exists"))
        .map(|entry| entry.expect("readable folder").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    files
}

fn astar_waypoints(world: &World) -> Waypoints {
    let task = Task::new(world).expect("validated worlds have a path");
    Waypoints::for_world(world, &task.grid, &task.shortest)
}

fn drive(world: &World, waypoints: &Waypoints) -> Trajectory {
    execute(
        world,
        waypoints,
        &WaypointController::default(),
        &ExecuteOptions::default(),
    )
}

/// Runs `command` for `seconds` in `world` and returns the rover's states, one per step.
fn hold(
    world: &World,
    seconds: f32,
    command: impl Fn(f32) -> WheelCommand,
) -> Vec<rover_sim::sim::RoverState> {
    let mut physics = Physics::new(world, &PhysicsConfig::default(), 0);
    let steps = (seconds / physics.dt()).round() as usize;
    let mut states = vec![physics.rover_state()];
    for _ in 0..steps {
        let contacts = physics.step(command(physics.time() as f32));
        assert!(contacts.is_empty(), "open field, no contact: {contacts:?}");
        states.push(physics.rover_state());
    }
    states
}

#[test]
fn straight_drive_covers_the_distance_the_wheel_limits_allow() {
    let world = open_field(vec![]);
    let spec = world.rover;
    let forward = WheelCommand {
        left: 1.0,
        right: 1.0,
    };
    let states = hold(&world, 3.0, |_| forward);
    let end = states.last().unwrap();
    // Ramp at max_wheel_accel to 1 m/s (1/3 s, 1/6 m), then 1 m/s for the other 8/3 s.
    let ramp = 1.0 / spec.max_wheel_accel;
    let expected = 0.5 * ramp + (3.0 - ramp);
    let covered = end.x - world.start.0;
    assert!(
        (covered - expected).abs() < 0.01,
        "covered {covered}, expected {expected}"
    );
    assert!(
        (end.y - world.start.1).abs() < 1e-4,
        "drifted sideways: {end:?}"
    );
    assert!(end.heading.abs() < 1e-4, "turned: {end:?}");
    assert!(
        states.iter().all(|s| s.lateral_speed.abs() < 1e-4),
        "slid sideways"
    );
}

#[test]
fn turn_in_place_keeps_the_position() {
    let world = open_field(vec![]);
    let spin = WheelCommand {
        left: -0.5,
        right: 0.5,
    };
    let states = hold(&world, 3.0, |_| spin);
    let start = states[0].position();
    let drift = states
        .iter()
        .map(|s| s.position().distance(start))
        .fold(0.0, f32::max);
    assert!(drift < 1e-3, "the axle centre moved {drift} m");
    // 2 rad/s after a 1/6 s ramp: about 5.83 rad of turn, counted through the wrap-around.
    let turned: f32 = states
        .windows(2)
        .map(|w| {
            let d = w[1].heading - w[0].heading;
            d.sin().atan2(d.cos())
        })
        .sum();
    let ramp = 0.5 / world.rover.max_wheel_accel;
    let expected = 2.0 * (3.0 - 0.5 * ramp);
    assert!(
        (turned - expected).abs() < 0.02,
        "turned {turned}, expected {expected}"
    );
}

#[test]
fn wheel_speed_and_acceleration_limits_hold() {
    let world = open_field(vec![]);
    let spec = world.rover;
    // Demands far past both limits, reversing every second.
    let states = hold(&world, 4.0, |t| {
        let sign = if (t as u32).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        WheelCommand {
            left: 10.0 * sign,
            right: -3.0 * sign,
        }
    });
    let dt = PhysicsConfig::default().dt;
    let step_limit = spec.max_wheel_accel * dt * (1.0 + 1e-4);
    for w in states.windows(2) {
        let (a, b) = (w[0].wheels, w[1].wheels);
        assert!(b.left.abs() <= spec.max_wheel_speed && b.right.abs() <= spec.max_wheel_speed);
        assert!((b.left - a.left).abs() <= step_limit, "{a:?} -> {b:?}");
        assert!((b.right - a.right).abs() <= step_limit, "{a:?} -> {b:?}");
    }
    assert!(
        states.iter().any(|s| s.wheels.left == spec.max_wheel_speed),
        "the speed limit is reached"
    );
    // The body follows the wheels: never faster than the fastest wheel.
    assert!(
        states
            .iter()
            .all(|s| s.forward_speed.abs() <= spec.max_wheel_speed + 1e-3)
    );
}

#[test]
fn a_path_straight_through_an_obstacle_ends_collided() {
    let world = open_field(vec![Obstacle::Box {
        center: (10.0, 5.5),
        half_extents: (0.5, 1.0),
        angle: 0.0,
    }]);
    let through = Waypoints::from_points([Vector::new(2.5, 5.5), Vector::new(17.5, 5.5)]);
    let t = drive(&world, &through);
    assert_eq!(t.outcome, Outcome::Collided);
    assert!(!t.reached());
    assert_eq!(t.collisions(), 1);
    let c = t.contacts[0];
    assert_eq!(c.obstacle, Some(0));
    assert!(
        (c.x - 9.5).abs() < 0.03 && (c.y - 5.5).abs() < 0.05,
        "contact on the box's near face: {c:?}"
    );
    let last = t.samples.last().unwrap();
    assert!(
        last.x < 9.5 - world.rover.radius + 0.02,
        "stopped at the face: {last:?}"
    );
    assert_eq!(ExecutionReport::new(&t, None).outcome, "collided");
}

#[test]
fn same_inputs_give_the_same_trajectory_bit_for_bit() {
    let world = World::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/worlds/dense.ron"))
        .expect("test world loads");
    let path = astar_waypoints(&world);
    let bits = |t: &Trajectory| -> Vec<u64> {
        let mut out = Vec::new();
        for s in &t.samples {
            out.push(s.t.to_bits());
            for f in [
                s.x,
                s.y,
                s.heading,
                s.left_wheel,
                s.right_wheel,
                s.left_command,
                s.right_command,
                s.cross_track,
            ] {
                out.push(f.to_bits() as u64);
            }
        }
        for c in &t.contacts {
            out.extend([c.t.to_bits(), c.x.to_bits() as u64, c.y.to_bits() as u64]);
        }
        out
    };
    let (a, b) = (drive(&world, &path), drive(&world, &path));
    assert!(a.samples.len() > 1000);
    assert_eq!(a.outcome, b.outcome);
    assert!(bits(&a) == bits(&b), "trajectories differ");
}

#[test]
fn every_world_file_is_driven_to_its_goal_without_contact() {
    println!(
        "{:<14} {:>4} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8}",
        "world", "hits", "max xt m", "rms xt m", "dist m", "sim s", "wall s", "speedup"
    );
    for file in world_files() {
        let world = static_part(World::load(&file).expect("world file loads"));
        let t = drive(&world, &astar_waypoints(&world));
        let r = ExecutionReport::new(&t, None);
        println!(
            "{:<14} {:>4} {:>9.4} {:>9.4} {:>8.2} {:>8.2} {:>8.4} {:>8.0}",
            world.name,
            r.collisions,
            r.max_cross_track_m,
            r.rms_cross_track_m,
            r.distance_m,
            r.sim_seconds,
            r.wall_seconds,
            t.speed_up()
        );
        let name = file.display();
        assert_eq!(t.outcome, Outcome::Reached, "{name}: {r:?}");
        assert_eq!(r.collisions, 0, "{name}: {:?}", t.contacts);
        assert!(r.max_cross_track_m <= MAX_CROSS_TRACK, "{name}: {r:?}");
    }
}

#[test]
fn smoothed_paths_are_driven_without_contact() {
    for file in world_files() {
        let world = static_part(World::load(&file).expect("world file loads"));
        let path = astar_waypoints(&world);
        let smooth = path.smoothed(&world);
        assert!(smooth.length() <= path.length() + 1e-3);
        let t = drive(&world, &smooth);
        let name = file.display();
        assert_eq!(
            t.outcome,
            Outcome::Reached,
            "{name}: {:?}",
            ExecutionReport::new(&t, None)
        );
        assert_eq!(t.collisions(), 0, "{name}: {:?}", t.contacts);
    }
}

#[test]
fn drive_json_fills_the_execution_report() {
    let out = rover_sim(&["drive", "--world", "tests/worlds/field.ron", "--json"]);
    assert!(out.status.success(), "{out:?}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(report["world"], "field");
    assert_eq!(report["planner"]["algo"], "astar");
    let e = &report["execution"];
    assert_eq!(e["reached"], true);
    assert_eq!(e["outcome"], "reached");
    assert_eq!(e["collisions"], 0);
    assert!(e["max_cross_track_m"].as_f64().unwrap() <= MAX_CROSS_TRACK);
    assert!(e["sim_seconds"].as_f64().unwrap() > 30.0);
    assert!(e["distance_m"].as_f64().unwrap() > 40.0);
}

#[test]
fn drive_prints_a_readable_report() {
    let out = rover_sim(&["drive", "--world", "tiny.ron"]);
    assert!(out.status.success(), "{out:?}");
    let text = stdout(&out);
    for key in [
        "outcome         reached",
        "collisions      0",
        "cross-track",
        "real time",
    ] {
        assert!(text.contains(key), "missing {key:?} in\n{text}");
    }
}

#[test]
fn drive_rejects_bad_input_with_one_line_and_exit_2() {
    for args in [
        &["drive", "--world", "no-such-world.ron"][..],
        &["drive", "--world", "tiny.ron", "--planner", "teleport"][..],
    ] {
        let out = rover_sim(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {out:?}");
        assert!(out.stdout.is_empty());
        assert!(!stderr(&out).contains("panicked"), "{args:?}");
    }
    assert_refused(&["drive", "--world", "no-such-world.ron"], "no-such-world");
}
