//! Snapshots of an environment for drawing it (`render()`) in Python: plain arrays and
//! numbers, no pixels; the picture is composed by `rover_sim/_render.py`.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rover_sim::env::GridEnv;
use rover_sim::grid::OccupancyGrid;
use rover_sim::gym::DriveGym;
use rover_sim::world::MoverShape;

fn blocked<'py>(py: Python<'py>, grid: &OccupancyGrid) -> PyResult<Bound<'py, PyAny>> {
    let flags: Vec<bool> = grid.blocked_flags().to_vec();
    Ok(PyArray1::from_vec(py, flags)
        .reshape([grid.rows(), grid.cols()])?
        .into_any())
}

/// The grid, visited cells, agent, start, goal and movers' cells of a grid environment.
pub fn grid_snapshot<'py>(
    py: Python<'py>,
    env: &GridEnv,
    name: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let grid = env.grid();
    let d = PyDict::new(py);
    d.set_item("world", name)?;
    d.set_item("blocked", blocked(py, grid)?)?;
    let visited: Vec<bool> = (0..grid.cols() * grid.rows())
        .map(|i| env.is_visited(grid.cell_of_index(i)))
        .collect();
    d.set_item(
        "visited",
        PyArray1::from_vec(py, visited).reshape([grid.rows(), grid.cols()])?,
    )?;
    let xy = |c: rover_sim::grid::Cell| (c.col, c.row);
    d.set_item("agent", xy(env.agent()))?;
    d.set_item("start", xy(env.start()))?;
    d.set_item("goal", xy(env.goal()))?;
    let movers: Vec<(u16, u16)> = env.mover_cells().iter().map(|c| xy(*c)).collect();
    d.set_item("movers", movers)?;
    let mut ascii = grid.to_ascii(env.start(), env.goal(), &[]).into_bytes();
    let stride = grid.cols() + 1;
    let mut mark = |c: rover_sim::grid::Cell, ch: u8| {
        let at = (grid.rows() - 1 - c.row as usize) * stride + c.col as usize;
        ascii[at] = ch;
    };
    for m in env.mover_cells() {
        mark(*m, b'M');
    }
    mark(env.agent(), b'A');
    d.set_item("ascii", String::from_utf8_lossy(&ascii).into_owned())?;
    Ok(d)
}

/// The arena, grid, rover, goal, movers and last lidar scan of a drive environment.
pub fn drive_snapshot<'py>(py: Python<'py>, gym: &DriveGym) -> PyResult<Bound<'py, PyDict>> {
    let world = gym.world();
    let grid = &gym.entry().task.grid;
    let d = PyDict::new(py);
    d.set_item("world", &gym.entry().name)?;
    d.set_item("size", world.size)?;
    d.set_item("blocked", blocked(py, grid)?)?;
    let s = gym.physics().rover_state();
    d.set_item("rover", (s.x, s.y, s.heading))?;
    d.set_item("radius", world.rover.radius)?;
    d.set_item("start", world.start)?;
    d.set_item("goal", gym.goal())?;
    d.set_item("time", gym.physics().time())?;
    let movers: Vec<(f32, f32, f32, f32)> = gym
        .physics()
        .mover_poses()
        .zip(&world.movers)
        .map(|(p, m)| {
            let r = match m.shape {
                MoverShape::Circle { radius } => radius,
                MoverShape::Box { half_extents } => half_extents.0.max(half_extents.1),
            };
            (p.x, p.y, p.heading, r)
        })
        .collect();
    d.set_item("movers", movers)?;
    let hits: Vec<(f32, f32)> = gym
        .last_scan()
        .map(|scan| {
            scan.beams
                .iter()
                .filter(|b| b.hit)
                .map(|b| {
                    let p = scan.point(b);
                    (p.x, p.y)
                })
                .collect()
        })
        .unwrap_or_default();
    d.set_item("lidar_hits", hits)?;
    Ok(d)
}
