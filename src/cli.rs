//! The command line: clap structs for every subcommand, turned into validated configs and run.
//! Only this module (and `eval`) sees every part of the product.

use std::io::Write;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::env::{GridEnv, RewardPreset};
use crate::grid::{OccupancyGrid, shortest_path};
use crate::report::{PlannerReport, Report, write_atomically};
use crate::rl::{
    Algo, EpisodeRecord, LearnerConfig, Policy, TrainOutcome, greedy_path_figures, train_on_world,
};
use crate::sim::{ExecuteOptions, WaypointController, Waypoints, execute};
use crate::world::{BUNDLED, World};

/// Physics-backed rover simulator that plans its path with deep reinforcement learning.
///
/// A world file (RON) becomes a rapier2d world and an occupancy grid; a DQN-family planner
/// learns the grid task, its path is driven by a differential-drive rover, and everything can
/// be watched in Rerun. `--world` takes a path, or the name of a bundled world
/// (see `rover-sim worlds`).
///
/// With no subcommand it runs the main job (`run`): `rover-sim --world complex.ron`.
#[derive(Debug, Parser)]
#[command(
    name = "rover-sim",
    version,
    about,
    long_about,
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    /// What to do (default: `run`).
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The main job's flags, when no subcommand is given.
    #[command(flatten)]
    pub run: RunArgs,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job (the default): train a planner, plan, drive the path, report, log to Rerun.
    Run(RunArgs),
    /// Print a world's occupancy grid and its figures (cells, blocked, shortest path).
    Grid(GridArgs),
    /// List the worlds bundled into the binary.
    Worlds,
    /// Drive a planned path with the rapier2d rover and print the execution report.
    Drive(DriveArgs),
    /// Train a planner on a world and save its policy, episodes and report.
    Train(TrainArgs),
    /// Load a saved policy and print its greedy cell path.
    Plan(PlanArgs),
    /// Train every (world, planner, seed) in parallel; write results, tables and figures.
    Eval(EvalArgs),
}

/// Which planner and how to train it: shared by `train`, `run` and `eval`.
#[derive(Debug, Clone, Args)]
pub struct LearnerArgs {
    /// Training episodes (default: the learner's default budget).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Reward preset the agent learns from: `shortest` (default, measured best) or `paper`.
    #[arg(long, value_enum)]
    pub reward: Option<RewardPreset>,
    /// Override any learner hyperparameter, as KEY=JSON (repeatable), e.g.
    /// `--set gamma=0.95 --set hidden=[128,128] --set 'encoding={"kind":"local-patch","k":5}'`.
    #[arg(long = "set", value_name = "KEY=JSON")]
    pub overrides: Vec<String>,
}

impl LearnerArgs {
    /// The validated config of a planner with these flags applied.
    pub fn config(&self, algo: Algo) -> Result<LearnerConfig> {
        let mut value = serde_json::to_value(algo.config())?;
        for item in &self.overrides {
            let (key, raw) = item
                .split_once('=')
                .with_context(|| format!("--set {item}: expected KEY=JSON"))?;
            let object = value.as_object_mut().context("config is an object")?;
            if !object.contains_key(key) {
                let keys: Vec<&String> = object.keys().collect();
                bail!("--set {item}: unknown hyperparameter `{key}` (known: {keys:?})");
            }
            let parsed = serde_json::from_str(raw)
                .unwrap_or_else(|_| serde_json::Value::String(raw.to_string()));
            object.insert(key.to_string(), parsed);
        }
        let mut config: LearnerConfig =
            serde_json::from_value(value).map_err(|e| anyhow!("--set: invalid value: {e}"))?;
        if let Some(episodes) = self.episodes {
            config.episodes = episodes;
        }
        if let Some(reward) = self.reward {
            config.reward = reward;
        }
        config.validate().map_err(|e| anyhow!(e))?;
        Ok(config)
    }
}

/// `rover-sim run`, also what `rover-sim` does without a subcommand.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// World file (RON), or the name of a bundled world.
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// Planner to train; several, comma-separated, train one after another and are plotted
    /// side by side; the first one's path is driven.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "iddqn")]
    pub algo: Vec<Algo>,
    /// Seed of every random source of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Learner settings.
    #[command(flatten)]
    pub learner: LearnerArgs,
    /// Skip training: drive the greedy path of this saved policy (from `train`).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["pretrained", "episodes", "reward", "overrides", "algo"])]
    pub policy: Option<PathBuf>,
    /// Skip training: use the policy shipped for the bundled world
    /// (assets/policies/<world>.safetensors); a full run in seconds.
    #[arg(long, conflicts_with_all = ["episodes", "reward", "overrides", "algo"])]
    pub pretrained: bool,
    /// Smooth the path any-angle before driving it (as `drive --smooth`).
    #[arg(long)]
    pub smooth: bool,
    /// Episodes between Q-map snapshots in the log (default: a twentieth of the episodes).
    #[arg(long, value_name = "K")]
    pub q_map_every: Option<usize>,
    /// Also write each trained planner's run folder (policy, episodes, report) under DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Stream to a new Rerun viewer (the default when a `rerun` executable is on PATH).
    #[arg(long, group = "log_output")]
    pub spawn: bool,
    /// Stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL", group = "log_output")]
    pub connect: Option<String>,
    /// Write the log to FILE.rrd (the default, as runs/<world>.rrd, when no viewer is on PATH).
    #[arg(long, value_name = "FILE.rrd", group = "log_output")]
    pub save: Option<PathBuf>,
    /// Log nothing (for timing the pipeline without Rerun).
    #[arg(long, group = "log_output")]
    pub no_log: bool,
    /// Print the SPEC section 7 report as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `rover-sim train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// World file (RON), or the name of a bundled world.
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// Planner.
    #[arg(long, value_enum, default_value = "iddqn")]
    pub algo: Algo,
    /// Seed of every random source of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Learner settings.
    #[command(flatten)]
    pub learner: LearnerArgs,
    /// Output folder; the run goes to DIR/<world>__<algo>__<seed>/.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Print the SPEC section 7 report as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `rover-sim eval`: a sweep over worlds x planners x seeds 1..=N (or one shard of it), or
/// `eval merge` of shard outputs.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct EvalArgs {
    /// `merge`, or nothing to run a sweep.
    #[command(subcommand)]
    pub command: Option<EvalCommand>,
    /// Worlds: files (RON) or bundled names, space or comma separated.
    #[arg(long = "world", value_name = "W", num_args = 1.., value_delimiter = ',')]
    pub worlds: Vec<String>,
    /// Planners, comma separated (dqn, ddqn, tls-dqn, ms-ddqn, ecms-ddqn, iddqn-a, iddqn-b, iddqn), or `all`.
    #[arg(long, value_name = "A,B,...|all", default_value = "all")]
    pub algo: String,
    /// Seeds 1..=N for every world and planner.
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub seeds: u64,
    /// Runs trained at once (default: the number of cores); results do not depend on it.
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// Learner settings, applied to every planner's defaults.
    #[command(flatten)]
    pub learner: LearnerArgs,
    /// Output folder: results.json, runs.csv, tables.md, figures/, curves.rrd (every run's
    /// curves for the Rerun viewer) and one folder per run.
    #[arg(long, value_name = "DIR", default_value = "runs/eval")]
    pub out: PathBuf,
    /// Run only the k-th of n slices of the run list (a Slurm array task); see `eval merge`.
    #[arg(long, value_name = "k/n")]
    pub shard: Option<String>,
    /// Also write each run's Rerun recording, DIR/<world>__<algo>__<seed>/run.rrd: the map,
    /// the training curves, the final Q-map and greedy path (`rerun FILE` opens it).
    #[arg(long)]
    pub rrd: bool,
    /// Keep the runs already finished in DIR (after Ctrl-C, a crash or a pre-empted batch
    /// job): a run folder whose report.json has this sweep's world, planner config and seed
    /// (and, with --rrd, its run.rrd) is read back instead of trained again. Runs are
    /// deterministic, so the results are those of an uninterrupted sweep, as long as the
    /// binary is the same: after changing the code, start a fresh DIR.
    #[arg(long)]
    pub resume: bool,
}

/// The subcommands of `eval`.
#[derive(Debug, Subcommand)]
pub enum EvalCommand {
    /// Merge the outputs of `eval --shard k/n` into the files one unsharded sweep writes.
    Merge(EvalMergeArgs),
}

/// `rover-sim eval merge`.
#[derive(Debug, Args)]
pub struct EvalMergeArgs {
    /// The shard output folders (every k of n once).
    #[arg(value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Folder for the merged output (may be one of the shard folders' parent, or new).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `rover-sim plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// World file (RON), or the name of a bundled world.
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// Policy file written by `train` (policy.safetensors).
    #[arg(long)]
    pub policy: PathBuf,
    /// Print the report with the planner part as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// `rover-sim grid`.
#[derive(Debug, Args)]
pub struct GridArgs {
    /// World file (RON), or the name of a bundled world such as `complex.ron`.
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// Print one JSON object (world, cols, rows, blocked, obstacle_ratio, shortest_path) instead of the map.
    #[arg(long)]
    pub json: bool,
}

/// `rover-sim drive`.
#[derive(Debug, Args)]
pub struct DriveArgs {
    /// World file (RON), or the name of a bundled world such as `complex.ron`.
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// Where the cell path comes from (default: `policy` with `--policy`, else `astar`).
    #[arg(long, value_enum)]
    pub planner: Option<DrivePlanner>,
    /// Drive the greedy path of this saved policy (from `train`); implies `--planner policy`.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Smooth the path any-angle (shortcuts proven free by a shape cast of the rover footprint).
    #[arg(long)]
    pub smooth: bool,
    /// Print the JSON report (SPEC section 7) with its `execution` part instead of the text.
    #[arg(long)]
    pub json: bool,
}

/// The planners `drive` can take a path from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DrivePlanner {
    /// The A* shortest path on the occupancy grid.
    Astar,
    /// The greedy path of the policy given by `--policy`.
    Policy,
}

/// Parses the command line and runs it.
pub fn run() -> Result<()> {
    let cli = Cli::parse();
    // No subcommand is the main job.
    match cli.command.unwrap_or(Command::Run(cli.run)) {
        Command::Run(args) => crate::run::main_job(&args),
        Command::Grid(args) => grid(&args),
        Command::Worlds => worlds(),
        Command::Drive(args) => drive(&args),
        Command::Train(args) => train(&args),
        Command::Plan(args) => plan(&args),
        Command::Eval(args) => crate::eval::run_command(&args),
    }
}

fn drive(args: &DriveArgs) -> Result<()> {
    let world = World::resolve(&args.world)?;
    let grid = OccupancyGrid::from_world(&world);
    let mut report = Report::for_world(&world, &grid);
    let start = grid.cell_at(world.start.0, world.start.1);
    let goal = grid.cell_at(world.goal.0, world.goal.1);
    let planner = match (args.planner, &args.policy) {
        (None | Some(DrivePlanner::Policy), Some(path)) => {
            let (policy, trained_grid) = Policy::load(path)?;
            let env = GridEnv::from_world(&world, policy.config().reward);
            policy.check_fits(&env, trained_grid)?;
            Some(policy)
        }
        (Some(DrivePlanner::Policy), None) => bail!("--planner policy needs --policy FILE"),
        (Some(DrivePlanner::Astar), Some(_)) => {
            bail!("--policy FILE drives a policy's path; it cannot go with --planner astar")
        }
        (None | Some(DrivePlanner::Astar), None) => None,
    };
    let clock = std::time::Instant::now();
    let cells = match &planner {
        None => shortest_path(&grid, start, goal).context("validated world has no path")?,
        Some(policy) => greedy_path_figures(&world, policy).0,
    };
    let plan_seconds = clock.elapsed().as_secs_f64();
    let cells_moves = cells.len() - 1;
    let mut waypoints = Waypoints::for_world(&world, &grid, &cells);
    if args.smooth {
        waypoints = waypoints.smoothed(&world);
    }
    let controller = WaypointController::default();
    let options = ExecuteOptions::default();
    let trajectory = execute(&world, &waypoints, &controller, &options);
    let mut execution = trajectory.report();
    execution.config = Some(serde_json::json!({
        "smooth": args.smooth,
        "waypoints": waypoints.points().len(),
        "controller": json_as_written(&controller)?,
        "options": json_as_written(&options)?,
    }));
    let planner_name = planner
        .as_ref()
        .map_or("A*".to_string(), |p| p.config().algo.clone());
    let reached_goal = cells.last() == Some(&goal);
    report.planner = Some(PlannerReport {
        algo: planner
            .as_ref()
            .map_or("astar".into(), |p| p.config().algo.clone()),
        seed: 0,
        episodes: planner.as_ref().map_or(0, |p| p.config().episodes),
        step_convergence_episode: None,
        reward_convergence_episode: None,
        avg_reward_after_convergence: None,
        path_length: cells_moves,
        reached_goal,
        optimal: reached_goal && cells_moves == report.shortest_path,
        path: cells,
        train_seconds: plan_seconds,
        // A* has no hyperparameters; a policy carries its whole training config.
        config: planner.as_ref().map_or(Ok(serde_json::json!({})), |p| {
            serde_json::to_value(p.config())
        })?,
    });
    let mut out = std::io::stdout().lock();
    if args.json {
        report.execution = Some(execution);
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
        return Ok(());
    }
    let e = &execution;
    writeln!(out, "world           {}", report.world)?;
    writeln!(
        out,
        "path            {} moves ({planner_name}), {} waypoints, {:.2} m{}",
        cells_moves,
        waypoints.points().len(),
        waypoints.length(),
        if args.smooth { ", smoothed" } else { "" }
    )?;
    writeln!(out, "outcome         {}", e.outcome)?;
    writeln!(out, "collisions      {}", e.collisions)?;
    for c in &trajectory.contacts {
        let what = c
            .obstacle
            .map_or("arena wall".to_string(), |i| format!("obstacle {i}"));
        writeln!(out, "  at {:7.2} s   ({:.2}, {:.2}) {what}", c.t, c.x, c.y)?;
    }
    writeln!(out, "distance        {:.2} m", e.distance_m)?;
    writeln!(
        out,
        "cross-track     max {:.3} m, rms {:.3} m",
        e.max_cross_track_m, e.rms_cross_track_m
    )?;
    writeln!(
        out,
        "time            {:.2} s simulated in {:.3} s wall ({:.0}x real time)",
        e.sim_seconds,
        e.wall_seconds,
        trajectory.speed_up()
    )?;
    Ok(())
}

/// A value as JSON, going through text so that f32 settings read as written (0.02) rather
/// than widened to f64 (0.019999999552965164).
pub fn json_as_written<T: serde::Serialize>(value: &T) -> Result<serde_json::Value> {
    Ok(serde_json::from_str(&serde_json::to_string(value)?)?)
}

fn grid(args: &GridArgs) -> Result<()> {
    let world = World::resolve(&args.world)?;
    let grid = OccupancyGrid::from_world(&world);
    let report = Report::for_world(&world, &grid);
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
        return Ok(());
    }
    let start = grid.cell_at(world.start.0, world.start.1);
    let goal = grid.cell_at(world.goal.0, world.goal.1);
    let path = shortest_path(&grid, start, goal).context("validated world has no path")?;
    write!(out, "{}", grid.to_ascii(start, goal, &path))?;
    writeln!(out, "world           {}", report.world)?;
    writeln!(
        out,
        "grid            {} cols x {} rows ({:.2} x {:.2} m cells, obstacles grown by {:.2} m)",
        report.cols,
        report.rows,
        grid.cell_size().0,
        grid.cell_size().1,
        grid.inflation()
    )?;
    writeln!(
        out,
        "blocked cells   {} ({:.1}%)",
        report.blocked,
        100.0 * report.obstacle_ratio
    )?;
    writeln!(
        out,
        "shortest path   {} moves (A*, shown as *)",
        report.shortest_path
    )?;
    Ok(())
}

fn worlds() -> Result<()> {
    let mut out = std::io::stdout().lock();
    for (name, text) in BUNDLED {
        let origin = std::path::PathBuf::from(format!("<bundled>/{name}"));
        let world = World::from_ron(text, &origin)?;
        let grid = OccupancyGrid::from_world(&world);
        let r = Report::for_world(&world, &grid);
        writeln!(
            out,
            "{name:<14} {} x {} m, {} x {} cells, {} blocked ({:.0}%), shortest path {}",
            world.size.0,
            world.size.1,
            r.cols,
            r.rows,
            r.blocked,
            100.0 * r.obstacle_ratio,
            r.shortest_path
        )?;
    }
    Ok(())
}

/// Set by Ctrl-C; long loops poll it and stop cleanly.
pub fn interrupted() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let setter = flag.clone();
        // If a handler cannot be installed, Ctrl-C keeps its default meaning (exit at once).
        let _ = ctrlc::set_handler(move || setter.store(true, Ordering::SeqCst));
        flag
    })
    .clone()
}

/// A progress bar over episodes on stderr; hidden when stderr is not a terminal.
pub fn episode_progress(total: usize, label: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} ep  {msg}  ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    bar
}

/// A training progress bar showing epsilon and moving averages of steps and return.
pub struct TrainingProgress {
    /// The bar itself.
    pub bar: indicatif::ProgressBar,
    ma_steps: f64,
    ma_return: f64,
}

impl TrainingProgress {
    /// A bar over `total` episodes labelled `label`.
    pub fn new(total: usize, label: &str) -> TrainingProgress {
        TrainingProgress {
            bar: episode_progress(total, label),
            ma_steps: 0.0,
            ma_return: 0.0,
        }
    }

    /// Shows a finished episode (exponential moving averages over about 20 episodes).
    pub fn episode(&mut self, record: &EpisodeRecord) {
        let k = if record.episode == 1 { 1.0 } else { 0.05 };
        self.ma_steps += k * (record.steps as f64 - self.ma_steps);
        self.ma_return += k * (record.return_train - self.ma_return);
        self.bar.set_position(record.episode as u64);
        self.bar.set_message(format!(
            "eps {:.2}  steps~{:.0}  return~{:.2}",
            record.epsilon, self.ma_steps, self.ma_return
        ));
    }
}

/// Trains one planner on one world with a progress bar and Ctrl-C handling.
pub fn train_with_progress(
    world: &World,
    config: &LearnerConfig,
    seed: u64,
) -> (TrainOutcome, PlannerReport) {
    let mut progress =
        TrainingProgress::new(config.episodes, &format!("{} {}", world.name, config.algo));
    let stop = interrupted();
    let result = train_on_world(world, config, seed, |record: &EpisodeRecord, _| {
        progress.episode(record);
        if stop.load(Ordering::SeqCst) {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    });
    progress.bar.finish_and_clear();
    if result.0.stopped_early {
        eprintln!(
            "rover-sim: interrupted after {} episodes; saving what was trained",
            result.0.episodes.len()
        );
    }
    result
}

/// The episode records as CSV (header + one row per episode).
pub fn episodes_csv(episodes: &[EpisodeRecord]) -> String {
    let mut csv = String::from(
        "episode,steps,return_train,return_paper,reached_goal,epsilon,mean_loss,greedy_path_length\n",
    );
    for e in episodes {
        let greedy = e
            .greedy_path_length
            .map(|g| g.to_string())
            .unwrap_or_default();
        let loss = if e.mean_loss.is_finite() {
            format!("{:.6}", e.mean_loss)
        } else {
            String::new()
        };
        csv.push_str(&format!(
            "{},{},{:.4},{:.4},{},{:.4},{},{}\n",
            e.episode,
            e.steps,
            e.return_train,
            e.return_paper,
            e.reached_goal,
            e.epsilon,
            loss,
            greedy
        ));
    }
    csv
}

/// Writes a run's files into `dir`: config.json, episodes.csv, policy.safetensors, report.json.
pub fn write_run_dir(
    dir: &Path,
    world: &World,
    grid: &OccupancyGrid,
    outcome: &TrainOutcome,
    report: &Report,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let config = serde_json::to_string_pretty(outcome.policy.config())?;
    write_atomically(&dir.join("config.json"), config.as_bytes())?;
    write_atomically(
        &dir.join("episodes.csv"),
        episodes_csv(&outcome.episodes).as_bytes(),
    )?;
    outcome.policy.save(
        &dir.join("policy.safetensors"),
        (grid.cols(), grid.rows()),
        &world.name,
    )?;
    write_atomically(
        &dir.join("report.json"),
        serde_json::to_string_pretty(report)?.as_bytes(),
    )?;
    Ok(())
}

fn train(args: &TrainArgs) -> Result<()> {
    let world = World::resolve(&args.world)?;
    let config = args.learner.config(args.algo)?;
    let grid = OccupancyGrid::from_world(&world);
    let (outcome, planner) = train_with_progress(&world, &config, args.seed);
    let mut report = Report::for_world(&world, &grid);
    let summary = format!(
        "{} on {}: path {} moves (A* {}), {}, step convergence {}, reward convergence {}, {:.1} s",
        planner.algo,
        world.name,
        planner.path_length,
        report.shortest_path,
        if planner.optimal {
            "optimal"
        } else if planner.reached_goal {
            "reaches the goal"
        } else {
            "does not reach the goal"
        },
        planner
            .step_convergence_episode
            .map_or("none".into(), |e| e.to_string()),
        planner
            .reward_convergence_episode
            .map_or("none".into(), |e| e.to_string()),
        planner.train_seconds
    );
    report.planner = Some(planner);
    let dir = args.out.join(format!(
        "{}__{}__{}",
        world.name,
        args.algo.name(),
        args.seed
    ));
    write_run_dir(&dir, &world, &grid, &outcome, &report)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!("{summary}\nwrote {}", dir.display());
    }
    Ok(())
}

fn plan(args: &PlanArgs) -> Result<()> {
    let world = World::resolve(&args.world)?;
    let (policy, trained_grid) = Policy::load(&args.policy)?;
    let grid = OccupancyGrid::from_world(&world);
    let env = GridEnv::from_world(&world, policy.config().reward);
    policy.check_fits(&env, trained_grid)?;
    let (path, reached, optimal) = greedy_path_figures(&world, &policy);
    let mut report = Report::for_world(&world, &grid);
    if args.json {
        report.planner = Some(PlannerReport {
            algo: policy.config().algo.clone(),
            seed: 0,
            episodes: policy.config().episodes,
            step_convergence_episode: None,
            reward_convergence_episode: None,
            avg_reward_after_convergence: None,
            path_length: path.len() - 1,
            path,
            reached_goal: reached,
            optimal,
            train_seconds: 0.0,
            config: serde_json::to_value(policy.config())?,
        });
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    print!("{}", grid.to_ascii(env.start(), env.goal(), &path));
    let cells: Vec<String> = path
        .iter()
        .map(|c| format!("[{},{}]", c.col, c.row))
        .collect();
    println!(
        "path ({} moves, A* {}, {}): {}",
        path.len() - 1,
        report.shortest_path,
        if optimal {
            "optimal"
        } else if reached {
            "reaches the goal"
        } else {
            "does not reach the goal"
        },
        cells.join(" ")
    );
    Ok(())
}
