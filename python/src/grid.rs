//! The grid task's classes: `GridCore` (one environment, optionally recorded to Rerun) and
//! `GridBatchCore` (many stepped together), over [`rover_sim::gym::GridGym`].

use std::sync::Mutex;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rover_sim::gym::{Batch, GridGym, GridGymConfig, GymEnv, resolve_worlds};

use crate::batch::{batch_reset, batch_step};
use crate::options::{
    check_batch_size, option_err, parse_autoreset, parse_encoding, parse_reward, py_err,
};
use crate::{info, record, render};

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

/// One grid-task environment.
#[pyclass(module = "rover_sim._native")]
pub struct GridCore {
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
pub struct GridBatchCore {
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
