//! `OccupancyGrid`: which cells of the arena an obstacle (grown by the rover's clearance)
//! touches, following docs/world-format.md: overlap with the cell's open square, and with growth
//! g > 0, distance below g, the arena's walls included. Every geometric test is a parry query.

use rapier2d::parry::math::{Pose, Vector};
use rapier2d::parry::query;
use rapier2d::parry::shape::Cuboid;
use serde::{Deserialize, Serialize};

use crate::world::{TerrainMap, World};

/// Sample points per cell side where the ground is looked up.
const GROUND_SAMPLES: usize = 8;

/// A grid cell, `col` along x and `row` along y (row 0 at the bottom). Serialises as `[col, row]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(from = "[u16; 2]", into = "[u16; 2]")]
pub struct Cell {
    /// Column (x index).
    pub col: u16,
    /// Row (y index).
    pub row: u16,
}

impl Cell {
    /// A cell from column and row.
    pub const fn new(col: u16, row: u16) -> Cell {
        Cell { col, row }
    }

    /// Manhattan distance in moves.
    pub fn manhattan(self, other: Cell) -> u32 {
        (self.col.abs_diff(other.col) + self.row.abs_diff(other.row)) as u32
    }
}

impl From<[u16; 2]> for Cell {
    fn from([col, row]: [u16; 2]) -> Cell {
        Cell { col, row }
    }
}

impl From<Cell> for [u16; 2] {
    fn from(c: Cell) -> [u16; 2] {
        [c.col, c.row]
    }
}

/// The occupancy grid of a world: `cols x rows` cells, each free or blocked.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGrid {
    cols: usize,
    rows: usize,
    cell_w: f32,
    cell_h: f32,
    inflation: f32,
    blocked: Vec<bool>,
}

impl OccupancyGrid {
    /// Rasterises the world's obstacles.
    ///
    /// Each obstacle's pose and shape come from [`crate::world::Obstacle::shape`]; only the
    /// cells under its bounding box (grown by g) are tested.
    pub fn from_world(world: &World) -> OccupancyGrid {
        let (cols, rows) = (world.grid.cols, world.grid.rows);
        let (cell_w, cell_h) = (world.size.0 / cols as f32, world.size.1 / rows as f32);
        let half_short_side = 0.5 * cell_w.min(cell_h);
        let inflation = (world.rover.radius + world.rover.margin - half_short_side).max(0.0);
        // "Touching an edge does not count": test against the open square, i.e. a square
        // shrunk by a hair far below any meaningful geometry.
        let shrink = 1e-4 * cell_w.min(cell_h);
        let open_square = Cuboid::new(Vector::new(0.5 * cell_w - shrink, 0.5 * cell_h - shrink));
        let closed_square = Cuboid::new(Vector::new(0.5 * cell_w, 0.5 * cell_h));
        let mut grid = OccupancyGrid {
            cols,
            rows,
            cell_w,
            cell_h,
            inflation,
            blocked: vec![false; cols * rows],
        };
        for obstacle in &world.obstacles {
            let (pose, shape) = obstacle.shape();
            let aabb = shape.compute_aabb(&pose);
            let col_range = grid.index_range(
                aabb.mins.x - inflation,
                aabb.maxs.x + inflation,
                cell_w,
                cols,
            );
            let row_range = grid.index_range(
                aabb.mins.y - inflation,
                aabb.maxs.y + inflation,
                cell_h,
                rows,
            );
            for row in row_range {
                for col in col_range.clone() {
                    let i = row * cols + col;
                    if grid.blocked[i] {
                        continue;
                    }
                    let (x, y) = grid.cell_center(Cell::new(col as u16, row as u16));
                    let cell_pose = Pose::translation(x, y);
                    let hit = if inflation > 0.0 {
                        query::distance(&cell_pose, &closed_square, &pose, &*shape)
                            .map(|d| d.distance < inflation)
                    } else {
                        query::intersection_test(&cell_pose, &open_square, &pose, &*shape)
                            .map(|t| t.intersecting)
                    };
                    // Every shape here is a cuboid, ball or convex polygon, all supported.
                    grid.blocked[i] = hit.unwrap_or(true);
                }
            }
        }
        grid.block_impassable(&TerrainMap::new(world));
        if inflation > 0.0 {
            // The arena's walls are obstacles too: every border cell's square touches them,
            // so with g > 0 a rover at a border cell's centre would scrape the wall.
            for row in 0..rows {
                for col in 0..cols {
                    if row == 0 || col == 0 || row == rows - 1 || col == cols - 1 {
                        grid.blocked[row * cols + col] = true;
                    }
                }
            }
        }
        grid
    }

    /// A grid from explicit blocked flags (row-major, row 0 at the bottom), for tests and tools.
    pub fn from_blocked(
        cols: usize,
        rows: usize,
        cell_size: f32,
        blocked: Vec<bool>,
    ) -> OccupancyGrid {
        assert_eq!(
            blocked.len(),
            cols * rows,
            "blocked flags must cover cols x rows"
        );
        OccupancyGrid {
            cols,
            rows,
            cell_w: cell_size,
            cell_h: cell_size,
            inflation: 0.0,
            blocked,
        }
    }

    /// Blocks every cell where the rover's footprint (the cell grown by the inflation) would
    /// touch impassable ground (water): a sample point of it on such ground. Nothing for a
    /// world without terrain.
    fn block_impassable(&mut self, terrain: &TerrainMap) {
        if !terrain.is_some() {
            return;
        }
        for index in 0..self.cols * self.rows {
            let cell = self.cell_of_index(index);
            let wet = !self.blocked[index]
                && self.sample_points(cell, self.inflation).any(|(x, y)| {
                    terrain
                        .ground_at(x, y)
                        .is_some_and(|g| g.props().is_impassable())
                });
            self.blocked[index] |= wet;
        }
    }

    /// 8 x 8 points evenly over a cell grown by `grow` metres on each side, row by row from the
    /// bottom left: where the ground under a cell is looked up.
    pub fn sample_points(&self, cell: Cell, grow: f32) -> impl Iterator<Item = (f32, f32)> {
        let (cx, cy) = self.cell_center(cell);
        let (sw, sh) = (self.cell_w + 2.0 * grow, self.cell_h + 2.0 * grow);
        let n = GROUND_SAMPLES as f32;
        (0..GROUND_SAMPLES * GROUND_SAMPLES).map(move |k| {
            let (i, j) = ((k % GROUND_SAMPLES) as f32, (k / GROUND_SAMPLES) as f32);
            (
                cx - 0.5 * sw + (i + 0.5) * sw / n,
                cy - 0.5 * sh + (j + 0.5) * sh / n,
            )
        })
    }

    fn index_range(&self, lo: f32, hi: f32, size: f32, count: usize) -> std::ops::Range<usize> {
        let first = (lo / size).floor().max(0.0) as usize;
        let last = ((hi / size).ceil().max(0.0) as usize).min(count);
        first.min(count)..last
    }

    /// Number of columns (cells along x).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of rows (cells along y).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Cell width and height in metres.
    pub fn cell_size(&self) -> (f32, f32) {
        (self.cell_w, self.cell_h)
    }

    /// How far obstacles were grown before rasterising, in metres (g of docs/world-format.md).
    pub fn inflation(&self) -> f32 {
        self.inflation
    }

    /// Row-major index of a cell.
    #[inline]
    pub fn index(&self, cell: Cell) -> usize {
        cell.row as usize * self.cols + cell.col as usize
    }

    /// The cell of a row-major index.
    #[inline]
    pub fn cell_of_index(&self, index: usize) -> Cell {
        Cell::new((index % self.cols) as u16, (index / self.cols) as u16)
    }

    /// Whether a cell inside the grid is blocked.
    #[inline]
    pub fn is_blocked(&self, cell: Cell) -> bool {
        self.blocked[self.index(cell)]
    }

    /// Whether a signed (col, row) lies inside the grid.
    #[inline]
    pub fn contains(&self, col: i32, row: i32) -> bool {
        col >= 0 && row >= 0 && (col as usize) < self.cols && (row as usize) < self.rows
    }

    /// Marks a cell inside the grid blocked or free (the closed loop's observed cells).
    pub fn set_blocked(&mut self, cell: Cell, blocked: bool) {
        let i = self.index(cell);
        self.blocked[i] = blocked;
    }

    /// The blocked flags, row-major, row 0 at the bottom.
    pub fn blocked_flags(&self) -> &[bool] {
        &self.blocked
    }

    /// Number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.blocked.iter().filter(|b| **b).count()
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.blocked.len() - self.blocked_count()
    }

    /// Blocked cells over all cells.
    pub fn obstacle_ratio(&self) -> f64 {
        self.blocked_count() as f64 / (self.cols * self.rows) as f64
    }

    /// The cell containing a point in metres (points on the far edge go to the last cell).
    pub fn cell_at(&self, x: f32, y: f32) -> Cell {
        let col = ((x / self.cell_w).floor().max(0.0) as usize).min(self.cols - 1);
        let row = ((y / self.cell_h).floor().max(0.0) as usize).min(self.rows - 1);
        Cell::new(col as u16, row as u16)
    }

    /// The centre of a cell in metres.
    pub fn cell_center(&self, cell: Cell) -> (f32, f32) {
        (
            (cell.col as f32 + 0.5) * self.cell_w,
            (cell.row as f32 + 0.5) * self.cell_h,
        )
    }

    /// Free 4-neighbours of a cell, in the order up, down, left, right.
    pub fn free_neighbours(&self, cell: Cell) -> impl Iterator<Item = Cell> + '_ {
        const STEPS: [(i32, i32); 4] = [(0, 1), (0, -1), (-1, 0), (1, 0)];
        STEPS.iter().filter_map(move |(dc, dr)| {
            let (c, r) = (cell.col as i32 + dc, cell.row as i32 + dr);
            let next = Cell::new(c as u16, r as u16);
            (self.contains(c, r) && !self.is_blocked(next)).then_some(next)
        })
    }

    /// Whether any of the 8 neighbours of a cell is blocked or off the grid edge.
    pub fn near_obstacle(&self, cell: Cell) -> bool {
        (-1..=1).any(|dr| {
            (-1..=1).any(|dc| {
                let (c, r) = (cell.col as i32 + dc, cell.row as i32 + dr);
                (dc, dr) != (0, 0)
                    && self.contains(c, r)
                    && self.is_blocked(Cell::new(c as u16, r as u16))
            })
        })
    }

    /// The map as text, top row first as the arena is drawn: `#` blocked, `.` free,
    /// `S` start, `G` goal, `*` path cells.
    pub fn to_ascii(&self, start: Cell, goal: Cell, path: &[Cell]) -> String {
        let mut chars: Vec<u8> = self
            .blocked
            .iter()
            .map(|b| if *b { b'#' } else { b'.' })
            .collect();
        for cell in path {
            chars[self.index(*cell)] = b'*';
        }
        chars[self.index(start)] = b'S';
        chars[self.index(goal)] = b'G';
        let mut out = String::with_capacity((self.cols + 1) * self.rows);
        for row in (0..self.rows).rev() {
            out.push_str(
                std::str::from_utf8(&chars[row * self.cols..(row + 1) * self.cols]).unwrap_or(""),
            );
            out.push('\n');
        }
        out
    }
}
