//! Every hyperparameter of the learner, each with its default and why, plus the composable
//! parts (target rule, replay, n-step, loss, action mask) that the eight presets choose.
//! The whole config is saved beside every run and embedded in every report.

use serde::{Deserialize, Serialize};

use crate::env::{Encoding, RewardPreset};
pub use crate::error::ConfigError;
use crate::grid::Task;

/// How the bootstrap action is chosen and valued.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TargetRule {
    /// DQN: max over the target network.
    Max,
    /// Double DQN: the online network picks a', the target network values it.
    Double,
}

/// Which replay memory the learner samples from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum ReplayKind {
    /// Uniform over the buffer.
    Uniform,
    /// Module A: sum-tree prioritized replay.
    Prioritized {
        /// Priority exponent alpha of P = p^alpha / sum.
        alpha: f32,
        /// Initial importance-sampling exponent, annealed linearly to 1 over training.
        beta0: f32,
        /// Priority floor mu in p = |d| + mu.
        mu: f32,
        /// Which error d sets a sampled transition's new priority (left out of a saved
        /// config when it is `loss`, so configs written before the field read back the same).
        #[serde(default, skip_serializing_if = "PriorityError::is_loss")]
        priority: PriorityError,
    },
    /// ECMS-DDQN's two pools (near-obstacle transitions, and all).
    TwoPool,
}

/// Which error sets the priorities of prioritized replay. The presets use `Td` (one-world
/// runs; world sets keep `Loss`, [`LearnerConfig::for_world_set`]). With Module B the two
/// differ: the second-order error keeps a share (1 - alpha)(TQ2 - TQ1) of the change between
/// the two target networks even where Q(s, a) has reached its target, while the TD error goes
/// to zero there. IDDQN on the tuning worlds (docs/tuning.md, fifth round, seeds 1-3): 45 of
/// 48 runs optimal and 48 reached with `Td`, 43 and 46 with `Loss`; on the four long tuning
/// worlds 8 of 12 optimal against 7.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PriorityError {
    /// The error the loss squares (with Module B, the second-order error). What a config
    /// that does not name one means, as every config before the field had.
    #[default]
    Loss,
    /// The one-step TD error TQ2 - Q(s, a) against the target network, whatever the loss.
    Td,
}

impl PriorityError {
    fn is_loss(&self) -> bool {
        *self == PriorityError::Loss
    }
}

/// The error the loss squares.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum LossKind {
    /// One-step (or n-step) TD error y - Q(s, a).
    Td,
    /// Module B: e = (1 - alpha)(TQ2 - TQ1) + sign * alpha (TQ1 - BQ2) (docs/planners.md;
    /// the paper's formula has sign = -1).
    SecondOrderTd {
        /// Weight alpha between the second-order term and the plain TD term.
        alpha: f32,
        /// Sign of the alpha term: -1 is the paper's formula, +1 the momentum reading. Default
        /// +1: with -1 the target extrapolates away from the newer target network and
        /// training diverged on simple (losses above 20, goal never reached; README).
        sign: f32,
    },
}

/// Which actions the epsilon-greedy policy may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionMask {
    /// Every action.
    None,
    /// TLS-DQN: no moves into cells visited this episode, in the greedy and the random
    /// branch; when all four are tabu, the unmasked greedy action.
    Tabu,
}

/// The learner's configuration. Defaults were chosen by the measurements in the README's
/// "Choosing the defaults" section; each field says what it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnerConfig {
    /// Preset name this config came from (informational).
    pub algo: String,
    /// Target rule for the bootstrap action.
    pub target: TargetRule,
    /// Replay memory.
    pub replay: ReplayKind,
    /// Steps per return (1 = one-step TD; MS-DDQN uses 3).
    pub n_step: usize,
    /// The error that the loss squares.
    pub loss: LossKind,
    /// Action mask of the behaviour policy.
    pub mask: ActionMask,
    /// Network input. Default one-hot of the cell; adding neighbour flags (`one-hot-neighbours`) made our paths 2-40 moves longer.
    pub encoding: Encoding,
    /// Hidden layer widths of the Q-network. Default one layer of 128: on complex, 128 found
    /// the optimum in 9 of 10 seeds against 8 of 10 for 64.
    pub hidden: Vec<usize>,
    /// Scale of the output layer's initial weights. Near-zero initial Q-values make every
    /// untried move look better than a tried one under step costs: systematic exploration.
    pub output_init_scale: f32,
    /// Reward preset the agent learns from (the tables also record paper returns). Default
    /// `steps`: under `paper` a longer path scores more (see the README); under `shortest`
    /// the revisit penalty depends on the episode's history, which a one-hot input does not
    /// show, and the learned Q-values came out biased by the exploration's revisits (-1.6 to
    /// -2.0 where the true value is -0.89, on mixed-a), enough to turn the greedy path off
    /// the shortest one. On the 16 tuning worlds (docs/tuning.md, third round) `steps` with
    /// `exploring_starts` 1 and `max_episode_steps` 1000 planned the optimum in 91 of 96
    /// runs, against 79 of 96 with `shortest` and neither. An input that shows the visited
    /// cells trains on `shortest` instead ([`LearnerConfig::for_encoding`]; the command line
    /// applies it unless `reward` is given).
    pub reward: RewardPreset,
    /// Training episodes: the budget's ceiling. Default 0: from the task, by
    /// [`LearnerConfig::budget`] (625 on `complex`, where IDDQN's episodes settle after 180-340).
    pub episodes: usize,
    /// Stop right after a greedy evaluation once exploration has ended (epsilon at its end
    /// value) and this many evaluations in a row reached the goal with the same number of
    /// moves (0: run every episode of the budget). Default 8 (200 episodes at `eval_every`
    /// 25): with `keep_best`, on the tuning worlds (docs/tuning.md) all 96 runs planned the
    /// same path with it as without it, in 29% fewer episodes; 4 stopped 4 runs before they
    /// found a shorter path.
    pub stop_when_stable: usize,
    /// Extra truncation after this many steps per episode (0: only the paper's reward floor).
    /// Default 1000: under `steps` a wandering episode reaches the reward floor only after
    /// 10 steps per cell (9,000 on a 30 x 30 grid); measured together with `reward` above.
    /// On a task it is raised to [`EPISODE_STEPS_PER_MOVE`] times the A* length where that is
    /// longer (paths over 250 moves at the default), so that an episode from the start can
    /// always reach the goal; no bundled, tuning or report world needs it (at most 177 moves).
    pub max_episode_steps: u32,
    /// Discount factor. Default 0: from the task, by [`LearnerConfig::discount`]: 0.95 up
    /// to a 58-move A* path (so `simple` and `complex` train as before; with 0.99 everywhere
    /// training settled later and one seed in five per world collapsed into a loop), and
    /// exp(-3 / L) beyond it (0.974 at 114 moves, 0.983 at 177). On the four long tuning
    /// worlds (114-177 moves) 0.95 gave IDDQN 0 of 12 optimal runs and this rule 7 of 12
    /// (DDQN 9 of 12; docs/tuning.md).
    pub gamma: f32,
    /// Adam step size at the first episode. Default 3e-3: with 1e-3 the complex world
    /// was solved in 3 of 4 seeds, with 3e-3 in 4 of 4.
    pub learning_rate: f32,
    /// Adam step size at the last episode (linear in between), so late updates cannot
    /// undo a converged policy.
    pub learning_rate_end: f32,
    /// Gradient clipping by global L2 norm.
    pub max_grad_norm: f32,
    /// Replay capacity in transitions.
    pub buffer_size: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Environment steps collected before the first gradient step.
    pub learning_starts: usize,
    /// Environment steps per gradient step.
    pub train_frequency: usize,
    /// Gradient steps between target syncs (theta2 <- theta1 <- theta). Default 500: 200
    /// collapsed more often, 1000 found the optimum in 2 of 5 seeds on complex.
    pub target_period: usize,
    /// Initial exploration rate.
    pub epsilon_start: f32,
    /// Final exploration rate. Default 0.05: on the tuning worlds (docs/tuning.md) 69 of 96
    /// IDDQN and DDQN runs planned the optimum with it against 67 with 0.01; with 0 the
    /// complex world was solved in 2 of 4 seeds.
    pub epsilon_end: f32,
    /// Fraction of the episodes over which epsilon decays linearly to its end value.
    /// Default 0.3 (180 of 600 episodes): 0.5 only delayed convergence.
    pub exploration_fraction: f32,
    /// Episodes between greedy evaluation rollouts (0: none during training).
    pub eval_every: usize,
    /// Keep the network of the greedy evaluation whose path reached the goal in the fewest
    /// moves (the latest of equals) instead of the network at the end of the run; the end's
    /// when no evaluation reached the goal. It picks by path length alone, never by the A*
    /// optimum. Default on: on the tuning worlds (docs/tuning.md) IDDQN and DDQN planned the
    /// optimum in 75 of 96 runs with it against 69 without (the same training, stopped by
    /// the same rule), and 79 of 96 with it and the stop rule at 8 evaluations.
    pub keep_best: bool,
    /// Train (and judge the greedy path) with the world's movers on the grid
    /// (docs/dynamic-worlds.md, "Movers on the grid"): every move steps them, meeting one
    /// ends the episode with the blocked reward. Default off: the static grid, as the paper.
    /// No effect in a world without movers.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub grid_movers: bool,
    /// Share of the exploration episodes (those while epsilon is still falling) that start
    /// at a cell drawn at random (seeded) among those that can reach the goal, rather than at
    /// the task's start; the goal is the task's. Later episodes, greedy evaluations and the
    /// planned path start at the start. Default 1: on the tuning worlds 91 of 96 runs optimal,
    /// against 86 with 0.5 (docs/tuning.md, third round); starting near the goal, the early
    /// episodes reach it and its value spreads back along long paths. 0 for an input that
    /// shows the visited cells ([`LearnerConfig::for_encoding`]).
    pub exploring_starts: f32,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig {
            algo: "iddqn".into(),
            target: TargetRule::Double,
            replay: ReplayKind::Prioritized {
                alpha: 0.6,
                beta0: 0.4,
                mu: 0.01,
                priority: PriorityError::Td,
            },
            n_step: 1,
            loss: LossKind::SecondOrderTd {
                alpha: 0.9,
                sign: 1.0,
            },
            mask: ActionMask::None,
            encoding: Encoding::OneHot,
            hidden: vec![128],
            output_init_scale: 0.1,
            reward: RewardPreset::Steps,
            episodes: 0,
            stop_when_stable: 8,
            max_episode_steps: 1000,
            gamma: 0.0,
            learning_rate: 3e-3,
            learning_rate_end: 3e-4,
            max_grad_norm: 10.0,
            buffer_size: 50_000,
            batch_size: 64,
            learning_starts: 500,
            train_frequency: 1,
            target_period: 500,
            epsilon_start: 1.0,
            epsilon_end: 0.05,
            exploration_fraction: 0.3,
            eval_every: 25,
            keep_best: true,
            grid_movers: false,
            exploring_starts: 1.0,
        }
    }
}

impl LearnerConfig {
    /// The training budget in episodes for a task of `free_cells` free cells whose shortest
    /// path is `shortest_moves` long: the larger of [`BUDGET_PER_FREE_CELL`] per free cell and
    /// [`BUDGET_PER_MOVE`] per move, at least [`BUDGET_MIN`], rounded up to a multiple of 25
    /// (the evaluation period).
    pub fn budget(free_cells: usize, shortest_moves: usize) -> usize {
        let per_cell = (BUDGET_PER_FREE_CELL * free_cells as f64).ceil() as usize;
        let per_move = BUDGET_PER_MOVE * shortest_moves;
        per_cell.max(per_move).max(BUDGET_MIN).div_ceil(25) * 25
    }

    /// The starting point of a run on a set of worlds (`train --world gen:mixed:0..2000`),
    /// before `--set`: the size-independent egocentric input (a 9 x 9 patch), two hidden
    /// layers, a fixed budget in episodes (there is no one task to size it from, and no one
    /// greedy path to settle), and a larger replay and slower target for the many tasks.
    /// Hidden [64, 64] with a gradient step every 8 environment steps: on 500 mixed worlds,
    /// 12,000 episodes of it scored on held-out worlds as 4,000 of [128, 128] every 4 steps
    /// did, in the same time, at 16-19k instead of 4-5k environment steps/s
    /// (docs/generalisation.md). The visited layer counts up to 4 visits: on 500 mixed worlds,
    /// 12,000 episodes, seeds 1-2, judged on validation worlds (seeds 900,000-900,049, neither
    /// training nor test), IDDQN / DDQN solved 65 / 70% of mazes and 82 / 73% of rooms
    /// against 54 / 56% and 64 / 74% with 0/1 marks (seed 1), greedy policies no longer
    /// circling where the surroundings repeat (docs/generalisation.md).
    pub fn for_world_set(&self) -> LearnerConfig {
        LearnerConfig {
            encoding: Encoding::Egocentric {
                k: 9,
                coarse: 0,
                movers: false,
                counts: 4,
                terrain: false,
            },
            hidden: vec![64, 64],
            episodes: 20_000,
            stop_when_stable: 0,
            eval_every: 0,
            buffer_size: 200_000,
            learning_starts: 2_000,
            train_frequency: 8,
            target_period: 1_000,
            learning_rate: 1e-3,
            learning_rate_end: 1e-4,
            exploration_fraction: 0.3,
            // The set's runs draw their own endpoints and cut their own episodes; their
            // input shows the visited cells, so the revisit penalty is no hidden state.
            reward: RewardPreset::Shortest,
            exploring_starts: 0.0,
            max_episode_steps: 0,
            // No one path to take the discount from: the floor, as on the bundled worlds.
            gamma: GAMMA_MIN,
            // The priorities the world-set defaults were measured with (the `Td` priority
            // was chosen on single worlds and not measured on sets).
            replay: match self.replay {
                ReplayKind::Prioritized {
                    alpha, beta0, mu, ..
                } => ReplayKind::Prioritized {
                    alpha,
                    beta0,
                    mu,
                    priority: PriorityError::Loss,
                },
                other => other,
            },
            ..self.clone()
        }
    }

    /// This config with the reward and starts that suit an input showing the visited cells
    /// ([`Encoding::shows_visited`]): `shortest`, every episode from the start. Unchanged for
    /// the one-hot and coordinate inputs. On `farmyard`, IDDQN with the egocentric input and
    /// the movers' layers, trained among the movers (seeds 1-3, each judged on 50 drive
    /// seeds), reached the goal in 137 of 150 runs with these against 24 with `steps` and
    /// exploring starts (docs/dynamic-worlds.md).
    pub fn for_encoding(&self) -> LearnerConfig {
        let mut config = self.clone();
        if config.encoding.shows_visited() {
            config.reward = RewardPreset::Shortest;
            config.exploring_starts = 0.0;
        }
        config
    }

    /// The discount for a task whose shortest path is `shortest_moves` long: the larger of
    /// [`GAMMA_MIN`] and exp(-[`GAMMA_HORIZON`] / L), so that the goal's reward seen from the
    /// start is discounted by at most e^-3 (about 0.05). At gamma 0.95 the values of
    /// neighbouring cells 150 moves from the goal differ by about 2 gamma^150 (1 - gamma) =
    /// 5e-5, below what the network resolves; the greedy path from the start then wanders.
    pub fn discount(shortest_moves: usize) -> f32 {
        let horizon = (-GAMMA_HORIZON / shortest_moves.max(1) as f64).exp() as f32;
        horizon.max(GAMMA_MIN)
    }

    /// This config fitted to a task with terrain, for what the user did not set (`given`):
    /// the `steps` reward becomes `time` (each move weighted by its seconds), so that the
    /// planner learns the fastest path, and the whole budget runs (`stop_when_stable` 0): a
    /// path that settles need not be the fastest. On `sand-quarry`, IDDQN seeds 1-10 planned
    /// the fastest path in 8 of 10 runs when stopped once settled, 10 of 10 with the whole
    /// budget (1.7 s a run; docs/results/terrain/). Unchanged without terrain.
    pub fn for_terrain(&self, task: &Task, given: TerrainGiven) -> LearnerConfig {
        let mut config = self.clone();
        if task.terrain.is_none() {
            return config;
        }
        if !given.reward && config.reward == RewardPreset::Steps {
            config.reward = RewardPreset::Time;
        }
        if !given.stop_when_stable {
            config.stop_when_stable = 0;
        }
        config
    }

    /// This config with `episodes = 0` replaced by the task's [`LearnerConfig::budget`],
    /// `gamma = 0` by its [`LearnerConfig::discount`], and a step cap shorter than
    /// [`EPISODE_STEPS_PER_MOVE`] times the path raised to it; the path is the task's optimum
    /// (the A* path, on terrain the fastest one).
    pub fn for_task(&self, task: &Task) -> LearnerConfig {
        // The path to learn: on terrain the fastest, which may take more moves.
        let moves = task.optimum().len().saturating_sub(1);
        self.for_grid(task.grid.free_count(), moves)
    }

    /// [`LearnerConfig::for_task`] from the task's two figures.
    pub fn for_grid(&self, free_cells: usize, shortest_moves: usize) -> LearnerConfig {
        let mut config = self.clone();
        if config.episodes == 0 {
            config.episodes = LearnerConfig::budget(free_cells, shortest_moves);
        }
        if config.gamma == 0.0 {
            config.gamma = LearnerConfig::discount(shortest_moves);
        }
        if config.max_episode_steps != 0 {
            let floor = u32::try_from(EPISODE_STEPS_PER_MOVE * shortest_moves).unwrap_or(u32::MAX);
            config.max_episode_steps = config.max_episode_steps.max(floor);
        }
        config
    }

    /// Whether a field is left to the task (`episodes` or `gamma` 0), so that
    /// [`LearnerConfig::for_grid`] must resolve it before training.
    pub fn from_the_task(&self) -> bool {
        self.episodes == 0 || self.gamma == 0.0
    }

    /// Epsilon for an episode: linear from start to end over `exploration_fraction` of the run.
    pub fn epsilon(&self, episode: usize) -> f32 {
        let t = (episode as f32 / self.exploration_span()).min(1.0);
        self.epsilon_start + t * (self.epsilon_end - self.epsilon_start)
    }

    /// Whether epsilon has reached its end value by (0-based) `episode`.
    pub fn explored_by(&self, episode: usize) -> bool {
        episode as f32 >= self.exploration_span()
    }

    /// Episodes over which epsilon decays (at least one).
    fn exploration_span(&self) -> f32 {
        (self.exploration_fraction * self.episodes as f32).max(1.0)
    }

    /// Adam step size for an episode.
    pub fn learning_rate_at(&self, episode: usize) -> f32 {
        let t = episode as f32 / self.episodes.max(1) as f32;
        self.learning_rate + t * (self.learning_rate_end - self.learning_rate)
    }

    /// Checks every value, so that a config that passes trains something meaningful and
    /// cannot size an allocation beyond the limits of [`LIMITS`] (docs/planners.md).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |field: &'static str, rule: &str| {
            Err(ConfigError {
                field,
                rule: rule.to_string(),
            })
        };
        let within = |field: &'static str, value: usize, max: usize| {
            if value == 0 || value > max {
                bad(field, &format!("must be between 1 and {max}, got {value}"))
            } else {
                Ok(())
            }
        };
        let unit = |field: &'static str, value: f32| {
            if (0.0..=1.0).contains(&value) {
                Ok(())
            } else {
                bad(field, &format!("must be in [0, 1], got {value}"))
            }
        };
        let positive = |field: &'static str, value: f32| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                bad(
                    field,
                    &format!("must be a positive finite number, got {value}"),
                )
            }
        };
        if self.episodes > LIMITS.episodes {
            return bad(
                "episodes",
                &format!(
                    "must be at most {} (0: from the task), got {}",
                    LIMITS.episodes, self.episodes
                ),
            );
        }
        within("n_step", self.n_step, LIMITS.n_step)?;
        within("batch_size", self.batch_size, LIMITS.batch_size)?;
        within("buffer_size", self.buffer_size, LIMITS.buffer_size)?;
        if self.buffer_size < self.batch_size {
            return bad("buffer_size", "must be at least batch_size");
        }
        within("target_period", self.target_period, usize::MAX)?;
        within("train_frequency", self.train_frequency, usize::MAX)?;
        if self.hidden.is_empty() || self.hidden.len() > LIMITS.hidden_layers {
            return bad(
                "hidden",
                &format!("needs 1 to {} layers", LIMITS.hidden_layers),
            );
        }
        for &width in &self.hidden {
            within("hidden", width, LIMITS.hidden_width)?;
        }
        unit("gamma", self.gamma)?; // 0: from the task
        unit("epsilon_start", self.epsilon_start)?;
        unit("epsilon_end", self.epsilon_end)?;
        unit("exploration_fraction", self.exploration_fraction)?;
        unit("exploring_starts", self.exploring_starts)?;
        positive("learning_rate", self.learning_rate)?;
        positive("learning_rate_end", self.learning_rate_end)?;
        positive("max_grad_norm", self.max_grad_norm)?;
        if !self.output_init_scale.is_finite() || self.output_init_scale < 0.0 {
            return bad("output_init_scale", "must be a finite number >= 0");
        }
        match self.replay {
            ReplayKind::Prioritized {
                alpha, beta0, mu, ..
            } => {
                unit("replay.alpha", alpha)?;
                unit("replay.beta0", beta0)?;
                positive("replay.mu", mu)?;
            }
            ReplayKind::Uniform | ReplayKind::TwoPool => {}
        }
        if let LossKind::SecondOrderTd { alpha, sign } = self.loss {
            unit("loss.alpha", alpha)?;
            if sign != 1.0 && sign != -1.0 {
                return bad("loss.sign", &format!("must be 1 or -1, got {sign}"));
            }
        }
        if let Some((field, rule)) = self.encoding.problem() {
            return bad(field, &rule);
        }
        if self.encoding == Encoding::WholeMap {
            if self.n_step != 1 {
                let rule = format!(
                    "must be 1 with the whole-map encoding (its learner takes one-step transitions), got {}",
                    self.n_step
                );
                return bad("n_step", &rule);
            }
            if self.mask == ActionMask::Tabu {
                return bad(
                    "mask",
                    "cannot be tabu with the whole-map encoding (its input has no visited cells)",
                );
            }
            if self.grid_movers {
                return bad(
                    "grid_movers",
                    "cannot be on with the whole-map encoding (it trains on static maps)",
                );
            }
        }
        Ok(())
    }

    /// This config with the whole-map planner's training settings for every key `given`
    /// does not name: a batch of 32, one gradient step every 32 environment steps from step
    /// 1,000, the target network renewed every 50 gradient steps, the learning rate 3e-2
    /// falling to 3e-3, the `steps` reward and the discount 0.99 (`docs/whole-map.md`: its
    /// 15-parameter network learns at rates an MLP would not take, and the value of cells
    /// far from the goal settles only as fast as the target network is renewed).
    pub fn for_whole_map(&self, given: impl Fn(&str) -> bool) -> LearnerConfig {
        let mut c = self.clone();
        let mut set = |key: &str, apply: &mut dyn FnMut(&mut LearnerConfig)| {
            if !given(key) {
                apply(&mut c);
            }
        };
        set("batch_size", &mut |c| c.batch_size = 32);
        set("learning_starts", &mut |c| c.learning_starts = 1_000);
        set("train_frequency", &mut |c| c.train_frequency = 32);
        set("target_period", &mut |c| c.target_period = 50);
        set("learning_rate", &mut |c| c.learning_rate = 3e-2);
        set("learning_rate_end", &mut |c| c.learning_rate_end = 3e-3);
        set("reward", &mut |c| c.reward = RewardPreset::Steps);
        set("gamma", &mut |c| c.gamma = 0.99);
        c
    }
}

/// The shortest step cap per move of the task's A* path: the held-out benchmark's own bound
/// on a greedy rollout (4 x the A* length).
pub const EPISODE_STEPS_PER_MOVE: usize = 4;
/// The discount's floor: [`LearnerConfig::discount`] gives it to every path up to 58 moves.
pub const GAMMA_MIN: f32 = 0.95;
/// The discount's horizon in e-folds over the shortest path: gamma^L = e^-3 at L moves.
/// Chosen on the long tuning worlds only (docs/tuning.md); on the six tuning worlds of 59-106
/// moves it planned the optimum in 33 of 36 runs against 32 with 0.95.
pub const GAMMA_HORIZON: f64 = 3.0;

/// Episodes of budget per free cell of the task: on `complex` (675 free cells) about the 600
/// episodes chosen there, and on the 50 x 50 `open-b` 2225, which it needs (docs/tuning.md).
pub const BUDGET_PER_FREE_CELL: f64 = 0.9;
/// Episodes of budget per move of the task's shortest path. Long, narrow worlds have few free
/// cells but need long exploration: on the tuning worlds, 10 per move took the runs that
/// reached the goal from 83 to 89 of 96 (docs/tuning.md); the spiral `rings-b` first reaches
/// its goal after about 250 episodes, so 300 in all left it unsolved.
pub const BUDGET_PER_MOVE: usize = 10;
/// The smallest budget, in episodes.
pub const BUDGET_MIN: usize = 300;

/// Which of the settings [`LearnerConfig::for_terrain`] fits the user gave.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TerrainGiven {
    /// The reward (`--reward`, or `--set reward=`).
    pub reward: bool,
    /// `--set stop_when_stable=`.
    pub stop_when_stable: bool,
}

/// The largest values a config may give to what sizes memory, so that no input can make an
/// allocation overflow or exhaust the machine (a 50k-transition buffer of the default
/// one-hot 900-cell input takes about 10 MB).
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Training episodes.
    pub episodes: usize,
    /// Replay capacity in transitions.
    pub buffer_size: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Steps per return.
    pub n_step: usize,
    /// Hidden layers.
    pub hidden_layers: usize,
    /// Width of a hidden layer.
    pub hidden_width: usize,
}

/// The limits every config is checked against.
pub const LIMITS: Limits = Limits {
    episodes: 10_000_000,
    buffer_size: 10_000_000,
    batch_size: 65_536,
    n_step: 1_000,
    hidden_layers: 16,
    hidden_width: 8_192,
};
