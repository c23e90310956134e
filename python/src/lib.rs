//! `rover_sim._native`: the Python extension. Thin pyo3 classes over the crate's
//! [`rover_sim::gym`] environments (one environment, or a batch stepped in Rust with the
//! GIL released), returning NumPy arrays; the Gymnasium classes around them are Python
//! (`rover_sim/`). Every error of the library becomes a Python exception carrying its
//! one-line message; a long batch step gives Ctrl-C its turn between physics rounds.

use pyo3::prelude::*;

mod batch;
mod drive;
mod grid;
mod info;
mod options;
mod policy;
mod record;
mod render;

use drive::{DriveBatchCore, DriveCore};
use grid::{GridBatchCore, GridCore};
use policy::PolicyCore;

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
