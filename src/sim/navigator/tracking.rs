//! The local picture of what the static map does not explain (`Picture`): the dynamic returns
//! of the last scan, when each cell last had one near it (grown by the rover's radius and
//! margin, forgotten after `memory_s`), and the tracks (`Track`: clusters of returns followed
//! from scan to scan, with a measured velocity); which cells are marked, and whether a point
//! lies inside a track or in the way of its straight run. `for_cells_near` is the grid walk
//! both the marking and the prediction use.

use rapier2d::prelude::Vector;

use super::config::{NavigatorConfig, VELOCITY_BASELINE};
use crate::grid::{Cell, OccupancyGrid};
use crate::sim::lidar::{Lidar, Scan};
use crate::sim::physics::Physics;

/// A cluster of dynamic returns followed from scan to scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Track {
    /// Mean of the cluster's returns, m.
    pub(super) centre: Vector,
    /// Largest distance of a return from the centre over the track's life, m (an object's
    /// size does not change; what shows of it does).
    pub(super) spread: f32,
    /// Velocity over the last `VELOCITY_BASELINE` scans, m/s.
    pub(super) velocity: Vector,
    /// The centres of the last scans, oldest first, with their times.
    history: [(f64, Vector); VELOCITY_BASELINE],
    /// Time of the scan that last saw it, s.
    seen: f64,
    /// Scans that saw it.
    pub(super) hits: u32,
}

/// What the lidar has shown that the static map does not explain.
pub(super) struct Picture {
    config: NavigatorConfig,
    /// The rover's radius and margin, m.
    grow: f32,
    /// Seconds per move of the plan.
    step_s: f32,
    /// Seconds between scans.
    period: f64,
    /// The lidar's range, m.
    range: f32,
    /// How much shorter than the static map predicts a return is to be dynamic, m.
    tolerance: f32,
    /// When each cell last had a dynamic return near it (`-inf`: never).
    seen: Vec<f64>,
    /// The dynamic returns of the last scan, in beam order.
    dynamic_points: Vec<Vector>,
    tracks: Vec<Track>,
}

impl Picture {
    /// Nothing seen yet, on a grid of `cells` cells, by `lidar`, for a rover whose radius and
    /// margin are `grow` (m) and whose moves take `step_s` (s).
    pub(super) fn new(
        config: NavigatorConfig,
        cells: usize,
        lidar: &Lidar,
        grow: f32,
        step_s: f32,
    ) -> Picture {
        Picture {
            config,
            grow,
            step_s,
            period: lidar.period(),
            range: lidar.spec().range,
            tolerance: config.dynamic_tolerance + 3.0 * lidar.spec().noise_std,
            seen: vec![f64::NEG_INFINITY; cells],
            dynamic_points: Vec::new(),
            tracks: Vec::new(),
        }
    }

    /// When each cell last had a dynamic return near it (`-inf`: never), by row-major index.
    pub(super) fn seen(&self) -> &[f64] {
        &self.seen
    }

    /// The dynamic returns of the last scan.
    pub(super) fn dynamic_points(&self) -> &[Vector] {
        &self.dynamic_points
    }

    /// The tracks seen by the last scan at `t` (or the one before, within float slack).
    pub(super) fn current(&self, t: f64) -> impl Iterator<Item = &Track> + '_ {
        self.tracks
            .iter()
            .filter(move |tr| t - tr.seen <= self.period + 1e-6)
    }

    /// Finds the returns the static map does not explain, marks the cells near them and
    /// updates the tracks.
    pub(super) fn observe(&mut self, grid: &OccupancyGrid, physics: &Physics, scan: &Scan) {
        self.dynamic_points.clear();
        let range = self.range;
        // A return from a wall or static obstacle is where the static map puts it, so its
        // static ray need not be cast again: it could only be explained.
        for beam in scan.beams.iter().filter(|b| b.hit && !b.on_static) {
            let dir = Vector::new(beam.angle.cos(), beam.angle.sin());
            let expected = physics
                .ray_to_static(scan.origin, dir, range)
                .unwrap_or(range);
            if beam.range < expected - self.tolerance {
                self.dynamic_points.push(scan.point(beam));
            }
        }
        self.mark_and_track(grid, scan.t);
    }

    /// As `observe` for a scan at `t` whose dynamic returns are `points`, in beam order.
    #[cfg(test)]
    pub(super) fn scanned(&mut self, grid: &OccupancyGrid, points: &[Vector], t: f64) {
        self.dynamic_points = points.to_vec();
        self.mark_and_track(grid, t);
    }

    /// Marks the cells near the dynamic returns of the scan at `t` and updates the tracks.
    fn mark_and_track(&mut self, grid: &OccupancyGrid, t: f64) {
        // A cell is marked when the rover at its centre, or passing a fifth of a cell off it
        // toward the return, would come within its radius and margin of the return.
        let reach = self.grow + slack_m(grid);
        for i in 0..self.dynamic_points.len() {
            let p = self.dynamic_points[i];
            let seen = &mut self.seen;
            for_cells_near(grid, p, reach, |index| seen[index] = t);
        }
        self.track(t);
    }

    /// Groups this scan's dynamic returns into clusters (returns of neighbouring beams closer
    /// than `cluster_gap`) and matches each to the nearest recent track, updating its
    /// velocity; tracks unseen for `memory_s` are dropped.
    fn track(&mut self, t: f64) {
        let gap = self.config.cluster_gap;
        let mut clusters: Vec<Vec<Vector>> = Vec::new();
        for &p in &self.dynamic_points {
            match clusters.last_mut() {
                Some(c) if c.last().is_some_and(|q| q.distance(p) < gap) => c.push(p),
                _ => clusters.push(vec![p]),
            }
        }
        // The scan is a circle: its last cluster may continue its first.
        if clusters.len() > 1
            && let (Some(first), Some(end)) =
                (self.dynamic_points.first(), self.dynamic_points.last())
            && first.distance(*end) < gap
            && let Some(tail) = clusters.pop()
        {
            clusters[0].extend(tail);
        }
        let memory = self.config.memory_s as f64;
        self.tracks.retain(|tr| t - tr.seen <= memory);
        let before = self.tracks.clone();
        let mut taken = vec![false; before.len()];
        for points in clusters {
            let centre = points.iter().fold(Vector::ZERO, |a, p| a + *p) / points.len() as f32;
            let spread = points
                .iter()
                .map(|p| p.distance(centre))
                .fold(0.0, f32::max);
            let nearest = before
                .iter()
                .enumerate()
                .filter(|(i, tr)| !taken[*i] && tr.centre.distance(centre) < 2.0 * gap)
                .min_by(|a, b| {
                    a.1.centre
                        .distance(centre)
                        .total_cmp(&b.1.centre.distance(centre))
                });
            match nearest {
                Some((i, tr)) => {
                    taken[i] = true;
                    // Oldest kept centre: the baseline's start (fewer scans while young).
                    let kept = (tr.hits as usize)
                        .min(self.config.velocity_scans)
                        .clamp(1, VELOCITY_BASELINE);
                    let (t_then, then) = tr.history[VELOCITY_BASELINE - kept];
                    let velocity = (centre - then) / ((t - t_then).max(1e-3) as f32);
                    let mut history = tr.history;
                    history.rotate_left(1);
                    history[VELOCITY_BASELINE - 1] = (t, centre);
                    self.tracks[i] = Track {
                        centre,
                        spread,
                        velocity,
                        history,
                        seen: t,
                        hits: tr.hits + 1,
                    };
                }
                None => self.tracks.push(Track {
                    centre,
                    spread,
                    velocity: Vector::ZERO,
                    history: [(t, centre); VELOCITY_BASELINE],
                    seen: t,
                    hits: 1,
                }),
            }
        }
    }

    /// The cells marked near recent dynamic returns.
    pub(super) fn marked_cells(&self, grid: &OccupancyGrid, t: f64) -> Vec<Cell> {
        let memory = self.config.memory_s as f64;
        self.seen
            .iter()
            .enumerate()
            .filter(|(_, s)| t - **s <= memory)
            .map(|(i, _)| grid.cell_of_index(i))
            .collect()
    }

    /// Whether `position` lies within a current track's footprint grown by the rover's radius
    /// and margin.
    pub(super) fn inside_track(&self, position: Vector, t: f64) -> bool {
        self.current(t)
            .any(|tr| tr.centre.distance(position) < tr.spread.max(0.2) + 0.1 + self.grow)
    }

    /// Whether a current track's straight run passes within `threat_distance` of `position`
    /// within the horizon.
    pub(super) fn threatened(&self, position: Vector, t: f64) -> bool {
        let horizon = self.config.horizon_steps as f32 * self.step_s;
        self.current(t).any(|tr| {
            let offset = position - tr.centre;
            let speed2 = tr.velocity.length_squared();
            let tau = if speed2 > 1e-6 {
                (offset.dot(tr.velocity) / speed2).clamp(0.0, horizon)
            } else {
                0.0
            };
            (tr.centre + tr.velocity * tau).distance(position) < self.config.threat_distance
        })
    }
}

/// How far off a cell's centre the rover may be while in it, for marking: a fifth of the
/// cell's shorter side.
fn slack_m(grid: &OccupancyGrid) -> f32 {
    let (w, h) = grid.cell_size();
    0.2 * w.min(h)
}

/// Calls `f` with the index of every cell of `grid` whose centre lies closer than `reach` to
/// `p`, row by row from the bottom.
pub(super) fn for_cells_near(
    grid: &OccupancyGrid,
    p: Vector,
    reach: f32,
    mut f: impl FnMut(usize),
) {
    let low = grid.cell_at(p.x - reach, p.y - reach);
    let high = grid.cell_at(p.x + reach, p.y + reach);
    for row in low.row..=high.row {
        for col in low.col..=high.col {
            let cell = Cell::new(col, row);
            let (x, y) = grid.cell_center(cell);
            let (dx, dy) = (x - p.x, y - p.y);
            if dx * dx + dy * dy < reach * reach {
                f(grid.index(cell));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::LidarSpec;

    /// Open ground of `cols` x `rows` cells of 1 m.
    fn open(cols: usize, rows: usize) -> OccupancyGrid {
        OccupancyGrid::from_blocked(cols, rows, 1.0, vec![false; cols * rows])
    }

    /// A picture by the default lidar (10 scans a second) for a rover grown by 0.3 m whose
    /// moves take 1 s.
    fn picture(cells: usize) -> Picture {
        let lidar = Lidar::new(LidarSpec::default(), 0);
        Picture::new(NavigatorConfig::default(), cells, &lidar, 0.3, 1.0)
    }

    fn close(a: Vector, b: Vector) -> bool {
        a.distance(b) < 1e-4
    }

    #[test]
    fn two_scans_half_a_metre_apart_in_a_tenth_of_a_second_make_one_track_at_5_m_s() {
        let grid = open(10, 10);
        let mut picture = picture(100);
        picture.scanned(&grid, &[Vector::new(3.0, 5.0)], 0.0);
        assert_eq!(picture.tracks.len(), 1);
        assert_eq!(
            picture.tracks[0].velocity,
            Vector::ZERO,
            "one scan: no velocity"
        );
        // 0.3 m east and 0.4 m north: 0.5 m in 0.1 s.
        picture.scanned(&grid, &[Vector::new(3.3, 5.4)], 0.1);
        assert_eq!(picture.tracks.len(), 1, "the same object");
        let track = picture.tracks[0];
        assert_eq!(track.hits, 2);
        assert!(close(track.centre, Vector::new(3.3, 5.4)), "{track:?}");
        assert!(close(track.velocity, Vector::new(3.0, 4.0)), "{track:?}");
        assert!((track.velocity.length() - 5.0).abs() < 1e-4);
    }

    #[test]
    fn a_cluster_at_the_end_of_the_scan_circle_joins_the_first() {
        let grid = open(10, 10);
        let mut picture = picture(100);
        // Beam order: two returns together, one far off, and the last beam's return 0.2 m
        // from the first (the circle closes between them).
        let points = [
            Vector::new(5.0, 5.0),
            Vector::new(5.2, 5.0),
            Vector::new(8.0, 8.0),
            Vector::new(4.8, 5.0),
        ];
        picture.scanned(&grid, &points, 0.0);
        assert_eq!(picture.tracks.len(), 2, "{:?}", picture.tracks);
        let first = picture.tracks[0];
        assert!(close(first.centre, Vector::new(5.0, 5.0)), "{first:?}");
        assert!((first.spread - 0.2).abs() < 1e-4, "{first:?}");
        assert!(close(picture.tracks[1].centre, Vector::new(8.0, 8.0)));
    }

    #[test]
    fn a_track_unseen_for_longer_than_memory_s_is_dropped_and_its_cells_forgotten() {
        let grid = open(10, 10);
        let mut picture = picture(100);
        picture.scanned(&grid, &[Vector::new(3.5, 5.5)], 0.0);
        // Marked: the cells whose centre lies within 0.3 + 0.2 m of the return: its own.
        assert_eq!(picture.marked_cells(&grid, 0.0), vec![Cell::new(3, 5)]);
        // memory_s is 1 s: still there at 1.0 s, gone after.
        picture.scanned(&grid, &[], 1.0);
        assert_eq!(picture.tracks.len(), 1);
        assert_eq!(picture.marked_cells(&grid, 1.0), vec![Cell::new(3, 5)]);
        picture.scanned(&grid, &[], 1.1);
        assert!(picture.tracks.is_empty(), "{:?}", picture.tracks);
        assert!(picture.marked_cells(&grid, 1.1).is_empty());
    }

    #[test]
    fn for_cells_near_visits_exactly_the_cells_whose_centres_lie_within_reach() {
        // Cells of 0.5 m: centres at 0.25, 0.75, 1.25, ...
        let grid = OccupancyGrid::from_blocked(6, 5, 0.5, vec![false; 30]);
        let brute = |p: Vector, reach: f32| -> Vec<usize> {
            (0..30)
                .filter(|&i| {
                    let (x, y) = grid.cell_center(grid.cell_of_index(i));
                    Vector::new(x, y).distance(p) < reach
                })
                .collect()
        };
        let visited = |p: Vector, reach: f32| {
            let mut out = Vec::new();
            for_cells_near(&grid, p, reach, |i| out.push(i));
            out.sort();
            out
        };
        // Within 0.8 m of (1.3, 1.1): columns 1 (rows 1-2), 2 and 3 (rows 1-3); the
        // farthest, (1.75, 1.75), at 0.79 m.
        let p = Vector::new(1.3, 1.1);
        let cells = [
            (1, 1),
            (1, 2),
            (2, 1),
            (2, 2),
            (2, 3),
            (3, 1),
            (3, 2),
            (3, 3),
        ];
        let mut expected: Vec<usize> = cells
            .iter()
            .map(|&(c, r)| grid.index(Cell::new(c, r)))
            .collect();
        expected.sort();
        assert_eq!(visited(p, 0.8), expected);
        assert_eq!(brute(p, 0.8), expected);
        // At the grid's corner and edge, and with a reach that covers it all.
        for (p, reach) in [
            (Vector::new(0.1, 0.1), 0.8),
            (Vector::new(2.9, 1.2), 0.6),
            (Vector::new(1.5, 1.25), 10.0),
        ] {
            assert_eq!(visited(p, reach), brute(p, reach), "{p:?} {reach}");
        }
        assert_eq!(visited(Vector::new(1.5, 1.25), 10.0).len(), 30);
    }

    #[test]
    fn a_track_threatens_what_lies_along_its_run_and_holds_what_lies_inside_it() {
        let grid = open(20, 10);
        let mut picture = picture(200);
        // East at 1 m/s along y = 5.
        picture.scanned(&grid, &[Vector::new(4.0, 5.0)], 0.0);
        picture.scanned(&grid, &[Vector::new(4.5, 5.0)], 0.5);
        let t = 0.5;
        // Ahead within the horizon (16 moves of 1 s): 10 m ahead, and 1.4 m off its run.
        assert!(picture.threatened(Vector::new(14.5, 5.0), t));
        assert!(picture.threatened(Vector::new(10.0, 6.4), t));
        // 1.6 m off its run, 2 m behind it, or 2 m beyond where its run ends at the horizon.
        assert!(!picture.threatened(Vector::new(10.0, 6.6), t));
        assert!(!picture.threatened(Vector::new(2.5, 5.0), t));
        assert!(!picture.threatened(Vector::new(22.5, 5.0), t));
        // Inside: within its least spread 0.2, 0.1 and the rover's 0.3 m.
        assert!(picture.inside_track(Vector::new(5.0, 5.0), t));
        assert!(!picture.inside_track(Vector::new(5.2, 5.0), t));
        // A track the last scan did not see is neither.
        let later = t + 0.2;
        assert!(!picture.threatened(Vector::new(14.5, 5.0), later));
        assert!(!picture.inside_track(Vector::new(4.5, 5.0), later));
    }
}
