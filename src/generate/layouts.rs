//! The four classic layouts a generator draws (and the dispatch to the courses): obstacles in metres from a seeded random stream.
//! Walls are boxes over whole cells, inset a little so they block only the cells they cover;
//! passages are wide enough that the rover's growth on the grid leaves them open.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier2d::parry::math::Vector;
use rapier2d::parry::transformation::convex_hull;

use super::GenKind;
use super::courses;
use super::frame::{Ends, Frame, Region};
use crate::world::Obstacle;

/// A concrete layout (what `mixed` resolves to, or a kind's own).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// See [`GenKind::Rocks`].
    Rocks,
    /// See [`GenKind::Orchard`].
    Orchard,
    /// See [`GenKind::Maze`].
    Maze,
    /// See [`GenKind::Rooms`].
    Rooms,
    /// See [`GenKind::UTraps`].
    UTraps,
    /// See [`GenKind::Serpentine`].
    Serpentine,
    /// See [`GenKind::Corridor`].
    Corridor,
    /// See [`GenKind::Open`].
    Open,
    /// See [`GenKind::Dense`].
    Dense,
    /// See [`GenKind::Slalom`].
    Slalom,
    /// See [`GenKind::Rings`].
    Rings,
}

impl Layout {
    /// The four layouts `mixed` draws from, in its order.
    pub const MIXED: [Layout; 4] = [Layout::Rocks, Layout::Orchard, Layout::Maze, Layout::Rooms];

    /// The layout of a kind other than `mixed`.
    pub(super) fn of(kind: GenKind) -> Layout {
        match kind {
            GenKind::Orchard => Layout::Orchard,
            GenKind::Maze => Layout::Maze,
            GenKind::Rooms => Layout::Rooms,
            GenKind::UTraps => Layout::UTraps,
            GenKind::Serpentine => Layout::Serpentine,
            GenKind::Corridor => Layout::Corridor,
            GenKind::Open => Layout::Open,
            GenKind::Dense => Layout::Dense,
            GenKind::Slalom => Layout::Slalom,
            GenKind::Rings => Layout::Rings,
            GenKind::Rocks | GenKind::Mixed => Layout::Rocks,
        }
    }

    /// The kind that names this layout.
    pub fn kind(self) -> GenKind {
        match self {
            Layout::Rocks => GenKind::Rocks,
            Layout::Orchard => GenKind::Orchard,
            Layout::Maze => GenKind::Maze,
            Layout::Rooms => GenKind::Rooms,
            Layout::UTraps => GenKind::UTraps,
            Layout::Serpentine => GenKind::Serpentine,
            Layout::Corridor => GenKind::Corridor,
            Layout::Open => GenKind::Open,
            Layout::Dense => GenKind::Dense,
            Layout::Slalom => GenKind::Slalom,
            Layout::Rings => GenKind::Rings,
        }
    }

    /// The obstacles of one draw.
    pub(super) fn draw(self, frame: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
        match self {
            Layout::Rocks => rocks(frame, density, rng),
            Layout::Orchard => orchard(frame, density, rng),
            Layout::Maze => maze(frame, density, rng),
            Layout::Rooms => rooms(frame, density, rng),
            Layout::UTraps => courses::u_traps(frame, density, rng),
            Layout::Serpentine => courses::serpentine(frame, density, rng),
            Layout::Corridor => courses::corridor(frame, density, rng),
            Layout::Open => courses::open(frame, density, rng),
            Layout::Dense => courses::dense(frame, density, rng),
            Layout::Slalom => courses::slalom(frame, density, rng),
            Layout::Rings => courses::rings(frame, density, rng),
        }
    }

    /// Where its start and goal go: the courses put them where the course tests the planner.
    pub(super) fn ends(self) -> Ends {
        match self {
            Layout::Rocks | Layout::Orchard | Layout::Maze | Layout::Rooms | Layout::Dense => {
                Ends::Anywhere
            }
            Layout::UTraps => Ends::Between(Region::WEST_MIDDLE, Region::EAST_MIDDLE),
            Layout::Corridor | Layout::Slalom => Ends::Between(Region::WEST, Region::EAST),
            Layout::Serpentine => Ends::Between(Region::SOUTH, Region::NORTH),
            Layout::Open => Ends::Between(Region::SOUTH_WEST, Region::NORTH_EAST),
            Layout::Rings => Ends::Between(Region::WEST, Region::CENTRE),
        }
    }
}

/// Convex rocks (polygons of 5 to 9 hull points) and round boulders, mostly small, until
/// about `density` of the cells are covered.
fn rocks(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let (width, height) = (f.cols as f32 * f.cw, f.rows as f32 * f.ch);
    let cell = f.cw.min(f.ch);
    let target = (density * (f.cols * f.rows) as f32) as usize;
    let mut covered = vec![false; f.cols * f.rows];
    let mut count = 0;
    let mut obstacles = Vec::new();
    while count < target && obstacles.len() < 4 * f.cols * f.rows {
        let u: f32 = rng.random();
        let r = cell * (0.35 + 1.4 * u * u);
        let (x, y) = (
            rng.random_range(r..(width - r).max(r + 1e-3)),
            rng.random_range(r..(height - r).max(r + 1e-3)),
        );
        let obstacle = if rng.random_bool(0.3) {
            Obstacle::Circle {
                center: (x, y),
                radius: r,
            }
        } else {
            let n = rng.random_range(5..=9);
            let (sx, sy) = (rng.random_range(0.6..1.0f32), rng.random_range(0.6..1.0f32));
            let turn: f32 = rng.random_range(0.0..std::f32::consts::TAU);
            let points: Vec<Vector> = (0..n)
                .map(|k| {
                    let a =
                        (k as f32 + rng.random_range(-0.3..0.3)) * std::f32::consts::TAU / n as f32;
                    let rr = r * rng.random_range(0.7..1.0f32);
                    let (px, py) = (rr * sx * a.cos(), rr * sy * a.sin());
                    let (c, s) = (turn.cos(), turn.sin());
                    // Millimetres before the hull, so the hull is convex in the numbers written.
                    Vector::new(
                        super::round3(x + c * px - s * py),
                        super::round3(y + s * px + c * py),
                    )
                })
                .collect();
            let hull = convex_hull(&points);
            if hull.len() < 3 {
                continue;
            }
            Obstacle::Polygon {
                points: hull.iter().map(|p| (p.x, p.y)).collect(),
            }
        };
        // Coverage estimate: cells whose centre lies within the rock's reach plus half a cell.
        count += f.cover(&mut covered, (x, y), 0.85 * r + 0.5 * cell);
        obstacles.push(obstacle);
    }
    obstacles
}

/// Rows of round trees (along x or y), a headland at each end, `density` of the tree
/// positions planted, and one or two cross aisles through every row.
fn orchard(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let along_x = rng.random_bool(0.5);
    let cell = f.cw.min(f.ch);
    let (length, across) = if along_x {
        (f.cols as f32 * f.cw, f.rows as f32 * f.ch)
    } else {
        (f.rows as f32 * f.ch, f.cols as f32 * f.cw)
    };
    let spacing = cell * rng.random_range((f.passage + 2)..=(f.passage + 3)) as f32;
    // Canopies overlap along a row: gaps come from missing trees and aisles only.
    let step = cell * rng.random_range(0.8..1.05f32);
    let rows = ((across - 2.0 * cell) / spacing).floor().max(1.0) as usize;
    let first = 0.5 * (across - (rows - 1) as f32 * spacing);
    let aisles: Vec<f32> = (0..rng.random_range(1..=2))
        .map(|_| rng.random_range(0.25 * length..0.75 * length))
        .collect();
    let aisle_half = 0.5 * (f.passage as f32 + 1.5) * cell;
    let mut trees = Vec::new();
    for k in 0..rows {
        // On a cell's centre line, so that a row blocks one cell across.
        let v = ((first + k as f32 * spacing) / cell).floor() * cell + 0.5 * cell;
        let start = cell * rng.random_range(2.0..4.0f32);
        let end = length - cell * rng.random_range(2.0..4.0f32);
        let mut u = start;
        while u < end {
            let in_aisle = aisles.iter().any(|a| (u - a).abs() < aisle_half);
            if !in_aisle && rng.random::<f32>() < density {
                let radius = cell * rng.random_range(0.3..0.45f32);
                let (du, dv) = (
                    rng.random_range(-0.08..0.08f32) * cell,
                    rng.random_range(-0.08..0.08f32) * cell,
                );
                let (a, b) = (u + du, v + dv);
                let center = if along_x { (a, b) } else { (b, a) };
                trees.push(Obstacle::Circle { center, radius });
            }
            u += step;
        }
    }
    trees
}

/// A maze on a lattice of passages one passage wide, walls one cell thick: a random
/// depth-first spanning tree, then `1 - density` of the remaining walls knocked out for loops.
fn maze(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let pitch = f.passage + 1;
    let (nx, ny) = ((f.cols + 1) / pitch, (f.rows + 1) / pitch);
    if nx < 2 || ny < 2 {
        return Vec::new();
    }
    let (cols, rows) = (f.cols, f.rows);
    let mut wall = vec![false; cols * rows];
    for i in 0..nx - 1 {
        let c = i * pitch + f.passage;
        for r in 0..rows {
            wall[r * cols + c] = true;
        }
    }
    for j in 0..ny - 1 {
        let r = j * pitch + f.passage;
        for c in 0..cols {
            wall[r * cols + c] = true;
        }
    }
    // Lattice edges: (i, j, horizontal) joins (i, j)-(i+1, j); vertical joins (i, j)-(i, j+1).
    // The last lattice cell of a row or column also takes the cells left over at the edge.
    let span = |i: usize, n: usize, cells: usize| {
        if i + 1 == n {
            cells - i * pitch
        } else {
            f.passage
        }
    };
    let open_edge = |wall: &mut Vec<bool>, i: usize, j: usize, horizontal: bool| {
        let across = if horizontal {
            span(j, ny, rows)
        } else {
            span(i, nx, cols)
        };
        for k in 0..across {
            let (c, r) = if horizontal {
                (i * pitch + f.passage, j * pitch + k)
            } else {
                (i * pitch + k, j * pitch + f.passage)
            };
            wall[r * cols + c] = false;
        }
    };
    let mut seen = vec![false; nx * ny];
    let mut stack = vec![(rng.random_range(0..nx), rng.random_range(0..ny))];
    seen[stack[0].1 * nx + stack[0].0] = true;
    let mut closed: Vec<(usize, usize, bool)> = Vec::new();
    while let Some(&(i, j)) = stack.last() {
        let mut options = Vec::with_capacity(4);
        if i + 1 < nx && !seen[j * nx + i + 1] {
            options.push((i + 1, j, (i, j, true)));
        }
        if i > 0 && !seen[j * nx + i - 1] {
            options.push((i - 1, j, (i - 1, j, true)));
        }
        if j + 1 < ny && !seen[(j + 1) * nx + i] {
            options.push((i, j + 1, (i, j, false)));
        }
        if j > 0 && !seen[(j - 1) * nx + i] {
            options.push((i, j - 1, (i, j - 1, false)));
        }
        if options.is_empty() {
            stack.pop();
            continue;
        }
        let (ni, nj, (ei, ej, h)) = options[rng.random_range(0..options.len())];
        open_edge(&mut wall, ei, ej, h);
        seen[nj * nx + ni] = true;
        stack.push((ni, nj));
    }
    for j in 0..ny {
        for i in 0..nx {
            for h in [true, false] {
                let inside = if h { i + 1 < nx } else { j + 1 < ny };
                let r = if h { j * pitch } else { j * pitch + f.passage };
                let c = if h { i * pitch + f.passage } else { i * pitch };
                if inside && wall[r * cols + c] {
                    closed.push((i, j, h));
                }
            }
        }
    }
    for (i, j, h) in closed {
        if rng.random::<f32>() >= density {
            open_edge(&mut wall, i, j, h);
        }
    }
    f.wall_boxes(&wall)
}

/// Rooms between wall lines one cell thick, joined by doorways one passage wide (a random
/// spanning tree of doors, plus extra doors on `1 - density` of the other walls), with a
/// table or a pillar in some rooms.
fn rooms(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let min_room = (f.passage + 4).max(5);
    let xs = wall_lines(f.cols, min_room, rng);
    let ys = wall_lines(f.rows, min_room, rng);
    let plan = RoomPlan { f, xs, ys };
    let (cols, rows) = (f.cols, f.rows);
    let mut wall = vec![false; cols * rows];
    for &c in &plan.xs {
        for r in 0..rows {
            wall[r * cols + c] = true;
        }
    }
    for &r in &plan.ys {
        for c in 0..cols {
            wall[r * cols + c] = true;
        }
    }
    plan.open_doors(&mut wall, density, rng);
    let mut obstacles = f.wall_boxes(&wall);
    plan.furnish(&mut obstacles, rng);
    obstacles
}

/// Where the wall lines across `n` cells go: 2 to 5 rooms of at least `min_room` cells where
/// they fit (one room otherwise), each line jittered by a cell.
fn wall_lines(n: usize, min_room: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let most = ((n + 1) / (min_room + 1)).max(1);
    let parts = if most >= 2 {
        rng.random_range(2..=most.min(5))
    } else {
        1
    };
    (1..parts)
        .map(|k| {
            let at = (k * n) / parts;
            let jitter = rng.random_range(-1..=1i32);
            (at as i32 + jitter).clamp(1, n as i32 - 2) as usize
        })
        .collect()
}

/// The rooms of [`rooms`]: the wall columns `xs` and rows `ys` of a frame.
struct RoomPlan<'a> {
    f: &'a Frame,
    xs: Vec<usize>,
    ys: Vec<usize>,
}

impl RoomPlan<'_> {
    /// The cells of room `i` along an axis between consecutive wall `lines` (of `n` cells).
    fn bounds(lines: &[usize], n: usize, i: usize) -> (usize, usize) {
        let lo = if i == 0 { 0 } else { lines[i - 1] + 1 };
        let hi = if i == lines.len() {
            n - 1
        } else {
            lines[i] - 1
        };
        (lo, hi)
    }

    /// Room (i, j)'s columns and rows.
    fn room(&self, i: usize, j: usize) -> ((usize, usize), (usize, usize)) {
        (
            Self::bounds(&self.xs, self.f.cols, i),
            Self::bounds(&self.ys, self.f.rows, j),
        )
    }

    /// A doorway between room (i, j) and (i+1, j) (`horizontal`: through the wall column)
    /// or (i, j+1), at a random place along the wall.
    fn door(&self, wall: &mut [bool], rng: &mut ChaCha8Rng, i: usize, j: usize, horizontal: bool) {
        let ((c0, c1), (r0, r1)) = self.room(i, j);
        let (lo, hi) = if horizontal { (r0, r1) } else { (c0, c1) };
        let span = hi + 1 - lo;
        let width = self.f.passage.min(span);
        let offset = lo + rng.random_range(0..=span - width);
        for k in offset..offset + width {
            let (c, r) = if horizontal {
                (self.xs[i], k)
            } else {
                (k, self.ys[j])
            };
            wall[r * self.f.cols + c] = false;
        }
    }

    /// A random spanning tree of doors (Kruskal over shuffled walls), then a door in each
    /// other wall with probability `1 - density`.
    fn open_doors(&self, wall: &mut [bool], density: f32, rng: &mut ChaCha8Rng) {
        let (nx, ny) = (self.xs.len() + 1, self.ys.len() + 1);
        let mut edges: Vec<(usize, usize, bool)> = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                if i + 1 < nx {
                    edges.push((i, j, true));
                }
                if j + 1 < ny {
                    edges.push((i, j, false));
                }
            }
        }
        let mut parent: Vec<usize> = (0..nx * ny).collect();
        fn root(parent: &mut [usize], mut a: usize) -> usize {
            while parent[a] != a {
                parent[a] = parent[parent[a]];
                a = parent[a];
            }
            a
        }
        for k in (1..edges.len()).rev() {
            edges.swap(k, rng.random_range(0..=k));
        }
        for (i, j, h) in edges {
            let (a, b) = (
                j * nx + i,
                if h { j * nx + i + 1 } else { (j + 1) * nx + i },
            );
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            if ra != rb {
                parent[ra] = rb;
                self.door(wall, rng, i, j, h);
            } else if rng.random::<f32>() >= density {
                self.door(wall, rng, i, j, h);
            }
        }
    }

    /// A table (a box) or a pillar (a disc) in half the rooms with room around it.
    fn furnish(&self, obstacles: &mut Vec<Obstacle>, rng: &mut ChaCha8Rng) {
        let f = self.f;
        let clear = f.passage + 1;
        for j in 0..self.ys.len() + 1 {
            for i in 0..self.xs.len() + 1 {
                let ((c0, c1), (r0, r1)) = self.room(i, j);
                if c1 < c0 + 2 * clear + 1 || r1 < r0 + 2 * clear + 1 || !rng.random_bool(0.5) {
                    continue;
                }
                let c = rng.random_range(c0 + clear..=c1 - clear);
                let r = rng.random_range(r0 + clear..=r1 - clear);
                let (x, y) = ((c as f32 + 0.5) * f.cw, (r as f32 + 0.5) * f.ch);
                obstacles.push(if rng.random_bool(0.5) {
                    Obstacle::Box {
                        center: (x, y),
                        half_extents: (
                            f.cw * rng.random_range(0.4..1.2f32),
                            f.ch * rng.random_range(0.3..0.8f32),
                        ),
                        angle: rng.random_range(-0.4..0.4f32),
                    }
                } else {
                    Obstacle::Circle {
                        center: (x, y),
                        radius: f.cw.min(f.ch) * rng.random_range(0.3..0.6f32),
                    }
                });
            }
        }
    }
}
