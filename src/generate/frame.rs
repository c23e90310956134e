//! The arena as the generators see it (`Frame`: cells, their size, the passage width the
//! rover's growth leaves open, boxes over whole cells), and where a layout wants its start and
//! goal (`Ends`).

use super::GenOptions;
use crate::world::{Obstacle, RoverSpec};

/// The arena as the layouts see it: cells, their size and how wide a passage must be.
pub(super) struct Frame {
    /// Columns of the grid.
    pub(super) cols: usize,
    /// Rows of the grid.
    pub(super) rows: usize,
    /// Cell width, m.
    pub(super) cw: f32,
    /// Cell height, m.
    pub(super) ch: f32,
    /// Cells a passage needs across so that at least one stays free after growth.
    pub(super) passage: usize,
}

impl Frame {
    pub(super) fn new(options: &GenOptions) -> Frame {
        let (cols, rows) = options.cells;
        let (cw, ch) = (options.size.0 / cols as f32, options.size.1 / rows as f32);
        let cell = cw.min(ch);
        // The grid grows obstacles by what the rover's clearance exceeds half a cell
        // (docs/world-format.md); a wall inset by `inset` then blocks `grow` cells beyond it.
        let rover = RoverSpec::default();
        let inflation = (rover.radius + rover.margin - 0.5 * cell).max(0.0);
        let grow = if inflation <= Frame::inset(cell) {
            0
        } else {
            ((inflation - Frame::inset(cell)) / cell).ceil() as usize
        };
        Frame {
            cols,
            rows,
            cw,
            ch,
            passage: 1 + 2 * grow,
        }
    }

    fn inset(cell: f32) -> f32 {
        0.05 * cell
    }

    /// A box over cells `c0..=c1` x `r0..=r1`, inset so that it overlaps no other cell.
    pub(super) fn cell_box(&self, (c0, c1): (usize, usize), (r0, r1): (usize, usize)) -> Obstacle {
        let inset = Frame::inset(self.cw.min(self.ch));
        Obstacle::Box {
            center: (
                0.5 * (c0 + c1 + 1) as f32 * self.cw,
                0.5 * (r0 + r1 + 1) as f32 * self.ch,
            ),
            half_extents: (
                0.5 * (c1 - c0 + 1) as f32 * self.cw - inset,
                0.5 * (r1 - r0 + 1) as f32 * self.ch - inset,
            ),
            angle: 0.0,
        }
    }

    /// Marks the cells whose centre lies within `reach` of `(x, y)` in `covered` (a cols x rows
    /// map) and returns how many were not marked before: a layout's estimate of what it has
    /// blocked so far.
    pub(super) fn cover(&self, covered: &mut [bool], (x, y): (f32, f32), reach: f32) -> usize {
        let cells = |lo: f32, hi: f32, size: f32, n: usize| {
            ((lo / size).floor().max(0.0) as usize)..((hi / size).ceil().min(n as f32) as usize)
        };
        let mut count = 0;
        for row in cells(y - reach, y + reach, self.ch, self.rows) {
            for col in cells(x - reach, x + reach, self.cw, self.cols) {
                let (cx, cy) = ((col as f32 + 0.5) * self.cw, (row as f32 + 0.5) * self.ch);
                let i = row * self.cols + col;
                if !covered[i] && (cx - x).hypot(cy - y) < reach {
                    covered[i] = true;
                    count += 1;
                }
            }
        }
        count
    }

    /// Boxes covering exactly the `true` cells of a cols x rows wall map: runs along rows
    /// where they are longer than one cell, along columns otherwise.
    pub(super) fn wall_boxes(&self, wall: &[bool]) -> Vec<Obstacle> {
        let (cols, rows) = (self.cols, self.rows);
        let mut covered = vec![false; wall.len()];
        let open =
            |c: usize, r: usize, covered: &[bool]| wall[r * cols + c] && !covered[r * cols + c];
        let mut boxes = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                if !open(c, r, &covered) {
                    continue;
                }
                let mut c1 = c;
                while c1 + 1 < cols && open(c1 + 1, r, &covered) {
                    c1 += 1;
                }
                let mut r1 = r;
                if c1 == c {
                    while r1 + 1 < rows && open(c, r1 + 1, &covered) {
                        r1 += 1;
                    }
                }
                for rr in r..=r1 {
                    for cc in c..=c1 {
                        covered[rr * cols + cc] = true;
                    }
                }
                boxes.push(self.cell_box((c, c1), (r, r1)));
            }
        }
        boxes
    }
}

/// A part of the arena, as fractions of its columns and rows (`[from, to)` each).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Region {
    /// Columns, as fractions of the width.
    pub(super) cols: (f32, f32),
    /// Rows, as fractions of the height.
    pub(super) rows: (f32, f32),
}

impl Region {
    /// The western sixth.
    pub(super) const WEST: Region = Region {
        cols: (0.0, 0.17),
        rows: (0.0, 1.0),
    };
    /// The eastern sixth.
    pub(super) const EAST: Region = Region {
        cols: (0.83, 1.0),
        rows: (0.0, 1.0),
    };
    /// The southern sixth.
    pub(super) const SOUTH: Region = Region {
        cols: (0.0, 1.0),
        rows: (0.0, 0.17),
    };
    /// The northern sixth.
    pub(super) const NORTH: Region = Region {
        cols: (0.0, 1.0),
        rows: (0.83, 1.0),
    };
    /// The western sixth's middle third.
    pub(super) const WEST_MIDDLE: Region = Region {
        cols: (0.0, 0.17),
        rows: (0.33, 0.67),
    };
    /// The eastern sixth's middle third.
    pub(super) const EAST_MIDDLE: Region = Region {
        cols: (0.83, 1.0),
        rows: (0.33, 0.67),
    };
    /// The south-western corner.
    pub(super) const SOUTH_WEST: Region = Region {
        cols: (0.0, 0.2),
        rows: (0.0, 0.2),
    };
    /// The north-eastern corner.
    pub(super) const NORTH_EAST: Region = Region {
        cols: (0.8, 1.0),
        rows: (0.8, 1.0),
    };
    /// The middle tenth each way.
    pub(super) const CENTRE: Region = Region {
        cols: (0.45, 0.55),
        rows: (0.45, 0.55),
    };

    /// Whether cell (`col`, `row`) of a `cols` x `rows` grid lies in the region (its centre).
    pub(super) fn holds(self, col: usize, row: usize, cols: usize, rows: usize) -> bool {
        let x = (col as f32 + 0.5) / cols as f32;
        let y = (row as f32 + 0.5) / rows as f32;
        (self.cols.0..self.cols.1).contains(&x) && (self.rows.0..self.rows.1).contains(&y)
    }
}

/// Where a layout's start and goal go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Ends {
    /// Anywhere in the largest free region, far enough apart.
    Anywhere,
    /// The start in the first region and the goal in the second, far enough apart.
    Between(Region, Region),
}
