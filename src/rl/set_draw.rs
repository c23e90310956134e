//! How a run on a set of worlds draws its episodes: the share with random endpoints, the
//! step cap, one environment per world, the seeded stream of draws and the episode loop.
//! Shared by the learners that train on sets (the MLP's and the whole-map planner's), so
//! that both draw the same episodes from the same seed.

use std::ops::ControlFlow;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::rollout::SUCCESS_FACTOR;
use crate::env::{GridEnv, RewardPreset, random_endpoints};
use crate::error::SettingError;
use crate::grid::Task;

/// How each training episode is drawn from the set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SetDraw {
    /// Share of episodes that start and end at random free cells of the drawn world (joined
    /// by a path) instead of its own start and goal: many more tasks per world.
    pub random_endpoints: f32,
    /// An episode is cut off after this many times the A* moves of its endpoints, plus 20.
    pub step_cap_factor: u32,
}

impl Default for SetDraw {
    fn default() -> Self {
        Self {
            random_endpoints: SetDraw::RANDOM_ENDPOINTS,
            step_cap_factor: SUCCESS_FACTOR as u32,
        }
    }
}

impl SetDraw {
    /// The default share of episodes with random endpoints.
    pub const RANDOM_ENDPOINTS: f32 = 0.5;

    /// Checks the values; the error names the bad one.
    pub fn validate(&self) -> Result<(), SettingError> {
        if !(0.0..=1.0).contains(&self.random_endpoints) {
            let got = self.random_endpoints;
            return Err(SettingError::out_of_range(
                "--random-endpoints",
                "in [0, 1]",
                got,
            ));
        }
        if !(1..=1000).contains(&self.step_cap_factor) {
            let (setting, got) = ("the step cap factor", self.step_cap_factor);
            return Err(SettingError::out_of_range(
                setting,
                "between 1 and 1000",
                got,
            ));
        }
        Ok(())
    }
}

/// One environment per task of a set, with the `reward` preset.
pub(crate) fn set_envs(tasks: &[Task], reward: RewardPreset) -> Vec<GridEnv> {
    tasks
        .iter()
        .map(|task| GridEnv::for_task(task, reward))
        .collect()
}

/// The stream a run on a set draws its episodes from, its own so that the learner's draws
/// are those of a one-world run.
fn set_draws(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_5E75_F03A_1100)
}

/// Draws the next episode's world from `envs` (one per task of `tasks`) and sets its
/// endpoints (the task's, or random ones for a share `draw.random_endpoints`) and its step
/// cap; returns the world's index.
fn draw_episode(
    envs: &mut [GridEnv],
    tasks: &[Task],
    draw: SetDraw,
    rng: &mut ChaCha8Rng,
) -> usize {
    let i = rng.random_range(0..envs.len());
    let (env, task) = (&mut envs[i], &tasks[i]);
    let (start, goal) = if rng.random::<f32>() < draw.random_endpoints {
        random_endpoints(env, rng).unwrap_or((task.start, task.goal))
    } else {
        (task.start, task.goal)
    };
    env.set_endpoints(start, goal);
    let moves = env.goal_distance(start).unwrap_or(0);
    env.set_max_steps(draw.step_cap_factor * moves + 20);
    i
}

/// Runs up to `episodes` episodes on the set of `tasks` (one environment each in `envs`): each
/// draws its world and endpoints from the seeded stream of `seed`, then `run(env, world,
/// episode)` runs it and returns its record, or `None` when the run was stopped; `observe`
/// sees every record and may stop the run. Returns the records and whether the run stopped
/// early.
pub(crate) fn run_set_episodes<R>(
    envs: &mut [GridEnv],
    tasks: &[Task],
    episodes: usize,
    draw: SetDraw,
    seed: u64,
    mut run: impl FnMut(&mut GridEnv, usize, usize) -> Option<R>,
    mut observe: impl FnMut(&R) -> ControlFlow<()>,
) -> (Vec<R>, bool) {
    let mut rng = set_draws(seed);
    let mut records = Vec::with_capacity(episodes);
    for episode in 0..episodes {
        let world = draw_episode(envs, tasks, draw, &mut rng);
        let Some(record) = run(&mut envs[world], world, episode) else {
            return (records, true);
        };
        let flow = observe(&record);
        records.push(record);
        if flow.is_break() {
            return (records, true);
        }
    }
    (records, false)
}
