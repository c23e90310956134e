//! The physics drive's classes: `DriveCore` (one rover, optionally recorded to Rerun) and
//! `DriveBatchCore` (many, each in its own rapier2d world, stepped together), over
//! [`rover_sim::gym::DriveGym`], and the drive's options from Python's keyword arguments.

use std::sync::Mutex;

use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rover_sim::gym::{
    ActionMode, Batch, DriveGym, DriveGymConfig, DriveReward, GymEnv, resolve_worlds,
};

use crate::batch::{batch_reset, batch_step};
use crate::options::{check_batch_size, option_err, parse_autoreset, py_err};
use crate::{info, record, render};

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

/// One rover in rapier2d.
#[pyclass(module = "rover_sim._native")]
pub struct DriveCore {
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
pub struct DriveBatchCore {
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
