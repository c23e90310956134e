//! The one training loop behind all eight planners. It reads top to bottom like CleanRL's
//! `dqn.py`: start the episode (at the start, or while exploring at a random cell that
//! reaches the goal), act epsilon-greedily, step, fold n-step returns, store, sample,
//! compute targets, loss, gradient step, sync targets. The parts that differ between
//! planners (target rule, replay, n-step, loss, action mask) are `LearnerConfig` values,
//! never separate code paths.

use std::collections::VecDeque;
use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier2d::na::DMatrix;
use serde::{Deserialize, Serialize};

use super::config::{ActionMask, LearnerConfig, LossKind, PriorityError, ReplayKind, TargetRule};
use super::frozen::FrozenNet;
use super::net::{Activations, Adam, Gradients, Mlp, SparseBatch};
use super::policy::{Policy, argmax, greedy_action};
use super::replay::{Batch, Replay, TransitionIn};
use crate::env::{Action, GridEnv, MoveEvent, RewardPreset};
use crate::grid::Cell;

/// One training episode as recorded in `episodes.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// 1-based episode number.
    pub episode: usize,
    /// Steps taken.
    pub steps: u32,
    /// Return under the reward preset the agent trains on.
    pub return_train: f64,
    /// Return under the paper's reward table (for Tables 3 and 5).
    pub return_paper: f64,
    /// Whether the goal was reached.
    pub reached_goal: bool,
    /// Exploration rate of the episode.
    pub epsilon: f32,
    /// Mean loss of the episode's gradient steps (NaN before learning starts).
    pub mean_loss: f64,
    /// Moves of the greedy path when a greedy evaluation ran after this episode.
    pub greedy_path_length: Option<usize>,
}

/// The result of a training run.
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    /// One record per episode run.
    pub episodes: Vec<EpisodeRecord>,
    /// The trained policy: the online network at the end, or with `keep_best` the one of the
    /// evaluation whose greedy path reached the goal in the fewest moves.
    pub policy: Policy,
    /// Wall time in seconds.
    pub train_seconds: f64,
    /// Environment steps taken.
    pub env_steps: u64,
    /// Gradient steps taken.
    pub gradient_steps: u64,
    /// Whether the observer stopped the run early.
    pub stopped_early: bool,
    /// The episode after which the run stopped because its greedy path had settled
    /// (`stop_when_stable`); `None` if it ran its whole budget or was stopped.
    pub settled_after: Option<usize>,
    /// The episode whose evaluation gave the kept policy (`keep_best`); `None`: the online
    /// network at the end.
    pub kept_from: Option<usize>,
}

/// Pending steps of the current episode not yet folded into an n-step transition.
struct PendingStep {
    row: usize,
    action: u8,
    reward: f32,
    near_obstacle: bool,
}

/// The learner: networks, optimiser, replay and every buffer, allocated once.
pub struct Learner {
    config: LearnerConfig,
    online: Mlp,
    target: FrozenNet,
    previous_target: FrozenNet,
    adam: Adam,
    replay: Replay,
    batch: Batch,
    act_train: Activations,
    act_next_online: Activations,
    act_single: Activations,
    d_out: DMatrix<f32>,
    grads: Gradients,
    abs_errors: Vec<f32>,
    dense: Vec<f32>,
    current: SparseBatch,
    next: SparseBatch,
    pending_obs: SparseBatch,
    pending: VecDeque<PendingStep>,
    pending_head: usize,
    env_steps: u64,
    rng: ChaCha8Rng,
    gradient_steps: u64,
    /// Polled every environment step: once set, the episode in progress ends and training
    /// stops (Ctrl-C, SIGTERM), however long an episode runs.
    stop: Option<Arc<AtomicBool>>,
    stopped: bool,
}

impl Learner {
    /// A learner for an environment; every random source derives from `seed`.
    /// A config whose `episodes` or `gamma` is 0 gets the budget or the discount of the
    /// environment's task.
    pub fn new(config: LearnerConfig, env: &GridEnv, seed: u64) -> Learner {
        let grid = env.grid();
        let config = if config.from_the_task() {
            let shortest = crate::grid::shortest_path(grid, env.start(), env.goal())
                .map_or(grid.cols() + grid.rows(), |path| path.len() - 1);
            config.for_grid(grid.free_count(), shortest)
        } else {
            config
        };
        let inputs = config.encoding.dim(grid.cols(), grid.rows());
        let mut sizes = vec![inputs];
        sizes.extend(&config.hidden);
        sizes.push(4);
        let mut init_rng = init_rng(seed);
        let online = Mlp::new(&sizes, config.output_init_scale, &mut init_rng);
        let nnz = config.encoding.max_nonzeros(grid.cols(), grid.rows());
        let replay = Replay::new(config.replay, config.buffer_size, nnz);
        let b = config.batch_size;
        Learner {
            adam: Adam::new(&online, config.learning_rate),
            target: FrozenNet::new(&online, b),
            previous_target: FrozenNet::new(&online, b),
            batch: Batch::new(b, nnz),
            act_train: Activations::new(&sizes, b),
            act_next_online: Activations::new(&sizes, b),
            act_single: Activations::new(&sizes, 1),
            d_out: DMatrix::zeros(4, b),
            grads: Gradients::zeros_like(&online),
            abs_errors: vec![0.0; b],
            dense: vec![0.0; inputs],
            current: SparseBatch::new(1, nnz),
            next: SparseBatch::new(1, nnz),
            pending_obs: SparseBatch::new(config.n_step + 1, nnz),
            pending: VecDeque::with_capacity(config.n_step + 1),
            pending_head: 0,
            env_steps: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            gradient_steps: 0,
            stop: None,
            stopped: false,
            online,
            replay,
            config,
        }
    }

    fn encode_into(&mut self, env: &GridEnv, which: Which) {
        self.config.encoding.encode(env, &mut self.dense);
        match which {
            Which::Current => self.current.set_dense(0, &self.dense),
            Which::Next => self.next.set_dense(0, &self.dense),
        }
    }

    /// Epsilon-greedy action for the current state, with the configured mask.
    fn act(&mut self, env: &GridEnv, epsilon: f32) -> Action {
        let tabu = self.config.mask == ActionMask::Tabu;
        let allowed = |a: Action| !tabu || !env.leads_to_visited(a);
        if self.rng.random::<f32>() < epsilon {
            let choices: [bool; 4] = Action::ALL.map(allowed);
            let count = choices.iter().filter(|c| **c).count();
            if count > 0 {
                let pick = self.rng.random_range(0..count);
                let i = (0..4).filter(|i| choices[*i]).nth(pick).unwrap_or(0);
                return Action::from_index(i);
            }
            return greedy_action(&self.online, &self.current, &mut self.act_single, |_| true);
        }
        greedy_action(&self.online, &self.current, &mut self.act_single, allowed)
    }

    /// Trains on `env` for `config.episodes` episodes; `observe` sees each finished episode
    /// and may stop the run.
    pub fn train(
        mut self,
        env: &mut GridEnv,
        mut observe: impl FnMut(&EpisodeRecord, &Learner) -> ControlFlow<()>,
    ) -> TrainOutcome {
        let started = Instant::now();
        let episodes = self.config.episodes;
        let eval_every = self.config.eval_every;
        let mut records = Vec::with_capacity(episodes);
        let mut stopped_early = false;
        let mut eval_env = env.for_evaluation();
        let mut settled_after = None;
        // Greedy evaluations in a row that reached the goal at the same cost (moves, or on
        // terrain under `time` seconds: [`GridEnv::path_cost`]).
        let (mut stable_evals, mut last_cost) = (0, None);
        // The network of the evaluation with the cheapest greedy path to the goal so far (the
        // latest of equals), and its episode.
        let mut best: Option<(f64, Mlp, usize)> = None;
        for episode in 0..episodes {
            let mut record = self.run_episode(env, episode);
            if self.stopped {
                // The cut-off episode is not a finished one: it is not recorded.
                stopped_early = true;
                break;
            }
            let evaluated = eval_every > 0 && (episode + 1) % eval_every == 0;
            if evaluated {
                let path = self.policy_view().greedy_path(&mut eval_env);
                let reached = path.last() == Some(&eval_env.goal());
                record.greedy_path_length = Some(if reached { path.len() - 1 } else { 0 });
                // What the reward optimises: moves, or on terrain under `time` the seconds.
                let cost = reached.then(|| eval_env.path_cost(&path));
                stable_evals = match cost {
                    None => 0,
                    Some(c) if Some(c) == last_cost => stable_evals + 1,
                    Some(_) => 1,
                };
                last_cost = cost;
                if let Some(cost) = cost.filter(|_| self.config.keep_best)
                    && best.as_ref().is_none_or(|(lowest, _, _)| cost <= *lowest)
                {
                    match &mut best {
                        Some((lowest, net, at)) => {
                            *lowest = cost;
                            net.clone_from(&self.online);
                            *at = episode + 1;
                        }
                        None => best = Some((cost, self.online.clone(), episode + 1)),
                    }
                }
            }
            // Checked right after an evaluation, so that the policy kept is the one evaluated.
            let settled = evaluated
                && self.config.stop_when_stable > 0
                && self.config.explored_by(episode)
                && stable_evals >= self.config.stop_when_stable;
            let flow = observe(&record, &self);
            records.push(record);
            if flow.is_break() {
                stopped_early = true;
                break;
            }
            if settled {
                settled_after = Some(episode + 1);
                break;
            }
        }
        // An interrupted run keeps what it trained, as the online network.
        let kept = best.filter(|_| !stopped_early);
        let kept_from = kept.as_ref().map(|(_, _, at)| *at);
        if let Some((_, net, _)) = kept {
            self.online = net;
        }
        let mut outcome = self.outcome(records, started.elapsed().as_secs_f64(), stopped_early);
        outcome.settled_after = settled_after;
        outcome.kept_from = kept_from;
        outcome
    }

    /// The outcome of a run that ended with these `records`: the online network as the policy.
    pub fn outcome(
        self,
        records: Vec<EpisodeRecord>,
        train_seconds: f64,
        stopped_early: bool,
    ) -> TrainOutcome {
        TrainOutcome {
            train_seconds,
            env_steps: self.env_steps,
            gradient_steps: self.gradient_steps,
            policy: Policy::new(self.config, self.online),
            episodes: records,
            stopped_early,
            settled_after: None,
            kept_from: None,
        }
    }

    /// Gradient steps taken so far.
    pub fn gradient_steps(&self) -> u64 {
        self.gradient_steps
    }

    /// Whether the stop flag ended the last episode (it is not a finished one).
    pub fn was_stopped(&self) -> bool {
        self.stopped
    }

    /// Resets `env` for training episode `episode`: at the task's start, or, while still
    /// exploring, with probability `exploring_starts` at a cell drawn at random from which
    /// the goal can be reached (never the goal itself: a free pocket walled off from the goal
    /// would only teach the floor's value).
    fn begin_episode(&mut self, env: &mut GridEnv, episode: usize) {
        env.reset(None);
        let share = self.config.exploring_starts;
        if share > 0.0 && !self.config.explored_by(episode) && self.rng.random::<f32>() < share {
            let (cols, rows) = (env.grid().cols(), env.grid().rows());
            // Drawn until one can reach the goal (the start can): a bounded number of tries.
            for _ in 0..1000 {
                let cell = Cell::new(
                    self.rng.random_range(0..cols) as u16,
                    self.rng.random_range(0..rows) as u16,
                );
                if env.goal_distance(cell).is_some_and(|moves| moves > 0) {
                    env.place_agent(cell);
                    break;
                }
            }
        }
    }

    /// Runs one training episode (0-based `episode` sets epsilon and the annealing).
    pub fn run_episode(&mut self, env: &mut GridEnv, episode: usize) -> EpisodeRecord {
        let cfg = self.config.clone();
        let paper = RewardPreset::Paper.table();
        let epsilon = schedule(&cfg, episode, &mut self.replay, &mut self.adam);
        self.begin_episode(env, episode);
        self.pending.clear();
        self.encode_into(env, Which::Current);
        let (mut return_train, mut return_paper, mut loss_sum, mut loss_count) =
            (0.0, 0.0, 0.0, 0u32);
        let reached_goal = loop {
            // 1. Act and step.
            let near_obstacle = env.grid().near_obstacle(env.agent());
            let action = self.act(env, epsilon);
            let step = env.step(action);
            self.env_steps += 1;
            return_train += step.reward as f64;
            return_paper += paper.reward(step.event) as f64;
            self.encode_into(env, Which::Next);

            // 2. Fold into n-step transitions and store them.
            self.store_step(
                action,
                step.reward,
                near_obstacle,
                step.terminated,
                step.truncated,
            );

            // 3. Learn: sample, targets, loss, gradient step, target sync.
            if self.env_steps as usize >= cfg.learning_starts
                && self.env_steps.is_multiple_of(cfg.train_frequency as u64)
                && self.replay.len() >= cfg.batch_size
            {
                loss_sum += self.gradient_step() as f64;
                loss_count += 1;
            }
            std::mem::swap(&mut self.current, &mut self.next);
            if step.terminated || step.truncated {
                break step.event == MoveEvent::Goal;
            }
            if self
                .stop
                .as_ref()
                .is_some_and(|s| s.load(Ordering::Relaxed))
            {
                self.stopped = true;
                break false;
            }
        };
        EpisodeRecord {
            episode: episode + 1,
            steps: env.steps(),
            return_train,
            return_paper,
            reached_goal,
            epsilon,
            mean_loss: if loss_count > 0 {
                loss_sum / loss_count as f64
            } else {
                f64::NAN
            },
            greedy_path_length: None,
        }
    }

    /// The epsilon-greedy action in the environment's current situation (encodes it first).
    pub fn select_action(&mut self, env: &GridEnv, epsilon: f32) -> Action {
        self.encode_into(env, Which::Current);
        self.act(env, epsilon)
    }

    /// Queues the step just taken (from `current` to `next`) and emits every n-step
    /// transition that is now complete: all of them at the end of an episode, with no
    /// bootstrap past a terminal step and a full bootstrap after a truncation.
    fn store_step(
        &mut self,
        action: Action,
        reward: f32,
        near_obstacle: bool,
        terminated: bool,
        truncated: bool,
    ) {
        let row = (self.pending_head) % (self.config.n_step + 1);
        self.pending_head += 1;
        self.pending_obs.copy_sample(row, &self.current, 0);
        self.pending.push_back(PendingStep {
            row,
            action: action as u8,
            reward,
            near_obstacle,
        });
        if terminated {
            self.flush_pending(0.0);
        } else if truncated {
            self.flush_pending(1.0);
        } else if self.pending.len() == self.config.n_step {
            self.emit_oldest(1.0);
        }
    }

    /// Folds the oldest pending step with the rewards after it into one transition that
    /// bootstraps from the newest state: R = sum gamma^k r_k, discount gamma^m (times `alive`).
    fn emit_oldest(&mut self, alive: f32) {
        let gamma = self.config.gamma;
        let (mut reward, mut scale) = (0.0, 1.0);
        for p in &self.pending {
            reward += scale * p.reward;
            scale *= gamma;
        }
        let Some(first) = self.pending.pop_front() else {
            return;
        };
        let near = first.near_obstacle;
        self.replay.push(&TransitionIn {
            obs: &self.pending_obs,
            obs_row: first.row,
            action: first.action,
            reward,
            discount: alive * scale,
            next: &self.next,
            next_row: 0,
            near_obstacle: near,
        });
    }

    fn flush_pending(&mut self, alive: f32) {
        while !self.pending.is_empty() {
            self.emit_oldest(alive);
        }
    }

    /// One gradient step on a sampled minibatch; returns the loss. Needs at least a batch
    /// of transitions in the replay.
    pub fn gradient_step(&mut self) -> f32 {
        let cfg = &self.config;
        self.replay.sample(&mut self.batch, &mut self.rng);
        let b = self.batch.size();

        // Targets. The easy thing to get wrong: the bootstrap action a* comes from the
        // online network for Double DQN but its value from the target network.
        let q_next_target = self.target.outputs(&self.batch.next);
        let q_next_online = match cfg.target {
            TargetRule::Double => Some(
                self.online
                    .forward_outputs(&self.batch.next, &mut self.act_next_online),
            ),
            TargetRule::Max => None,
        };
        let q_next_previous = match cfg.loss {
            LossKind::SecondOrderTd { .. } => Some(self.previous_target.outputs(&self.batch.next)),
            LossKind::Td => None,
        };
        let q = self.online.forward(&self.batch.obs, &mut self.act_train);
        self.d_out.as_mut_slice().fill(0.0);
        let mut loss = 0.0;
        // Every replay but the prioritized one gets the loss's own |error| (two-pool replay
        // tracks it per pool).
        let priority = match cfg.replay {
            ReplayKind::Prioritized { priority, .. } => priority,
            _ => PriorityError::Loss,
        };
        let column = |m: &DMatrix<f32>, i: usize| [m[(0, i)], m[(1, i)], m[(2, i)], m[(3, i)]];
        for i in 0..b {
            let (r, d, w) = (
                self.batch.reward[i],
                self.batch.discount[i],
                self.batch.weight[i],
            );
            let a = self.batch.action[i] as usize;
            let q_sa = q[(a, i)];
            let (tq2, tq1) = bootstrap(
                cfg.target,
                q_next_online.map(|m| column(m, i)),
                column(q_next_target, i),
                q_next_previous.map(|m| column(m, i)),
                (r, d),
            );
            let (error, slope) = sample_error(cfg.loss, tq2, tq1, q_sa);
            loss += 0.5 * w * error * error;
            self.d_out[(a, i)] = w * error * slope / b as f32;
            self.abs_errors[i] = priority_error(priority, error, tq2, q_sa);
        }
        self.online.backward(
            &self.batch.obs,
            &mut self.act_train,
            &self.d_out,
            &mut self.grads,
        );
        let norm = self.grads.norm();
        if norm > cfg.max_grad_norm {
            self.grads.scale(cfg.max_grad_norm / norm);
        }
        self.adam.step(&mut self.online, &self.grads);
        self.replay.update(&self.batch, &self.abs_errors);

        self.gradient_steps += 1;
        if self.gradient_steps.is_multiple_of(cfg.target_period as u64) {
            // theta2 <- theta1 (with the outputs remembered for it), theta1 <- theta.
            std::mem::swap(&mut self.previous_target, &mut self.target);
            self.target.load(&self.online);
        }
        loss / b as f32
    }

    /// Stops training within one environment step of `flag` being set.
    pub fn stop_on(mut self, flag: Arc<AtomicBool>) -> Learner {
        self.stop = Some(flag);
        self
    }

    /// A policy that borrows nothing: a snapshot of the online network.
    pub fn policy_view(&self) -> Policy {
        Policy::new(self.config.clone(), self.online.clone())
    }

    /// The configuration.
    pub fn config(&self) -> &LearnerConfig {
        &self.config
    }

    /// Share of each batch from the near-obstacle pool (ECMS-DDQN only).
    pub fn near_share(&self) -> Option<f32> {
        self.replay.near_share()
    }
}

/// The stream a learner seeded `seed` draws its network's initial weights from, its own so
/// that the weights do not depend on the learner's other draws.
pub(crate) fn init_rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15)
}

/// Sets the replay's and the optimiser's schedules for 0-based `episode` of `config` (the
/// prioritized replay's importance exponent, the two-pool share, the learning rate) and
/// returns the episode's exploration rate.
pub(crate) fn schedule(
    config: &LearnerConfig,
    episode: usize,
    replay: &mut Replay,
    adam: &mut Adam,
) -> f32 {
    let epsilon = config.epsilon(episode);
    let progress = episode as f32 / config.episodes as f32;
    replay.set_beta(match config.replay {
        ReplayKind::Prioritized { beta0, .. } => beta0 + progress * (1.0 - beta0),
        _ => 1.0,
    });
    replay.adapt_near_share(epsilon, progress);
    adam.lr = config.learning_rate_at(episode);
    epsilon
}

/// The bootstrapped targets of one sample from the next state's Q-values: a* is the argmax
/// of the online network's values for Double DQN and of the target network's for DQN
/// (`online_next` is `None` then); TQ2 = r + d Q(s', a*; theta1) from the target network, and
/// for Module B TQ1 = r + d Q(s', a*; theta2) from the previous target network.
pub(crate) fn bootstrap(
    rule: TargetRule,
    online_next: Option<[f32; 4]>,
    target_next: [f32; 4],
    previous_next: Option<[f32; 4]>,
    (r, d): (f32, f32),
) -> (f32, Option<f32>) {
    let chooser = match (rule, online_next) {
        (TargetRule::Double, Some(online)) => online,
        _ => target_next,
    };
    let a_star = argmax(chooser.iter().copied());
    let tq1 = previous_next.map(|previous| r + d * previous[a_star]);
    (r + d * target_next[a_star], tq1)
}

/// The error the loss squares and its slope dError/dQ(s, a).
///
/// `tq2` = r + discount Q(s', a*; theta1) (the DDQN target), `tq1` the same with the previous
/// target theta2 (Module B only), `q_sa` = Q(s, a; theta) (BQ2).
pub(crate) fn sample_error(loss: LossKind, tq2: f32, tq1: Option<f32>, q_sa: f32) -> (f32, f32) {
    match (loss, tq1) {
        (LossKind::SecondOrderTd { alpha, sign }, Some(tq1)) => (
            (1.0 - alpha) * (tq2 - tq1) + sign * alpha * (tq1 - q_sa),
            -sign * alpha,
        ),
        _ => (tq2 - q_sa, -1.0),
    }
}

/// The |error| that sets a sampled transition's new priority: the loss's own `error`, or the
/// one-step TD error `tq2 - q_sa` ([`PriorityError`]).
pub(crate) fn priority_error(priority: PriorityError, error: f32, tq2: f32, q_sa: f32) -> f32 {
    match priority {
        PriorityError::Loss => error.abs(),
        PriorityError::Td => (tq2 - q_sa).abs(),
    }
}

#[derive(Clone, Copy)]
enum Which {
    Current,
    Next,
}

#[cfg(test)]
mod tests;
