//! The main job, `rover-sim run` (the default command): one world through the whole product
//! with every stage logged to Rerun. Stages, in order: validate the flags into a
//! [`RunConfig`] (world, planners or policy, log target) -> open the recording -> static
//! scene -> train (or load) -> plan -> drive -> report -> close the recording (a saved log is
//! written to a temporary file and renamed only when the run succeeded).

use std::io::Write;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use anyhow::{Context, Result, bail};
use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::cli::{RunArgs, TrainingProgress, interrupted, json_as_written, write_run_dir};
use crate::env::GridEnv;
use crate::grid::{Cell, OccupancyGrid, shortest_path};
use crate::report::{PlannerReport, Report};
use crate::rl::{EpisodeRecord, Learner, LearnerConfig, Policy, TrainOutcome, train_on_world};
use crate::sim::{ExecuteOptions, WaypointController, Waypoints, execute};
use crate::viz;
use crate::world::World;

/// Where the Rerun log goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LogTarget {
    /// Spawn a viewer (the `rerun` executable on PATH) and stream to it.
    Spawn,
    /// Stream to a running viewer or server at this URL.
    Connect(String),
    /// Write an .rrd file.
    Save(PathBuf),
    /// No log at all.
    Off,
}

/// Where the driven path comes from.
#[derive(Clone, Debug)]
pub enum PlannerSource {
    /// Train these planners one after another; the first one's path is driven.
    Train(Vec<LearnerConfig>),
    /// A saved policy, with the file it came from.
    Policy(Box<Policy>, PathBuf),
}

/// The validated main job: everything `run` needs, checked before anything is written.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// The world.
    pub world: World,
    /// Seed of every random source.
    pub seed: u64,
    /// Planners to train, or the policy to use.
    pub planners: PlannerSource,
    /// Episodes between Q-map snapshots.
    pub q_map_every: usize,
    /// Smooth the waypoints any-angle before driving.
    pub smooth: bool,
    /// Where the Rerun log goes.
    pub log: LogTarget,
    /// Where to write each trained planner's run folder, if anywhere.
    pub out: Option<PathBuf>,
}

/// What a finished main job produced.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// The SPEC section 7 report (planner = the driven one).
    pub report: Report,
    /// Every trained planner's report, in `--algo` order (empty with a saved policy).
    pub planners: Vec<PlannerReport>,
    /// Training stopped early by Ctrl-C.
    pub interrupted: bool,
}

/// The `--json` object: the SPEC section 7 report, plus `planners` when several trained.
#[derive(serde::Serialize)]
struct RunJson<'a> {
    #[serde(flatten)]
    report: &'a Report,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    planners: &'a [PlannerReport],
}

/// `rover-sim run`: validate, run, print the report (text, or JSON with `--json`).
pub fn main_job(args: &RunArgs) -> Result<()> {
    let config = RunConfig::from_args(args)?;
    let outcome = run(&config)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        // Several planners: all their reports follow the driven one's, under `planners`.
        let planners: &[PlannerReport] = if outcome.planners.len() > 1 {
            &outcome.planners
        } else {
            &[]
        };
        let json = RunJson {
            report: &outcome.report,
            planners,
        };
        writeln!(out, "{}", serde_json::to_string(&json)?)?;
    } else {
        write_summary(&mut out, &outcome)?;
    }
    Ok(())
}

impl RunConfig {
    /// Turns the typed flags into a checked config: the world loads, the policy loads and fits
    /// the world's grid, the learner settings are valid and the log target is decided.
    pub fn from_args(args: &RunArgs) -> Result<RunConfig> {
        let world = World::resolve(&args.world)?;
        let policy_file = match (&args.policy, args.pretrained) {
            (Some(path), _) => Some(path.clone()),
            (None, true) => Some(pretrained_policy(&world)?),
            (None, false) => None,
        };
        let planners = match policy_file {
            Some(path) => {
                let (policy, trained_grid) = Policy::load(&path)?;
                let env = GridEnv::from_world(&world, policy.config().reward);
                policy.check_fits(&env, trained_grid)?;
                PlannerSource::Policy(Box::new(policy), path)
            }
            None => {
                let mut configs = Vec::new();
                for algo in &args.algo {
                    if configs
                        .iter()
                        .any(|c: &LearnerConfig| c.algo == algo.name())
                    {
                        bail!("--algo lists {} twice", algo.name());
                    }
                    configs.push(args.learner.config(*algo)?);
                }
                PlannerSource::Train(configs)
            }
        };
        let episodes = match &planners {
            PlannerSource::Train(configs) => configs.iter().map(|c| c.episodes).max().unwrap_or(1),
            PlannerSource::Policy(..) => 1,
        };
        let q_map_every = match args.q_map_every {
            Some(0) => bail!("--q-map-every must be at least 1"),
            Some(k) => k,
            None => (episodes / 20).max(1),
        };
        let log = if args.spawn {
            LogTarget::Spawn
        } else if let Some(url) = &args.connect {
            LogTarget::Connect(url.clone())
        } else if let Some(path) = &args.save {
            LogTarget::Save(path.clone())
        } else if args.no_log {
            LogTarget::Off
        } else if viewer_on_path() {
            LogTarget::Spawn
        } else {
            let path = PathBuf::from("runs").join(format!("{}.rrd", world.name));
            eprintln!(
                "rover-sim: no `rerun` viewer on PATH; saving the log to {} (open it with `rerun {}`)",
                path.display(),
                path.display()
            );
            LogTarget::Save(path)
        };
        if let LogTarget::Save(path) = &log
            && path.is_dir()
        {
            bail!("--save {}: is a folder, expected FILE.rrd", path.display());
        }
        Ok(RunConfig {
            world,
            seed: args.seed,
            planners,
            q_map_every,
            smooth: args.smooth,
            log,
            out: args.out.clone(),
        })
    }
}

/// Whether an executable named `rerun` is on PATH (what `--spawn` would start).
fn viewer_on_path() -> bool {
    let Some(path) = std::env::var_os("PATH") else {
        return false;
    };
    std::env::split_paths(&path).any(|dir| {
        let candidate = dir.join("rerun");
        std::fs::metadata(&candidate).is_ok_and(|m| {
            use std::os::unix::fs::PermissionsExt;
            m.is_file() && m.permissions().mode() & 0o111 != 0
        })
    })
}

/// The shipped policy of a bundled world: `assets/policies/<world>.safetensors`, looked up
/// from the current folder, then from the source tree the binary was built from.
pub fn pretrained_policy(world: &World) -> Result<PathBuf> {
    let file = format!("{}.safetensors", world.name);
    let roots = [
        PathBuf::from("."),
        PathBuf::from(env!("CARGO_MANIFEST_DIR")),
    ];
    for root in &roots {
        let path = root.join("assets/policies").join(&file);
        if path.is_file() {
            return Ok(path);
        }
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/policies");
    let mut have: Vec<String> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter_map(|n| n.strip_suffix(".safetensors").map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    have.sort();
    bail!(
        "--pretrained: no shipped policy for world `{}` (have: {}); train one with `rover-sim train`",
        world.name,
        if have.is_empty() {
            "none".to_string()
        } else {
            have.join(", ")
        }
    )
}

/// The recording of one run, opened at the edge of a command (the main job, `eval`'s
/// recordings). A saved log goes to a hidden temporary file beside its target, renamed by
/// [`Recording::finish`]; dropped unfinished (an error), the file is removed.
pub struct Recording {
    stream: RecordingStream,
    file: Option<PendingFile>,
}

struct PendingFile {
    tmp: PathBuf,
    path: PathBuf,
    done: bool,
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl Recording {
    /// Opens a log named `name` (the world, or an eval run) with the viewer layout
    /// `blueprint`.
    pub fn open(
        target: &LogTarget,
        name: &str,
        blueprint: rerun::blueprint::Blueprint,
    ) -> Result<Recording> {
        let builder = RecordingStreamBuilder::new(viz::APP_ID)
            .recording_name(name)
            .with_blueprint(blueprint);
        let (stream, file) = match target {
            LogTarget::Off => (RecordingStream::disabled(), None),
            LogTarget::Spawn => (
                builder
                    .spawn()
                    .context("cannot spawn the Rerun viewer (`rerun` on PATH)")?,
                None,
            ),
            LogTarget::Connect(url) => (
                builder
                    .connect_grpc_opts(url.clone())
                    .with_context(|| format!("--connect {url}"))?,
                None,
            ),
            LogTarget::Save(path) => {
                let dir = path
                    .parent()
                    .filter(|p| !p.as_os_str().is_empty())
                    .unwrap_or(Path::new("."));
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                let name = path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .with_context(|| format!("--save {}: not a file name", path.display()))?;
                let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
                let pending = PendingFile {
                    tmp: tmp.clone(),
                    path: path.clone(),
                    done: false,
                };
                // Rows wait up to 10 s to share a chunk (the default 200 ms gives one chunk
                // per training episode: most of a long run's file would be chunk headers).
                let stream = builder
                    .batcher_config(rerun::log::ChunkBatcherConfig {
                        flush_tick: std::time::Duration::from_secs(10),
                        ..rerun::log::ChunkBatcherConfig::DEFAULT
                    })
                    .save(&tmp)
                    .with_context(|| format!("cannot write {}", path.display()))?;
                (stream, Some(pending))
            }
        };
        // The wall-clock timelines would only clutter the time panel and the file.
        stream.set_log_time_enabled(false);
        stream.set_log_tick_enabled(false);
        Ok(Recording { stream, file })
    }

    /// The stream to log to ([`crate::viz`] takes it).
    pub fn stream(&self) -> &RecordingStream {
        &self.stream
    }

    /// Flushes everything (a saved file gets its footer), then moves a saved file into place;
    /// returns its path.
    pub fn finish(mut self) -> Result<Option<PathBuf>> {
        self.stream
            .flush_blocking()
            .context("cannot flush the Rerun log")?;
        self.stream.finalize_deferred_sinks();
        let file = self.file.take();
        drop(self.stream);
        let Some(mut file) = file else {
            return Ok(None);
        };
        std::fs::rename(&file.tmp, &file.path)
            .with_context(|| format!("cannot write {}", file.path.display()))?;
        file.done = true;
        Ok(Some(file.path.clone()))
    }
}

/// Runs the validated main job.
pub fn run(config: &RunConfig) -> Result<RunOutcome> {
    let world = &config.world;
    let grid = OccupancyGrid::from_world(world);
    let start = grid.cell_at(world.start.0, world.start.1);
    let goal = grid.cell_at(world.goal.0, world.goal.1);
    let astar = shortest_path(&grid, start, goal).context("validated world has no path")?;
    // Installed before the log opens: Ctrl-C then never kills the process mid-file.
    interrupted();
    let (names, timeline) = match &config.planners {
        PlannerSource::Train(configs) => (
            configs.iter().map(|c| c.algo.clone()).collect::<Vec<_>>(),
            viz::EPISODE,
        ),
        PlannerSource::Policy(policy, _) => (vec![policy.config().algo.clone()], viz::SIM_TIME),
    };
    let recording = Recording::open(&config.log, &world.name, viz::blueprint(&names, timeline))?;
    let rec = recording.stream();
    viz::log_scene(rec, world, &grid, &astar)?;

    let mut report = Report::for_world(world, &grid);
    let (planner, planners, was_interrupted) = match &config.planners {
        PlannerSource::Train(configs) => {
            let trained = train_all(rec, config, configs, report.shortest_path)?;
            let interrupted_now = trained.iter().any(|(o, _)| o.stopped_early);
            if let Some(dir) = &config.out {
                for (outcome, planner) in &trained {
                    let mut r = Report::for_world(world, &grid);
                    r.planner = Some(planner.clone());
                    let run_dir =
                        dir.join(format!("{}__{}__{}", world.name, planner.algo, config.seed));
                    write_run_dir(&run_dir, world, &grid, outcome, &r)?;
                }
            }
            let planners: Vec<PlannerReport> = trained.into_iter().map(|(_, p)| p).collect();
            let first = planners.first().cloned().context("no planner trained")?;
            (first, planners, interrupted_now)
        }
        PlannerSource::Policy(policy, _) => {
            let env = GridEnv::from_world(world, policy.config().reward);
            viz::log_training_series(rec, &policy.config().algo, 0, env.grid())?;
            viz::log_q_map(
                rec,
                &policy.config().algo,
                policy.config().episodes,
                &env,
                policy,
            )?;
            let (path, reached, optimal) = crate::rl::greedy_path_figures(world, policy);
            let planner = PlannerReport {
                algo: policy.config().algo.clone(),
                seed: config.seed,
                episodes: policy.config().episodes,
                step_convergence_episode: None,
                reward_convergence_episode: None,
                avg_reward_after_convergence: None,
                path_length: path.len().saturating_sub(1),
                path,
                reached_goal: reached,
                optimal,
                train_seconds: 0.0,
                config: serde_json::to_value(policy.config())?,
            };
            (planner, Vec::new(), false)
        }
    };

    let cells: &[Cell] = &planner.path;
    if !planner.reached_goal {
        eprintln!(
            "rover-sim: the {} greedy path does not reach the goal ({} moves); driving it anyway",
            planner.algo, planner.path_length
        );
    }
    let mut waypoints = Waypoints::for_world(world, &grid, cells);
    if config.smooth {
        waypoints = waypoints.smoothed(world);
    }
    viz::log_plan(rec, &grid, &planner.algo, cells, &waypoints)?;
    let controller = WaypointController::default();
    let options = ExecuteOptions::default();
    let trajectory = execute(world, &waypoints, &controller, &options);
    viz::log_drive(rec, world, &trajectory)?;
    let mut execution = trajectory.report();
    execution.config = Some(serde_json::json!({
        "smooth": config.smooth,
        "waypoints": waypoints.points().len(),
        "controller": json_as_written(&controller)?,
        "options": json_as_written(&options)?,
    }));
    report.planner = Some(planner);
    report.execution = Some(execution);
    let saved = recording.finish()?;
    report.rrd = saved.map(|p| p.display().to_string());
    Ok(RunOutcome {
        report,
        planners,
        interrupted: was_interrupted,
    })
}

/// Trains every planner in turn with a progress bar, logging each episode and a Q-map every
/// `q_map_every` episodes. Ctrl-C stops the planner in training and skips the rest; what was
/// trained is kept.
fn train_all(
    rec: &RecordingStream,
    config: &RunConfig,
    configs: &[LearnerConfig],
    shortest: usize,
) -> Result<Vec<(TrainOutcome, PlannerReport)>> {
    let world = &config.world;
    let stop = interrupted();
    let longest = configs.iter().map(|c| c.episodes).max().unwrap_or(1);
    viz::log_optimum(rec, shortest, longest)?;
    let mut trained = Vec::new();
    for (index, learner_config) in configs.iter().enumerate() {
        if stop.load(Ordering::SeqCst) {
            eprintln!(
                "rover-sim: interrupted; {} not trained",
                learner_config.algo
            );
            continue;
        }
        let algo = learner_config.algo.clone();
        let env = GridEnv::from_world(world, learner_config.reward);
        viz::log_training_series(rec, &algo, index, env.grid())?;
        let mut progress =
            TrainingProgress::new(learner_config.episodes, &format!("{} {algo}", world.name));
        let mut failure: Option<anyhow::Error> = None;
        let mut last_map = 0;
        let observe = |record: &EpisodeRecord, learner: &Learner| {
            progress.episode(record);
            let mut logged = viz::log_episode(rec, &algo, record);
            let stopping = stop.load(Ordering::SeqCst);
            let last = record.episode == learner_config.episodes || stopping;
            if logged.is_ok() && (record.episode.is_multiple_of(config.q_map_every) || last) {
                logged = viz::log_q_map(rec, &algo, record.episode, &env, &learner.policy_view());
                last_map = record.episode;
            }
            if let Err(e) = logged {
                failure = Some(anyhow::Error::new(e).context("cannot log to Rerun"));
                return ControlFlow::Break(());
            }
            if stopping {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let (outcome, planner) = train_on_world(world, learner_config, config.seed, observe);
        progress.bar.finish_and_clear();
        if let Some(e) = failure {
            return Err(e);
        }
        if outcome.stopped_early {
            eprintln!(
                "rover-sim: interrupted after {} episodes of {algo}; driving what was trained",
                outcome.episodes.len()
            );
        }
        if last_map != outcome.episodes.len() {
            viz::log_q_map(rec, &algo, outcome.episodes.len(), &env, &outcome.policy)?;
        }
        viz::log_convergence(rec, &planner)?;
        trained.push((outcome, planner));
    }
    Ok(trained)
}

fn write_summary(out: &mut impl Write, outcome: &RunOutcome) -> Result<()> {
    let r = &outcome.report;
    writeln!(
        out,
        "world      {} ({} x {} cells, {} blocked, A* {} moves)",
        r.world, r.cols, r.rows, r.blocked, r.shortest_path
    )?;
    let shown: Vec<&PlannerReport> = if outcome.planners.is_empty() {
        r.planner.iter().collect()
    } else {
        outcome.planners.iter().collect()
    };
    for p in shown {
        let verdict = if p.optimal {
            "optimal"
        } else if p.reached_goal {
            "reaches the goal"
        } else {
            "does not reach the goal"
        };
        let convergence = |e: Option<usize>| e.map_or("none".to_string(), |e| e.to_string());
        writeln!(
            out,
            "planner    {}: path {} moves, {verdict}; {} episodes, step convergence {}, reward convergence {}, {:.1} s",
            p.algo,
            p.path_length,
            p.episodes,
            convergence(p.step_convergence_episode),
            convergence(p.reward_convergence_episode),
            p.train_seconds
        )?;
    }
    if let Some(e) = &r.execution {
        writeln!(
            out,
            "drive      {}, {} collisions, {:.1} s simulated, {:.2} m, max cross-track {:.3} m",
            e.outcome, e.collisions, e.sim_seconds, e.distance_m, e.max_cross_track_m
        )?;
    }
    if let Some(path) = &r.rrd {
        writeln!(out, "log        {path} (open it with `rerun {path}`)")?;
    }
    if outcome.interrupted {
        writeln!(out, "note       training was interrupted (Ctrl-C)")?;
    }
    Ok(())
}
