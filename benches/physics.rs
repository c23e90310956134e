//! Headless physics execution: driving `complex.ron`'s A* path end to end (world build,
//! every rapier step, controller and bookkeeping), the same on `meadow.ron`'s terrain (the
//! ground looked up under both wheels every step), one bare physics step, one lidar scan, and
//! `complex-dynamic.ron` driven blind (movers, no lidar) and closed-loop (movers, lidar,
//! repairs). Prints each drive's simulated seconds so the time per iteration reads as a
//! speed-up over real time.
use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use rover_sim::grid::Task;
use rover_sim::plan::{DriveSettings, drive_with};
use rover_sim::sim::{
    ExecuteOptions, Lidar, Physics, PhysicsConfig, WaypointController, Waypoints, WheelCommand,
    execute,
};
use rover_sim::world::World;

/// A bundled world and the waypoints of its A* path (the fastest on terrain).
fn world_path(name: &str) -> (World, Waypoints) {
    let world = World::resolve(name).expect("bundled world");
    let task = Task::new(&world).expect("validated world has a path");
    let waypoints = Waypoints::for_world(&world, &task.grid, task.optimum());
    (world, waypoints)
}

fn complex_path() -> (World, Waypoints) {
    world_path("complex.ron")
}

/// Drives `name`'s A* path end to end, printing its speed-up over real time.
fn drive_world(c: &mut Criterion, name: &str, bench: &str) {
    let (world, waypoints) = world_path(name);
    let controller = WaypointController::default();
    let options = ExecuteOptions::default();
    let probe = execute(&world, &waypoints, &controller, &options);
    let sim = probe.sim_seconds();
    // A direct measurement beside criterion's, over enough drives to be stable.
    let runs = 20;
    let clock = Instant::now();
    for _ in 0..runs {
        black_box(execute(&world, &waypoints, &controller, &options));
    }
    let wall = clock.elapsed().as_secs_f64() / runs as f64;
    eprintln!(
        "{bench}: {} ({} steps), {sim:.2} s simulated in {:.2} ms wall = {:.0}x real time",
        probe.outcome.as_str(),
        probe.samples.len() - 1,
        wall * 1e3,
        sim / wall
    );
    c.bench_function(bench, |b| {
        b.iter(|| black_box(execute(&world, &waypoints, &controller, &options)))
    });
}

fn drive_complex(c: &mut Criterion) {
    drive_world(c, "complex.ron", "physics/drive_complex");
}

/// The same on terrain: every step looks up the ground under both wheels.
fn drive_meadow(c: &mut Criterion) {
    drive_world(c, "meadow.ron", "physics/drive_meadow");
}

fn physics_step(c: &mut Criterion) {
    let (world, _) = complex_path();
    let mut physics = Physics::new(&world, &PhysicsConfig::default(), 0);
    // Turning in place keeps the rover clear of everything however long criterion runs.
    let spin = WheelCommand {
        left: -0.5,
        right: 0.5,
    };
    c.bench_function("physics/step", |b| {
        b.iter(|| black_box(physics.step(black_box(spin))))
    });
}

fn lidar_scan(c: &mut Criterion) {
    let world = World::resolve("complex-dynamic.ron").expect("bundled world");
    let physics = Physics::new(&world, &PhysicsConfig::default(), 1);
    let mut lidar = Lidar::new(world.rover.lidar, 1);
    c.bench_function("lidar/scan_90_beams_complex_dynamic", |b| {
        b.iter(|| black_box(lidar.scan(&physics)))
    });
}

/// Drives complex-dynamic.ron's A* path blind and closed-loop over seeds 1..=5 and prints
/// the speed-up over real time of each (simulated seconds over wall seconds, summed).
fn drive_complex_dynamic(c: &mut Criterion) {
    let world = World::resolve("complex-dynamic.ron").expect("bundled world");
    let task = Task::new(&world).expect("validated world has a path");
    for (name, replan) in [("blind", false), ("closed_loop", true)] {
        let settings = |seed| DriveSettings {
            replan,
            seed,
            ..DriveSettings::default()
        };
        let (mut sim, mut wall) = (0.0, 0.0);
        for seed in 1..=5 {
            let clock = Instant::now();
            let drive = drive_with(&world, &task, &task.shortest, &settings(seed), None);
            wall += clock.elapsed().as_secs_f64();
            sim += drive.trajectory.sim_seconds();
        }
        eprintln!(
            "physics/drive_complex_dynamic_{name}: {sim:.1} s simulated over seeds 1-5 in {:.1} ms wall = {:.0}x real time{}",
            wall * 1e3,
            sim / wall,
            if replan {
                " (movers, lidar, repairs)"
            } else {
                " (movers, no lidar)"
            }
        );
        c.bench_function(&format!("physics/drive_complex_dynamic_{name}"), |b| {
            b.iter(|| {
                black_box(drive_with(
                    &world,
                    &task,
                    &task.shortest,
                    &settings(1),
                    None,
                ))
            })
        });
    }
}

criterion_group!(
    benches,
    drive_complex,
    drive_meadow,
    physics_step,
    lidar_scan,
    drive_complex_dynamic
);
criterion_main!(benches);
