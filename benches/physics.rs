//! Headless physics execution: driving `complex.ron`'s A* path end to end (world build,
//! every rapier step, controller and bookkeeping), and one bare physics step. Prints the
//! drive's simulated seconds so the time per iteration reads as a speed-up over real time.
use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use rover_sim::grid::Task;
use rover_sim::sim::{
    ExecuteOptions, Physics, PhysicsConfig, WaypointController, Waypoints, WheelCommand, execute,
};
use rover_sim::world::World;

fn complex_path() -> (World, Waypoints) {
    let world = World::resolve("complex.ron").expect("bundled world");
    let task = Task::new(&world).expect("validated world has a path");
    let waypoints = Waypoints::for_world(&world, &task.grid, &task.shortest);
    (world, waypoints)
}

fn drive_complex(c: &mut Criterion) {
    let (world, waypoints) = complex_path();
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
        "physics/drive_complex: {} ({} steps), {sim:.2} s simulated in {:.2} ms wall = {:.0}x real time",
        probe.outcome.as_str(),
        probe.samples.len() - 1,
        wall * 1e3,
        sim / wall
    );
    c.bench_function("physics/drive_complex", |b| {
        b.iter(|| black_box(execute(&world, &waypoints, &controller, &options)))
    });
}

fn physics_step(c: &mut Criterion) {
    let (world, _) = complex_path();
    let mut physics = Physics::new(&world, &PhysicsConfig::default());
    // Turning in place keeps the rover clear of everything however long criterion runs.
    let spin = WheelCommand {
        left: -0.5,
        right: 0.5,
    };
    c.bench_function("physics/step", |b| {
        b.iter(|| black_box(physics.step(black_box(spin))))
    });
}

criterion_group!(benches, drive_complex, physics_step);
criterion_main!(benches);
