//! `rover_sim._native`: the Python extension. Thin pyo3 classes over the crate's
//! [`rover_sim::gym`] environments (one environment, or a batch stepped in Rust with the
//! GIL released), returning NumPy arrays; the Gymnasium classes around them are Python
//! (`rover_sim/`). Every error of the library becomes a Python exception carrying its
//! one-line message; a long batch step gives Ctrl-C its turn between physics rounds.

use std::sync::Mutex;

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rover_sim::env::{Encoding, RewardPreset};
use rover_sim::error::{GymError, PolicyError, WorldProblem};
use rover_sim::gym::{
    ActionMode, Autoreset, Batch, BatchStep, DriveGym, DriveGymConfig, DriveReward, GridGym,
    GridGymConfig, GymEnv, resolve_worlds,
};
use rover_sim::rl::Policy;

mod info;
mod record;
mod render;

use info::ToColumns;

/// The library's error as the Python exception a caller expects.
fn py_err(e: GymError) -> PyErr {
    let message = e.to_string();
    match &e {
        GymError::World(w) => match &w.problem {
            WorldProblem::NotFound { .. } => PyFileNotFoundError::new_err(message),
            WorldProblem::Io(io) if io.kind() == std::io::ErrorKind::NotFound => {
                PyFileNotFoundError::new_err(message)
            }
            _ => PyValueError::new_err(message),
        },
        _ => PyValueError::new_err(message),
    }
}

fn option_err(option: &'static str, why: String) -> PyErr {
    py_err(GymError::Option { option, why })
}

/// An encoding by name (`one-hot`, `egocentric`, ... with the patch side 7 where it has
/// one) or as the JSON the command line's `--set encoding=` takes.
fn parse_encoding(text: &str) -> PyResult<Encoding> {
    let json = if text.trim_start().starts_with('{') {
        text.to_string()
    } else {
        match text {
            "local-patch" | "egocentric" | "egocentric-guided" => {
                format!(r#"{{"kind": "{text}", "k": 7}}"#)
            }
            _ => format!(r#"{{"kind": "{text}"}}"#),
        }
    };
    serde_json::from_str(&json).map_err(|e| {
        option_err(
            "encoding",
            format!(
                "`{text}` is not an encoding ({e}); names: coordinates, one-hot, one-hot-neighbours, local-patch, whole-grid, egocentric, egocentric-guided, or JSON such as {{\"kind\": \"egocentric\", \"k\": 9}}"
            ),
        )
    })
}

fn parse_reward(text: &str) -> PyResult<RewardPreset> {
    serde_json::from_str(&format!("\"{text}\"")).map_err(|_| {
        option_err(
            "reward",
            format!("`{text}` is not a reward preset (paper, shortest, steps)"),
        )
    })
}

fn parse_autoreset(text: &str) -> PyResult<Autoreset> {
    match text {
        "next-step" | "next_step" | "NextStep" => Ok(Autoreset::NextStep),
        "same-step" | "same_step" | "SameStep" => Ok(Autoreset::SameStep),
        other => Err(option_err(
            "autoreset",
            format!("`{other}` is not an autoreset mode (next-step, same-step)"),
        )),
    }
}

fn grid_gym(
    world: &str,
    encoding: &str,
    reward: &str,
    random_endpoints: f32,
    max_steps: Option<u32>,
    movers: bool,
    n: usize,
) -> PyResult<Vec<GridGym>> {
    let config = GridGymConfig {
        encoding: parse_encoding(encoding)?,
        reward: parse_reward(reward)?,
        random_endpoints,
        max_steps,
        movers,
    };
    let worlds = resolve_worlds(world).map_err(py_err)?;
    (0..n)
        .map(|_| GridGym::new(worlds.clone(), config).map_err(py_err))
        .collect()
}

/// The drive's options from the keyword arguments the Python class passes.
#[allow(clippy::too_many_arguments)]
fn drive_config(
    action: &str,
    control_hz: f32,
    beams: Option<u32>,
    patch: Option<usize>,
    reward: Option<&Bound<'_, PyDict>>,
    terminate_on_collision: bool,
    time_limit: Option<f32>,
    goal_radius: Option<f32>,
    random_endpoints: f32,
) -> PyResult<DriveGymConfig> {
    let action = match action {
        "twist" => ActionMode::Twist,
        "wheels" => ActionMode::Wheels,
        other => {
            return Err(option_err(
                "action",
                format!("`{other}` is not an action mode (twist, wheels)"),
            ));
        }
    };
    let mut weights = DriveReward::default();
    if let Some(terms) = reward {
        for (key, value) in terms.iter() {
            let key: String = key.extract()?;
            let value: f32 = value
                .extract()
                .map_err(|_| option_err("reward", format!("{key} must be a number")))?;
            let slot = match key.as_str() {
                "progress" => &mut weights.progress,
                "time" => &mut weights.time,
                "collision" => &mut weights.collision,
                "mover" => &mut weights.mover,
                "goal" => &mut weights.goal,
                other => {
                    return Err(option_err(
                        "reward",
                        format!(
                            "no term `{other}` (terms: progress, time, collision, mover, goal)"
                        ),
                    ));
                }
            };
            *slot = value;
        }
    }
    Ok(DriveGymConfig {
        action,
        control_hz,
        beams,
        patch,
        reward: weights,
        terminate_on_collision,
        time_limit,
        goal_radius,
        random_endpoints,
    })
}

fn drive_gyms(world: &str, config: DriveGymConfig, n: usize) -> PyResult<Vec<DriveGym>> {
    let worlds = resolve_worlds(world).map_err(py_err)?;
    (0..n)
        .map(|_| DriveGym::new(worlds.clone(), config).map_err(py_err))
        .collect()
}

fn check_batch_size(n: usize) -> PyResult<()> {
    if (1..=1 << 16).contains(&n) {
        Ok(())
    } else {
        Err(option_err(
            "num_envs",
            format!("must be between 1 and 65536, got {n}"),
        ))
    }
}

/// One grid-task environment.
#[pyclass(module = "rover_sim._native")]
struct GridCore {
    gym: GridGym,
    log: Mutex<Option<record::Log>>,
}

#[pymethods]
impl GridCore {
    #[new]
    #[pyo3(signature = (world, encoding="one-hot", reward="steps", random_endpoints=0.0, max_steps=None, movers=false, record=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: &str,
        encoding: &str,
        reward: &str,
        random_endpoints: f32,
        max_steps: Option<u32>,
        movers: bool,
        record: Option<&str>,
    ) -> PyResult<GridCore> {
        let mut gyms = grid_gym(
            world,
            encoding,
            reward,
            random_endpoints,
            max_steps,
            movers,
            1,
        )?;
        let log = record
            .map(|target| record::Log::open(target, world, rover_sim::viz::STEP))
            .transpose()?;
        Ok(GridCore {
            gym: gyms.remove(0),
            log: Mutex::new(log),
        })
    }

    /// Ends the recording, if any: the .rrd file appears complete or not at all.
    fn close(&mut self) -> PyResult<()> {
        let log = self.log.get_mut().unwrap_or_else(|p| p.into_inner()).take();
        log.map_or(Ok(()), record::Log::finish)
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.gym.obs_dim()
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let mut obs = vec![0.0; self.gym.obs_dim()];
        let info = self.gym.reset(seed, &mut obs);
        if let Some(log) = self.log.get_mut().unwrap_or_else(|p| p.into_inner()) {
            log.grid(&self.gym, true)?;
        }
        Ok((PyArray1::from_vec(py, obs), info::grid_dict(py, &info)?))
    }

    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f32,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        if !(0..4).contains(&action) {
            return Err(option_err(
                "action",
                format!("must be 0, 1, 2 or 3, got {action}"),
            ));
        }
        let mut obs = vec![0.0; self.gym.obs_dim()];
        let t = self.gym.step(&[action as f32], &mut obs);
        if let Some(log) = self.log.get_mut().unwrap_or_else(|p| p.into_inner()) {
            log.grid(&self.gym, false)?;
        }
        let info = info::grid_dict(py, &t.info)?;
        Ok((
            PyArray1::from_vec(py, obs),
            t.reward,
            t.terminated,
            t.truncated,
            info,
        ))
    }

    /// Where things are now, for rendering: blocked (rows x cols, row 0 at the bottom),
    /// visited, agent, goal, start and the movers' cells.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        render::grid_snapshot(py, self.gym.env(), &self.gym.world().name)
    }
}

/// Many grid-task environments stepped together.
#[pyclass(module = "rover_sim._native")]
struct GridBatchCore {
    batch: Batch<GridGym>,
}

#[pymethods]
impl GridBatchCore {
    #[new]
    #[pyo3(signature = (num_envs, world, encoding="one-hot", reward="steps", random_endpoints=0.0, max_steps=None, movers=false, autoreset="next-step"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        world: &str,
        encoding: &str,
        reward: &str,
        random_endpoints: f32,
        max_steps: Option<u32>,
        movers: bool,
        autoreset: &str,
    ) -> PyResult<GridBatchCore> {
        check_batch_size(num_envs)?;
        let mode = parse_autoreset(autoreset)?;
        let gyms = grid_gym(
            world,
            encoding,
            reward,
            random_endpoints,
            max_steps,
            movers,
            num_envs,
        )?;
        Ok(GridBatchCore {
            batch: Batch::new(gyms, mode),
        })
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.batch.obs_dim()
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyAny>> {
        batch_reset(py, &mut self.batch, seed)
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let actions = actions.as_slice()?;
        if actions.len() != self.batch.len() {
            return Err(option_err(
                "actions",
                format!(
                    "{} actions for {} environments",
                    actions.len(),
                    self.batch.len()
                ),
            ));
        }
        if let Some(bad) = actions.iter().find(|a| !(0..4).contains(*a)) {
            return Err(option_err(
                "actions",
                format!("each must be 0, 1, 2 or 3, got {bad}"),
            ));
        }
        let actions: Vec<f32> = actions.iter().map(|a| *a as f32).collect();
        batch_step(py, &mut self.batch, &actions)
    }

    /// The snapshot of environment `i` (see `GridCore.snapshot`).
    fn snapshot<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let gym = self
            .batch
            .envs()
            .get(i)
            .ok_or_else(|| option_err("index", format!("no environment {i}")))?;
        render::grid_snapshot(py, gym.env(), &gym.world().name)
    }
}

/// One rover in rapier2d.
#[pyclass(module = "rover_sim._native")]
struct DriveCore {
    gym: Mutex<DriveGym>,
    log: Mutex<Option<record::Log>>,
}

#[pymethods]
impl DriveCore {
    #[new]
    #[pyo3(signature = (world, action="twist", control_hz=10.0, beams=None, patch=None, reward=None, terminate_on_collision=true, time_limit=None, goal_radius=None, random_endpoints=0.0, record=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: &str,
        action: &str,
        control_hz: f32,
        beams: Option<u32>,
        patch: Option<usize>,
        reward: Option<&Bound<'_, PyDict>>,
        terminate_on_collision: bool,
        time_limit: Option<f32>,
        goal_radius: Option<f32>,
        random_endpoints: f32,
        record: Option<&str>,
    ) -> PyResult<DriveCore> {
        let config = drive_config(
            action,
            control_hz,
            beams,
            patch,
            reward,
            terminate_on_collision,
            time_limit,
            goal_radius,
            random_endpoints,
        )?;
        let mut gyms = drive_gyms(world, config, 1)?;
        let log = record
            .map(|target| record::Log::open(target, world, rover_sim::viz::SIM_TIME))
            .transpose()?;
        Ok(DriveCore {
            gym: Mutex::new(gyms.remove(0)),
            log: Mutex::new(log),
        })
    }

    /// Ends the recording, if any: the .rrd file appears complete or not at all.
    fn close(&mut self) -> PyResult<()> {
        let log = self.log.get_mut().unwrap_or_else(|p| p.into_inner()).take();
        log.map_or(Ok(()), record::Log::finish)
    }

    #[getter]
    fn obs_dim(&mut self) -> usize {
        self.gym().obs_dim()
    }

    /// The lidar's beams, the number of leading observation entries that are ranges.
    #[getter]
    fn beams(&mut self) -> usize {
        self.gym().beams()
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let gym = self.gym.get_mut().unwrap_or_else(|p| p.into_inner());
        let mut obs = vec![0.0; gym.obs_dim()];
        let info = gym.reset(seed, &mut obs);
        if let Some(log) = self.log.get_mut().unwrap_or_else(|p| p.into_inner()) {
            log.drive(gym, true)?;
        }
        Ok((PyArray1::from_vec(py, obs), info::drive_dict(py, &info)?))
    }

    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f32,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let action = action.as_slice()?.to_vec();
        if action.len() != 2 {
            return Err(option_err(
                "action",
                format!("must hold 2 numbers, got {}", action.len()),
            ));
        }
        let gym = self.gym.get_mut().unwrap_or_else(|p| p.into_inner());
        let mut obs = vec![0.0; gym.obs_dim()];
        let t = py.detach(|| gym.step(&action, &mut obs));
        if let Some(log) = self.log.get_mut().unwrap_or_else(|p| p.into_inner()) {
            log.drive(gym, false)?;
        }
        let info = info::drive_dict(py, &t.info)?;
        Ok((
            PyArray1::from_vec(py, obs),
            t.reward,
            t.terminated,
            t.truncated,
            info,
        ))
    }

    /// Where things are now, for rendering and recording.
    fn snapshot<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        render::drive_snapshot(py, self.gym())
    }
}

impl DriveCore {
    fn gym(&mut self) -> &mut DriveGym {
        self.gym
            .get_mut()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// Many rovers, each in its own rapier2d world, stepped together.
#[pyclass(module = "rover_sim._native")]
struct DriveBatchCore {
    batch: Mutex<Batch<DriveGym>>,
}

#[pymethods]
impl DriveBatchCore {
    #[new]
    #[pyo3(signature = (num_envs, world, action="twist", control_hz=10.0, beams=None, patch=None, reward=None, terminate_on_collision=true, time_limit=None, goal_radius=None, random_endpoints=0.0, autoreset="next-step"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        world: &str,
        action: &str,
        control_hz: f32,
        beams: Option<u32>,
        patch: Option<usize>,
        reward: Option<&Bound<'_, PyDict>>,
        terminate_on_collision: bool,
        time_limit: Option<f32>,
        goal_radius: Option<f32>,
        random_endpoints: f32,
        autoreset: &str,
    ) -> PyResult<DriveBatchCore> {
        check_batch_size(num_envs)?;
        let mode = parse_autoreset(autoreset)?;
        let config = drive_config(
            action,
            control_hz,
            beams,
            patch,
            reward,
            terminate_on_collision,
            time_limit,
            goal_radius,
            random_endpoints,
        )?;
        let gyms = drive_gyms(world, config, num_envs)?;
        Ok(DriveBatchCore {
            batch: Mutex::new(Batch::new(gyms, mode)),
        })
    }

    #[getter]
    fn obs_dim(&mut self) -> usize {
        self.batch().obs_dim()
    }

    /// The lidar's beams, the number of leading observation entries that are ranges.
    #[getter]
    fn beams(&mut self) -> usize {
        self.batch().envs().first().map_or(0, DriveGym::beams)
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyAny>> {
        batch_reset(py, self.batch(), seed)
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.batch().len();
        if actions.shape() != [n, 2] {
            return Err(option_err(
                "actions",
                format!("must have shape ({n}, 2), got {:?}", actions.shape()),
            ));
        }
        let actions = actions.as_slice()?.to_vec();
        batch_step(py, self.batch(), &actions)
    }

    /// The snapshot of environment `i` (see `DriveCore.snapshot`).
    fn snapshot<'py>(&mut self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let batch = self.batch();
        let gym = batch
            .envs()
            .get(i)
            .ok_or_else(|| option_err("index", format!("no environment {i}")))?;
        render::drive_snapshot(py, gym)
    }
}

impl DriveBatchCore {
    fn batch(&mut self) -> &mut Batch<DriveGym> {
        self.batch
            .get_mut()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// An uninitialised `n x dim` array for a batch to fill: every environment writes its whole
/// observation row in every reset and step (the crate's gym tests hold this), so zeroing it
/// first would only cost time.
fn rows_to_fill(py: Python<'_>, n: usize, dim: usize) -> Bound<'_, PyArray2<f32>> {
    // SAFETY: the array is written in full before Python sees it.
    unsafe { PyArray2::new(py, [n, dim], false) }
}

/// `(obs, infos)` of a batch reset: obs is `n x obs_dim`.
fn batch_reset<'py, E>(
    py: Python<'py>,
    batch: &mut Batch<E>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyAny>>
where
    E: GymEnv,
    E::Info: ToColumns,
{
    let obs = rows_to_fill(py, batch.len(), batch.obs_dim());
    // SAFETY: `obs` is new, so nothing else reads or writes it while the batch fills it.
    let rows = unsafe { obs.as_slice_mut()? };
    let infos = py.detach(|| batch.reset(seed, rows));
    let infos = E::Info::columns(py, &infos.iter().collect::<Vec<_>>())?;
    Ok((obs, infos).into_pyobject(py)?.into_any())
}

/// `(obs, rewards, terminated, truncated, infos, final_obs, final_infos)` of a batch step;
/// the last two are `None` in next-step mode.
fn batch_step<'py, E>(
    py: Python<'py>,
    batch: &mut Batch<E>,
    actions: &[f32],
) -> PyResult<Bound<'py, PyAny>>
where
    E: GymEnv,
    E::Info: ToColumns,
{
    let (n, dim) = (batch.len(), batch.obs_dim());
    let same_step = batch.mode() == Autoreset::SameStep;
    let obs = rows_to_fill(py, n, dim);
    // Rows of episodes that did not end stay zero.
    let final_obs = PyArray2::<f32>::zeros(py, [if same_step { n } else { 0 }, dim], false);
    // SAFETY: both arrays are new, so nothing else reads or writes them during the step.
    let (obs_rows, final_rows) = unsafe { (obs.as_slice_mut()?, final_obs.as_slice_mut()?) };
    let (mut rewards, mut terminated, mut truncated) =
        (vec![0.0; n], vec![false; n], vec![false; n]);
    let mut signal: Option<PyErr> = None;
    let result = py.detach(|| {
        let out = BatchStep {
            obs: obs_rows,
            rewards: &mut rewards,
            terminated: &mut terminated,
            truncated: &mut truncated,
            final_obs: same_step.then_some(final_rows),
        };
        let mut interrupted = || match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                signal = Some(e);
                true
            }
        };
        batch.step(actions, out, &mut interrupted)
    });
    let steps = match result {
        Ok(steps) => steps,
        Err(_) => {
            return Err(signal.unwrap_or_else(|| {
                pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted during a batch step")
            }));
        }
    };
    let now: Vec<&E::Info> = steps.iter().map(|s| &s.info).collect();
    let infos = E::Info::columns(py, &now)?;
    infos.set_item(
        "was_reset",
        PyArray1::from_iter(py, steps.iter().map(|s| s.was_reset)),
    )?;
    let rewards = PyArray1::from_vec(py, rewards);
    let terminated = PyArray1::from_vec(py, terminated);
    let truncated = PyArray1::from_vec(py, truncated);
    let (final_obs, final_infos) = if same_step {
        let ended: Vec<&E::Info> = steps
            .iter()
            .map(|s| s.final_info.as_ref().unwrap_or(&s.info))
            .collect();
        let finals = E::Info::columns(py, &ended)?;
        let has_final = steps.iter().map(|s| s.final_info.is_some());
        finals.set_item("_final", PyArray1::from_iter(py, has_final))?;
        (final_obs.into_any(), finals.into_any())
    } else {
        (py.None().into_bound(py), py.None().into_bound(py))
    };
    Ok((
        obs,
        rewards,
        terminated,
        truncated,
        infos,
        final_obs,
        final_infos,
    )
        .into_pyobject(py)?
        .into_any())
}

/// A policy file saved by `rover-sim train` (or shipped in `assets/policies/`).
#[pyclass(module = "rover_sim._native", frozen)]
struct PolicyCore {
    policy: Policy,
    grid: (usize, usize),
}

#[pymethods]
impl PolicyCore {
    #[staticmethod]
    fn load(path: &str) -> PyResult<PolicyCore> {
        let (policy, grid) = Policy::load(std::path::Path::new(path)).map_err(|e| match &e {
            PolicyError::Io { cause, .. } if cause.kind() == std::io::ErrorKind::NotFound => {
                PyFileNotFoundError::new_err(e.to_string())
            }
            _ => PyValueError::new_err(e.to_string()),
        })?;
        Ok(PolicyCore { policy, grid })
    }

    /// The encoding it observes, as JSON (what `GridEnv(encoding=...)` takes).
    #[getter]
    fn encoding(&self) -> PyResult<String> {
        serde_json::to_string(&self.policy.config().encoding)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The grid (cols, rows) it was trained on.
    #[getter]
    fn grid(&self) -> (usize, usize) {
        self.grid
    }

    /// The length of the observation it takes.
    #[getter]
    fn input_size(&self) -> usize {
        self.policy.input_size()
    }

    /// The four Q-values of an observation.
    fn q_values(&self, obs: PyReadonlyArray1<'_, f32>) -> PyResult<[f32; 4]> {
        let obs = obs.as_slice()?;
        if obs.len() != self.policy.input_size() {
            return Err(PyValueError::new_err(format!(
                "observation: the policy takes {} inputs, got {}",
                self.policy.input_size(),
                obs.len()
            )));
        }
        Ok(self.policy.q_values_of(obs))
    }
}

/// The names of the grid's move events, by the codes a vector environment's `event` uses.
#[pyfunction]
fn event_names() -> Vec<&'static str> {
    info::EVENTS.iter().map(|(_, name)| *name).collect()
}

/// A Rust panic, for the test that it reaches Python as an exception.
#[pyfunction]
fn _panic_for_test() {
    panic!("a panic raised on purpose");
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<GridCore>()?;
    m.add_class::<GridBatchCore>()?;
    m.add_class::<DriveCore>()?;
    m.add_class::<DriveBatchCore>()?;
    m.add_class::<PolicyCore>()?;
    m.add_function(wrap_pyfunction!(event_names, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    Ok(())
}
