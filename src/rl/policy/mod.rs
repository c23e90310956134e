//! A trained policy: the online Q-network with the config it was trained under, an MLP on the
//! config's encoding or, with the `whole-map` encoding, the whole-map planner's network; its
//! Q-values, greedy walks and fingerprint. Its file is `file.rs`'s, so a policy used on
//! another grid or encoding is refused clearly.

use super::config::{ActionMask, LearnerConfig};
use super::net::{Activations, Mlp, SparseBatch};
use super::rollout::rollout_cap;
use super::vprop::{self, VProp};
use crate::env::{Action, GridEnv, MoveEvent};
use crate::error::PolicyError;
use crate::grid::{Cell, Task};
use crate::sim::MoverDraw;

mod file;

/// A planner's cell path from the start and how it compares with the task's optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct GreedyPath {
    /// Cells from the start on, `[col, row]` each.
    pub cells: Vec<Cell>,
    /// The path ends at the goal.
    pub reached_goal: bool,
    /// The path reaches the goal in exactly the A* length (on terrain: as fast as the
    /// cost-aware A* path).
    pub optimal: bool,
    /// Seconds the path takes on the world's ground (`None`: no terrain).
    pub seconds: Option<f64>,
}

impl GreedyPath {
    /// `cells` judged against `task`.
    pub fn judged(task: &Task, cells: Vec<Cell>) -> GreedyPath {
        GreedyPath {
            reached_goal: task.reaches_goal(&cells),
            optimal: task.is_optimal(&cells),
            seconds: task.path_seconds(&cells),
            cells,
        }
    }

    /// Moves in the path.
    pub fn moves(&self) -> usize {
        self.cells.len().saturating_sub(1)
    }
}

/// A policy's network.
#[derive(Clone, Debug, PartialEq)]
enum Net {
    /// An MLP on the config's encoding of the agent's situation.
    Mlp(Mlp),
    /// The whole-map planner's network (the `whole-map` encoding).
    WholeMap(VProp),
}

/// A Q-network policy with its training config.
#[derive(Clone, Debug, PartialEq)]
pub struct Policy {
    config: LearnerConfig,
    net: Net,
}

impl Policy {
    /// Wraps a trained MLP.
    pub fn new(config: LearnerConfig, net: Mlp) -> Policy {
        Policy {
            config,
            net: Net::Mlp(net),
        }
    }

    /// Wraps a trained whole-map network (`config.encoding` is `whole-map`).
    pub fn whole_map(config: LearnerConfig, net: VProp) -> Policy {
        Policy {
            config,
            net: Net::WholeMap(net),
        }
    }

    /// The training config.
    pub fn config(&self) -> &LearnerConfig {
        &self.config
    }

    /// The MLP, unless the policy is the whole-map planner's.
    pub fn mlp(&self) -> Option<&Mlp> {
        match &self.net {
            Net::Mlp(net) => Some(net),
            Net::WholeMap(_) => None,
        }
    }

    /// The whole-map planner's network, if the policy is one.
    pub fn whole_map_net(&self) -> Option<&VProp> {
        match &self.net {
            Net::WholeMap(net) => Some(net),
            Net::Mlp(_) => None,
        }
    }

    /// Q-values of the environment's current situation (for the whole-map planner on a grid
    /// larger than it takes, which [`Policy::check_fits`] refuses: all zero).
    pub fn q_values(&self, env: &GridEnv) -> [f32; 4] {
        let net = match &self.net {
            Net::Mlp(net) => net,
            Net::WholeMap(net) => {
                return net
                    .q_map(env.grid(), env.goal())
                    .map_or([0.0; 4], |(input, trace)| trace.q_row(&input, env.agent()));
            }
        };
        let grid = env.grid();
        let mut dense = vec![0.0; self.config.encoding.dim(grid.cols(), grid.rows())];
        self.config.encoding.encode(env, &mut dense);
        mlp_q_values(net, &dense)
    }

    /// Q-values of an encoded input (its length must be the network's input size, which
    /// [`Policy::input_size`] gives); `None` for the whole-map planner, which takes a grid.
    pub fn q_values_of(&self, input: &[f32]) -> Option<[f32; 4]> {
        self.mlp().map(|net| mlp_q_values(net, input))
    }

    /// Length of the MLP's input; `None` for the whole-map planner, which takes a grid.
    pub fn input_size(&self) -> Option<usize> {
        self.mlp().map(|net| net.sizes()[0])
    }

    /// The greedy (epsilon = 0) rollout from the start: cells from start on, ending at the goal
    /// or where the episode is cut off (reward floor, or [`rollout_cap`] steps).
    pub fn greedy_path(&self, env: &mut GridEnv) -> Vec<Cell> {
        env.reset(None);
        // A goal that cannot be reached has no A* moves: the walk is then cut at the cells'
        // count times the factor.
        let cells = env.grid().cols() * env.grid().rows();
        let shortest = env.goal_distance(env.start()).map_or(cells, |m| m as usize);
        let limit = rollout_cap(shortest);
        self.greedy_from_here(env, limit)
    }

    /// The greedy rollout from the environment's current situation (its agent, visited
    /// cells and last moves kept), at most `limit` steps: the cells from the agent's on.
    pub fn greedy_from_here(&self, env: &mut GridEnv, limit: usize) -> Vec<Cell> {
        self.greedy_walk(env, limit).0
    }

    /// [`Policy::greedy_from_here`], with the event of the last move (`None`: no move).
    pub fn greedy_walk(&self, env: &mut GridEnv, limit: usize) -> (Vec<Cell>, Option<MoveEvent>) {
        let net = match &self.net {
            Net::Mlp(net) => net,
            Net::WholeMap(net) => return whole_map_walk(net, env, limit),
        };
        let mut last = None;
        let mut path = vec![env.agent()];
        let dim = self
            .config
            .encoding
            .dim(env.grid().cols(), env.grid().rows());
        let mut dense = vec![0.0; dim];
        let mut state = SparseBatch::new(1, dim);
        let mut act = Activations::new(net.sizes(), 1);
        let tabu = self.config.mask == ActionMask::Tabu;
        for _ in 0..limit {
            self.config.encoding.encode(env, &mut dense);
            state.set_dense(0, &dense);
            let action = greedy_action(net, &state, &mut act, |a: Action| {
                !tabu || !env.leads_to_visited(a)
            });
            let step = env.step(action);
            last = Some(step.event);
            if step.obs != *path.last().unwrap_or(&step.obs) {
                path.push(step.obs);
            }
            if step.terminated || step.truncated {
                break;
            }
        }
        (path, last)
    }

    /// Refuses a task on a grid of another size than the policy was trained on.
    /// A size-independent encoding fits every grid, the whole-map planner's every grid it
    /// takes.
    pub fn check_fits(&self, task: &Task, trained_grid: (usize, usize)) -> Result<(), PolicyError> {
        let here = (task.grid.cols(), task.grid.rows());
        if let Net::WholeMap(_) = self.net {
            return vprop::check_size(&task.grid).map_err(PolicyError::TooLarge);
        }
        if here != trained_grid && !self.config.encoding.size_independent() {
            return Err(PolicyError::GridMismatch {
                policy: trained_grid,
                world: here,
            });
        }
        Ok(())
    }

    /// The greedy rollout on `task` from its start, judged against the task's A* optimum.
    pub fn greedy_on(&self, task: &Task) -> GreedyPath {
        let mut env = GridEnv::for_task(task, self.config.reward);
        GreedyPath::judged(task, self.greedy_path(&mut env))
    }

    /// The greedy rollout on `task` among its world's movers as the drive seeded `seed` moves
    /// them (the static [`Policy::greedy_on`] when the world has none): a rollout that meets
    /// a mover ends there, short of the goal.
    pub fn greedy_among_movers(&self, task: &Task, seed: u64) -> GreedyPath {
        let mut env = GridEnv::for_task(task, self.config.reward)
            .with_task_movers(task, MoverDraw::Fixed(seed));
        GreedyPath::judged(task, self.greedy_path(&mut env))
    }

    /// A fingerprint of the policy: its config and every weight and bias (FNV-1a, 16 hex
    /// digits). A run's report records it, so a run folder whose policy file was replaced by
    /// another run's is told apart from a finished run.
    pub fn digest(&self) -> String {
        let mut hash = crate::digest::Fnv1a::default();
        hash.eat(
            serde_json::to_string(&self.config)
                .unwrap_or_default()
                .as_bytes(),
        );
        match &self.net {
            Net::Mlp(net) => {
                for l in 0..net.layers() {
                    for v in net.weights()[l].iter().chain(net.biases()[l].iter()) {
                        hash.eat(&v.to_le_bytes());
                    }
                }
            }
            Net::WholeMap(net) => {
                for v in net.params() {
                    hash.eat(&v.to_le_bytes());
                }
            }
        }
        hash.hex()
    }
}

/// The MLP's Q-values of one encoded input.
fn mlp_q_values(net: &Mlp, input: &[f32]) -> [f32; 4] {
    let mut state = SparseBatch::new(1, input.len());
    state.set_dense(0, input);
    let mut act = Activations::new(net.sizes(), 1);
    let q = net.forward(&state, &mut act);
    [q[(0, 0)], q[(1, 0)], q[(2, 0)], q[(3, 0)]]
}

/// The greedy walk of the whole-map network `net` from `env`'s situation, at most `limit`
/// steps: one Q-map of the environment's grid and goal serves the whole walk, and the walk
/// moves only into free cells (no move where every neighbour is blocked, or where the grid
/// is larger than the network takes).
fn whole_map_walk(net: &VProp, env: &mut GridEnv, limit: usize) -> (Vec<Cell>, Option<MoveEvent>) {
    let mut path = vec![env.agent()];
    let Ok((input, trace)) = net.q_map(env.grid(), env.goal()) else {
        return (path, None);
    };
    let mut last = None;
    for _ in 0..limit {
        let Some(action) = trace.greedy(&input, env.agent()) else {
            break;
        };
        let step = env.step(action);
        last = Some(step.event);
        path.push(step.obs);
        if step.terminated || step.truncated {
            break;
        }
    }
    (path, last)
}

/// Index of the largest value (the first on ties).
pub(crate) fn argmax(values: impl Iterator<Item = f32>) -> usize {
    let mut best = (0, f32::NEG_INFINITY);
    for (i, v) in values.enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}

/// The greedy action among those `allowed`; the unmasked greedy action when none is.
pub(crate) fn greedy_action(
    net: &Mlp,
    state: &SparseBatch,
    act: &mut Activations,
    allowed: impl Fn(Action) -> bool,
) -> Action {
    let q = net.forward(state, act);
    let mut best: Option<(usize, f32)> = None;
    for i in 0..4 {
        if allowed(Action::from_index(i)) && best.is_none_or(|(_, v)| q[(i, 0)] > v) {
            best = Some((i, q[(i, 0)]));
        }
    }
    Action::from_index(
        best.map(|b| b.0)
            .unwrap_or_else(|| argmax(q.column(0).iter().copied())),
    )
}
