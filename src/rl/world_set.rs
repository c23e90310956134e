//! Training on a set of worlds and judging a policy on worlds it never saw. Each episode
//! draws one world of the set (and, for a share of episodes, a random start and goal on it)
//! from a seeded stream; the learner is the same one every planner uses. Scoring rolls the
//! greedy policy out on each task from its own start: a success reaches the goal within
//! [`SUCCESS_FACTOR`](super::rollout::SUCCESS_FACTOR) times the A* length (the one rollout rule, [`super::rollout::rollout_cap`]).
//! The `whole-map` encoding trains the whole-map planner's network ([`super::vprop`]) instead
//! of an MLP; its policy is scored the same way.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::set_draw::{SetDraw, run_set_episodes, set_envs};
use super::vprop::train_whole_map;
use super::{EpisodeRecord, Learner, LearnerConfig, Policy, TrainOutcome};
use crate::env::{Encoding, GridEnv};
use crate::grid::{Cell, Task};

/// Trains `config` on `tasks` (every encoding must be size-independent or the grids equal)
/// for `config.episodes` episodes; `observe` sees every episode and may stop the run. The
/// `whole-map` encoding trains the whole-map planner (every grid at most 64 x 64 cells).
pub fn train_on_set(
    tasks: &[Task],
    config: &LearnerConfig,
    draw: SetDraw,
    seed: u64,
    stop: Arc<AtomicBool>,
    observe: impl FnMut(&EpisodeRecord) -> ControlFlow<()>,
) -> TrainOutcome {
    if config.encoding == Encoding::WholeMap {
        let outcome = train_whole_map(tasks, config, draw, seed, stop, observe);
        return TrainOutcome {
            episodes: outcome.episodes,
            policy: Policy::whole_map(config.clone(), outcome.net),
            train_seconds: outcome.train_seconds,
            env_steps: outcome.env_steps,
            gradient_steps: outcome.gradient_steps,
            stopped_early: outcome.stopped_early,
            settled_after: None,
            kept_from: None,
        };
    }
    let mut envs = set_envs(tasks, config.reward);
    let mut learner = Learner::new(config.clone(), &envs[0], seed).stop_on(stop);
    let started = std::time::Instant::now();
    let (records, stopped_early) = run_set_episodes(
        &mut envs,
        tasks,
        config.episodes,
        draw,
        seed,
        |env, _, episode| {
            let record = learner.run_episode(env, episode);
            (!learner.was_stopped()).then_some(record)
        },
        observe,
    );
    learner.outcome(records, started.elapsed().as_secs_f64(), stopped_early)
}

/// How a greedy policy did on one task.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskScore {
    /// Moves of the A* path.
    pub shortest: usize,
    /// Moves of the greedy path when it succeeded.
    pub moves: Option<usize>,
}

impl TaskScore {
    /// The score of a rollout `path` (from [`greedy_rollout`]) on `task`.
    pub fn of(task: &Task, path: &[Cell]) -> TaskScore {
        TaskScore {
            shortest: task.shortest_moves(),
            moves: (path.last() == Some(&task.goal)).then(|| path.len() - 1),
        }
    }

    /// Path length over A* length, for a success.
    pub fn ratio(&self) -> Option<f64> {
        self.moves.map(|m| m as f64 / self.shortest.max(1) as f64)
    }
}

/// The greedy rollout of `policy` on `task` from its start, cut by
/// [`rollout_cap`](super::rollout::rollout_cap): the cells visited.
pub fn greedy_rollout(policy: &Policy, task: &Task) -> Vec<Cell> {
    let mut env = GridEnv::for_task(task, policy.config().reward);
    policy.greedy_path(&mut env)
}

/// The score of `policy` on `task`.
pub fn score(policy: &Policy, task: &Task) -> TaskScore {
    TaskScore::of(task, &greedy_rollout(policy, task))
}

/// Success share, mean and worst length ratio over the successes, of a set of scores.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SetSummary {
    /// Tasks scored.
    pub tasks: usize,
    /// Tasks where the greedy path reached the goal within the cap.
    pub successes: usize,
    /// successes / tasks.
    pub success_rate: f64,
    /// Mean of path / A* moves over the successes.
    pub mean_ratio: Option<f64>,
    /// Largest path / A* moves over the successes.
    pub worst_ratio: Option<f64>,
    /// Successes with exactly the A* length.
    pub optimal: usize,
}

impl SetSummary {
    /// The summary of `scores`.
    pub fn of(scores: &[TaskScore]) -> SetSummary {
        let ratios: Vec<f64> = scores.iter().filter_map(TaskScore::ratio).collect();
        let successes = ratios.len();
        SetSummary {
            tasks: scores.len(),
            successes,
            success_rate: successes as f64 / scores.len().max(1) as f64,
            mean_ratio: (successes > 0).then(|| ratios.iter().sum::<f64>() / successes as f64),
            worst_ratio: ratios.iter().copied().reduce(f64::max),
            optimal: scores
                .iter()
                .filter(|s| s.moves == Some(s.shortest))
                .count(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{GenKind, GenOptions, generate};
    use crate::rl::Algo;

    fn tiny_tasks(kind: GenKind, seeds: std::ops::Range<u64>) -> Vec<Task> {
        let options = GenOptions {
            size: (10.0, 10.0),
            cells: (10, 10),
            ..GenOptions::default()
        };
        seeds
            .map(|s| Task::new(&generate(kind, s, &options).unwrap().world).unwrap())
            .collect()
    }

    /// A small run on 40 tiny generated worlds plans on 30 it never saw (the test range),
    /// far better than the same network untrained: what the benchmark measures, in small.
    #[test]
    fn a_policy_trained_on_tiny_worlds_reaches_goals_on_unseen_ones() {
        let train = tiny_tasks(GenKind::Rocks, 0..40);
        let test = tiny_tasks(GenKind::Rocks, 1_000_000..1_000_030);
        let config = LearnerConfig {
            episodes: 1_500,
            hidden: vec![64, 64],
            train_frequency: 8,
            ..Algo::Ddqn.config().for_world_set()
        };
        let stop = Arc::new(AtomicBool::new(false));
        let score_of = |episodes: usize| {
            let config = LearnerConfig {
                episodes,
                ..config.clone()
            };
            let outcome =
                train_on_set(&train, &config, SetDraw::default(), 3, stop.clone(), |_| {
                    ControlFlow::Continue(())
                });
            let scores: Vec<TaskScore> = test.iter().map(|t| score(&outcome.policy, t)).collect();
            SetSummary::of(&scores)
        };
        let untrained = score_of(1);
        let trained = score_of(config.episodes);
        eprintln!("untrained {untrained:?}\ntrained {trained:?}");
        assert!(trained.success_rate >= 0.8, "{trained:?}");
        assert!(
            trained.success_rate >= untrained.success_rate + 0.3,
            "{untrained:?}"
        );
        assert!(trained.mean_ratio.is_some_and(|r| r < 2.2), "{trained:?}");
    }

    #[test]
    fn set_draws_are_checked() {
        assert!(SetDraw::default().validate().is_ok());
        let bad = SetDraw {
            random_endpoints: 1.5,
            ..SetDraw::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("--random-endpoints")
        );
    }
}
