//! `Sweep`: the validated run list of `rover-sim eval` (worlds x planners x seeds, one slice of
//! it with `--shard`), run in parallel on a rayon pool, and the files every output folder gets:
//! one folder per run (with `--rrd` its `run.rrd`), `results.json`, `runs.csv`, `figures/`,
//! `curves.rrd` and `tables.md`.
//! Each run is deterministic for its seed whatever the number of threads: runs share nothing.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use rayon::prelude::*;

use super::Shard;
use super::curves::Curves;
use super::figures::write_figures;
use super::recordings::{CURVES_RRD, RUN_RRD, write_curves_rrd, write_run_rrd};
use super::results::{LearnerFlags, Results, RunKey, SweepHeader, WorldMap};
use super::tables::tables_markdown;
use crate::cli::{LearnerArgs, episode_progress, interrupted, write_run_dir};
use crate::grid::OccupancyGrid;
use crate::report::{Report, write_atomically};
use crate::rl::{Algo, LearnerConfig, train_on_world};
use crate::world::World;

/// A sweep ready to run: loaded worlds, one validated learner config per planner, the header
/// that goes into `results.json`.
pub struct Sweep {
    worlds: Vec<(World, OccupancyGrid)>,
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
        algos: &[Algo],
        seeds: u64,
        learner: &LearnerArgs,
        shard: Shard,
    ) -> Result<Sweep> {
        if world_args.is_empty() {
            bail!(
                "no worlds: give --world W... (files or bundled names, e.g. --world simple.ron complex.ron)"
            );
        }
        if seeds == 0 {
            bail!("--seeds 0: need at least one seed");
        }
        let mut worlds = Vec::new();
        let mut maps = Vec::new();
        for source in world_args {
            let world = World::resolve(source)?;
            if world.name.is_empty() || world.name.contains(['/', '\\']) || world.name == ".." {
                bail!(
                    "{source}: world name `{}` cannot name a run folder",
                    world.name
                );
            }
            if maps.iter().any(|m: &WorldMap| m.name == world.name) {
                bail!(
                    "{source}: another --world is also named `{}` (run folders would collide)",
                    world.name
                );
            }
            let grid = OccupancyGrid::from_world(&world);
            maps.push(WorldMap::new(&world, &grid, source));
            worlds.push((world, grid));
        }
        let configs = algos
            .iter()
            .map(|&a| learner.config(a))
            .collect::<Result<Vec<_>>>()?;
        let header = SweepHeader {
            version: env!("CARGO_PKG_VERSION").to_string(),
            worlds: maps,
            algos: algos.iter().map(|a| a.name().to_string()).collect(),
            seeds,
            flags: LearnerFlags {
                episodes: learner.episodes,
                reward: learner.reward.map(|r| r.name().to_string()),
                set: learner.overrides.clone(),
            },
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
        if options.jobs == 0 {
            bail!("--jobs 0: need at least one thread");
        }
        let keys = self.header.shard_keys();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.jobs)
            .build()
            .context("cannot start the worker threads")?;
        std::fs::create_dir_all(&options.out)
            .with_context(|| format!("cannot create {}", options.out.display()))?;
        let total_runs = self.header.run_keys().len();
        eprintln!(
            "rover-sim eval: {} of {total_runs} runs (shard {}) on {} threads into {}",
            keys.len(),
            self.header.shard,
            options.jobs,
            options.out.display()
        );
        let episodes: usize = keys.iter().map(|k| self.configs[k.algo].episodes).sum();
        let bar = episode_progress(episodes, "eval");
        bar.set_message(format!("0/{} runs", keys.len()));
        let done = AtomicUsize::new(0);
        let stop = interrupted();
        let runs = pool.install(|| {
            keys.par_iter()
                .map(|&key| {
                    if stop.load(Ordering::SeqCst) {
                        return Ok(None);
                    }
                    let Some((report, kept)) = self.run_one(key, options, &bar, &stop)? else {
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
            bail!(
                "interrupted (Ctrl-C): {} of {} runs finished and are kept in {}; run the same \
                 command with --resume to continue",
                runs.iter().flatten().count(),
                keys.len(),
                options.out.display()
            );
        }
        let results = Results {
            sweep: self.header.clone(),
            runs: runs.into_iter().flatten().collect(),
        };
        write_outputs(&options.out, &results)?;
        Ok(results)
    }

    /// One run: train, summarise, write its folder (and its recording with `--rrd`); or,
    /// with `--resume`, the finished run already in its folder (then `true`). `None` when
    /// Ctrl-C (`stop`) cut the training short: nothing of that run is written.
    fn run_one(
        &self,
        key: RunKey,
        options: &SweepOptions,
        bar: &indicatif::ProgressBar,
        stop: &AtomicBool,
    ) -> Result<Option<(Report, bool)>> {
        let (world, grid) = &self.worlds[key.world];
        let config = &self.configs[key.algo];
        let dir = options.out.join(self.header.run_dir_name(key));
        if options.resume
            && let Some(report) = finished_run(&dir, world, grid, config, key.seed, options.rrd)
        {
            bar.inc(config.episodes as u64);
            return Ok(Some((report, true)));
        }
        let (outcome, planner) = train_on_world(world, config, key.seed, |_, _| {
            bar.inc(1);
            if stop.load(Ordering::SeqCst) {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        if outcome.stopped_early {
            return Ok(None);
        }
        let mut report = Report::for_world(world, grid);
        report.planner = Some(planner);
        write_run_dir(&dir, world, grid, &outcome, &report)
            .with_context(|| format!("cannot write {}", dir.display()))?;
        if options.rrd {
            write_run_rrd(&dir.join(RUN_RRD), world, grid, &outcome, key.seed)?;
        }
        Ok(Some((report, false)))
    }
}

/// The report of a run folder that holds a finished run of exactly this world, config and
/// seed (`report.json` is the last file a run writes), or `None` to train it.
fn finished_run(
    dir: &Path,
    world: &World,
    grid: &OccupancyGrid,
    config: &LearnerConfig,
    seed: u64,
    rrd: bool,
) -> Option<Report> {
    if rrd && !dir.join(RUN_RRD).is_file() {
        return None;
    }
    let text = std::fs::read_to_string(dir.join("report.json")).ok()?;
    let stored: Report = serde_json::from_str(&text).ok()?;
    let planner = stored.planner.as_ref()?;
    let same_world = Report {
        planner: stored.planner.clone(),
        ..Report::for_world(world, grid)
    } == stored;
    let same_run = planner.seed == seed && planner.config == serde_json::to_value(config).ok()?;
    (same_world && same_run).then_some(stored)
}

/// One line per finished run, for the log of a long sweep.
fn run_line(report: &Report) -> String {
    let Some(p) = &report.planner else {
        return report.world.clone();
    };
    let episode = |e: Option<usize>| e.map_or("none".into(), |e| e.to_string());
    format!(
        "{} {} seed {}: path {} moves (A* {}{}), step convergence {}, reward convergence {}, {:.1} s",
        report.world,
        p.algo,
        p.seed,
        p.path_length,
        report.shortest_path,
        if p.optimal {
            ", optimal"
        } else if p.reached_goal {
            ""
        } else {
            ", goal not reached"
        },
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
    let written = |name: &str| format!("cannot write {}", out.join(name).display());
    write_atomically(&out.join("results.json"), results.to_json()?.as_bytes())
        .with_context(|| written("results.json"))?;
    write_atomically(&out.join("runs.csv"), results.runs_csv().as_bytes())
        .with_context(|| written("runs.csv"))?;
    let curves = results
        .run_dir_names()
        .iter()
        .map(|name| Curves::load(&out.join(name)))
        .collect::<Result<Vec<_>>>()?;
    let notes = write_figures(out, results, &curves)?;
    write_curves_rrd(out, results, &curves).with_context(|| written(CURVES_RRD))?;
    write_atomically(
        &out.join("tables.md"),
        tables_markdown(results, &notes).as_bytes(),
    )
    .with_context(|| written("tables.md"))?;
    Ok(())
}
