//! A trained policy: the online Q-network with the config it was trained under, an MLP on the
//! config's encoding or, with the `whole-map` encoding, the whole-map planner's network. Saved
//! as a safetensors file (`w0, b0, w1, ...`, f32, row-major; the whole-map network's
//! parameters as one tensor `vprop`) whose metadata carries the config, grid size and world,
//! so a policy used on another grid or encoding is refused clearly.

use std::path::Path;

use rapier2d::na::{DMatrix, DVector};
use safetensors::tensor::{Dtype, SafeTensors};

use super::config::{ActionMask, LearnerConfig};
use super::net::{Activations, Mlp, SparseBatch};
use super::rollout::rollout_cap;
use super::vprop::{self, VProp};
use crate::env::{Action, Encoding, GridEnv, MoveEvent};
use crate::error::PolicyError;
use crate::grid::{Cell, Task};
use crate::sim::MoverDraw;

const META_CONFIG: &str = "rover_sim.config";
/// The largest policy file read (the default 900-128-4 network takes about 470 kB).
pub const MAX_POLICY_FILE_BYTES: u64 = 1 << 30;
const META_GRID: &str = "rover_sim.grid";
const META_WORLD: &str = "rover_sim.world";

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

/// The name of the whole-map network's tensor in a policy file.
const VPROP_TENSOR: &str = "vprop";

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
        let dim = self.config.encoding.dim(grid.cols(), grid.rows());
        let mut dense = vec![0.0; dim];
        self.config.encoding.encode(env, &mut dense);
        let mut state = SparseBatch::new(1, dim);
        state.set_dense(0, &dense);
        let mut act = Activations::new(net.sizes(), 1);
        let q = net.forward(&state, &mut act);
        [q[(0, 0)], q[(1, 0)], q[(2, 0)], q[(3, 0)]]
    }

    /// Q-values of an encoded input (its length must be the network's input size, which
    /// [`Policy::input_size`] gives); `None` for the whole-map planner, which takes a grid.
    pub fn q_values_of(&self, input: &[f32]) -> Option<[f32; 4]> {
        let net = self.mlp()?;
        let mut state = SparseBatch::new(1, input.len());
        state.set_dense(0, input);
        let mut act = Activations::new(net.sizes(), 1);
        let q = net.forward(&state, &mut act);
        Some([q[(0, 0)], q[(1, 0)], q[(2, 0)], q[(3, 0)]])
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
            return vprop::MapInput::new(&task.grid, task.goal)
                .map(|_| ())
                .map_err(PolicyError::TooLarge);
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

    /// Saves the policy as safetensors with its config, grid size and world in the metadata.
    /// The bytes depend only on the policy and its arguments: the header is written with its
    /// keys in a fixed order (the `safetensors` crate writes metadata from a `HashMap`, whose
    /// order changes from run to run), so the same seed gives the same file.
    pub fn save(&self, path: &Path, grid: (usize, usize), world: &str) -> Result<(), PolicyError> {
        let tensors = self.tensors();
        let mut header = String::new();
        self.write_header(&mut header, grid, world, &tensors)?;
        let offset: usize = tensors.iter().map(|t| t.2.len()).sum();
        let mut out = Vec::with_capacity(8 + header.len() + offset);
        out.extend_from_slice(&(header.len() as u64).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        for (_, _, data) in &tensors {
            out.extend_from_slice(data);
        }
        crate::atomic_write::write_atomically(path, &out).map_err(PolicyError::Write)
    }

    /// The network's tensors (name, shape, little-endian f32 bytes), sorted by name.
    fn tensors(&self) -> Vec<(String, Vec<usize>, Vec<u8>)> {
        let bytes = |values: &mut dyn Iterator<Item = f32>| -> Vec<u8> {
            values.flat_map(f32::to_le_bytes).collect()
        };
        let mut tensors: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
        match &self.net {
            Net::Mlp(net) => {
                for l in 0..net.layers() {
                    let w = &net.weights()[l];
                    let row_major = bytes(
                        &mut (0..w.nrows()).flat_map(|r| (0..w.ncols()).map(move |c| w[(r, c)])),
                    );
                    tensors.push((format!("w{l}"), vec![w.nrows(), w.ncols()], row_major));
                    let b = &net.biases()[l];
                    tensors.push((
                        format!("b{l}"),
                        vec![b.len()],
                        bytes(&mut b.iter().copied()),
                    ));
                }
            }
            Net::WholeMap(net) => {
                let p = net.params();
                tensors.push((
                    VPROP_TENSOR.into(),
                    vec![p.len()],
                    bytes(&mut p.iter().copied()),
                ));
            }
        }
        tensors.sort_by(|a, b| a.0.cmp(&b.0));
        tensors
    }

    /// The safetensors header of `tensors` with the metadata, its keys in a fixed order,
    /// padded so that the data starts 8-byte aligned.
    fn write_header(
        &self,
        header: &mut String,
        grid: (usize, usize),
        world: &str,
        tensors: &[(String, Vec<usize>, Vec<u8>)],
    ) -> Result<(), PolicyError> {
        let format = |e: serde_json::Error| PolicyError::Format(e.to_string());
        header.push_str("{\"__metadata__\":{");
        let metadata = [
            (
                META_CONFIG,
                serde_json::to_string(&self.config).map_err(format)?,
            ),
            (META_GRID, format!("{}x{}", grid.0, grid.1)),
            (META_WORLD, world.to_string()),
        ];
        for (i, (key, value)) in metadata.iter().enumerate() {
            let sep = if i == 0 { "" } else { "," };
            header.push_str(&format!(
                "{sep}{}:{}",
                serde_json::to_string(key).map_err(format)?,
                serde_json::to_string(value).map_err(format)?
            ));
        }
        header.push('}');
        let mut offset = 0;
        for (name, shape, data) in tensors {
            header.push_str(&format!(
                ",{}:{{\"dtype\":\"F32\",\"shape\":{},\"data_offsets\":[{offset},{}]}}",
                serde_json::to_string(name).map_err(format)?,
                serde_json::to_string(shape).map_err(format)?,
                offset + data.len()
            ));
            offset += data.len();
        }
        header.push('}');
        // The data starts 8-byte aligned, as the safetensors crate writes it.
        while header.len() % 8 != 0 {
            header.push(' ');
        }
        Ok(())
    }

    /// Loads a policy; returns it with the grid size it was trained on.
    pub fn load(path: &Path) -> Result<(Policy, (usize, usize)), PolicyError> {
        let size = std::fs::metadata(path)
            .map_err(|e| PolicyError::Io {
                path: path.to_path_buf(),
                cause: e,
            })?
            .len();
        if size > MAX_POLICY_FILE_BYTES {
            return Err(PolicyError::Corrupt {
                path: path.to_path_buf(),
                why: format!("{size} bytes, more than the {MAX_POLICY_FILE_BYTES}-byte limit"),
            });
        }
        let bytes = crate::input_file::read_regular(path, MAX_POLICY_FILE_BYTES).map_err(|e| {
            PolicyError::Io {
                path: path.to_path_buf(),
                cause: e,
            }
        })?;
        let corrupt = |why: String| PolicyError::Corrupt {
            path: path.to_path_buf(),
            why,
        };
        let (_, header) = SafeTensors::read_metadata(&bytes)
            .map_err(|e| corrupt(format!("not a safetensors file ({e})")))?;
        let tensors = SafeTensors::deserialize(&bytes)
            .map_err(|e| corrupt(format!("not a safetensors file ({e})")))?;
        let meta = header.metadata().clone().unwrap_or_default();
        let config_text = meta
            .get(META_CONFIG)
            .ok_or_else(|| corrupt("no rover-sim config in its metadata".into()))?;
        let config: LearnerConfig = serde_json::from_str(config_text)
            .map_err(|e| corrupt(format!("unreadable config in its metadata ({e})")))?;
        config
            .validate()
            .map_err(|e| corrupt(format!("its metadata holds an {e}")))?;
        let grid = meta
            .get(META_GRID)
            .and_then(|g| g.split_once('x'))
            .and_then(|(c, r)| Some((c.parse().ok()?, r.parse().ok()?)))
            .ok_or_else(|| corrupt("no grid size in its metadata".into()))?;
        if !(2..=1024).contains(&grid.0) || !(2..=1024).contains(&grid.1) {
            return Err(corrupt(format!(
                "its metadata gives a {}x{} grid (2 to 1024 cells per axis)",
                grid.0, grid.1
            )));
        }
        if config.encoding == Encoding::WholeMap {
            let params =
                read_tensor(&tensors, VPROP_TENSOR, &[vprop::PARAMETERS]).map_err(corrupt)?;
            if tensors.names().len() != 1 {
                return Err(corrupt(format!(
                    "has {} tensors, the whole-map planner has 1",
                    tensors.names().len()
                )));
            }
            let net = VProp::from_params(params)
                .ok_or_else(|| corrupt("bad whole-map parameters".into()))?;
            return Ok((Policy::whole_map(config, net), grid));
        }
        let mut sizes = vec![config.encoding.dim(grid.0, grid.1)];
        sizes.extend(&config.hidden);
        sizes.push(4);
        let mut w = Vec::new();
        let mut b = Vec::new();
        for l in 0..sizes.len() - 1 {
            let (rows, cols) = (sizes[l + 1], sizes[l]);
            let wl = read_tensor(&tensors, &format!("w{l}"), &[rows, cols]).map_err(corrupt)?;
            let bl = read_tensor(&tensors, &format!("b{l}"), &[rows]).map_err(corrupt)?;
            w.push(DMatrix::from_row_slice(rows, cols, &wl));
            b.push(DVector::from_vec(bl));
        }
        if tensors.names().len() != 2 * (sizes.len() - 1) {
            return Err(corrupt(format!(
                "has {} tensors, the config implies {}",
                tensors.names().len(),
                2 * (sizes.len() - 1)
            )));
        }
        let net = Mlp::from_parts(&sizes, w, b);
        Ok((Policy::new(config, net), grid))
    }
}

fn read_tensor(tensors: &SafeTensors, name: &str, shape: &[usize]) -> Result<Vec<f32>, String> {
    let t = tensors
        .tensor(name)
        .map_err(|_| format!("tensor {name} is missing"))?;
    if t.dtype() != Dtype::F32 || t.shape() != shape {
        return Err(format!(
            "tensor {name} is {:?} {:?}, expected F32 {shape:?}",
            t.dtype(),
            t.shape()
        ));
    }
    let values: Vec<f32> = t
        .data()
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if values.iter().any(|v| !v.is_finite()) {
        return Err(format!("tensor {name} holds NaN or infinite values"));
    }
    Ok(values)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::{Algo, Learner};

    fn tiny_policy() -> (Policy, Task) {
        let world = crate::world::World::resolve("tiny.ron").unwrap();
        let task = Task::new(&world).unwrap();
        let config = Algo::Ddqn.config();
        let env = GridEnv::for_task(&task, config.reward);
        (Learner::new(config, &env, 3).policy_view(), task)
    }

    #[test]
    fn saving_twice_gives_the_same_bytes_and_loads_back_the_same_policy() {
        let (policy, task) = tiny_policy();
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        policy.save(&a, task.grid_size(), "tiny").unwrap();
        policy.save(&b, task.grid_size(), "tiny").unwrap();
        let bytes = std::fs::read(&a).unwrap();
        assert_eq!(bytes, std::fs::read(&b).unwrap());
        // The safetensors crate reads what we wrote.
        let parsed = SafeTensors::deserialize(&bytes).unwrap();
        assert_eq!(parsed.names().len(), 2 * policy.mlp().unwrap().layers());
        let (loaded, grid) = Policy::load(&a).unwrap();
        assert_eq!(grid, task.grid_size());
        assert_eq!(loaded, policy);
    }

    #[test]
    fn metadata_that_disagrees_with_what_training_accepts_is_refused() {
        let (mut policy, task) = tiny_policy();
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p");
        policy.config.encoding = crate::env::Encoding::LocalPatch { k: 4 };
        policy.save(&file, task.grid_size(), "tiny").unwrap();
        let err = Policy::load(&file).unwrap_err().to_string();
        assert!(
            err.contains("corrupt policy file") && err.contains("encoding.k"),
            "{err}"
        );
        // An even coarse view once panicked `plan` and `drive` (no middle block to index).
        policy.config.encoding = crate::env::Encoding::Egocentric {
            k: 9,
            coarse: 2,
            movers: false,
            counts: 0,
            terrain: false,
        };
        policy.save(&file, task.grid_size(), "tiny").unwrap();
        let err = Policy::load(&file).unwrap_err().to_string();
        assert!(err.contains("encoding.coarse"), "{err}");
        let (policy, _) = tiny_policy();
        policy.save(&file, (1, 2000), "tiny").unwrap();
        let err = Policy::load(&file).unwrap_err().to_string();
        assert!(err.contains("1x2000 grid"), "{err}");
    }
}
