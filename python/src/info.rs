//! The `info` of a step: a dict of plain values for one environment, and for a batch a dict
//! of NumPy columns (one row per environment), built without a Python object per environment.

use numpy::{PyArray1, PyArrayMethods};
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

enum Column {
    I32(Vec<i32>),
    F32(Vec<f32>),
    Bool(Vec<bool>),
    /// Rows of `width` values.
    F32Rows(Vec<f32>, usize),
    I32Rows(Vec<i32>, usize),
}

/// Named columns of a batch's infos.
pub struct Columns {
    n: usize,
    names: Vec<&'static str>,
    columns: Vec<Column>,
    /// Where the next lookup starts: rows push their columns in the same order each time,
    /// so the name is nearly always found at the first try.
    next: usize,
}

impl Columns {
    /// Columns for `n` environments.
    pub fn new(n: usize) -> Columns {
        Columns {
            n,
            names: Vec::new(),
            columns: Vec::new(),
            next: 0,
        }
    }

    fn slot(&mut self, name: &'static str, make: impl FnOnce(usize) -> Column) -> &mut Column {
        let hinted = self
            .names
            .get(self.next)
            .is_some_and(|x| std::ptr::eq(*x, name));
        let found = if hinted {
            Some(self.next)
        } else {
            self.names.iter().position(|x| *x == name)
        };
        let i = match found {
            Some(i) => i,
            None => {
                self.names.push(name);
                self.columns.push(make(self.n));
                self.columns.len() - 1
            }
        };
        self.next = if i + 1 == self.names.len() { 0 } else { i + 1 };
        &mut self.columns[i]
    }

    fn i32(&mut self, name: &'static str, v: i32) {
        if let Column::I32(c) = self.slot(name, |n| Column::I32(Vec::with_capacity(n))) {
            c.push(v)
        }
    }

    fn f32(&mut self, name: &'static str, v: f32) {
        if let Column::F32(c) = self.slot(name, |n| Column::F32(Vec::with_capacity(n))) {
            c.push(v)
        }
    }

    fn bool(&mut self, name: &'static str, v: bool) {
        if let Column::Bool(c) = self.slot(name, |n| Column::Bool(Vec::with_capacity(n))) {
            c.push(v)
        }
    }

    fn f32_row(&mut self, name: &'static str, v: &[f32]) {
        let width = v.len();
        let make = |n| Column::F32Rows(Vec::with_capacity(n * width), width);
        if let Column::F32Rows(c, _) = self.slot(name, make) {
            c.extend_from_slice(v)
        }
    }

    fn i32_row(&mut self, name: &'static str, v: &[i32]) {
        let width = v.len();
        let make = |n| Column::I32Rows(Vec::with_capacity(n * width), width);
        if let Column::I32Rows(c, _) = self.slot(name, make) {
            c.extend_from_slice(v)
        }
    }

    /// Sets row `i` of a flag column that is false elsewhere.
    pub fn flag(&mut self, name: &'static str, i: usize, v: bool) {
        if let Column::Bool(c) = self.slot(name, |n| Column::Bool(vec![false; n])) {
            c[i] = v
        }
    }

    /// The columns as a dict of NumPy arrays.
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        let n = self.n;
        for (name, column) in self.names.into_iter().zip(self.columns) {
            match column {
                Column::I32(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
                Column::F32(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
                Column::Bool(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
                Column::F32Rows(v, w) => {
                    d.set_item(name, PyArray1::from_vec(py, v).reshape([n, w])?)?
                }
                Column::I32Rows(v, w) => {
                    d.set_item(name, PyArray1::from_vec(py, v).reshape([n, w])?)?
                }
            }
        }
        Ok(d)
    }
}

/// An info that becomes one row of a batch's columns.
pub trait ToColumns {
    /// Appends this info's values.
    fn push(&self, columns: &mut Columns);
}

impl ToColumns for GridInfo {
    fn push(&self, c: &mut Columns) {
        c.i32_row("cell", &[self.cell.col as i32, self.cell.row as i32]);
        c.i32("event", event_code(self.event));
        c.i32("astar_moves", self.astar_moves as i32);
        c.bool("is_success", self.is_success);
        c.i32("steps", self.steps as i32);
        c.i32("world", self.world as i32);
        c.i32_row("goal", &[self.goal.col as i32, self.goal.row as i32]);
    }
}

impl ToColumns for DriveInfo {
    fn push(&self, c: &mut Columns) {
        let s = self.state;
        c.f32_row("pose", &[s.x, s.y, s.heading]);
        c.f32("forward_speed", s.forward_speed);
        c.f32("yaw_rate", s.yaw_rate);
        c.f32("distance", self.distance);
        c.f32("time", self.time);
        c.bool("is_success", self.is_success);
        c.i32("collisions", self.collisions as i32);
        c.i32("mover_collisions", self.mover_collisions as i32);
        c.i32("world", self.world as i32);
        c.f32_row("goal", &[self.goal.0, self.goal.1]);
    }
}
