//! Environment steps per second and the rasterisation of `complex.ron`.
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rover_sim::env::{Action, GridEnv, RewardPreset};
use rover_sim::grid::OccupancyGrid;
use rover_sim::world::World;

fn env_step(c: &mut Criterion) {
    let world = World::resolve("complex.ron").unwrap();
    let task = rover_sim::grid::Task::new(&world).unwrap();
    let mut env = GridEnv::for_task(&task, RewardPreset::Paper);
    // A fixed pseudo-random action stream, reset when an episode ends.
    let actions: Vec<Action> = (0..4096u32)
        .map(|i| Action::from_index((i.wrapping_mul(2654435761) >> 13) as usize))
        .collect();
    let mut group = c.benchmark_group("env");
    group.throughput(Throughput::Elements(actions.len() as u64));
    group.bench_function("step_x4096", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for &a in &actions {
                let s = env.step(black_box(a));
                total += s.reward;
                if s.terminated || s.truncated {
                    env.reset(None);
                }
            }
            black_box(total)
        })
    });
    group.finish();
}

fn rasterise(c: &mut Criterion) {
    let world = World::resolve("complex.ron").unwrap();
    c.bench_function("rasterise_complex", |b| {
        b.iter(|| black_box(OccupancyGrid::from_world(black_box(&world))))
    });
}

criterion_group!(benches, env_step, rasterise);
criterion_main!(benches);
