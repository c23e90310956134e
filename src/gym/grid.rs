//! [`GridGym`]: the paper's grid task ([`GridEnv`]) with the options a learner outside this
//! crate chooses: the encoding it observes, the reward preset, random start and goal, the step
//! cap, the movers, and a set of worlds to draw each episode's world from.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{GymEnv, GymWorld, Transition};
use crate::env::{Action, Encoding, GridEnv, MoveEvent, RewardPreset, random_endpoints};
use crate::error::GymError;
use crate::grid::Cell;
use crate::rl::SUCCESS_FACTOR;
use crate::sim::MoverDraw;

/// The most steps an episode may be capped at.
pub const MAX_STEP_CAP: u32 = 10_000_000;

/// The options of a [`GridGym`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridGymConfig {
    /// What the agent observes.
    pub encoding: Encoding,
    /// The reward of each move event.
    pub reward: RewardPreset,
    /// Share of episodes that start and end at random free cells joined by a path, instead
    /// of the world's own start and goal.
    pub random_endpoints: f32,
    /// Truncate an episode after this many steps; `None`: after
    /// [`SUCCESS_FACTOR`] times the A* moves of its endpoints, plus 20 (the world-set rule).
    pub max_steps: Option<u32>,
    /// Step the world's movers with the agent (meeting one truncates the episode).
    pub movers: bool,
}

impl Default for GridGymConfig {
    fn default() -> Self {
        Self {
            encoding: Encoding::OneHot,
            reward: RewardPreset::Steps,
            random_endpoints: 0.0,
            max_steps: None,
            movers: false,
        }
    }
}

/// What a grid step or reset reports beside the observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridInfo {
    /// The agent's cell.
    pub cell: Cell,
    /// What the last move did (`None` after a reset).
    pub event: Option<MoveEvent>,
    /// A* moves from this episode's start to its goal.
    pub astar_moves: u32,
    /// The goal was reached.
    pub is_success: bool,
    /// Steps taken this episode.
    pub steps: u32,
    /// Index of this episode's world in the set.
    pub world: usize,
    /// The goal cell.
    pub goal: Cell,
}

/// The grid task of one of a set of worlds, redrawn at each reset.
#[derive(Clone, Debug)]
pub struct GridGym {
    worlds: Arc<Vec<GymWorld>>,
    config: GridGymConfig,
    current: usize,
    env: GridEnv,
    rng: ChaCha8Rng,
    astar_moves: u32,
    dim: usize,
}

impl GridGym {
    /// An environment over `worlds` (at least one); the error names the option that does not
    /// fit them.
    pub fn new(worlds: Arc<Vec<GymWorld>>, config: GridGymConfig) -> Result<GridGym, GymError> {
        check_config(&worlds, &config)?;
        let first = &worlds[0].task;
        let (cols, rows) = first.grid_size();
        let env = GridEnv::for_task(first, config.reward);
        Ok(GridGym {
            dim: config.encoding.dim(cols, rows),
            astar_moves: first.shortest_moves() as u32,
            rng: ChaCha8Rng::seed_from_u64(0),
            current: 0,
            env,
            worlds,
            config,
        })
    }

    /// The underlying environment (its grid, agent, goal, visited cells and movers).
    pub fn env(&self) -> &GridEnv {
        &self.env
    }

    /// The world of the current episode.
    pub fn world(&self) -> &GymWorld {
        &self.worlds[self.current]
    }

    /// The options.
    pub fn config(&self) -> &GridGymConfig {
        &self.config
    }

    fn info(&self, event: Option<MoveEvent>) -> GridInfo {
        GridInfo {
            cell: self.env.agent(),
            event,
            astar_moves: self.astar_moves,
            is_success: event == Some(MoveEvent::Goal),
            steps: self.env.steps(),
            world: self.current,
            goal: self.env.goal(),
        }
    }
}

fn check_config(worlds: &[GymWorld], config: &GridGymConfig) -> Result<(), GymError> {
    let bad = |option, why: String| Err(GymError::Option { option, why });
    let Some(first) = worlds.first() else {
        return bad("world", "no world given".into());
    };
    if !(0.0..=1.0).contains(&config.random_endpoints) {
        return bad(
            "random_endpoints",
            format!("must be in [0, 1], got {}", config.random_endpoints),
        );
    }
    if let Some(cap) = config.max_steps
        && !(1..=MAX_STEP_CAP).contains(&cap)
    {
        return bad(
            "max_steps",
            format!("must be between 1 and {MAX_STEP_CAP}, got {cap}"),
        );
    }
    if let Some((field, rule)) = config.encoding.problem() {
        return bad("encoding", format!("{field} {rule}"));
    }
    let size = first.task.grid_size();
    if !config.encoding.size_independent()
        && let Some(other) = worlds.iter().find(|w| w.task.grid_size() != size)
    {
        return bad(
            "encoding",
            format!(
                "{:?} depends on the grid's size, and {} is {}x{} where {} is {}x{}; use an egocentric encoding",
                config.encoding,
                other.name,
                other.task.grid_size().0,
                other.task.grid_size().1,
                first.name,
                size.0,
                size.1
            ),
        );
    }
    if config.movers && worlds.iter().all(|w| w.task.movers_of.is_none()) {
        return bad("movers", format!("{} has no movers", first.name));
    }
    Ok(())
}

impl GymEnv for GridGym {
    type Info = GridInfo;

    fn obs_dim(&self) -> usize {
        self.dim
    }

    fn action_dim(&self) -> usize {
        1
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> GridInfo {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        let drawn = match self.worlds.len() {
            1 => 0,
            n => self.rng.random_range(0..n),
        };
        let task = &self.worlds[drawn].task;
        if drawn != self.current {
            self.current = drawn;
            self.env = GridEnv::for_task(task, self.config.reward);
        }
        let p = self.config.random_endpoints;
        let (start, goal) = if p > 0.0 && self.rng.random::<f32>() < p {
            random_endpoints(&mut self.env, &mut self.rng).unwrap_or((task.start, task.goal))
        } else {
            (task.start, task.goal)
        };
        self.env.set_endpoints(start, goal);
        if self.config.movers {
            let mover_seed = seed.unwrap_or_else(|| self.rng.random());
            self.env.set_task_movers(task, MoverDraw::Fixed(mover_seed));
        }
        self.astar_moves = self.env.goal_distance(start).unwrap_or(0);
        let cap = (self.config.max_steps).unwrap_or(SUCCESS_FACTOR as u32 * self.astar_moves + 20);
        self.env.set_max_steps(cap);
        self.env.reset(None);
        self.config.encoding.encode(&self.env, obs);
        self.info(None)
    }

    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Transition<GridInfo> {
        let step = self.env.step(Action::from_index(action[0] as usize));
        self.config.encoding.encode(&self.env, obs);
        Transition {
            reward: step.reward,
            terminated: step.terminated,
            truncated: step.truncated,
            info: self.info(Some(step.event)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gym::resolve_worlds;

    fn gym(name: &str, config: GridGymConfig) -> GridGym {
        GridGym::new(resolve_worlds(name).unwrap(), config).unwrap()
    }

    #[test]
    fn the_astar_path_earns_the_cli_environments_return() {
        let mut g = gym("simple.ron", GridGymConfig::default());
        let mut obs = vec![0.0; g.obs_dim()];
        let info = g.reset(Some(3), &mut obs);
        let task = g.world().task.clone();
        assert_eq!(info.astar_moves as usize, task.shortest_moves());
        let mut reference = GridEnv::for_task(&task, RewardPreset::Steps);
        let (mut ours, mut theirs) = (0.0, 0.0);
        for pair in task.shortest.windows(2) {
            let a = Action::between(pair[0], pair[1]).unwrap();
            let t = g.step(&[a as usize as f32], &mut obs);
            ours += t.reward;
            theirs += reference.step(a).reward;
            assert_eq!(t.info.cell, pair[1]);
        }
        assert_eq!(ours, theirs);
        assert!((ours - (1.0 - 0.05 * (task.shortest_moves() - 1) as f32)).abs() < 1e-4);
    }

    #[test]
    fn a_seed_repeats_the_episodes_of_a_set() {
        let config = GridGymConfig {
            encoding: Encoding::Egocentric {
                k: 7,
                coarse: 0,
                movers: false,
                counts: 0,
                terrain: false,
            },
            random_endpoints: 1.0,
            ..GridGymConfig::default()
        };
        let draws = |seed| {
            let mut g = gym("gen:rocks:0..4", config);
            let mut obs = vec![0.0; g.obs_dim()];
            let first = g.reset(Some(seed), &mut obs);
            let second = g.reset(None, &mut obs);
            (
                first.world,
                first.cell,
                first.goal,
                second.cell,
                second.goal,
            )
        };
        assert_eq!(draws(5), draws(5));
        assert_ne!(draws(5), draws(6));
    }

    #[test]
    fn an_encoding_that_depends_on_the_size_is_refused_on_mixed_sizes() {
        let worlds = resolve_worlds("simple.ron,complex.ron").unwrap();
        let err = GridGym::new(worlds, GridGymConfig::default()).unwrap_err();
        assert!(err.to_string().starts_with("encoding: "), "{err}");
    }

    #[test]
    fn the_step_cap_truncates() {
        let config = GridGymConfig {
            max_steps: Some(3),
            ..GridGymConfig::default()
        };
        let mut g = gym("simple.ron", config);
        let mut obs = vec![0.0; g.obs_dim()];
        g.reset(Some(0), &mut obs);
        let ends: Vec<bool> = (0..3).map(|_| g.step(&[1.0], &mut obs).truncated).collect();
        assert_eq!(ends, [false, false, true]);
    }
}
