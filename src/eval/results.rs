//! `Results`: what `results.json` holds (the sweep that was asked for, and one JSON report per
//! run, docs/report.md) and its flat view `runs.csv`. The tables and figures are drawn from these
//! same structs, so what a table says can always be recomputed from `results.json`.

use crate::input_file::{MAX_RUN_FILE_BYTES, read_regular_text};
use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::Shard;
use crate::grid::{Cell, Task};
use crate::report::{ExecutionReport, Report, TerrainSummary};
use crate::rl::TerrainGiven;
use crate::rundir::RunDir;
use crate::world::World;

/// The contents of `results.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The sweep these runs belong to (the same in every shard but for `shard`).
    pub sweep: SweepHeader,
    /// One report per run, `planner` filled, in the sweep's order (world, algorithm, seed).
    /// In a world with movers each run's path is also driven closed-loop (`execution`).
    pub runs: Vec<Report>,
    /// The A* drives of every world with movers and seed: blind and closed-loop.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub baselines: Vec<BaselineDrive>,
}

/// What was asked for: enough to check that shards belong together and to draw the maps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepHeader {
    /// Version of rover-sim that ran the sweep.
    pub version: String,
    /// The worlds, in the order given.
    pub worlds: Vec<WorldMap>,
    /// Planner names, in the order given.
    pub algos: Vec<String>,
    /// Seeds 1..=seeds were run for every world and planner.
    pub seeds: u64,
    /// The learner flags as typed (the full config of each run is in its report).
    pub flags: LearnerFlags,
    /// Which slice of the run list this output holds (`1/1` after a merge).
    pub shard: Shard,
}

/// The user's learner flags, kept so that shards of different sweeps are not merged.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LearnerFlags {
    /// `--episodes`, if given.
    pub episodes: Option<usize>,
    /// `--reward`, if given (`paper` or `shortest`).
    pub reward: Option<String>,
    /// Every `--set KEY=JSON`, in order.
    pub set: Vec<String>,
}

impl LearnerFlags {
    /// Whether a `--set KEY=...` sets `key`.
    pub fn given(&self, key: &str) -> bool {
        self.set
            .iter()
            .any(|kv| kv.split_once('=').is_some_and(|(k, _)| k.trim() == key))
    }

    /// Which of the settings fitted to terrain these flags give.
    pub fn terrain_given(&self) -> TerrainGiven {
        TerrainGiven {
            reward: self.reward.is_some() || self.given("reward"),
            stop_when_stable: self.given("stop_when_stable"),
        }
    }
}

/// A world as the figures need it: its grid, start, goal and blocked cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldMap {
    /// World name (run folders are `<name>__<algo>__<seed>`).
    pub name: String,
    /// The `--world` argument it was loaded from.
    pub source: String,
    /// Grid columns.
    pub cols: usize,
    /// Grid rows.
    pub rows: usize,
    /// Start cell, `[col, row]`.
    pub start: Cell,
    /// Goal cell, `[col, row]`.
    pub goal: Cell,
    /// A* length in moves.
    pub shortest_path: usize,
    /// One string per row, row 0 (south) first, one character per column: `#` blocked, `.` free.
    pub blocked: Vec<String>,
    /// How many movers the world has (its paths are then also driven closed-loop).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub movers: usize,
    /// The two A* paths on the ground, when the world has terrain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainSummary>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl WorldMap {
    /// The map of a loaded world; `source` is what the user typed to get it.
    pub fn new(world: &World, task: &Task, source: &str) -> WorldMap {
        let grid = &task.grid;
        let blocked = (0..grid.rows())
            .map(|row| {
                (0..grid.cols())
                    .map(|col| {
                        let cell = Cell::new(col as u16, row as u16);
                        if grid.is_blocked(cell) { '#' } else { '.' }
                    })
                    .collect()
            })
            .collect();
        WorldMap {
            name: world.name.clone(),
            source: source.to_string(),
            cols: grid.cols(),
            rows: grid.rows(),
            start: task.start,
            goal: task.goal,
            shortest_path: task.shortest_moves(),
            terrain: TerrainSummary::of(task),
            blocked,
            movers: world.movers.len(),
        }
    }

    /// Whether a cell is blocked (cells outside the map count as blocked).
    pub fn is_blocked(&self, cell: Cell) -> bool {
        self.blocked
            .get(cell.row as usize)
            .and_then(|row| row.as_bytes().get(cell.col as usize))
            .is_none_or(|c| *c == b'#')
    }

    /// Number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.blocked
            .iter()
            .map(|r| r.bytes().filter(|c| *c == b'#').count())
            .sum()
    }
}

/// One run of a sweep: which world (by position in the header), planner and seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunKey {
    /// Position of the world in [`SweepHeader::worlds`].
    pub world: usize,
    /// Position of the planner in [`SweepHeader::algos`].
    pub algo: usize,
    /// Seed, 1-based.
    pub seed: u64,
}

impl SweepHeader {
    /// Every run of the whole sweep in its canonical order: world, then planner, then seed.
    pub fn run_keys(&self) -> Vec<RunKey> {
        let mut keys = Vec::new();
        for world in 0..self.worlds.len() {
            for algo in 0..self.algos.len() {
                for seed in 1..=self.seeds {
                    keys.push(RunKey { world, algo, seed });
                }
            }
        }
        keys
    }

    /// The runs of this header's shard, in canonical order.
    pub fn shard_keys(&self) -> Vec<RunKey> {
        let shard = self.shard;
        self.run_keys()
            .into_iter()
            .enumerate()
            .filter(|(i, _)| shard.contains(*i))
            .map(|(_, k)| k)
            .collect()
    }

    /// The folder name of a run: `<world>__<algo>__<seed>`.
    pub fn run_dir_name(&self, key: RunKey) -> String {
        RunDir::name(
            &self.worlds[key.world].name,
            &self.algos[key.algo],
            key.seed,
        )
    }

    /// Which run a report is, if it belongs to this sweep.
    pub fn key_of(&self, report: &Report) -> Option<RunKey> {
        let planner = report.planner.as_ref()?;
        let world = self.worlds.iter().position(|w| w.name == report.world)?;
        let algo = self.algos.iter().position(|a| *a == planner.algo)?;
        (1..=self.seeds).contains(&planner.seed).then_some(RunKey {
            world,
            algo,
            seed: planner.seed,
        })
    }
}

impl Results {
    /// Reads `DIR/results.json`.
    pub fn load(dir: &Path) -> Result<Results> {
        let path = dir.join("results.json");
        let text = read_regular_text(&path, MAX_RUN_FILE_BYTES).with_context(|| {
            format!(
                "{}: cannot read results.json (not an eval output folder?)",
                dir.display()
            )
        })?;
        let results: Results = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a results file", path.display()))?;
        // A hand-edited shard would otherwise slice the run list wrongly (or divide by zero).
        let shard = results.sweep.shard;
        Shard::new(shard.index, shard.count)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        // Names become folder names (merge copies run folders by them): none may leave `dir`.
        let worlds = results
            .sweep
            .worlds
            .iter()
            .map(|w| ("world", w.name.as_str()));
        let algos = results.sweep.algos.iter().map(|a| ("planner", a.as_str()));
        let runs = results.runs.iter().flat_map(|r| {
            [("world", r.world.as_str())]
                .into_iter()
                .chain(r.planner.iter().map(|p| ("planner", p.algo.as_str())))
        });
        for (what, name) in worlds.chain(algos).chain(runs) {
            RunDir::check_component(what, name).with_context(|| path.display().to_string())?;
        }
        Ok(results)
    }

    /// The run folder name of each report, in order.
    pub fn run_dir_names(&self) -> Vec<String> {
        self.runs
            .iter()
            .map(|r| {
                let (algo, seed) = r
                    .planner
                    .as_ref()
                    .map_or(("", 0), |p| (p.algo.as_str(), p.seed));
                RunDir::name(&r.world, algo, seed)
            })
            .collect()
    }

    /// The JSON text of `results.json`.
    pub fn to_json(&self) -> Result<String> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// The reports of one world and planner, in seed order.
    pub fn runs_of<'a>(
        &'a self,
        world: &'a str,
        algo: &'a str,
    ) -> impl Iterator<Item = &'a Report> {
        self.runs.iter().filter(move |r| is_run_of(r, world, algo))
    }

    /// Positions in `runs` of one world and planner's reports, in seed order (to pair them
    /// with what was read from their run folders, such as curves).
    pub fn run_indices_of(&self, world: &str, algo: &str) -> Vec<usize> {
        (0..self.runs.len())
            .filter(|&i| is_run_of(&self.runs[i], world, algo))
            .collect()
    }

    /// `runs.csv`: one row per run with the figures of the tables. Numbers are written exactly
    /// as in `results.json` (shortest round-trip form); null is an empty field.
    pub fn runs_csv(&self) -> String {
        let mut csv = String::from(
            "world,algo,seed,episodes,shortest_path,path_length,reached_goal,optimal,\
             step_convergence_episode,reward_convergence_episode,avg_reward_after_convergence,\
             train_seconds\n",
        );
        let opt = |v: Option<String>| v.unwrap_or_default();
        for run in &self.runs {
            let Some(p) = &run.planner else { continue };
            csv.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{}\n",
                run.world,
                p.algo,
                p.seed,
                p.episodes,
                run.shortest_path,
                p.path_length,
                p.reached_goal,
                p.optimal,
                opt(p.step_convergence_episode.map(|e| e.to_string())),
                opt(p.reward_convergence_episode.map(|e| e.to_string())),
                opt(p.avg_reward_after_convergence.map(|r| r.to_string())),
                p.train_seconds
            ));
        }
        csv
    }
}

fn is_run_of(report: &Report, world: &str, algo: &str) -> bool {
    report.world == world && report.planner.as_ref().is_some_and(|p| p.algo == algo)
}

/// One A* drive of a world with movers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaselineDrive {
    /// World name.
    pub world: String,
    /// `astar-blind` or `astar-replan`.
    pub planner: String,
    /// The seed (movers' phases and headings, lidar noise).
    pub seed: u64,
    /// The drive.
    pub execution: ExecutionReport,
}
