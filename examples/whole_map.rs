//! Trains the whole-map planner (`rover_sim::rl::vprop`) by RL on generated worlds and
//! scores it on held-out ones, as the held-out benchmark does: success within the rollout
//! cap, mean and worst path ratio over the successes, per test set. Run by
//! `scripts/whole-map.sh`; prints a markdown table and one JSON line of the trained
//! parameters.
//!
//!   cargo run --release --example whole_map -- [--algo A] [--episodes N] [--seed S]
//!       [--train KIND:FIRST..LAST] [--test KIND:FIRST..LAST ...] [--size CELLS]
//!       [--train-frequency STEPS] [--target-period STEPS] [--gamma G] [--test-size CELLS]
//!
//! `--size` is the side of the training worlds (cells and metres, default 30), `--test-size`
//! that of the test worlds (default: `--size`).
use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rover_sim::env::Encoding;
use rover_sim::generate::{GenOptions, GenSeeds, generate, parse_gen_name};
use rover_sim::grid::Task;
use rover_sim::rl::vprop::train_whole_map;
use rover_sim::rl::{Algo, LearnerConfig, Policy, SetDraw, SetSummary, TaskScore, score};

/// `KIND:FIRST..LAST` (a `gen:` set name without its prefix) as generated tasks on grids of
/// `size` cells (and metres).
fn tasks(spec: &str, size: usize) -> Vec<Task> {
    let Ok(Some((kind, GenSeeds::Range(first, last)))) = parse_gen_name(&format!("gen:{spec}"))
    else {
        panic!("{spec}: expected KIND:FIRST..LAST");
    };
    let options = GenOptions {
        size: (size as f32, size as f32),
        cells: (size, size),
        ..GenOptions::default()
    };
    (first..last)
        .map(|s| Task::new(&generate(kind, s, &options).unwrap().world).unwrap())
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .map(|i| args[i + 1].clone())
    };
    let algo = Algo::parse(&value("--algo").unwrap_or("iddqn".into())).expect("a planner");
    let episodes: usize = value("--episodes").map_or(3000, |v| v.parse().unwrap());
    let seed: u64 = value("--seed").map_or(1, |v| v.parse().unwrap());
    let size: usize = value("--size").map_or(30, |v| v.parse().unwrap());
    let test_size: usize = value("--test-size").map_or(size, |v| v.parse().unwrap());
    let every: usize = value("--train-frequency").map_or(32, |v| v.parse().unwrap());
    let gamma: f32 = value("--gamma").map_or(0.99, |v| v.parse().unwrap());
    let target_period: usize = value("--target-period").map_or(50, |v| v.parse().unwrap());
    let train = tasks(&value("--train").unwrap_or("mixed:0..500".into()), size);
    let tests: Vec<String> = args
        .windows(2)
        .filter(|w| w[0] == "--test")
        .map(|w| w[1].clone())
        .collect();
    let base = LearnerConfig {
        encoding: Encoding::WholeMap,
        ..algo.config().for_world_set()
    };
    let config = LearnerConfig {
        episodes,
        gamma,
        train_frequency: every,
        target_period,
        ..base.for_whole_map(|_| false)
    };
    if let Err(e) = config.validate() {
        eprintln!("error: {}: {e}", algo.name());
        std::process::exit(2);
    }
    let stop = Arc::new(AtomicBool::new(false));
    let outcome = train_whole_map(&train, &config, SetDraw::default(), seed, stop, |_| {
        ControlFlow::Continue(())
    });
    let policy = Policy::whole_map(config.clone(), outcome.net.clone());
    println!(
        "{} seed {seed}: {} episodes, {} gradient steps, {} forwards, {:.1} s",
        algo.name(),
        outcome.episodes.len(),
        outcome.gradient_steps,
        outcome.forwards,
        outcome.train_seconds
    );
    println!("\n| test set | tasks | success | mean ratio | worst ratio |\n|---|---|---|---|---|");
    for spec in &tests {
        let set = tasks(spec, test_size);
        let scores: Vec<TaskScore> = set.iter().map(|t| score(&policy, t)).collect();
        let s = SetSummary::of(&scores);
        println!(
            "| {spec} ({test_size} x {test_size}) | {} | {:.1}% | {} | {} |",
            s.tasks,
            100.0 * s.success_rate,
            s.mean_ratio.map_or("-".into(), |r| format!("{r:.3}")),
            s.worst_ratio.map_or("-".into(), |r| format!("{r:.2}")),
        );
    }
    println!("\nparams {:?}", outcome.net.params());
}
