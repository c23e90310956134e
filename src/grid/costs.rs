//! The ground under the grid: each free cell's traversal cost, the seconds per metre at the
//! speed its ground lets the rover hold ([`GroundProps::speed`] at the rover's top wheel
//! speed), averaged over the cell's area (the rasteriser's 8 x 8 sample points, each taking
//! the ground the later-wins rule gives there). A move costs the cell it enters: its seconds
//! per metre times the cell's side along the move. (Impassable ground is blocked by the
//! rasteriser, like an obstacle.)

use serde::Serialize;

use super::occupancy::{Cell, OccupancyGrid};
use crate::world::{Ground, GroundProps, TerrainMap, World};

/// The traversal costs of a world with terrain.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellCosts {
    /// Seconds per metre of each cell, row-major, row 0 at the bottom (infinite: blocked).
    seconds_per_metre: Vec<f32>,
    /// The ground covering most of each cell (`None`: the rover's ideal ground).
    ground: Vec<Option<Ground>>,
    /// The smallest seconds per metre of any free cell: the cost-aware A*'s heuristic drives
    /// everything at this speed, and the `time` reward counts moves in its units.
    fastest: f32,
    /// The cell side along x and along y, m.
    cell_size: (f32, f32),
}

impl CellCosts {
    /// The costs of `world`'s cells on its rasterised `grid`; `None` for a world without
    /// terrain (every move then costs the same).
    pub fn of(world: &World, grid: &OccupancyGrid) -> Option<CellCosts> {
        let map = TerrainMap::new(world);
        if !map.is_some() {
            return None;
        }
        let top = world.rover.max_wheel_speed;
        // The ideal ground's speed is the rover's own: its traction never limits a cruise.
        let ideal = GroundProps::ideal(1.0);
        let pace = |g: Option<Ground>| 1.0 / g.map_or(ideal, Ground::props).speed(top);
        let cells = grid.cols() * grid.rows();
        let (mut seconds_per_metre, mut ground) = (vec![f32::INFINITY; cells], vec![None; cells]);
        for index in 0..cells {
            let cell = grid.cell_of_index(index);
            let grounds: Vec<Option<Ground>> = grid
                .sample_points(cell, 0.0)
                .map(|(x, y)| map.ground_at(x, y))
                .collect();
            ground[index] = most_common(&grounds);
            if !grid.is_blocked(cell) {
                let total: f32 = grounds.iter().map(|g| pace(*g)).sum();
                seconds_per_metre[index] = total / grounds.len() as f32;
            }
        }
        // No free cell at all leaves the heuristic at zero (still admissible).
        let fastest = Some(
            seconds_per_metre
                .iter()
                .copied()
                .fold(f32::INFINITY, f32::min),
        )
        .filter(|s| s.is_finite())
        .unwrap_or(0.0);
        Some(CellCosts {
            seconds_per_metre,
            ground,
            fastest,
            cell_size: grid.cell_size(),
        })
    }

    /// Seconds per metre of a cell (infinite: blocked).
    pub fn seconds_per_metre(&self, index: usize) -> f32 {
        self.seconds_per_metre[index]
    }

    /// Every cell's seconds per metre, row-major.
    pub fn all_seconds_per_metre(&self) -> &[f32] {
        &self.seconds_per_metre
    }

    /// The ground covering most of a cell.
    pub fn ground(&self, index: usize) -> Option<Ground> {
        self.ground[index]
    }

    /// The seconds the move from `from` into the 4-neighbour `to` (row-major index `to_index`)
    /// takes: the entered cell's seconds per metre times the side crossed.
    pub fn move_seconds(&self, from: Cell, to: Cell, to_index: usize) -> f32 {
        let side = if from.row == to.row {
            self.cell_size.0
        } else {
            self.cell_size.1
        };
        self.seconds_per_metre[to_index] * side
    }

    /// The smallest seconds per metre of any free cell (the fastest ground's pace).
    pub fn quickest_pace(&self) -> f32 {
        self.fastest
    }

    /// The seconds of the quickest possible move: the fastest cell's pace over the shorter
    /// cell side (the `time` reward's unit).
    pub fn quickest_move_seconds(&self) -> f32 {
        self.fastest * self.cell_size.0.min(self.cell_size.1)
    }

    /// A lower bound on the seconds from `from` to `to`: their Manhattan distance in metres at
    /// the fastest ground's speed.
    pub fn lower_bound(&self, from: Cell, to: Cell) -> f32 {
        let dx = from.col.abs_diff(to.col) as f32 * self.cell_size.0;
        let dy = from.row.abs_diff(to.row) as f32 * self.cell_size.1;
        (dx + dy) * self.fastest
    }

    /// The seconds a path of 4-neighbour cells takes (its first cell is where it starts).
    pub fn path_seconds(&self, grid: &OccupancyGrid, path: &[Cell]) -> f64 {
        path.windows(2)
            .map(|w| f64::from(self.move_seconds(w[0], w[1], grid.index(w[1]))))
            .sum()
    }
}

/// The value that occurs most often (the first of equals, in order of first appearance).
fn most_common(grounds: &[Option<Ground>]) -> Option<Ground> {
    let mut best = (None, 0);
    for (i, g) in grounds.iter().enumerate() {
        if grounds[..i].contains(g) {
            continue;
        }
        let count = grounds.iter().filter(|h| *h == g).count();
        if count > best.1 {
            best = (*g, count);
        }
    }
    best.0
}
