//! `Sweep`: the validated run list of `rover-sim eval` (worlds x planners x seeds, one slice of
//! it with `--shard`), run in parallel on a rayon pool, and the files every output folder gets:
//! one folder per run (with `--rrd` its `run.rrd`), `results.json`, `runs.csv`, `figures/`,
//! `curves.rrd` and `tables.md`.
//! Each run is deterministic for its seed whatever the number of threads: runs share nothing.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use rayon::prelude::*;

use super::Shard;
use super::curves::Curves;
use super::figures::write_figures;
use super::recordings::{CURVES_RRD, RUN_RRD, write_curves_rrd, write_run_rrd};
use super::results::{LearnerFlags, Results, RunKey, SweepHeader, WorldMap};
use super::tables::tables_markdown;
use crate::atomic_write::write_atomically;
use crate::error::Interrupted;
use crate::grid::Task;
use crate::report::{PlannerReport, Report};
use crate::rl::{Algo, LearnerConfig, train_until};
use crate::rundir::RunDir;
use crate::world::World;

/// The most seeds a sweep runs per world and planner.
pub const MAX_SEEDS: u64 = 100_000;

/// The most threads a sweep starts (`--jobs`): far above any machine this runs on, far below
/// what would exhaust the process's threads.
pub const MAX_JOBS: usize = 256;

/// A sweep ready to run: loaded worlds, one validated learner config per planner, the header
/// that goes into `results.json`.
pub struct Sweep {
    worlds: Vec<(World, Task)>,
    configs: Vec<LearnerConfig>,
    header: SweepHeader,
}

/// How to run a sweep (none of it changes the results).
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Runs trained at once (threads of the rayon pool).
    pub jobs: usize,
    /// Output folder.
    pub out: PathBuf,
    /// Write each run's Rerun recording.
    pub rrd: bool,
    /// Read back the runs already finished in `out` instead of training them again.
    pub resume: bool,
    /// Set (by Ctrl-C or SIGTERM) to stop: runs in training end within an episode.
    pub stop: Arc<AtomicBool>,
    /// Advanced by one per trained episode (hidden when stderr is not a terminal).
    pub progress: indicatif::ProgressBar,
}

/// Planners from `--algo`: a comma-separated list of names, or `all`.
///
/// ```
/// use rover_sim::eval::parse_algos;
/// assert_eq!(parse_algos("all").unwrap().len(), 8);
/// assert_eq!(parse_algos("ddqn, iddqn").unwrap().len(), 2);
/// assert!(parse_algos("ddqn,sarsa").is_err());
/// ```
pub fn parse_algos(list: &str) -> Result<Vec<Algo>> {
    if list.trim() == "all" {
        return Ok(Algo::ALL.to_vec());
    }
    let known = || {
        Algo::ALL
            .iter()
            .map(|a| a.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut algos = Vec::new();
    for name in list.split(',').map(str::trim) {
        if name.is_empty() {
            continue;
        }
        let algo = Algo::parse(name).ok_or_else(|| {
            anyhow!(
                "--algo: unknown planner `{name}` (known: {}, or all)",
                known()
            )
        })?;
        if algos.contains(&algo) {
            bail!("--algo: `{name}` is listed twice");
        }
        algos.push(algo);
    }
    if algos.is_empty() {
        bail!("--algo: no planner given (known: {}, or all)", known());
    }
    Ok(algos)
}

impl Sweep {
    /// Loads and checks everything a sweep needs before any training starts, so that bad
    /// input fails at once with one line.
    pub fn new(
        world_args: &[String],
        configs: Vec<LearnerConfig>,
        seeds: u64,
        flags: LearnerFlags,
        shard: Shard,
    ) -> Result<Sweep> {
        if world_args.is_empty() {
            bail!(
                "no worlds: give --world W... (files or bundled names, e.g. --world simple.ron complex.ron)"
            );
        }
        if !(1..=MAX_SEEDS).contains(&seeds) {
            bail!("--seeds {seeds}: must be between 1 and {MAX_SEEDS}");
        }
        let mut worlds = Vec::new();
        let mut maps = Vec::new();
        for source in world_args {
            let (world, task) = crate::generate::resolve(source)?;
            if maps.iter().any(|m: &WorldMap| m.name == world.name) {
                bail!(
                    "{source}: another --world is also named `{}` (run folders would collide)",
                    world.name
                );
            }
            maps.push(WorldMap::new(&world, &task, source));
            worlds.push((world, task));
        }
        if configs.is_empty() {
            bail!("no planners to evaluate");
        }
        if configs.iter().any(|c| c.grid_movers)
            && let Some((world, _)) = worlds.iter().find(|(_, t)| t.movers_of.is_none())
        {
            bail!("--set grid_movers: {} has no movers", world.name);
        }
        let header = SweepHeader {
            version: env!("CARGO_PKG_VERSION").to_string(),
            worlds: maps,
            algos: configs.iter().map(|c| c.algo.clone()).collect(),
            seeds,
            flags,
            shard,
        };
        Ok(Sweep {
            worlds,
            configs,
            header,
        })
    }

    /// What goes into `results.json` beside the runs.
    pub fn header(&self) -> &SweepHeader {
        &self.header
    }

    /// Trains this sweep's runs (its shard's) on `options.jobs` threads, writes every output
    /// file into `options.out` and returns the results. Progress goes to stderr.
    pub fn run(&self, options: &SweepOptions) -> Result<Results> {
        if !(1..=MAX_JOBS).contains(&options.jobs) {
            bail!("--jobs {}: must be between 1 and {MAX_JOBS}", options.jobs);
        }
        let keys = self.header.shard_keys();
        let _lock = crate::out_lock::OutLock::acquire(&options.out)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.jobs)
            .build()
            .context("cannot start the worker threads")?;
        // Every run folder is checked before the first run trains.
        for key in &keys {
            let (world, _) = &self.worlds[key.world];
            let algo = &self.configs[key.algo].algo;
            RunDir::under(&options.out, &world.name, algo, key.seed)?.check_writable()?;
        }
        let total_runs = self.header.run_keys().len();
        eprintln!(
            "rover-sim eval: {} of {total_runs} runs (shard {}) on {} threads into {}",
            keys.len(),
            self.header.shard,
            options.jobs,
            options.out.display()
        );
        let episodes: usize = keys.iter().map(|k| self.config_of(*k).episodes).sum();
        let bar = &options.progress;
        bar.set_length(episodes as u64);
        bar.set_message(format!("0/{} runs", keys.len()));
        let done = AtomicUsize::new(0);
        let stop = &options.stop;
        let runs = pool.install(|| {
            keys.par_iter()
                .map(|&key| {
                    if stop.load(Ordering::SeqCst) {
                        return Ok(None);
                    }
                    let Some((report, kept)) = self.run_one(key, options, bar, stop)? else {
                        return Ok(None);
                    };
                    let finished = done.fetch_add(1, Ordering::SeqCst) + 1;
                    bar.set_message(format!("{finished}/{} runs", keys.len()));
                    let mut line = run_line(&report);
                    if kept {
                        line.push_str(" (finished earlier; kept by --resume)");
                    }
                    if bar.is_hidden() {
                        eprintln!("{line}");
                    } else {
                        bar.println(line);
                    }
                    Ok(Some(report))
                })
                .collect::<Result<Vec<Option<Report>>>>()
        });
        bar.finish_and_clear();
        let runs = runs?;
        if stop.load(Ordering::SeqCst) {
            return Err(Interrupted(format!(
                "interrupted (Ctrl-C): {} of {} runs finished and are kept in {}; run the same \
                 command with --resume to continue",
                runs.iter().flatten().count(),
                keys.len(),
                options.out.display()
            ))
            .into());
        }
        // The A* baselines of every world with movers, once per seed of this shard.
        let baseline_keys: Vec<RunKey> = keys
            .iter()
            .copied()
            .filter(|k| k.algo == 0 && !self.worlds[k.world].0.movers.is_empty())
            .collect();
        let baselines = pool.install(|| {
            baseline_keys
                .par_iter()
                .map(|k| {
                    let (world, task) = &self.worlds[k.world];
                    super::dynamic::baseline_drives(world, task, k.seed)
                })
                .collect::<Result<Vec<_>>>()
        })?;
        let results = Results {
            sweep: self.header.clone(),
            runs: runs.into_iter().flatten().collect(),
            baselines: baselines.into_iter().flatten().collect(),
        };
        write_outputs(&options.out, &results)?;
        Ok(results)
    }

    /// One run: train, summarise, write its folder (and its recording with `--rrd`); or,
    /// with `--resume`, the finished run already in its folder (then `true`). `None` when
    /// The config of one run: its planner's, fitted to its world's task (and terrain, for
    /// what the sweep's flags leave open).
    fn config_of(&self, key: RunKey) -> LearnerConfig {
        let task = &self.worlds[key.world].1;
        self.configs[key.algo]
            .for_task(task)
            .for_terrain(task, self.header.flags.terrain_given())
    }

    /// Ctrl-C (`stop`) cut the training short: nothing of that run is written.
    fn run_one(
        &self,
        key: RunKey,
        options: &SweepOptions,
        bar: &indicatif::ProgressBar,
        stop: &Arc<AtomicBool>,
    ) -> Result<Option<(Report, bool)>> {
        let (world, task) = &self.worlds[key.world];
        let config = &self.config_of(key);
        let dir = RunDir::under(&options.out, &world.name, &config.algo, key.seed)?;
        if options.resume
            && let Some(report) = finished_run(&dir, world, task, config, key.seed, options.rrd)
        {
            bar.inc(config.episodes as u64);
            return Ok(Some((report, true)));
        }
        // The learner polls `stop` every environment step.
        let trained = train_until(task, config, key.seed, stop.clone(), |_, _| {
            bar.inc(1);
            ControlFlow::Continue(())
        });
        if trained.outcome.stopped_early {
            return Ok(None);
        }
        // A run that settled before its budget's end: its remaining episodes count as done.
        bar.inc((config.episodes - trained.outcome.episodes.len()) as u64);
        let mut report = Report::new(&world.name, task);
        report.planner = Some(PlannerReport::trained(&trained, key.seed)?);
        if !world.movers.is_empty() {
            report.execution = Some(super::dynamic::drive_trained(
                world,
                task,
                &trained.greedy.cells,
                &trained.outcome.policy,
                key.seed,
            )?);
        }
        dir.write(&trained.outcome, &report, task.grid_size())?;
        if options.rrd {
            write_run_rrd(&dir.path().join(RUN_RRD), world, task, &trained, key.seed)?;
        }
        Ok(Some((report, false)))
    }
}

/// The report of a run folder that holds a finished run of exactly this world, config and
/// seed (`report.json` is the last file a run writes), or `None` to train it.
fn finished_run(
    dir: &RunDir,
    world: &World,
    task: &Task,
    config: &LearnerConfig,
    seed: u64,
    rrd: bool,
) -> Option<Report> {
    if rrd && !dir.path().join(RUN_RRD).is_file() {
        return None;
    }
    let stored = dir.finished_report()?;
    let planner = stored.planner.as_ref()?;
    let same_world = Report {
        planner: stored.planner.clone(),
        execution: stored.execution.clone(),
        ..Report::new(&world.name, task)
    } == stored;
    // A run in a world with movers is finished once its closed-loop drive is in.
    let driven = world.movers.is_empty() || stored.execution.is_some();
    let same_run = planner.seed == seed
        && planner.config == serde_json::to_value(config).ok()?
        && planner.task_digest.as_deref() == Some(task.digest().as_str());
    (same_world && same_run && driven).then_some(stored)
}

/// One line per finished run, for the log of a long sweep.
fn run_line(report: &Report) -> String {
    let Some(p) = &report.planner else {
        return report.world.clone();
    };
    let episode = |e: Option<usize>| e.map_or("none".into(), |e| e.to_string());
    // On terrain the optimum is the fastest path, in seconds.
    let (path, optimum) = match (&report.terrain, p.path_seconds) {
        (Some(t), Some(s)) => (
            format!("{} moves, {s:.1} s", p.path_length),
            format!("fastest {:.1} s", t.fastest_path_seconds),
        ),
        _ => (
            format!("{} moves", p.path_length),
            format!("A* {}", report.shortest_path),
        ),
    };
    format!(
        "{} {} seed {}: path {path} ({optimum}, {}), step convergence {}, reward convergence {}, {:.1} s",
        report.world,
        p.algo,
        p.seed,
        p.verdict(),
        episode(p.step_convergence_episode),
        episode(p.reward_convergence_episode),
        p.train_seconds
    )
}

/// Writes the files of an output folder from `results` and the run folders already in it:
/// `results.json`, `runs.csv`, `figures/` (PNG and SVG) and `curves.rrd` (curves read back
/// from each run's `episodes.csv`, so a merge draws exactly what a single run draws) and
/// `tables.md`.
pub fn write_outputs(out: &Path, results: &Results) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // Everything is read and drawn before the first file is replaced, so a damaged run folder
    // fails the command without leaving a new results.json beside old tables.
    let curves = results
        .run_dir_names()
        .iter()
        .map(|name| Curves::load(&out.join(name)))
        .collect::<Result<Vec<_>>>()?;
    write_atomically(&out.join("results.json"), results.to_json()?.as_bytes())?;
    write_atomically(&out.join("runs.csv"), results.runs_csv().as_bytes())?;
    let notes = write_figures(out, results, &curves)?;
    write_curves_rrd(out, results, &curves)
        .with_context(|| format!("cannot write {}", out.join(CURVES_RRD).display()))?;
    write_atomically(
        &out.join("tables.md"),
        tables_markdown(results, &notes).as_bytes(),
    )?;
    Ok(())
}
