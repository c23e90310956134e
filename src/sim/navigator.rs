//! The closed loop of a rover that senses: a `Navigator` scans with the lidar, keeps a local
//! picture of what the static map does not explain (dynamic cells, grown by the rover's
//! radius and margin and forgotten after `memory_s`; each cluster of dynamic returns is
//! tracked from scan to scan and the cells it will sweep within `predict_s` at its measured
//! velocity are marked too), slows or stops when a dynamic return lies ahead within a safety
//! distance, and repairs the plan from the rover's cell when the path ahead is blocked or
//! every `replan_every_s`. Which planner repairs is a [`Repair`]:
//! A* here, a learned policy in `plan`.

use serde::{Deserialize, Serialize};

use rapier2d::prelude::Vector;

use super::lidar::{Lidar, Scan};
use super::physics::Physics;
use super::waypoints::Waypoints;
use crate::grid::{Cell, OccupancyGrid, shortest_path};
use crate::world::World;

/// The closed loop's settings, with the reasons for their defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavigatorConfig {
    /// Seconds a dynamic cell stays blocked after its last return. One second is ten scans
    /// at the default rate: a mover at 0.8 m/s has left a 1 m cell by then.
    pub memory_s: f32,
    /// A return is dynamic when it is this much shorter than the static map predicts, m; three
    /// noise standard deviations are added to it.
    pub dynamic_tolerance: f32,
    /// The plan is repaired when a dynamic cell lies on its next this many cells.
    pub lookahead_cells: usize,
    /// The plan is also repaired this often, s, so it returns to the shortest way once the
    /// movers have gone.
    pub replan_every_s: f32,
    /// Stop while a dynamic return lies ahead this close to the rover's edge, m.
    pub stop_distance: f32,
    /// Slow down while a dynamic return lies ahead this close to the rover's edge, m.
    pub slow_distance: f32,
    /// Fraction of the commanded speed while slowing.
    pub slow_factor: f32,
    /// "Ahead" is within this angle of the direction to the next waypoint, rad.
    pub ahead_half_angle: f32,
    /// Dynamic returns closer than this to each other are one object, m.
    pub cluster_gap: f32,
    /// The cells a tracked object will sweep in this many seconds at its measured velocity
    /// are marked as well, s (0: mark only where it is).
    pub predict_s: f32,
    /// A repair longer than the static shortest path from the rover's cell by more than this
    /// many moves is not taken while the rover's own cell is clear: it waits for the way to
    /// open instead of going far round a mover that will soon have passed.
    pub max_detour_moves: usize,
}

impl Default for NavigatorConfig {
    fn default() -> Self {
        Self {
            memory_s: 1.0,
            dynamic_tolerance: 0.15,
            lookahead_cells: 6,
            replan_every_s: 2.0,
            stop_distance: 0.5,
            slow_distance: 1.5,
            slow_factor: 0.5,
            ahead_half_angle: 0.8,
            cluster_gap: 0.6,
            predict_s: 2.0,
            max_detour_moves: 10,
        }
    }
}

/// What the rover is allowed to do right now.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Guard {
    /// Drive as the controller says.
    Go,
    /// A dynamic return ahead: drive at `slow_factor`.
    Slow,
    /// A dynamic return close ahead, no path, or waiting rather than going far round: stand
    /// still.
    Stop,
}

/// Why the plan was repaired.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReplanReason {
    /// A dynamic cell on the path ahead.
    Blocked,
    /// The periodic repair found a different path.
    Periodic,
}

/// One repair of the plan that changed it.
#[derive(Clone, Debug, PartialEq)]
pub struct Replan {
    /// Simulated time, s.
    pub t: f64,
    /// The cell planned from (the rover's).
    pub from: Cell,
    /// The new cell path, `from` first.
    pub cells: Vec<Cell>,
    /// Which planner made it (`astar`, or a policy's algorithm name).
    pub planner: String,
    /// Why.
    pub reason: ReplanReason,
}

/// A planner that can repair a path on a grid with observed cells blocked.
pub trait Repair {
    /// A cell path from `from` to `goal` on `grid`, and the name of the planner that made it;
    /// `None` when there is none.
    fn repair(
        &mut self,
        grid: &OccupancyGrid,
        from: Cell,
        goal: Cell,
    ) -> Option<(Vec<Cell>, String)>;
}

/// Repairs with A* on the grid as given.
#[derive(Clone, Copy, Debug, Default)]
pub struct AstarRepair;

impl Repair for AstarRepair {
    fn repair(
        &mut self,
        grid: &OccupancyGrid,
        from: Cell,
        goal: Cell,
    ) -> Option<(Vec<Cell>, String)> {
        shortest_path(grid, from, goal).map(|cells| (cells, "astar".to_string()))
    }
}

/// What the closed loop recorded, beyond the plain drive.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Perception {
    /// Every scan.
    pub scans: Vec<Scan>,
    /// After each scan: its time and the dynamic cells then blocked.
    pub observed: Vec<(f64, Vec<Cell>)>,
    /// Every repair that changed the plan.
    pub replans: Vec<Replan>,
    /// Every change of the guard, with its time; the drive starts in `Go`.
    pub guard: Vec<(f64, Guard)>,
    /// Seconds the guard held the rover stopped.
    pub stopped_seconds: f64,
}

/// A cluster of dynamic returns followed from scan to scan.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Track {
    /// Mean of the cluster's returns, m.
    centre: Vector,
    /// Measured velocity (smoothed), m/s.
    velocity: Vector,
    /// Time of the scan that last saw it, s.
    seen: f64,
    /// Scans that saw it.
    hits: u32,
}

/// The closed loop's state during one drive.
pub struct Navigator<'a> {
    config: NavigatorConfig,
    lidar: Lidar,
    grid: &'a OccupancyGrid,
    goal: Cell,
    goal_point: Vector,
    repair: &'a mut dyn Repair,
    grow: f32,
    rover_radius: f32,
    tolerance: f32,
    /// When each cell last returned a dynamic hit (`-inf`: never).
    seen: Vec<f64>,
    plan: Vec<Cell>,
    /// Index in `plan` of the rover's cell when last found.
    progress: usize,
    dynamic_points: Vec<Vector>,
    tracks: Vec<Track>,
    no_path: bool,
    waiting: bool,
    next_scan: f64,
    next_replan: f64,
    guard: Guard,
    /// What was recorded.
    pub perception: Perception,
}

impl<'a> Navigator<'a> {
    /// A navigator on the static `grid` of `world`, following `plan` to `goal` and repairing
    /// with `repair`; the lidar's noise is seeded with `seed`.
    pub fn new(
        world: &World,
        grid: &'a OccupancyGrid,
        plan: &[Cell],
        goal: Cell,
        repair: &'a mut dyn Repair,
        config: NavigatorConfig,
        seed: u64,
    ) -> Navigator<'a> {
        let lidar = Lidar::new(world.rover.lidar, seed);
        Navigator {
            config,
            tolerance: config.dynamic_tolerance + 3.0 * world.rover.lidar.noise_std,
            lidar,
            grid,
            goal,
            goal_point: Vector::new(world.goal.0, world.goal.1),
            repair,
            grow: world.rover.radius + world.rover.margin,
            rover_radius: world.rover.radius,
            seen: vec![f64::NEG_INFINITY; grid.cols() * grid.rows()],
            plan: plan.to_vec(),
            progress: 0,
            dynamic_points: Vec::new(),
            tracks: Vec::new(),
            no_path: false,
            waiting: false,
            next_scan: 0.0,
            next_replan: config.replan_every_s as f64,
            guard: Guard::Go,
            perception: Perception::default(),
        }
    }

    /// One control tick before the physics step: scan when one is due, update the picture,
    /// repair the plan if needed (returning the new waypoints), and decide the guard.
    pub fn tick(
        &mut self,
        physics: &Physics,
        waypoints: &Waypoints,
        segment: usize,
    ) -> (Option<Waypoints>, Guard) {
        let t = physics.time();
        let state = physics.rover_state();
        let here = self.grid.cell_at(state.x, state.y);
        let mut new_waypoints = None;
        if t + 1e-9 >= self.next_scan {
            self.next_scan += self.lidar.period();
            let scan = self.lidar.scan(physics);
            self.observe(physics, &scan);
            self.perception.scans.push(scan);
            let active = self.active_cells(t);
            self.perception.observed.push((t, active));
            if self.no_path || self.waiting || self.blocked_ahead(here, t) {
                new_waypoints = self.replan(t, here, state.position(), ReplanReason::Blocked);
            }
        }
        if t + 1e-9 >= self.next_replan {
            self.next_replan += self.config.replan_every_s as f64;
            if new_waypoints.is_none() {
                new_waypoints = self.replan(t, here, state.position(), ReplanReason::Periodic);
            }
        }
        let toward = match &new_waypoints {
            Some(w) => w.points().get(1).copied(),
            None => waypoints.points().get(segment + 1).copied(),
        };
        let guard = if self.no_path || self.waiting {
            Guard::Stop
        } else {
            self.guard_for(state.position(), toward)
        };
        if guard != self.guard {
            self.guard = guard;
            self.perception.guard.push((t, guard));
        }
        (new_waypoints, guard)
    }

    /// The speed factor of `Guard::Slow`.
    pub fn slow_factor(&self) -> f32 {
        self.config.slow_factor
    }

    /// Adds the step's time to the stopped total when the guard holds the rover.
    pub fn account(&mut self, dt: f32) {
        if self.guard == Guard::Stop {
            self.perception.stopped_seconds += dt as f64;
        }
    }

    /// Marks the cells near every return the static map does not explain.
    fn observe(&mut self, physics: &Physics, scan: &Scan) {
        self.dynamic_points.clear();
        let range = self.lidar.spec().range;
        for beam in scan.beams.iter().filter(|b| b.hit) {
            let dir = Vector::new(beam.angle.cos(), beam.angle.sin());
            let expected = physics
                .ray_to_static(scan.origin, dir, range)
                .unwrap_or(range);
            if beam.range < expected - self.tolerance {
                self.dynamic_points.push(scan.point(beam));
            }
        }
        for i in 0..self.dynamic_points.len() {
            self.mark_near(self.dynamic_points[i], scan.t);
        }
        self.track(scan.t);
        // Where each moving track will be within `predict_s`, every quarter of a cell.
        let (w, h) = self.grid.cell_size();
        let spacing = 0.25 * w.min(h);
        for k in 0..self.tracks.len() {
            let track = self.tracks[k];
            if track.seen < scan.t || track.hits < 2 {
                continue;
            }
            let reach = track.velocity.length() * self.config.predict_s;
            let steps = (reach / spacing).ceil() as usize;
            for j in 1..=steps {
                let tau = self.config.predict_s * j as f32 / steps as f32;
                self.mark_near(track.centre + track.velocity * tau, scan.t);
            }
        }
    }

    /// Marks every cell whose square lies closer than the rover's radius and margin to `p`.
    fn mark_near(&mut self, p: Vector, t: f64) {
        let (w, h) = self.grid.cell_size();
        let (c0, r0) = self.cell_index_clamped(p.x - self.grow, p.y - self.grow);
        let (c1, r1) = self.cell_index_clamped(p.x + self.grow, p.y + self.grow);
        for row in r0..=r1 {
            for col in c0..=c1 {
                // Distance from p to the cell's square.
                let (x0, y0) = (col as f32 * w, row as f32 * h);
                let dx = (x0 - p.x).max(p.x - (x0 + w)).max(0.0);
                let dy = (y0 - p.y).max(p.y - (y0 + h)).max(0.0);
                if dx.hypot(dy) < self.grow {
                    self.seen[row * self.grid.cols() + col] = t;
                }
            }
        }
    }

    /// Groups this scan's dynamic returns into clusters (returns of neighbouring beams closer
    /// than `cluster_gap`) and matches each to the nearest track of the last scans, updating
    /// its velocity; tracks unseen for `memory_s` are dropped.
    fn track(&mut self, t: f64) {
        let gap = self.config.cluster_gap;
        let mut clusters: Vec<(Vector, u32)> = Vec::new();
        let mut last: Option<Vector> = None;
        for &p in &self.dynamic_points {
            match (last, clusters.last_mut()) {
                (Some(q), Some((sum, n))) if q.distance(p) < gap => {
                    *sum += p;
                    *n += 1;
                }
                _ => clusters.push((p, 1)),
            }
            last = Some(p);
        }
        // The scan is a circle: its last cluster may continue its first.
        if clusters.len() > 1
            && let (Some(first), Some(end)) =
                (self.dynamic_points.first(), self.dynamic_points.last())
            && first.distance(*end) < gap
        {
            let (sum, n) = clusters.pop().unwrap_or((Vector::ZERO, 0));
            clusters[0].0 += sum;
            clusters[0].1 += n;
        }
        let memory = self.config.memory_s as f64;
        self.tracks.retain(|tr| t - tr.seen <= memory);
        let before = self.tracks.clone();
        let mut taken = vec![false; before.len()];
        for (sum, n) in clusters {
            let centre = sum / n as f32;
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
                    let dt = (t - tr.seen).max(1e-3) as f32;
                    let measured = (centre - tr.centre) / dt;
                    let velocity = if tr.hits < 2 {
                        measured
                    } else {
                        tr.velocity * 0.5 + measured * 0.5
                    };
                    self.tracks[i] = Track {
                        centre,
                        velocity,
                        seen: t,
                        hits: tr.hits + 1,
                    };
                }
                None => self.tracks.push(Track {
                    centre,
                    velocity: Vector::ZERO,
                    seen: t,
                    hits: 1,
                }),
            }
        }
    }

    fn cell_index_clamped(&self, x: f32, y: f32) -> (usize, usize) {
        let c = self.grid.cell_at(x, y);
        (c.col as usize, c.row as usize)
    }

    /// The dynamic cells seen within the memory.
    fn active_cells(&self, t: f64) -> Vec<Cell> {
        let memory = self.config.memory_s as f64;
        self.seen
            .iter()
            .enumerate()
            .filter(|(_, s)| t - **s <= memory)
            .map(|(i, _)| self.grid.cell_of_index(i))
            .collect()
    }

    fn is_observed(&self, cell: Cell, t: f64) -> bool {
        t - self.seen[self.grid.index(cell)] <= self.config.memory_s as f64
    }

    /// Whether a dynamic cell lies on the next `lookahead_cells` of the plan.
    fn blocked_ahead(&mut self, here: Cell, t: f64) -> bool {
        if let Some(k) = self.plan[self.progress..].iter().position(|c| *c == here) {
            self.progress += k;
        } else if let Some(k) = self.plan.iter().position(|c| *c == here) {
            self.progress = k;
        }
        let ahead = self.plan.iter().skip(self.progress + 1);
        ahead
            .take(self.config.lookahead_cells)
            .any(|c| self.is_observed(*c, t))
    }

    /// Plans from the rover's cell on the static grid with the observed cells blocked (the
    /// rover's own cell stays free); returns new waypoints when the path changed.
    fn replan(
        &mut self,
        t: f64,
        here: Cell,
        position: Vector,
        reason: ReplanReason,
    ) -> Option<Waypoints> {
        let mut grid = self.grid.clone();
        for cell in self.active_cells(t) {
            if cell != here {
                grid.set_blocked(cell, true);
            }
        }
        grid.set_blocked(here, false);
        let Some((cells, planner)) = self.repair.repair(&grid, here, self.goal) else {
            self.no_path = true;
            return None;
        };
        self.no_path = false;
        // Wait rather than go far round, unless a mover is coming at the rover's own cell.
        let unblocked = shortest_path(self.grid, here, self.goal).map_or(usize::MAX, |p| p.len());
        self.waiting = cells.len() > unblocked.saturating_add(self.config.max_detour_moves)
            && !self.is_observed(here, t);
        if self.waiting {
            return None;
        }
        let remaining = &self.plan[self.progress.min(self.plan.len())..];
        if cells == remaining {
            return None;
        }
        self.plan = cells.clone();
        self.progress = 0;
        self.perception.replans.push(Replan {
            t,
            from: here,
            cells: cells.clone(),
            planner,
            reason,
        });
        let centres = cells.iter().map(|c| {
            let (x, y) = self.grid.cell_center(*c);
            Vector::new(x, y)
        });
        Some(Waypoints::from_points(
            std::iter::once(position)
                .chain(centres)
                .chain([self.goal_point]),
        ))
    }

    /// Stop or slow for dynamic returns ahead of the rover (toward `toward`).
    fn guard_for(&self, position: Vector, toward: Option<Vector>) -> Guard {
        let Some(toward) = toward else {
            return Guard::Go;
        };
        let d = (toward - position).normalize_or_zero();
        if d == Vector::ZERO {
            return Guard::Go;
        }
        let cos_limit = self.config.ahead_half_angle.cos();
        let radius = self.rover_radius;
        let mut guard = Guard::Go;
        for q in &self.dynamic_points {
            let v = *q - position;
            let distance = v.length();
            if v.dot(d) < distance * cos_limit {
                continue;
            }
            let gap = distance - radius;
            if gap < self.config.stop_distance {
                return Guard::Stop;
            }
            if gap < self.config.slow_distance {
                guard = Guard::Slow;
            }
        }
        guard
    }
}
