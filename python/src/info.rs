//! The `info` of a step: a dict of plain values for one environment, and for a batch a dict
//! of NumPy columns (one row per environment), built without a Python object per environment.

use numpy::{Element, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rover_sim::env::MoveEvent;
use rover_sim::gym::{DriveInfo, GridInfo};

/// The grid's move events and their names; a vector environment's `event` is the index
/// (-1: the step was a reset).
pub const EVENTS: [(MoveEvent, &str); 6] = [
    (MoveEvent::Fresh, "fresh"),
    (MoveEvent::Revisit, "revisit"),
    (MoveEvent::Blocked, "blocked"),
    (MoveEvent::OffGrid, "off_grid"),
    (MoveEvent::Goal, "goal"),
    (MoveEvent::MoverHit, "mover_hit"),
];

fn event_code(event: Option<MoveEvent>) -> i32 {
    event.map_or(-1, |e| {
        EVENTS
            .iter()
            .position(|(x, _)| *x == e)
            .map_or(-1, |i| i as i32)
    })
}

fn event_name(event: Option<MoveEvent>) -> Option<&'static str> {
    event.and_then(|e| EVENTS.iter().find(|(x, _)| *x == e).map(|(_, n)| *n))
}

/// The info of one grid step.
pub fn grid_dict<'py>(py: Python<'py>, info: &GridInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("cell", (info.cell.col, info.cell.row))?;
    d.set_item("event", event_name(info.event))?;
    d.set_item("astar_moves", info.astar_moves)?;
    d.set_item("is_success", info.is_success)?;
    d.set_item("steps", info.steps)?;
    d.set_item("world", info.world)?;
    d.set_item("goal", (info.goal.col, info.goal.row))?;
    Ok(d)
}

/// The info of one drive step.
pub fn drive_dict<'py>(py: Python<'py>, info: &DriveInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let s = info.state;
    d.set_item("pose", (s.x, s.y, s.heading))?;
    d.set_item("forward_speed", s.forward_speed)?;
    d.set_item("yaw_rate", s.yaw_rate)?;
    d.set_item("distance", info.distance)?;
    d.set_item("time", info.time)?;
    d.set_item("is_success", info.is_success)?;
    d.set_item("collisions", info.collisions)?;
    d.set_item("mover_collisions", info.mover_collisions)?;
    d.set_item("world", info.world)?;
    d.set_item("goal", info.goal)?;
    Ok(d)
}

/// One value per environment.
fn column<T: Element>(py: Python<'_>, values: impl Iterator<Item = T>) -> Bound<'_, PyArray1<T>> {
    PyArray1::from_vec(py, values.collect())
}

/// `W` values per environment: an `n x W` array.
fn rows<'py, T: Element + Copy, const W: usize>(
    py: Python<'py>,
    values: impl Iterator<Item = [T; W]>,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let flat: Vec<T> = values.flat_map(|row| row.into_iter()).collect();
    let n = flat.len() / W;
    PyArray1::from_vec(py, flat).reshape([n, W])
}

/// An info of which a batch's infos become a dict of NumPy columns, one row per environment.
pub trait ToColumns: Sized {
    /// The columns of `infos`.
    fn columns<'py>(py: Python<'py>, infos: &[&Self]) -> PyResult<Bound<'py, PyDict>>;
}

impl ToColumns for GridInfo {
    fn columns<'py>(py: Python<'py>, infos: &[&Self]) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let each = || infos.iter().copied();
        d.set_item(
            "cell",
            rows(py, each().map(|i| [i.cell.col as i32, i.cell.row as i32]))?,
        )?;
        d.set_item("event", column(py, each().map(|i| event_code(i.event))))?;
        d.set_item(
            "astar_moves",
            column(py, each().map(|i| i.astar_moves as i32)),
        )?;
        d.set_item("is_success", column(py, each().map(|i| i.is_success)))?;
        d.set_item("steps", column(py, each().map(|i| i.steps as i32)))?;
        d.set_item("world", column(py, each().map(|i| i.world as i32)))?;
        d.set_item(
            "goal",
            rows(py, each().map(|i| [i.goal.col as i32, i.goal.row as i32]))?,
        )?;
        Ok(d)
    }
}

impl ToColumns for DriveInfo {
    fn columns<'py>(py: Python<'py>, infos: &[&Self]) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let each = || infos.iter().copied();
        d.set_item(
            "pose",
            rows(py, each().map(|i| [i.state.x, i.state.y, i.state.heading]))?,
        )?;
        d.set_item(
            "forward_speed",
            column(py, each().map(|i| i.state.forward_speed)),
        )?;
        d.set_item("yaw_rate", column(py, each().map(|i| i.state.yaw_rate)))?;
        d.set_item("distance", column(py, each().map(|i| i.distance)))?;
        d.set_item("time", column(py, each().map(|i| i.time)))?;
        d.set_item("is_success", column(py, each().map(|i| i.is_success)))?;
        d.set_item(
            "collisions",
            column(py, each().map(|i| i.collisions as i32)),
        )?;
        d.set_item(
            "mover_collisions",
            column(py, each().map(|i| i.mover_collisions as i32)),
        )?;
        d.set_item("world", column(py, each().map(|i| i.world as i32)))?;
        d.set_item("goal", rows(py, each().map(|i| [i.goal.0, i.goal.1]))?)?;
        Ok(d)
    }
}
