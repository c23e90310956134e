//! What the user can type: the clap structs of every subcommand and their `--help`. Nothing
//! here is checked beyond what clap parses; `config` turns these into validated configs.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::env::RewardPreset;
use crate::rl::Algo;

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
    /// Generate a world (rocks, orchard, maze, rooms or mixed) from a seed and print or save it.
    Gen(GenArgs),
}

/// `rover-sim gen`: a seeded world in the ordinary RON format, solvable (start and goal at
/// least the grid's width in moves apart) and the same bytes for the same arguments.
/// Anywhere a world is accepted, `gen:KIND:S` names the world this prints with the default
/// options, and `gen:KIND:A..B` the set of seeds A to B-1. Seeds from 1000000 up are kept for
/// held-out tests: train below them.
#[derive(Debug, Args)]
pub struct GenArgs {
    /// The generator.
    #[arg(value_enum)]
    pub kind: crate::generate::GenKind,
    /// Seed of the layout, start and goal.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Arena size in metres, WxH.
    #[arg(long, value_name = "WxH", default_value = "30x30", value_parser = parse_size)]
    pub size: (f32, f32),
    /// Planner grid in cells, CxR.
    #[arg(long, value_name = "CxR", default_value = "30x30", value_parser = parse_cells)]
    pub cells: (usize, usize),
    /// How much is obstacle, 0 to 1 (per kind: rocks, share of cells blocked, 0.22; orchard,
    /// share of tree positions planted, 0.9; maze, share of a perfect maze's walls kept, 0.9;
    /// rooms, share of walls between rooms without an extra doorway, 0.5; u-traps, the pens'
    /// share of the height, 0.5; serpentine, slalom, rings, share of the walls, fences or
    /// rings drawn, 1; corridor, share of the links beside it left closed, 0.9; open and
    /// dense, share of the cells covered, 0.04 and 0.3).
    #[arg(long, allow_negative_numbers = true)]
    pub density: Option<f32>,
    /// Lay terrain over the world: grass with a sandy band, mud patches, sometimes a pond and
    /// one or two gravel tracks (docs/world-format.md); the obstacles, start and goal are those
    /// of the same seed without it.
    #[arg(long)]
    pub terrain: bool,
    /// The world's name (default gen-KIND-SEED, or gen-KIND-SEED-terrain): one plain path component, as it names run
    /// folders.
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// Write the world to FILE (atomically) instead of printing it.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

fn parse_pair<T: std::str::FromStr>(text: &str, what: &str) -> Result<(T, T), String> {
    let (a, b) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{what} is WxH, e.g. 30x30, got `{text}`"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<T>()
            .map_err(|_| format!("{what}: `{v}` is not a number"))
    };
    Ok((parse(a)?, parse(b)?))
}

fn parse_size(text: &str) -> Result<(f32, f32), String> {
    parse_pair(text, "--size")
}

fn parse_cells(text: &str) -> Result<(usize, usize), String> {
    parse_pair(text, "--cells")
}

/// Which planner and how to train it: shared by `train`, `run` and `eval`.
#[derive(Debug, Clone, Args)]
pub struct LearnerArgs {
    /// Training episodes: the budget's ceiling (default, or 0: from the world, the larger of
    /// 0.9 per free cell and 10 per move of the A* path, at least 300). A run stops sooner
    /// once its greedy path has settled, unless `--set stop_when_stable=0`.
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Reward preset the agent learns from: `steps`, `shortest`, `paper` or `time`. Default
    /// `steps` for the one-hot input (`time` on a world with terrain), `shortest` for inputs
    /// that show the visited cells (`--set encoding=`; they also start every episode at the
    /// start): each measured best for its input.
    #[arg(long, value_enum)]
    pub reward: Option<RewardPreset>,
    /// Override any learner hyperparameter, as KEY=JSON (repeatable), e.g.
    /// `--set gamma=0.95 --set hidden=[128,128] --set 'encoding={"kind":"local-patch","k":5}'`;
    /// a bare name stands for a choice with its defaults: `--set encoding=whole-map`.
    #[arg(long = "set", value_name = "KEY=JSON")]
    pub overrides: Vec<String>,
}

/// `rover-sim run`, also what `rover-sim` does without a subcommand.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// World file (RON). A path that exists is the file read; a bare name with no such file
    /// (e.g. `complex.ron`) is a bundled world (`rover-sim worlds`).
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
    /// (assets/policies/<world>.safetensors); on any other world the shipped whole-map planner
    /// where the grid fits it (at most 64 x 64 cells), else the shipped generalist, said on
    /// stderr; a full run in seconds.
    #[arg(long, conflicts_with_all = ["episodes", "reward", "overrides", "algo"])]
    pub pretrained: bool,
    /// Smooth the path any-angle before driving it (as `drive --smooth`).
    #[arg(long)]
    pub smooth: bool,
    /// Drive closed-loop (lidar, stop or slow for movers, repair the plan; as
    /// `drive --replan`). The default when the world has movers.
    #[arg(long, conflicts_with = "no_replan")]
    pub replan: bool,
    /// Drive the first plan blind even in a world with movers.
    #[arg(long)]
    pub no_replan: bool,
    /// Let the policy drive cell by cell (as `drive --closed-loop`): at every cell the rover
    /// reaches, the policy picks the way on from where the rover really is.
    #[arg(long, conflicts_with = "replan")]
    pub closed_loop: bool,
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
    /// Print the report (docs/report.md) as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `rover-sim train`: on one world, or on a set of worlds (`--world gen:mixed:0..2000`, or
/// several names comma-separated), where each episode draws a world and the policy learns an
/// input that plans on worlds it never saw.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// World file (RON). A path that exists is the file read; a bare name with no such file
    /// (e.g. `complex.ron`) is a bundled world (`rover-sim worlds`); `gen:KIND:S` is a
    /// generated world and `gen:KIND:A..B` the set of seeds A to B-1 (`rover-sim gen`).
    /// Several, comma-separated, make a set.
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// On a world set: the share of episodes that start and end at random free cells of the
    /// drawn world instead of its own start and goal [default: 0.5].
    #[arg(long, value_name = "SHARE")]
    pub random_endpoints: Option<f32>,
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
    /// Print the report (docs/report.md) as one JSON object on stdout.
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
    /// Worlds: files (RON) or bundled names (as for `run --world`), space or comma separated.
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
    /// The held-out benchmark: train each planner and seed once on the world set of
    /// `--world` (e.g. `gen:mixed:0..2000`) and judge it on this test set of worlds it never
    /// saw (e.g. `gen:maze:1000000..1000200`, or `simple,complex`); repeat for more test sets.
    /// Writes held-out.json, held-out.md and scores.csv.
    #[arg(long = "test", value_name = "SET")]
    pub tests: Vec<String>,
    /// Held-out benchmark: the share of training episodes with a random start and goal
    /// [default: 0.5].
    #[arg(long, value_name = "SHARE")]
    pub random_endpoints: Option<f32>,
    /// Held-out benchmark: greedy paths driven in rapier2d per test set and run (its first
    /// worlds) [default: 10].
    #[arg(long, value_name = "N")]
    pub drive_sample: Option<usize>,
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
    /// World file (RON). A path that exists is the file read; a bare name with no such file
    /// (e.g. `complex.ron`) is a bundled world (`rover-sim worlds`).
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// Policy file written by `train` (policy.safetensors).
    #[arg(long)]
    pub policy: PathBuf,
    /// Print the report with the planner part as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// In a world with movers: walk the policy's greedy path among the movers of drive seeds
    /// 1..=N on the grid (a mover's cell after k moves is where the drive of that seed has it
    /// at k x cell size / the rover's top speed), beside two baselines on the same movers (the
    /// A* path walked blind; A* replanned at every move around the movers' cells), and print,
    /// per planner, how many reached the goal and how many met a mover (with --json: every
    /// seed's run).
    #[arg(long, value_name = "N")]
    pub among_movers: Option<u64>,
}

/// `rover-sim grid`.
#[derive(Debug, Args)]
pub struct GridArgs {
    /// World file (RON). A path that exists is the file read; a bare name with no such file
    /// (e.g. `complex.ron`) is a bundled world (`rover-sim worlds`).
    #[arg(long, default_value = "complex.ron")]
    pub world: String,
    /// Print one JSON object (world, cols, rows, blocked, obstacle_ratio, shortest_path; on
    /// terrain also the fastest path and every cell's seconds per metre and ground) instead of
    /// the map.
    #[arg(long)]
    pub json: bool,
}

/// `rover-sim drive`.
#[derive(Debug, Args)]
pub struct DriveArgs {
    /// World file (RON). A path that exists is the file read; a bare name with no such file
    /// (e.g. `complex.ron`) is a bundled world (`rover-sim worlds`).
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
    /// Close the loop: scan with the lidar, stop or slow for movers ahead, and repair the plan
    /// from the rover's cell when the path ahead is blocked (A*, or the policy where its input
    /// sees the observed cells). Without it the rover drives its first plan blind.
    #[arg(long, conflicts_with = "closed_loop")]
    pub replan: bool,
    /// Let the policy (`--policy`) drive cell by cell: at every cell the rover enters, the
    /// policy picks the way on from where the rover really is and the cells it has been in,
    /// instead of the rover following its first path. For policies with a size-independent
    /// input (trained on a world set); the report counts the decisions.
    #[arg(long, requires = "policy")]
    pub closed_loop: bool,
    /// Seed of the movers' random parts (a patrol's phase, a wanderer's headings) and the
    /// lidar's noise: the same seed gives the same drive bit for bit.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the scene and the drive (movers, scans, repairs) to FILE.rrd.
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,
    /// Override a closed-loop setting, as KEY=JSON (repeatable), e.g. `--nav horizon_steps=10`
    /// (docs/dynamic-worlds.md lists them).
    #[arg(long = "nav", value_name = "KEY=JSON")]
    pub nav: Vec<String>,
    /// Print the JSON report (docs/report.md) with its `execution` part instead of the text.
    #[arg(long)]
    pub json: bool,
}

/// The planners `drive` can take a path from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DrivePlanner {
    /// The A* path on the occupancy grid: the fastest on terrain, else the shortest.
    Astar,
    /// The fewest-moves A* path, whatever the ground (the same as `astar` without terrain).
    AstarMoves,
    /// The greedy path of the policy given by `--policy`.
    Policy,
}
