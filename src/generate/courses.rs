//! The obstacle courses a generator draws, each a test of one thing a planner must get right:
//! `u-traps` (pens that trap a greedy walk), `serpentine` (a zig-zag far longer than the
//! arena), `corridor` (one narrow winding way), `open` (almost nothing in the way), `dense`
//! (clutter everywhere), `slalom` (fences with offset gates) and `rings` (nested rings round
//! the goal). Walls are whole cells (boxes from [`Frame::wall_boxes`]); every passage is at
//! least [`Frame`]'s passage wide, so the rover's growth on the grid leaves it open.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::frame::Frame;
use crate::world::Obstacle;

/// A map of wall cells, row by row.
struct Walls {
    cols: usize,
    rows: usize,
    cells: Vec<bool>,
}

impl Walls {
    fn new(f: &Frame, filled: bool) -> Walls {
        Walls {
            cols: f.cols,
            rows: f.rows,
            cells: vec![filled; f.cols * f.rows],
        }
    }

    /// Sets cells `c0..=c1` x `r0..=r1` (clipped to the grid) to `wall`.
    fn set(&mut self, (c0, c1): (usize, usize), (r0, r1): (usize, usize), wall: bool) {
        for r in r0..=r1.min(self.rows - 1) {
            for c in c0..=c1.min(self.cols - 1) {
                self.cells[r * self.cols + c] = wall;
            }
        }
    }
}

/// Two to four U-shaped pens in a row across the middle of the arena, each open to the west
/// (toward the start) with its back wall to the east (toward the goal), `density` of the
/// height tall; a walk that heads straight for the goal ends in one.
pub(super) fn u_traps(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let p = f.passage;
    let mut walls = Walls::new(f, false);
    let n = rng
        .random_range(2..=4usize)
        .min((f.cols / (3 * p + 3)).max(1));
    let slot = f.cols / (n + 1);
    let room = f.rows.saturating_sub(2 * p + 2);
    let tall = ((density * f.rows as f32) as usize).clamp(2 * p + 3, room.max(2 * p + 3));
    for k in 1..=n {
        let back = k * slot;
        let depth = (slot / 2).max(p + 1).min(back);
        // Centred on the middle rows, where the start and goal are, a cell or two off.
        let top = f.rows.saturating_sub(tall + p + 1);
        let middle = f.rows.saturating_sub(tall) / 2;
        let r0 = (middle + rng.random_range(0..=2))
            .saturating_sub(1)
            .clamp((p + 1).min(top), top);
        let r1 = r0 + tall - 1;
        walls.set((back, back), (r0, r1), true);
        walls.set((back - depth, back), (r0, r0), true);
        walls.set((back - depth, back), (r1, r1), true);
    }
    f.wall_boxes(&walls.cells)
}

/// Walls across the arena from side to side, each with a gap at the end opposite the last
/// one's: the way from south to north zig-zags through all of them. `density` of the walls
/// are drawn (fewer give shortcuts).
pub(super) fn serpentine(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let p = f.passage;
    let mut walls = Walls::new(f, false);
    let mut row = p + rng.random_range(1..=2);
    let mut gap_east = rng.random_bool(0.5);
    while row + p + 1 < f.rows {
        if rng.random::<f32>() < density {
            let gap = p + rng.random_range(0..=1);
            let (c0, c1) = if gap_east {
                (0, (f.cols - 1).saturating_sub(gap))
            } else {
                (gap, f.cols - 1)
            };
            walls.set((c0, c1), (row, row), true);
        }
        gap_east = !gap_east;
        row += p + 1 + rng.random_range(1..=2);
    }
    f.wall_boxes(&walls.cells)
}

/// Everything blocked but one corridor, a passage wide, winding from the west edge to the
/// east edge on a lattice (a random depth-first walk); `1 - density` of the lattice links
/// beside it are opened as dead ends.
pub(super) fn corridor(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let p = f.passage;
    let pitch = p + 1;
    let (nx, ny) = ((f.cols - 1) / pitch, (f.rows - 1) / pitch);
    let mut walls = Walls::new(f, true);
    if nx < 2 || ny < 2 {
        return Vec::new();
    }
    // Node (i, j) is the passage square at cells (1 + i pitch, 1 + j pitch).
    let node = |i: usize, j: usize| (1 + i * pitch, 1 + j * pitch);
    let carve = |walls: &mut Walls, (i, j): (usize, usize), (k, l): (usize, usize)| {
        let ((c0, r0), (c1, r1)) = (node(i.min(k), j.min(l)), node(i.max(k), j.max(l)));
        walls.set((c0, c1 + p - 1), (r0, r1 + p - 1), false);
    };
    let mut seen = vec![false; nx * ny];
    let start = (0, rng.random_range(0..ny));
    let mut path = vec![start];
    seen[start.1 * nx] = true;
    // A depth-first walk: the corridor is its stack the first time it stands in the east
    // column after visiting half the lattice (the longest such stack if it never does).
    let (mut visited, mut longest): (usize, Vec<(usize, usize)>) = (1, Vec::new());
    while let Some(&(i, j)) = path.last() {
        if i + 1 == nx {
            if path.len() > longest.len() {
                longest.clone_from(&path);
            }
            if 2 * visited >= nx * ny {
                break;
            }
        }
        let next: Vec<(usize, usize)> = [(1i32, 0i32), (0, 1), (0, -1), (-1, 0)]
            .iter()
            .map(|&(di, dj)| (i as i32 + di, j as i32 + dj))
            .filter(|&(a, b)| a >= 0 && b >= 0 && (a as usize) < nx && (b as usize) < ny)
            .map(|(a, b)| (a as usize, b as usize))
            .filter(|&(a, b)| !seen[b * nx + a])
            .collect();
        if next.is_empty() {
            path.pop();
            continue;
        }
        let to = next[rng.random_range(0..next.len())];
        seen[to.1 * nx + to.0] = true;
        visited += 1;
        path.push(to);
    }
    let path = longest;
    for pair in path.windows(2) {
        carve(&mut walls, pair[0], pair[1]);
    }
    // Its ends reach the west and east edges, where the start and goal go.
    let ((c0, r0), (c1, r1)) = (
        node(path[0].0, path[0].1),
        node(nx - 1, path[path.len() - 1].1),
    );
    walls.set((0, c0 + p - 1), (r0, r0 + p - 1), false);
    walls.set((c1, f.cols - 1), (r1, r1 + p - 1), false);
    // Dead ends off the corridor.
    for &(i, j) in &path {
        for (a, b) in [(i + 1, j), (i, j + 1)] {
            if a < nx && b < ny && !path.contains(&(a, b)) && rng.random::<f32>() >= density {
                carve(&mut walls, (i, j), (a, b));
            }
        }
    }
    f.wall_boxes(&walls.cells)
}

/// An open field: a few round boulders and rotated boxes until `density` of the cells are
/// covered (default 4%); the start and goal at opposite corners.
pub(super) fn open(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    clutter(f, density, (0.6, 1.6), rng)
}

/// Clutter everywhere: small discs and rotated boxes until `density` of the cells are
/// covered (default 30%).
pub(super) fn dense(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    clutter(f, density, (0.3, 0.7), rng)
}

/// Discs and rotated boxes of `size` cells (radius or half side, uniform in the range) at
/// random places until about `density` of the cells lie within their reach.
fn clutter(f: &Frame, density: f32, size: (f32, f32), rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let (width, height) = (f.cols as f32 * f.cw, f.rows as f32 * f.ch);
    let cell = f.cw.min(f.ch);
    let target = (density * (f.cols * f.rows) as f32) as usize;
    let mut covered = vec![false; f.cols * f.rows];
    let (mut count, mut obstacles) = (0, Vec::new());
    while count < target && obstacles.len() < 4 * f.cols * f.rows {
        let r = cell * rng.random_range(size.0..size.1);
        let x = rng.random_range(r..(width - r).max(r + 1e-3));
        let y = rng.random_range(r..(height - r).max(r + 1e-3));
        obstacles.push(if rng.random_bool(0.5) {
            Obstacle::Circle {
                center: (x, y),
                radius: r,
            }
        } else {
            Obstacle::Box {
                center: (x, y),
                half_extents: (r, r * rng.random_range(0.5..1.0f32)),
                angle: rng.random_range(-1.5..1.5f32),
            }
        });
        count += f.cover(&mut covered, (x, y), r + 0.5 * cell);
    }
    obstacles
}

/// Fences across the arena from north to south, a few cells apart, each with one gate a
/// passage wide, the gates alternating between the upper and the lower half; `density` of
/// the fences are drawn.
pub(super) fn slalom(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let p = f.passage;
    let mut walls = Walls::new(f, false);
    let mut col = p + rng.random_range(2..=3);
    let mut upper = rng.random_bool(0.5);
    while col + p + 2 < f.cols {
        if rng.random::<f32>() < density {
            let half = f.rows / 2;
            let (lo, hi) = if upper {
                (half, f.rows.saturating_sub(p))
            } else {
                (0, half.saturating_sub(p))
            };
            let gate = rng.random_range(lo..=hi.max(lo));
            walls.set((col, col), (0, f.rows - 1), true);
            walls.set((col, col), (gate, gate + p - 1), false);
        }
        upper = !upper;
        col += p + 1 + rng.random_range(1..=3);
    }
    f.wall_boxes(&walls.cells)
}

/// Square rings round the centre, a passage apart, each with one opening a passage wide on a
/// random side: the goal is in the middle, the start outside; `density` of the rings are
/// drawn.
pub(super) fn rings(f: &Frame, density: f32, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let p = f.passage;
    let mut walls = Walls::new(f, false);
    let (cc, cr) = (f.cols / 2, f.rows / 2);
    // Ring k is the square outline at distance d_k = p + 1 + k (p + 1) from the centre cell,
    // keeping a passage free inside the outermost ring and outside it.
    let mut d = p + 1;
    while d + p + 1 < cc.min(cr) {
        if rng.random::<f32>() < density {
            let (c0, c1, r0, r1) = (cc - d, cc + d, cr - d, cr + d);
            walls.set((c0, c1), (r0, r0), true);
            walls.set((c0, c1), (r1, r1), true);
            walls.set((c0, c0), (r0, r1), true);
            walls.set((c1, c1), (r0, r1), true);
            // The opening, away from the corners.
            let at = rng.random_range(r0 + 1..=(r1 - p).max(r0 + 1));
            let along = rng.random_range(c0 + 1..=(c1 - p).max(c0 + 1));
            match rng.random_range(0..4) {
                0 => walls.set((along, along + p - 1), (r0, r0), false),
                1 => walls.set((along, along + p - 1), (r1, r1), false),
                2 => walls.set((c0, c0), (at, at + p - 1), false),
                _ => walls.set((c1, c1), (at, at + p - 1), false),
            }
        }
        d += p + 1;
    }
    f.wall_boxes(&walls.cells)
}
