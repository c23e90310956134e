//! The learner's hot paths: one gradient step at batch 64 with the default network, greedy
//! action selection, and a whole IDDQN training run on `complex.ron` with the defaults; and
//! the same for the world-set defaults (egocentric 9 x 9 input, [64, 64], a gradient step
//! every 8 environment steps), plus 20,000 environment steps on 20 generated worlds (learning
//! from step 2,000 on, as in a real run; criterion's time / 20,000 is the cost per step).
//! `adam_step_one_hot_batch64` times Adam alone on what one gradient step of the one-hot
//! network touches (64 first-layer columns, the output layer and the biases): the part of a
//! step whose square roots and divisions no reordering removes.
use std::hint::black_box;
use std::ops::ControlFlow;

use criterion::{Criterion, criterion_group, criterion_main};
use rover_sim::env::GridEnv;
use rover_sim::generate::{GenKind, GenOptions, generate};
use rover_sim::grid::Task;
use rover_sim::rl::{Algo, Learner, LearnerConfig, SetDraw, train, train_on_set};

fn warmed_learner() -> (Learner, GridEnv) {
    let (_, task) = rover_sim::generate::resolve("complex.ron").unwrap();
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

fn adam_step(c: &mut Criterion) {
    use rand::SeedableRng;
    use rover_sim::rl::net::{Activations, Adam, Gradients, Mlp, SparseBatch};
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let mut net = Mlp::new(&[900, 128, 4], 0.1, &mut rng);
    // 64 distinct cells, as a batch of one-hot states mostly is.
    let mut x = SparseBatch::new(64, 1);
    let mut dense = vec![0.0f32; 900];
    for s in 0..64 {
        dense.fill(0.0);
        dense[s * 13] = 1.0;
        x.set_dense(s, &dense);
    }
    let mut act = Activations::new(net.sizes(), 64);
    net.forward(&x, &mut act);
    let d_out = rapier2d::na::DMatrix::from_fn(4, 64, |o, s| ((o + s) % 5) as f32 * 1e-3);
    let mut grads = Gradients::zeros_like(&net);
    net.backward(&x, &mut act, &d_out, &mut grads);
    let mut adam = Adam::new(&net, 1e-6);
    c.bench_function("adam_step_one_hot_batch64", |b| {
        b.iter(|| adam.step(black_box(&mut net), black_box(&grads)))
    });
}

fn action_selection(c: &mut Criterion) {
    let (mut learner, env) = warmed_learner();
    c.bench_function("greedy_action", |b| {
        b.iter(|| black_box(learner.select_action(black_box(&env), 0.0)))
    });
}

fn full_training(c: &mut Criterion) {
    let (_, task) = rover_sim::generate::resolve("complex.ron").unwrap();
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

fn generated_tasks(n: u64) -> Vec<Task> {
    (0..n)
        .map(|seed| {
            let world = generate(GenKind::Mixed, seed, &GenOptions::default())
                .unwrap()
                .world;
            Task::new(&world).unwrap()
        })
        .collect()
}

fn set_config() -> LearnerConfig {
    Algo::Iddqn.config().for_world_set()
}

fn world_set_hot_paths(c: &mut Criterion) {
    let tasks = generated_tasks(1);
    let config = set_config();
    let mut env = GridEnv::for_task(&tasks[0], config.reward).with_max_steps(400);
    let mut learner = Learner::new(config, &env, 1);
    let mut episode = 0;
    while learner.gradient_steps() == 0 {
        learner.run_episode(&mut env, episode);
        episode += 1;
    }
    c.bench_function("egocentric_gradient_step_batch64", |b| {
        b.iter(|| black_box(learner.gradient_step()))
    });
    c.bench_function("egocentric_greedy_action", |b| {
        b.iter(|| black_box(learner.select_action(black_box(&env), 0.0)))
    });
}

fn world_set_training(c: &mut Criterion) {
    let tasks = generated_tasks(20);
    let mut group = c.benchmark_group("world_set");
    group.sample_size(10);
    group.bench_function("iddqn_20000_env_steps_20_mixed_worlds", |b| {
        b.iter(|| {
            // Episodes until 20,000 steps: the replay fills and learning starts within them.
            let config = LearnerConfig {
                episodes: 100_000,
                ..set_config()
            };
            let mut steps = 0u64;
            let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let outcome = train_on_set(&tasks, &config, SetDraw::default(), 1, stop, |record| {
                steps += record.steps as u64;
                if steps >= 20_000 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            });
            black_box(outcome.env_steps)
        })
    });
    group.finish();
}

criterion_group!(
    hot_paths,
    gradient_step,
    adam_step,
    action_selection,
    world_set_hot_paths
);
criterion_group!(name = training; config = Criterion::default().sample_size(10); targets = full_training, world_set_training);
criterion_main!(hot_paths, training);
