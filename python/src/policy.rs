//! `PolicyCore`: a trained policy file loaded for Python, its Q-values of an observation.

use numpy::PyReadonlyArray1;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;

use rover_sim::error::PolicyError;
use rover_sim::rl::Policy;

/// A policy file saved by `rover-sim train` (or shipped in `assets/policies/`).
#[pyclass(module = "rover_sim._native", frozen)]
pub struct PolicyCore {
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

    /// The length of the observation it takes (`None` for the whole-map planner, which
    /// takes a grid, not an observation vector).
    #[getter]
    fn input_size(&self) -> Option<usize> {
        self.policy.input_size()
    }

    /// The four Q-values of an observation.
    fn q_values(&self, obs: PyReadonlyArray1<'_, f32>) -> PyResult<[f32; 4]> {
        let obs = obs.as_slice()?;
        let Some(size) = self.policy.input_size() else {
            return Err(PyValueError::new_err(
                "the whole-map planner's policy reads the whole grid, not an observation vector",
            ));
        };
        if obs.len() != size {
            return Err(PyValueError::new_err(format!(
                "observation: the policy takes {size} inputs, got {}",
                obs.len()
            )));
        }
        self.policy
            .q_values_of(obs)
            .ok_or_else(|| PyValueError::new_err("the policy takes no observation vector"))
    }
}
