//! The JSON report (docs/report.md): one object per command on stdout with `--json`, and the
//! record each evaluation run leaves in `results.json`. Keys may be added, never re-meant.
//! Each part has one constructor; [`Verdict`] is the one wording of how a path did.

use serde::{Deserialize, Serialize};

use crate::grid::{Cell, Task};
use crate::rl::{Convergence, GreedyPath, Policy, Trained};
use crate::sim::Trajectory;

/// The whole report. `grid --json` prints the first six keys only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// World name.
    pub world: String,
    /// Grid columns.
    pub cols: usize,
    /// Grid rows.
    pub rows: usize,
    /// Blocked cells.
    pub blocked: usize,
    /// Blocked over all cells.
    pub obstacle_ratio: f64,
    /// A* shortest path length in moves.
    pub shortest_path: usize,
    /// The ground's view of the task, when the world has terrain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainSummary>,
    /// The planner's training and path, when one ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerReport>,
    /// The physics execution, when the path was driven.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub execution: Option<ExecutionReport>,
    /// The .rrd file written, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rrd: Option<String>,
}

/// The two A* paths of a world with terrain: the fewest moves and the fastest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TerrainSummary {
    /// Seconds the fewest-moves A* path takes on the ground (from the cell costs).
    pub shortest_path_seconds: f64,
    /// Moves of the cost-aware A* path.
    pub fastest_path: usize,
    /// Its seconds: the optimum on terrain.
    pub fastest_path_seconds: f64,
}

impl TerrainSummary {
    /// The summary of `task`'s terrain (`None`: it has none).
    pub fn of(task: &Task) -> Option<TerrainSummary> {
        let plan = task.terrain.as_ref()?;
        Some(TerrainSummary {
            shortest_path_seconds: task.path_seconds(&task.shortest)?,
            fastest_path: plan.fastest.len() - 1,
            fastest_path_seconds: plan.seconds,
        })
    }
}

/// What training a planner produced (docs/metrics.md, docs/report.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerReport {
    /// Algorithm name (`iddqn`, `ddqn`, ... or `astar`).
    pub algo: String,
    /// The run's seed.
    pub seed: u64,
    /// Episodes trained.
    pub episodes: usize,
    /// First episode after which the 20-episode mean of steps stays in band; null if never.
    pub step_convergence_episode: Option<usize>,
    /// The same on returns (paper rewards); null if never.
    pub reward_convergence_episode: Option<usize>,
    /// Mean paper return from the reward-convergence episode on; null if never converged.
    pub avg_reward_after_convergence: Option<f64>,
    /// Greedy cell path from the start, `[col, row]` each.
    pub path: Vec<Cell>,
    /// Moves in `path`.
    pub path_length: usize,
    /// Whether the greedy path reaches the goal.
    pub reached_goal: bool,
    /// Reached the goal in exactly the A* length (on terrain: as fast as the cost-aware A*).
    pub optimal: bool,
    /// Seconds `path` takes on the world's ground, from the cell costs (terrain only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_seconds: Option<f64>,
    /// Wall time of training in seconds.
    pub train_seconds: f64,
    /// The full learner configuration.
    pub config: serde_json::Value,
    /// Fingerprint of the grid task trained on (grid size, blocked cells, start, goal), for
    /// trained planners.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_digest: Option<String>,
    /// Fingerprint of the trained policy (its config, weights and biases), for trained
    /// planners: `eval --resume` and `eval merge` keep a run folder only when its policy file
    /// has it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy_digest: Option<String>,
}

/// What driving the path in the physics world produced (docs/report.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExecutionReport {
    /// Ended within the goal tolerance.
    pub reached: bool,
    /// Distinct contacts between the rover and an obstacle or wall.
    pub collisions: usize,
    /// Simulated seconds.
    pub sim_seconds: f64,
    /// Distance driven in metres.
    pub distance_m: f64,
    /// Largest distance from the waypoint polyline, metres.
    pub max_cross_track_m: f64,
    /// Root mean square cross-track error, metres.
    pub rms_cross_track_m: f64,
    /// Wall time of the simulation in seconds.
    pub wall_seconds: f64,
    /// `reached`, `collided` or `timeout`.
    pub outcome: String,
    /// Distinct contacts between the rover and a mover, whoever moved into whom.
    #[serde(default)]
    pub mover_collisions: usize,
    /// Repairs of the plan that changed it while driving (0 for a blind drive).
    #[serde(default)]
    pub replans: usize,
    /// Closest distance between the rover's footprint and a mover's, metres; null without
    /// movers.
    #[serde(default)]
    pub min_mover_clearance_m: Option<f64>,
    /// Simulated seconds the closed loop held the rover stopped.
    #[serde(default)]
    pub stopped_seconds: f64,
    /// Repairs per planner (`astar`, or a policy's algorithm).
    #[serde(default)]
    pub planner_repairs: std::collections::BTreeMap<String, usize>,
    /// The settings the drive ran with (waypoints, controller gains, physics constants).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<serde_json::Value>,
}

/// How a planner's path compares with the A* optimum: the one wording every output uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Reaches the goal in the A* length.
    Optimal,
    /// Reaches the goal on a longer path.
    ReachesGoal,
    /// Ends elsewhere.
    MissesGoal,
}

impl Verdict {
    /// The verdict of a path that does (not) reach the goal and is (not) optimal.
    pub fn of(reached_goal: bool, optimal: bool) -> Verdict {
        match (reached_goal, optimal) {
            (true, true) => Verdict::Optimal,
            (true, false) => Verdict::ReachesGoal,
            (false, _) => Verdict::MissesGoal,
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Optimal => "optimal",
            Verdict::ReachesGoal => "reaches the goal",
            Verdict::MissesGoal => "does not reach the goal",
        })
    }
}

impl Report {
    /// The grid part of the report (the first six keys) of a world's task.
    pub fn new(world: &str, task: &Task) -> Report {
        Report {
            world: world.to_string(),
            cols: task.grid.cols(),
            rows: task.grid.rows(),
            blocked: task.grid.blocked_count(),
            obstacle_ratio: task.grid.obstacle_ratio(),
            shortest_path: task.shortest_moves(),
            terrain: TerrainSummary::of(task),
            planner: None,
            execution: None,
            rrd: None,
        }
    }
}

impl PlannerReport {
    /// The report of a planner: what it is (`algo`, `config`), how it trained (`episodes`,
    /// `convergence`, `train_seconds`) and the path it plans.
    pub fn new(
        algo: &str,
        seed: u64,
        episodes: usize,
        convergence: Convergence,
        path: &GreedyPath,
        train_seconds: f64,
        config: serde_json::Value,
    ) -> PlannerReport {
        PlannerReport {
            algo: algo.to_string(),
            seed,
            episodes,
            step_convergence_episode: convergence.step_episode,
            reward_convergence_episode: convergence.reward_episode,
            avg_reward_after_convergence: convergence.avg_reward_after,
            path_length: path.moves(),
            path: path.cells.clone(),
            reached_goal: path.reached_goal,
            optimal: path.optimal,
            path_seconds: path.seconds,
            train_seconds,
            config,
            task_digest: None,
            policy_digest: None,
        }
    }

    /// The report of a finished training run.
    pub fn trained(run: &Trained, seed: u64) -> serde_json::Result<PlannerReport> {
        let config = run.outcome.policy.config();
        Ok(PlannerReport {
            task_digest: Some(run.task_digest.clone()),
            policy_digest: Some(run.outcome.policy.digest()),
            ..PlannerReport::new(
                &config.algo,
                seed,
                run.outcome.episodes.len(),
                run.convergence,
                &run.greedy,
                run.outcome.train_seconds,
                serde_json::to_value(config)?,
            )
        })
    }

    /// The report of a saved policy's path (no training here: no convergence figures).
    pub fn loaded(
        policy: &Policy,
        path: &GreedyPath,
        seed: u64,
        plan_seconds: f64,
    ) -> serde_json::Result<PlannerReport> {
        Ok(PlannerReport::new(
            &policy.config().algo,
            seed,
            policy.config().episodes,
            Convergence::default(),
            path,
            plan_seconds,
            serde_json::to_value(policy.config())?,
        ))
    }

    /// The report of an A* path (`algo`: `astar` for the task's optimum, `astar-moves` for the
    /// fewest moves on terrain; no hyperparameters).
    pub fn astar(algo: &str, path: &GreedyPath, plan_seconds: f64) -> PlannerReport {
        PlannerReport::new(
            algo,
            0,
            0,
            Convergence::default(),
            path,
            plan_seconds,
            serde_json::json!({}),
        )
    }

    /// How the path compares with the optimum.
    pub fn verdict(&self) -> Verdict {
        Verdict::of(self.reached_goal, self.optimal)
    }
}

impl ExecutionReport {
    /// The repairs per planner as words, ` (3 by astar, 1 by escape)`, or nothing when there
    /// were none.
    pub fn repairs_by_planner(&self) -> String {
        let by: Vec<String> = self
            .planner_repairs
            .iter()
            .map(|(planner, n)| format!("{n} by {planner}"))
            .collect();
        if by.is_empty() {
            String::new()
        } else {
            format!(" ({})", by.join(", "))
        }
    }

    /// The execution part of a drive; `config` holds the settings it ran with.
    pub fn new(trajectory: &Trajectory, config: Option<serde_json::Value>) -> ExecutionReport {
        ExecutionReport {
            reached: trajectory.reached(),
            collisions: trajectory.collisions(),
            sim_seconds: trajectory.sim_seconds(),
            distance_m: trajectory.distance_m(),
            max_cross_track_m: trajectory.max_cross_track_m(),
            rms_cross_track_m: trajectory.rms_cross_track_m(),
            wall_seconds: trajectory.wall_seconds,
            outcome: trajectory.outcome.as_str().to_string(),
            mover_collisions: trajectory.mover_collisions(),
            replans: trajectory.perception.replans.len(),
            min_mover_clearance_m: trajectory.min_mover_clearance_m.map(f64::from),
            stopped_seconds: trajectory.perception.stopped_seconds,
            planner_repairs: trajectory.perception.replans.iter().fold(
                std::collections::BTreeMap::new(),
                |mut counts, r| {
                    *counts.entry(r.planner.clone()).or_insert(0) += 1;
                    counts
                },
            ),
            config,
        }
    }
}

/// A value as JSON, going through text so that f32 settings read as written (0.02) rather
/// than widened to f64 (0.019999999552965164).
pub fn json_as_written<T: Serialize>(value: &T) -> serde_json::Result<serde_json::Value> {
    serde_json::from_str(&serde_json::to_string(value)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_verdict_wording_follows_reach_and_optimality() {
        assert_eq!(Verdict::of(true, true).to_string(), "optimal");
        assert_eq!(Verdict::of(true, false).to_string(), "reaches the goal");
        assert_eq!(
            Verdict::of(false, false).to_string(),
            "does not reach the goal"
        );
        // A path that misses the goal is never optimal, whatever the flag says.
        assert_eq!(Verdict::of(false, true), Verdict::MissesGoal);
    }

    #[test]
    fn json_as_written_keeps_f32_settings_short() {
        let value = json_as_written(&0.02f32).unwrap();
        assert_eq!(value.to_string(), "0.02");
    }
}
