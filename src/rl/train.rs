//! One whole training run on a task: environment, learner, the convergence metrics over its
//! episodes and the trained policy's greedy path. Plain data out; `report` turns it into the
//! JSON report and `rundir` into files.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::{
    EpisodeRecord, GreedyPath, Learner, LearnerConfig, TrainOutcome, average_after,
    reward_convergence, step_convergence,
};
use crate::env::GridEnv;
use crate::grid::Task;
use crate::sim::MoverDraw;

/// The convergence figures of a run's episodes (docs/metrics.md).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Convergence {
    /// First episode after which the 20-episode mean of steps stays in band; `None` if never.
    pub step_episode: Option<usize>,
    /// The same on the paper-table returns; `None` if never.
    pub reward_episode: Option<usize>,
    /// Mean paper-table return from the reward-convergence episode on.
    pub avg_reward_after: Option<f64>,
}

impl Convergence {
    /// The figures of `episodes`, in order.
    pub fn of(episodes: &[EpisodeRecord]) -> Convergence {
        let steps: Vec<f64> = episodes.iter().map(|e| e.steps as f64).collect();
        let returns: Vec<f64> = episodes.iter().map(|e| e.return_paper).collect();
        let reward_episode = reward_convergence(&returns);
        Convergence {
            step_episode: step_convergence(&steps),
            reward_episode,
            avg_reward_after: average_after(&returns, reward_episode),
        }
    }
}

/// What a training run produced: the learner's outcome, its convergence and the greedy path.
#[derive(Clone, Debug)]
pub struct Trained {
    /// Episodes, policy, counters.
    pub outcome: TrainOutcome,
    /// Convergence over the episodes.
    pub convergence: Convergence,
    /// The trained policy's greedy path on the task (among the movers of the run's seed when
    /// it trained with them).
    pub greedy: GreedyPath,
    /// [`Task::digest`] of the task it trained on.
    pub task_digest: String,
}

/// Trains `config` on `task` with `seed`; `observe` sees every episode (and the learner, for
/// Q-map snapshots) and may stop the run.
pub fn train(
    task: &Task,
    config: &LearnerConfig,
    seed: u64,
    observe: impl FnMut(&EpisodeRecord, &Learner) -> ControlFlow<()>,
) -> Trained {
    train_until(
        task,
        config,
        seed,
        Arc::new(AtomicBool::new(false)),
        observe,
    )
}

/// [`train`], stopped within one environment step once `stop` is set (the episode in
/// progress is dropped; `outcome.stopped_early` tells).
pub fn train_until(
    task: &Task,
    config: &LearnerConfig,
    seed: u64,
    stop: Arc<AtomicBool>,
    observe: impl FnMut(&EpisodeRecord, &Learner) -> ControlFlow<()>,
) -> Trained {
    let config = &config.for_task(task);
    let mut env = GridEnv::for_task(task, config.reward).with_max_steps(config.max_episode_steps);
    if config.grid_movers {
        env = env.with_task_movers(task, MoverDraw::Training(seed));
    }
    let learner = Learner::new(config.clone(), &env, seed).stop_on(stop);
    let outcome = learner.train(&mut env, observe);
    let greedy = if config.grid_movers {
        outcome.policy.greedy_among_movers(task, seed)
    } else {
        outcome.policy.greedy_on(task)
    };
    Trained {
        convergence: Convergence::of(&outcome.episodes),
        greedy,
        task_digest: task.digest(),
        outcome,
    }
}
