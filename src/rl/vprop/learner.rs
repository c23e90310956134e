//! Training the whole-map planner by reinforcement learning on a set of worlds, with the DQN
//! family's parts: the target rule (max or double), the loss (TD or IDDQN's second-order TD
//! error), the replay (uniform, sum-tree prioritized, two-pool) and their schedules, all the
//! learner's own (`bootstrap`, `sample_error`, `priority_error`, [`Replay`]). No A* in the
//! input and no expert: episodes from random starts to random goals, epsilon-greedy on the
//! Q-map.
//!
//! A transition's state is its world, goal and cell, stored in the replay as two sparse
//! entries (the world's index; the goal's and the cell's). A gradient step groups the batch
//! by (world, goal): one forward of the online network (recorded), one of the target network
//! and, for the second-order loss, one of the previous target network serve every
//! transition of that pair, and one backward takes all their errors. Acting uses the online
//! network's Q-map of the episode's world and goal, recomputed every `REFRESH` steps. The
//! planner sees the map: it only moves into free cells, exploring or not, and its bootstrap
//! picks among free moves.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{MAX_SIDE, MapInput, PARAMETERS, Trace, VProp, rounds_for};
use crate::env::{Action, GridEnv, MoveEvent, RewardPreset};
use crate::grid::{Cell, Task};
use crate::rl::config::{LearnerConfig, LossKind, PriorityError, ReplayKind};
use crate::rl::learner::{bootstrap, init_rng, priority_error, sample_error, schedule};
use crate::rl::net::{Adam, SparseBatch};
use crate::rl::replay::{Batch, Replay, TransitionIn};
use crate::rl::set_draw::{SetDraw, run_set_episodes, set_envs};
use crate::rl::{EpisodeRecord, TargetRule};

/// Environment steps between two recomputations of the acting Q-map.
const REFRESH: u32 = 16;
/// The value given to moves into blocked cells when a bootstrap picks its move.
const MASKED: f32 = -1e30;

/// The result of a training run.
#[derive(Clone, Debug)]
pub struct WholeMapOutcome {
    /// The trained network (the online one at the end).
    pub net: VProp,
    /// One record per episode.
    pub episodes: Vec<EpisodeRecord>,
    /// Wall time, s.
    pub train_seconds: f64,
    /// Environment steps taken.
    pub env_steps: u64,
    /// Gradient steps taken.
    pub gradient_steps: u64,
    /// (world, goal) forwards of the gradient steps, all networks counted.
    pub forwards: u64,
    /// Whether the stop flag ended the run.
    pub stopped_early: bool,
}

/// The learner: three networks, the optimiser and the replay.
struct Learner<'a> {
    tasks: &'a [Task],
    config: LearnerConfig,
    online: VProp,
    target: VProp,
    previous: VProp,
    adam: Adam,
    replay: Replay,
    batch: Batch,
    grads: Vec<f32>,
    abs_errors: Vec<f32>,
    rng: ChaCha8Rng,
    env_steps: u64,
    gradient_steps: u64,
    forwards: u64,
}

/// The replay's sparse form of the state (world `world`, goal `goal`, agent at `cell`).
fn encode(state: &mut SparseBatch, world: usize, goal: Cell, cell: Cell) {
    let side = MAX_SIDE as u32;
    let index = |c: Cell| u32::from(c.row) * side + u32::from(c.col);
    state.idx[..2].copy_from_slice(&[world as u32, index(goal) * side * side + index(cell)]);
    state.val[..2].copy_from_slice(&[1.0, 1.0]);
    state.len[0] = 2;
}

/// The (world, goal, cell) of row `b` of a sparse batch written by [`encode`].
fn decode(states: &SparseBatch, b: usize) -> (usize, Cell, Cell) {
    let side = MAX_SIDE as u32;
    let (world, key) = (states.idx[b * states.nnz], states.idx[b * states.nnz + 1]);
    let cell = |i: u32| Cell::new((i % side) as u16, (i / side) as u16);
    (
        world as usize,
        cell(key / (side * side)),
        cell(key % (side * side)),
    )
}

impl<'a> Learner<'a> {
    fn new(tasks: &'a [Task], config: LearnerConfig, seed: u64) -> Learner<'a> {
        let mut init = init_rng(seed);
        let rewards = config.reward.table();
        let walk = rewards.fresh / (1.0 - config.gamma).max(1e-3);
        let online = VProp::new(&mut init).with_read_out(walk, rewards.goal);
        let b = config.batch_size;
        Learner {
            tasks,
            adam: Adam::for_flat(PARAMETERS, config.learning_rate),
            replay: Replay::new(config.replay, config.buffer_size, 2),
            batch: Batch::new(b, 2),
            grads: vec![0.0; PARAMETERS],
            abs_errors: vec![0.0; b],
            rng: ChaCha8Rng::seed_from_u64(seed),
            env_steps: 0,
            gradient_steps: 0,
            forwards: 0,
            target: online.clone(),
            previous: online.clone(),
            online,
            config,
        }
    }

    /// The online network's Q-map of `env`'s world and goal.
    fn q_map(&self, env: &GridEnv) -> (MapInput, Trace) {
        self.online
            .q_map(env.grid(), env.goal())
            .expect("checked before training")
    }

    /// Epsilon-greedy among the moves into free cells.
    fn act(&mut self, env: &GridEnv, map: &(MapInput, Trace), epsilon: f32) -> Action {
        let here = env.agent();
        if self.rng.random::<f32>() < epsilon {
            let free: Vec<Action> = Action::ALL
                .into_iter()
                .filter(|a| map.0.free_move(here, *a))
                .collect();
            if !free.is_empty() {
                return free[self.rng.random_range(0..free.len())];
            }
        }
        map.1.greedy(&map.0, here).unwrap_or(Action::Up)
    }

    /// One episode on world `world` (its environment `env`, endpoints already set).
    fn run_episode(&mut self, env: &mut GridEnv, world: usize, episode: usize) -> EpisodeRecord {
        let cfg = self.config.clone();
        let epsilon = schedule(&cfg, episode, &mut self.replay, &mut self.adam);
        env.reset(None);
        let paper = RewardPreset::Paper.table();
        let (goal, mut map) = (env.goal(), self.q_map(env));
        let (mut now, mut next) = (SparseBatch::new(1, 2), SparseBatch::new(1, 2));
        let (mut return_train, mut return_paper, mut loss_sum, mut losses) = (0.0, 0.0, 0.0, 0);
        let reached = loop {
            let here = env.agent();
            let near_obstacle = env.grid().near_obstacle(here);
            let action = self.act(env, &map, epsilon);
            let step = env.step(action);
            self.env_steps += 1;
            return_train += f64::from(step.reward);
            return_paper += f64::from(paper.reward(step.event));
            encode(&mut now, world, goal, here);
            encode(&mut next, world, goal, step.obs);
            self.replay.push(&TransitionIn {
                obs: &now,
                obs_row: 0,
                action: action as u8,
                reward: step.reward,
                discount: if step.terminated { 0.0 } else { cfg.gamma },
                next: &next,
                next_row: 0,
                near_obstacle,
            });
            if self.env_steps as usize >= cfg.learning_starts
                && self.env_steps.is_multiple_of(cfg.train_frequency as u64)
                && self.replay.len() >= cfg.batch_size
            {
                loss_sum += f64::from(self.gradient_step());
                losses += 1;
            }
            if step.terminated || step.truncated {
                break step.event == MoveEvent::Goal;
            }
            if env.steps().is_multiple_of(REFRESH) {
                map = self.q_map(env);
            }
        };
        EpisodeRecord {
            episode: episode + 1,
            steps: env.steps(),
            return_train,
            return_paper,
            reached_goal: reached,
            epsilon,
            mean_loss: if losses > 0 {
                loss_sum / f64::from(losses)
            } else {
                f64::NAN
            },
            greedy_path_length: None,
        }
    }

    /// One gradient step on a sampled batch, grouped by (world, goal); returns the loss.
    fn gradient_step(&mut self) -> f32 {
        let cfg = self.config.clone();
        self.replay.sample(&mut self.batch, &mut self.rng);
        let b = self.batch.size();
        let mut rows: Vec<(usize, Cell, usize)> = (0..b)
            .map(|i| {
                let (world, goal, _) = decode(&self.batch.obs, i);
                (world, goal, i)
            })
            .collect();
        rows.sort_unstable_by_key(|&(w, g, i)| (w, g.row, g.col, i));
        let priority = match cfg.replay {
            ReplayKind::Prioritized { priority, .. } => priority,
            _ => PriorityError::Loss,
        };
        self.grads.fill(0.0);
        let mut loss = 0.0;
        for group in rows.chunk_by(|a, b| (a.0, a.1) == (b.0, b.1)) {
            loss += self.group_step(group, &cfg, priority, b);
        }
        let norm = self.grads.iter().map(|g| g * g).sum::<f32>().sqrt();
        if norm > cfg.max_grad_norm {
            let k = cfg.max_grad_norm / norm;
            self.grads.iter_mut().for_each(|g| *g *= k);
        }
        self.adam.step_flat(self.online.params_mut(), &self.grads);
        self.replay.update(&self.batch, &self.abs_errors);
        self.gradient_steps += 1;
        if self.gradient_steps.is_multiple_of(cfg.target_period as u64) {
            std::mem::swap(&mut self.previous, &mut self.target);
            self.target.clone_from(&self.online);
        }
        loss / b as f32
    }

    /// The forwards, errors and backward of one (world, goal) group of batch rows `group`
    /// (world, goal, row) of a batch of `b`; returns the group's part of the loss.
    fn group_step(
        &mut self,
        group: &[(usize, Cell, usize)],
        cfg: &LearnerConfig,
        priority: PriorityError,
        b: usize,
    ) -> f32 {
        let (world, goal) = (group[0].0, group[0].1);
        let grid = &self.tasks[world].grid;
        let input = MapInput::new(grid, goal).expect("checked before training");
        let k = rounds_for(grid, goal);
        let mut online = Trace::default();
        self.online.forward(&input, k, true, &mut online);
        let mut target = Trace::default();
        self.target.forward(&input, k, false, &mut target);
        let previous = matches!(cfg.loss, LossKind::SecondOrderTd { .. }).then(|| {
            let mut trace = Trace::default();
            self.previous.forward(&input, k, false, &mut trace);
            trace
        });
        self.forwards += 2 + u64::from(previous.is_some());
        // A bootstrap picks among the moves into free cells.
        let masked = |trace: &Trace, cell: Cell| {
            let mut q = trace.q_row(&input, cell);
            for a in Action::ALL {
                if !input.free_move(cell, a) {
                    q[a as usize] = MASKED;
                }
            }
            q
        };
        let mut dq = Vec::with_capacity(group.len());
        let mut loss = 0.0;
        for &(_, _, i) in group {
            let (_, _, from) = decode(&self.batch.obs, i);
            let (_, _, to) = decode(&self.batch.next, i);
            let action = Action::from_index(self.batch.action[i] as usize);
            let (r, d, w) = (
                self.batch.reward[i],
                self.batch.discount[i],
                self.batch.weight[i],
            );
            let q_sa = online.q(&input, from, action);
            let target_next = masked(&target, to);
            let (tq2, tq1) = bootstrap(
                cfg.target,
                (cfg.target == TargetRule::Double).then(|| masked(&online, to)),
                target_next,
                previous.as_ref().map(|p| masked(p, to)),
                (r, d),
            );
            let (error, slope) = sample_error(cfg.loss, tq2, tq1, q_sa);
            loss += 0.5 * w * error * error;
            dq.push((from, action, w * error * slope / b as f32));
            self.abs_errors[i] = priority_error(priority, error, tq2, q_sa);
        }
        self.online.backward(&input, &online, &dq, &mut self.grads);
        loss
    }
}

/// Trains the whole-map planner with `config` on `tasks` for `config.episodes` episodes,
/// each on a world drawn from the set with its endpoints drawn as `draw` says; `observe` sees
/// every episode and may stop the run, as may `stop`. Every task must fit the planner
/// ([`MapInput::new`]) and `config` valid ([`LearnerConfig::validate`]: one-step
/// transitions, no tabu mask).
pub fn train_whole_map(
    tasks: &[Task],
    config: &LearnerConfig,
    draw: SetDraw,
    seed: u64,
    stop: Arc<AtomicBool>,
    observe: impl FnMut(&EpisodeRecord) -> ControlFlow<()>,
) -> WholeMapOutcome {
    let mut envs = set_envs(tasks, config.reward);
    let mut learner = Learner::new(tasks, config.clone(), seed);
    let started = Instant::now();
    let (records, stopped_early) = run_set_episodes(
        &mut envs,
        tasks,
        config.episodes,
        draw,
        seed,
        |env, world, episode| {
            (!stop.load(Ordering::Relaxed)).then(|| learner.run_episode(env, world, episode))
        },
        observe,
    );
    WholeMapOutcome {
        net: learner.online,
        episodes: records,
        train_seconds: started.elapsed().as_secs_f64(),
        env_steps: learner.env_steps,
        gradient_steps: learner.gradient_steps,
        forwards: learner.forwards,
        stopped_early,
    }
}
