//! The learner's hot paths: one gradient step at batch 64 with the default network, greedy
//! action selection, and a whole IDDQN training run on `complex.ron` with the defaults.
use std::hint::black_box;
use std::ops::ControlFlow;

use criterion::{Criterion, criterion_group, criterion_main};
use rover_sim::env::GridEnv;
use rover_sim::grid::Task;
use rover_sim::rl::{Algo, Learner, train};

fn warmed_learner() -> (Learner, GridEnv) {
    let (_, task) = Task::resolve("complex.ron").unwrap();
    let config = Algo::Iddqn.config();
    let mut env = GridEnv::for_task(&task, config.reward).with_max_steps(config.max_episode_steps);
    let mut learner = Learner::new(config, &env, 1);
    for episode in 0..3 {
        learner.run_episode(&mut env, episode);
    }
    (learner, env)
}

fn gradient_step(c: &mut Criterion) {
    let (mut learner, _) = warmed_learner();
    c.bench_function("gradient_step_batch64", |b| {
        b.iter(|| black_box(learner.gradient_step()))
    });
}

fn action_selection(c: &mut Criterion) {
    let (mut learner, env) = warmed_learner();
    c.bench_function("greedy_action", |b| {
        b.iter(|| black_box(learner.select_action(black_box(&env), 0.0)))
    });
}

fn full_training(c: &mut Criterion) {
    let (_, task) = Task::resolve("complex.ron").unwrap();
    let config = Algo::Iddqn.config();
    let mut group = c.benchmark_group("train");
    group.sample_size(10);
    group.bench_function("iddqn_complex_defaults", |b| {
        b.iter(|| {
            black_box(
                train(&task, &config, 1, |_, _| ControlFlow::Continue(()))
                    .greedy
                    .moves(),
            )
        })
    });
    group.finish();
}

criterion_group!(hot_paths, gradient_step, action_selection);
criterion_group!(name = training; config = Criterion::default().sample_size(10); targets = full_training);
criterion_main!(hot_paths, training);
