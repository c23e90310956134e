//! The held-out benchmark: planners trained on one set of worlds and judged on test sets they
//! never saw. For every (planner, seed): one training run on the whole training set, then on
//! every test world the greedy rollout from its own start (success within 4 x A*, length
//! ratio to A*), and a sample of those paths driven in rapier2d. Writes held-out.json,
//! scores.csv and held-out.md; A* itself is the reference (success 1, ratio 1).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Result, bail};
use rayon::prelude::*;
use serde::Serialize;

use super::spread::Spread;
use crate::atomic_write::write_atomically;
use crate::env::Encoding;
use crate::error::Interrupted;
use crate::generate::{
    NamedTask, WorldName, expand_world_set, resolve_set, set_label, test_seed_warning,
};
use crate::grid::{Cell, Task};
use crate::plan::{DriveSettings, drive_with};
use crate::rl::vprop::check_size;
use crate::rl::{
    LearnerConfig, Policy, SetDraw, SetSummary, TaskScore, greedy_rollout, train_on_set,
};
use crate::rundir::RunDir;

/// A held-out benchmark, validated.
pub struct HeldOut {
    /// The training set's names as given.
    pub train: Vec<String>,
    /// Each test set's names as given.
    pub tests: Vec<Vec<String>>,
    /// The planners.
    pub configs: Vec<LearnerConfig>,
    /// Seeds 1..=seeds.
    pub seeds: u64,
    /// How training episodes are drawn.
    pub draw: SetDraw,
    /// Paths driven in physics per test set and run (the first worlds of the set).
    pub drive_sample: usize,
    /// Runs trained at once.
    pub jobs: usize,
    /// Output folder.
    pub out: PathBuf,
    /// Set on Ctrl-C.
    pub stop: Arc<AtomicBool>,
    /// Progress over every run's episodes; what the benchmark says goes above it.
    pub progress: indicatif::ProgressBar,
}

/// One test set's result for one run.
#[derive(Clone, Debug, Serialize)]
pub struct TestResult {
    /// The test set's label.
    pub set: String,
    /// Greedy scores summed up.
    pub summary: SetSummary,
    /// Paths driven in physics.
    pub driven: usize,
    /// Of those, drives that reached the goal without touching an obstacle.
    pub driven_reached: usize,
    /// Contacts with obstacles over those drives.
    pub driven_collisions: usize,
}

/// The error of a benchmark stopped by Ctrl-C or SIGTERM (exit code 130).
fn stopped() -> anyhow::Error {
    Interrupted("interrupted: the held-out benchmark stopped before its tables (finished runs' folders are kept)".into()).into()
}

/// One (planner, seed) run.
#[derive(Clone, Debug, Serialize)]
pub struct HeldOutRun {
    /// Planner.
    pub algo: String,
    /// Seed.
    pub seed: u64,
    /// Training wall time, s.
    pub train_seconds: f64,
    /// Environment steps of training.
    pub env_steps: u64,
    /// env_steps / train_seconds.
    pub env_steps_per_second: f64,
    /// One entry per test set.
    pub tests: Vec<TestResult>,
    #[serde(skip)]
    scores: Vec<Vec<(String, TaskScore)>>,
}

impl HeldOut {
    /// Builds every world, trains every run, scores and writes the outputs.
    pub fn run(&self) -> Result<Vec<HeldOutRun>> {
        let (train_names, test_names) = self.check_names()?;
        let train_label = set_label(&self.train);
        let _lock = crate::out_lock::OutLock::acquire(&self.out)?;
        // Every output is checked before any world is built (the names are checked).
        for config in &self.configs {
            for seed in 1..=self.seeds {
                RunDir::under(&self.out, &train_label, &config.algo, seed)?.check_writable()?;
            }
        }
        let bar = &self.progress;
        say(
            bar,
            format!("rover-sim: building {} training worlds", train_names.len()),
        );
        let train_named = resolve_set(&train_names)?;
        check_set_sizes(&self.configs, &train_named)?;
        let train_tasks: Vec<Task> = train_named.into_iter().map(|t| t.task).collect();
        let mut test_sets: Vec<(String, Vec<NamedTask>)> = Vec::new();
        for (label, expanded) in test_names {
            say(
                bar,
                format!(
                    "rover-sim: building {} test worlds ({label})",
                    expanded.len()
                ),
            );
            let tests = resolve_set(&expanded)?;
            check_set_sizes(&self.configs, &tests)?;
            test_sets.push((label, tests));
        }
        let keys: Vec<(usize, u64)> = (0..self.configs.len())
            .flat_map(|c| (1..=self.seeds).map(move |s| (c, s)))
            .collect();
        let episodes: usize = self.configs.iter().map(|c| c.episodes).sum();
        bar.set_length(episodes as u64 * self.seeds);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.jobs.max(1))
            .build()?;
        let runs: Vec<Result<HeldOutRun>> = pool.install(|| {
            keys.par_iter()
                .map(|&(c, seed)| {
                    self.train_and_score(&self.configs[c], seed, &train_tasks, &test_sets)
                })
                .collect()
        });
        bar.finish_and_clear();
        // Ctrl-C first: the other runs' errors are then only its echoes.
        if let Some(i) = runs
            .iter()
            .position(|r| r.as_ref().is_err_and(|e| e.is::<Interrupted>()))
        {
            return Err(runs
                .into_iter()
                .nth(i)
                .and_then(Result::err)
                .unwrap_or_else(stopped));
        }
        let runs: Vec<HeldOutRun> = runs.into_iter().collect::<Result<_>>()?;
        self.write(&train_label, train_names.len(), &test_sets, &runs)?;
        Ok(runs)
    }

    /// Checks `--seeds` and expands the training and test set names (no test world may be a
    /// training world), before anything is built: the training names and each test set's
    /// label with its names.
    #[allow(clippy::type_complexity)]
    fn check_names(&self) -> Result<(Vec<WorldName>, Vec<(String, Vec<WorldName>)>)> {
        let max = super::sweep::MAX_SEEDS;
        if !(1..=max).contains(&self.seeds) {
            bail!("--seeds {}: must be between 1 and {max}", self.seeds);
        }
        let train_names = expand_world_set(&self.train).map_err(anyhow::Error::msg)?;
        if let Some(warning) = test_seed_warning(&train_names) {
            say(&self.progress, format!("rover-sim: warning: {warning}"));
        }
        let mut test_names = Vec::new();
        for names in &self.tests {
            let expanded = expand_world_set(names)
                .map_err(|e| anyhow::anyhow!("--test {:?}: {e}", names.join(",")))?;
            let overlap = expanded.iter().filter(|n| train_names.contains(n)).count();
            if overlap > 0 {
                bail!(
                    "--test {}: {overlap} of its worlds are in the training set",
                    names.join(",")
                );
            }
            test_names.push((set_label(names), expanded));
        }
        Ok((train_names, test_names))
    }

    /// One run: trains `config` with `seed` on the training worlds, writes its run folder and
    /// scores its greedy paths on every test set.
    fn train_and_score(
        &self,
        config: &LearnerConfig,
        seed: u64,
        train_tasks: &[Task],
        test_sets: &[(String, Vec<NamedTask>)],
    ) -> Result<HeldOutRun> {
        if self.stop.load(std::sync::atomic::Ordering::SeqCst) {
            return Err(stopped());
        }
        let bar = &self.progress;
        let outcome = train_on_set(
            train_tasks,
            config,
            self.draw,
            seed,
            self.stop.clone(),
            |_| {
                bar.inc(1);
                std::ops::ControlFlow::Continue(())
            },
        );
        if outcome.stopped_early {
            return Err(stopped());
        }
        let train_label = set_label(&self.train);
        let dir = RunDir::under(&self.out, &train_label, &config.algo, seed)?;
        let summary = serde_json::json!({
            "worlds": self.train, "algo": config.algo, "seed": seed,
            "draw": self.draw, "env_steps": outcome.env_steps,
            "train_seconds": outcome.train_seconds, "config": config,
        });
        dir.write_set(&outcome, &summary, train_tasks[0].grid_size(), &train_label)?;
        let (tests, scores) = self.score(&outcome.policy, test_sets)?;
        let line: Vec<String> = tests
            .iter()
            .map(|t| format!("{} {}/{}", t.set, t.summary.successes, t.summary.tasks))
            .collect();
        say(
            bar,
            format!(
                "rover-sim: {} seed {seed}: {}",
                config.algo,
                line.join(", ")
            ),
        );
        Ok(HeldOutRun {
            algo: config.algo.clone(),
            seed,
            train_seconds: outcome.train_seconds,
            env_steps: outcome.env_steps,
            env_steps_per_second: outcome.env_steps as f64 / outcome.train_seconds.max(1e-9),
            tests,
            scores,
        })
    }

    /// A trained policy's greedy paths on every test set: each set's summary with its driven
    /// sample, and every world's score by name.
    #[allow(clippy::type_complexity)]
    fn score(
        &self,
        policy: &Policy,
        test_sets: &[(String, Vec<NamedTask>)],
    ) -> Result<(Vec<TestResult>, Vec<Vec<(String, TaskScore)>>)> {
        let mut tests = Vec::new();
        let mut scores = Vec::new();
        for (label, tasks) in test_sets {
            let paths: Vec<Vec<Cell>> = tasks
                .iter()
                .map(|t| greedy_rollout(policy, &t.task))
                .collect();
            let set_scores: Vec<(String, TaskScore)> = tasks
                .iter()
                .zip(&paths)
                .map(|(t, path)| (t.name.to_string(), TaskScore::of(&t.task, path)))
                .collect();
            let (driven, driven_reached, driven_collisions) =
                drive_sample(tasks, &paths, self.drive_sample)?;
            let plain: Vec<TaskScore> = set_scores.iter().map(|(_, s)| s.clone()).collect();
            tests.push(TestResult {
                set: label.clone(),
                summary: SetSummary::of(&plain),
                driven,
                driven_reached,
                driven_collisions,
            });
            scores.push(set_scores);
        }
        Ok((tests, scores))
    }

    fn write(
        &self,
        train_label: &str,
        train_count: usize,
        test_sets: &[(String, Vec<NamedTask>)],
        runs: &[HeldOutRun],
    ) -> Result<()> {
        std::fs::create_dir_all(&self.out)?;
        let json = serde_json::json!({
            "train": self.train,
            "train_worlds": train_count,
            "tests": test_sets.iter().map(|(l, t)| serde_json::json!({"set": l, "worlds": t.len()})).collect::<Vec<_>>(),
            "draw": self.draw,
            "success_rule": format!("greedy rollout from the world's start reaches the goal within {} x the A* moves", crate::rl::SUCCESS_FACTOR),
            "configs": self.configs,
            "runs": runs,
        });
        write_atomically(
            &self.out.join("held-out.json"),
            serde_json::to_string_pretty(&json)?.as_bytes(),
        )?;
        let mut csv = String::from("algo,seed,test_set,world,astar_moves,moves\n");
        for run in runs {
            for ((label, _), scores) in test_sets.iter().zip(&run.scores) {
                for (world, s) in scores {
                    csv.push_str(&format!(
                        "{},{},{},{},{},{}\n",
                        run.algo,
                        run.seed,
                        label,
                        world,
                        s.shortest,
                        s.moves.map_or(String::new(), |m| m.to_string())
                    ));
                }
            }
        }
        write_atomically(&self.out.join("scores.csv"), csv.as_bytes())?;
        let md = held_out_markdown(train_label, train_count, test_sets, runs);
        write_atomically(&self.out.join("held-out.md"), md.as_bytes())?;
        Ok(())
    }
}

/// A line on stderr above the progress bar (shown whether or not the bar is drawn).
fn say(bar: &indicatif::ProgressBar, line: String) {
    bar.suspend(|| eprintln!("{line}"));
}

/// Drives the greedy `paths` of the first `n` worlds of `tasks` (those that reach the goal;
/// the others are not driven): (driven, reached clean, contacts).
fn drive_sample(
    tasks: &[NamedTask],
    paths: &[Vec<Cell>],
    n: usize,
) -> Result<(usize, usize, usize)> {
    let settings = DriveSettings {
        seed: 1,
        ..DriveSettings::default()
    };
    let (mut driven, mut reached, mut collisions) = (0, 0, 0);
    for (t, cells) in tasks.iter().zip(paths).take(n) {
        if cells.last() != Some(&t.task.goal) {
            continue;
        }
        let world = crate::generate::resolve_world(&t.name.to_string())?;
        let drive = drive_with(&world, &t.task, cells, &settings, None);
        let report = drive.report()?;
        driven += 1;
        reached += (report.reached && report.collisions == 0) as usize;
        collisions += report.collisions;
    }
    Ok((driven, reached, collisions))
}

/// The mean of `values` (0 for none).
fn mean(values: impl IntoIterator<Item = f64>) -> f64 {
    Spread::of(values).map_or(0.0, |s| s.mean)
}

/// The held-out table: one row per (test set, planner), over its seeds.
pub fn held_out_markdown(
    train_label: &str,
    train_count: usize,
    test_sets: &[(String, Vec<NamedTask>)],
    runs: &[HeldOutRun],
) -> String {
    let mut md = format!(
        "# Held-out worlds\n\nTrained on `{train_label}` ({train_count} worlds); success = the greedy rollout from the world's start reaches the goal within {} x the A* moves. Mean over seeds ± sample standard deviation; ratios are path / A* moves over the successes (A* itself: success 100%, ratio 1.000).\n\n| test set | worlds | planner | seeds | success % | mean ratio | worst ratio | optimal % | driven: reached clean / driven | env steps/s |\n|---|---|---|---|---|---|---|---|---|---|\n",
        crate::rl::SUCCESS_FACTOR
    );
    let mut algos: Vec<&str> = runs.iter().map(|r| r.algo.as_str()).collect();
    algos.dedup();
    for (i, (label, tasks)) in test_sets.iter().enumerate() {
        for algo in &algos {
            let of: Vec<&HeldOutRun> = runs.iter().filter(|r| r.algo == *algo).collect();
            let tests: Vec<&TestResult> = of.iter().map(|r| &r.tests[i]).collect();
            let success = Spread::of(tests.iter().map(|t| 100.0 * t.summary.success_rate))
                .map_or("-".into(), |s| s.cell(1));
            let ratios: Vec<f64> = tests.iter().filter_map(|t| t.summary.mean_ratio).collect();
            let worst = tests
                .iter()
                .filter_map(|t| t.summary.worst_ratio)
                .reduce(f64::max);
            let optimal = mean(
                tests
                    .iter()
                    .map(|t| 100.0 * t.summary.optimal as f64 / t.summary.tasks.max(1) as f64),
            );
            let (driven, reached): (usize, usize) = tests
                .iter()
                .fold((0, 0), |(d, r), t| (d + t.driven, r + t.driven_reached));
            let sps = mean(of.iter().map(|r| r.env_steps_per_second));
            md.push_str(&format!(
                "| {label} | {} | {algo} | {} | {success} | {} | {} | {optimal:.1} | {reached}/{driven} | {sps:.0} |\n",
                tasks.len(),
                of.len(),
                if ratios.is_empty() {
                    "-".into()
                } else {
                    format!("{:.3}", mean(ratios.iter().copied()))
                },
                worst.map_or("-".into(), |w| format!("{w:.2}")),
            ));
        }
    }
    md
}
/// Refuses a world of `worlds` larger than a planner of `configs` takes, before any training:
/// the whole-map planner takes grids of at most 64 x 64 cells (an MLP on a size-independent
/// input takes any). The error is one line naming the world.
pub fn check_set_sizes(configs: &[LearnerConfig], worlds: &[NamedTask]) -> Result<()> {
    if !configs.iter().any(|c| c.encoding == Encoding::WholeMap) {
        return Ok(());
    }
    for world in worlds {
        if let Err(e) = check_size(&world.task.grid) {
            bail!("{}: {e}", world.name);
        }
    }
    Ok(())
}
