//! The options shared by the environment classes, parsed from the keyword arguments
//! Python passes, and the library's errors as the Python exceptions a caller expects.

use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;

use rover_sim::env::{Encoding, RewardPreset};
use rover_sim::error::{GymError, WorldProblem};
use rover_sim::gym::Autoreset;

/// The library's error as the Python exception a caller expects.
pub fn py_err(e: GymError) -> PyErr {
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

pub fn option_err(option: &'static str, why: String) -> PyErr {
    py_err(GymError::Option { option, why })
}

/// An encoding by name (`one-hot`, `egocentric`, ... with the patch side 7 where it has
/// one) or as the JSON the command line's `--set encoding=` takes.
pub fn parse_encoding(text: &str) -> PyResult<Encoding> {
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
                "`{text}` is not an encoding ({e}); names: coordinates, one-hot, one-hot-neighbours, local-patch, whole-grid, egocentric, egocentric-guided, whole-map, or JSON such as {{\"kind\": \"egocentric\", \"k\": 9}}"
            ),
        )
    })
}

pub fn parse_reward(text: &str) -> PyResult<RewardPreset> {
    serde_json::from_str(&format!("\"{text}\"")).map_err(|_| {
        option_err(
            "reward",
            format!("`{text}` is not a reward preset (paper, shortest, steps, time)"),
        )
    })
}

pub fn parse_autoreset(text: &str) -> PyResult<Autoreset> {
    match text {
        "next-step" | "next_step" | "NextStep" => Ok(Autoreset::NextStep),
        "same-step" | "same_step" | "SameStep" => Ok(Autoreset::SameStep),
        other => Err(option_err(
            "autoreset",
            format!("`{other}` is not an autoreset mode (next-step, same-step)"),
        )),
    }
}

pub fn check_batch_size(n: usize) -> PyResult<()> {
    if (1..=1 << 16).contains(&n) {
        Ok(())
    } else {
        Err(option_err(
            "num_envs",
            format!("must be between 1 and 65536, got {n}"),
        ))
    }
}
