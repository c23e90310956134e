//! A batch's reset and step as NumPy arrays: the observation rows filled in Rust with the
//! GIL released, the infos as columns, and Ctrl-C given its turn between physics rounds.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use rover_sim::gym::{Autoreset, Batch, BatchStep, GymEnv};

use crate::info::ToColumns;

/// An uninitialised `n x dim` array for a batch to fill: every environment writes its whole
/// observation row in every reset and step (the crate's gym tests hold this), so zeroing it
/// first would only cost time.
fn rows_to_fill(py: Python<'_>, n: usize, dim: usize) -> Bound<'_, PyArray2<f32>> {
    // SAFETY: the array is written in full before Python sees it.
    unsafe { PyArray2::new(py, [n, dim], false) }
}

/// `(obs, infos)` of a batch reset: obs is `n x obs_dim`.
pub fn batch_reset<'py, E>(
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
pub fn batch_step<'py, E>(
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
