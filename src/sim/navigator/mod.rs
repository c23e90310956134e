//! The closed loop of a rover that senses. A `Navigator` scans with the lidar and keeps a
//! local picture of what the static map does not explain: the cells near each dynamic return
//! (grown by the rover's radius and margin, forgotten after `memory_s`), and tracks (clusters
//! of returns followed from scan to scan, with a measured velocity) whose cells are predicted
//! step by step over a horizon. The plan is repaired by space-time A* (`spacetime`) from the
//! rover's cell whenever the plan would meet a predicted cell, and every `replan_every_s`,
//! each step in a cell where movers have been seen costing `traffic_cost` moves more; a
//! repair may wait in place, which stops the rover. A policy whose input shows the observed
//! cells may propose the repair first ([`Repair`]); it is taken when it meets no predicted
//! cell. A guard stops or slows the rover for a dynamic return right ahead, and when no
//! repair exists within the horizon the rover gets out of the way of whatever is coming at
//! it.

use serde::{Deserialize, Serialize};

use rapier2d::prelude::Vector;

use super::lidar::{Lidar, Scan};
use super::physics::Physics;
use super::spacetime::{self, Occupancy};
use super::waypoints::Waypoints;
use crate::grid::{Cell, OccupancyGrid};
use crate::world::World;

/// The closed loop's settings, with the reasons for their defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavigatorConfig {
    /// Seconds a dynamic return keeps its cells marked. One second is ten scans at the
    /// default rate: a mover at 0.8 m/s has left a 1 m cell by then.
    pub memory_s: f32,
    /// Marked cells count as occupied for this many steps of the plan (their object's motion
    /// unknown); a track's cells are predicted instead. Default 3, with `stop_distance` 0.7:
    /// on the tuning seeds 1001-1100 and 2001-2100 of the four bundled dynamic worlds, 792 of
    /// 800 drives succeeded against 786 with 2 and 0.5 (docs/results/navigator-tuning/).
    pub marked_steps: usize,
    /// A return is dynamic when it is this much shorter than the static map predicts, m; three
    /// noise standard deviations are added to it.
    pub dynamic_tolerance: f32,
    /// Dynamic returns of neighbouring beams closer than this are one object, m.
    pub cluster_gap: f32,
    /// Steps of the plan over which tracks are predicted (one step is one move). Eight moves
    /// of 1 m cells is 8-10 s: what a 6 m lidar sees of a mover at 0.8 m/s.
    pub horizon_steps: usize,
    /// A move takes the cell's length over the controller's cruise speed, times this (turns
    /// and braking).
    pub move_time_factor: f32,
    /// A tracked object occupies a cell at step k when its predicted footprint touches the
    /// cell at any time within this many steps of k (slack for timing errors both ways).
    pub time_slack_steps: f32,
    /// The plan is also repaired this often, s, so it returns to the shortest way once the
    /// movers have gone.
    pub replan_every_s: f32,
    /// Stop while a dynamic return lies ahead this close to the rover's edge, m (default 0.7,
    /// chosen with `marked_steps`).
    pub stop_distance: f32,
    /// Slow down while a dynamic return lies ahead this close to the rover's edge, m.
    pub slow_distance: f32,
    /// Fraction of the commanded speed while slowing.
    pub slow_factor: f32,
    /// "Ahead" is within this angle of the direction to the next waypoint, rad.
    pub ahead_half_angle: f32,
    /// The rate the rover turns in place at, for the plan's timing, rad/s (the waypoint
    /// controller's `max_turn_rate`).
    pub turn_rate: f32,
    /// A track's velocity is its displacement over this many scans (at most 8): one scan's
    /// centre jitters by centimetres as the visible face changes.
    pub velocity_scans: usize,
    /// Added to a track's spread for its footprint, m (its returns lie on its near face).
    pub track_margin: f32,
    /// Predict a track back the way it came as well as ahead (a patrol turns round at its
    /// ends), so the rover never trails a mover down a lane.
    pub predict_both_ways: bool,
    /// With `predict_both_ways`, once the rover has come no closer to the goal for
    /// `patience_s`, the run back the way a track came is a cost of this many moves per step
    /// in its cells rather than forbidden, until it comes closer (0: always forbidden).
    pub back_run_cost: u32,
    /// Seconds without coming closer to the goal (in static moves) before `back_run_cost`
    /// applies.
    pub patience_s: f32,
    /// Getting out of the way is not held up by the guard.
    pub escape_ignores_guard: bool,
    /// When the guard stops the rover getting out of the way, another way out that keeps out
    /// of the cell it was heading into is looked for at each scan.
    pub reroute_stopped_escape: bool,
    /// The way out of the way keeps out of each cell while it is predicted occupied (one move
    /// per step), not only out of what is predicted there next step.
    pub escape_in_time: bool,
    /// A periodic repair replaces a plan that still works only when it is at least this many
    /// steps shorter.
    pub switch_margin_steps: usize,
    /// Extra cost, in moves, of a step in a cell where a dynamic return has been seen during
    /// the drive: of two ways, the one that spends fewer steps where movers go is taken.
    pub traffic_cost: u32,
    /// When no repair exists, a cell counts as out of the way when no track's straight run
    /// passes within this distance of its centre within `horizon_steps`, m.
    pub threat_distance: f32,
}

impl Default for NavigatorConfig {
    fn default() -> Self {
        Self {
            memory_s: 1.0,
            marked_steps: 3,
            dynamic_tolerance: 0.15,
            cluster_gap: 0.6,
            horizon_steps: 16,
            move_time_factor: 1.2,
            time_slack_steps: 1.5,
            replan_every_s: 2.0,
            stop_distance: 0.7,
            slow_distance: 1.5,
            slow_factor: 0.5,
            ahead_half_angle: 0.8,
            turn_rate: 2.0,
            velocity_scans: 8,
            track_margin: 0.5,
            predict_both_ways: true,
            back_run_cost: 8,
            patience_s: 20.0,
            escape_ignores_guard: false,
            reroute_stopped_escape: true,
            escape_in_time: true,
            switch_margin_steps: 2,
            threat_distance: 1.5,
            traffic_cost: 4,
        }
    }
}

impl NavigatorConfig {
    /// Every setting in its range, or which one is not.
    pub fn validate(&self) -> Result<(), String> {
        // Each bound keeps the work of a drive bounded: a turn rate near zero makes every
        // move's predicted duration, and with it the space-time search, unbounded.
        let ranges = [
            ("move_time_factor", self.move_time_factor, 0.1, 10.0),
            ("replan_every_s", self.replan_every_s, 0.05, 3600.0),
            ("turn_rate", self.turn_rate, 0.1, 50.0),
            ("cluster_gap", self.cluster_gap, 0.01, 10.0),
            ("memory_s", self.memory_s, 0.0, 60.0),
            ("dynamic_tolerance", self.dynamic_tolerance, 0.0, 10.0),
            ("time_slack_steps", self.time_slack_steps, 0.0, 8.0),
            ("stop_distance", self.stop_distance, 0.0, 20.0),
            ("slow_distance", self.slow_distance, 0.0, 20.0),
            ("track_margin", self.track_margin, 0.0, 10.0),
            ("threat_distance", self.threat_distance, 0.0, 20.0),
            ("patience_s", self.patience_s, 0.0, 3600.0),
        ];
        for (name, v, min, max) in ranges {
            if !(v.is_finite() && (min..=max).contains(&v)) {
                return Err(format!("{name} must be between {min} and {max}, got {v}"));
            }
        }
        if !(0.0..=1.0).contains(&self.slow_factor) {
            return Err(format!(
                "slow_factor must be in [0, 1], got {}",
                self.slow_factor
            ));
        }
        if !(0.0..=std::f32::consts::PI).contains(&self.ahead_half_angle) {
            return Err(format!(
                "ahead_half_angle must be in [0, pi], got {}",
                self.ahead_half_angle
            ));
        }
        for (name, v) in [
            ("traffic_cost", self.traffic_cost),
            ("back_run_cost", self.back_run_cost),
        ] {
            if v > 64 {
                return Err(format!("{name} must be at most 64, got {v}"));
            }
        }
        for (name, v, max) in [
            ("horizon_steps", self.horizon_steps, 64),
            ("marked_steps", self.marked_steps, 64),
            ("velocity_scans", self.velocity_scans, VELOCITY_BASELINE),
            ("switch_margin_steps", self.switch_margin_steps, 64),
        ] {
            if v > max {
                return Err(format!("{name} must be at most {max}, got {v}"));
            }
        }
        if self.velocity_scans == 0 {
            return Err("velocity_scans must be at least 1".into());
        }
        Ok(())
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
    /// A dynamic return close ahead, or the plan waits here: stand still.
    Stop,
}

/// Why the plan was repaired.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReplanReason {
    /// The plan would have met a predicted or marked cell.
    Blocked,
    /// The periodic repair found a different path.
    Periodic,
    /// No repair within the horizon: out of the way of something coming at the rover, to
    /// the nearest cell its straight run does not pass (planner `escape`).
    Escape,
}

/// One repair of the plan that changed it.
#[derive(Clone, Debug, PartialEq)]
pub struct Replan {
    /// Simulated time, s.
    pub t: f64,
    /// The cell planned from (the rover's).
    pub from: Cell,
    /// The new cell path, `from` first; a wait repeats a cell.
    pub cells: Vec<Cell>,
    /// Which planner made it (`astar`, a policy's algorithm name, or `escape`).
    pub planner: String,
    /// Why.
    pub reason: ReplanReason,
}

/// A planner that may propose a repair before space-time A* makes one.
pub trait Repair {
    /// Whether it proposes at all (when not, the navigator does not build the grid for it).
    fn proposes(&self) -> bool {
        true
    }

    /// A cell path from `from` to `goal` on `grid` (the static grid with the cells observed
    /// now blocked) and the planner's name, or `None` to leave the repair to A*.
    fn propose(
        &mut self,
        grid: &OccupancyGrid,
        from: Cell,
        goal: Cell,
    ) -> Option<(Vec<Cell>, String)>;
}

/// Leaves every repair to space-time A*.
#[derive(Clone, Copy, Debug, Default)]
pub struct AstarRepair;

impl Repair for AstarRepair {
    fn proposes(&self) -> bool {
        false
    }

    fn propose(&mut self, _: &OccupancyGrid, _: Cell, _: Cell) -> Option<(Vec<Cell>, String)> {
        None
    }
}

/// What the closed loop recorded, beyond the plain drive.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Perception {
    /// Every scan.
    pub scans: Vec<Scan>,
    /// After each scan: its time and the cells then marked near dynamic returns.
    pub observed: Vec<(f64, Vec<Cell>)>,
    /// Every repair that changed the plan.
    pub replans: Vec<Replan>,
    /// Every change of the guard, with its time; the drive starts in `Go`.
    pub guard: Vec<(f64, Guard)>,
    /// Seconds the guard held the rover stopped.
    pub stopped_seconds: f64,
}

/// The most scans a track's velocity is measured over (`velocity_scans`).
const VELOCITY_BASELINE: usize = 8;

/// A cluster of dynamic returns followed from scan to scan.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Track {
    /// Mean of the cluster's returns, m.
    centre: Vector,
    /// Largest distance of a return from the centre over the track's life, m (an object's
    /// size does not change; what shows of it does).
    spread: f32,
    /// Velocity over the last `VELOCITY_BASELINE` scans, m/s.
    velocity: Vector,
    /// The centres of the last scans, oldest first, with their times.
    history: [(f64, Vector); VELOCITY_BASELINE],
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
    /// Static moves to the goal from every cell.
    distance: Vec<u32>,
    grow: f32,
    rover_radius: f32,
    tolerance: f32,
    /// Seconds per move of the plan.
    step_s: f32,
    /// When each cell last had a dynamic return near it (`-inf`: never).
    seen: Vec<f64>,
    /// The cells being followed (waits removed).
    plan: Vec<Cell>,
    /// Index in `plan` of the rover's cell when last found.
    progress: usize,
    dynamic_points: Vec<Vector>,
    tracks: Vec<Track>,
    occupancy: Occupancy,
    /// The tracks' runs back, when they are a cost (`back_run_cost`).
    back: Occupancy,
    /// The fewest static moves to the goal the rover has been at, and since when.
    closest: (u32, f64),
    planner: spacetime::Planner,
    /// The plan waits in the rover's cell.
    waiting: bool,
    /// Driving out of the way (the waypoints end short of the goal).
    escaping: bool,
    next_scan: f64,
    next_replan: f64,
    guard: Guard,
    /// What was recorded.
    pub perception: Perception,
}

impl<'a> Navigator<'a> {
    /// A navigator on the static `grid` of `world`, following `plan` to `goal` at
    /// `cruise_speed` (m/s), repairs proposed by `repair`; the lidar's noise is seeded with
    /// `seed`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        world: &World,
        grid: &'a OccupancyGrid,
        plan: &[Cell],
        goal: Cell,
        repair: &'a mut dyn Repair,
        config: NavigatorConfig,
        cruise_speed: f32,
        seed: u64,
    ) -> Navigator<'a> {
        let lidar = Lidar::new(world.rover.lidar, seed);
        let (w, h) = grid.cell_size();
        let speed = cruise_speed.min(world.rover.max_wheel_speed).max(1e-3);
        let n = grid.cols() * grid.rows();
        Navigator {
            config,
            tolerance: config.dynamic_tolerance + 3.0 * world.rover.lidar.noise_std,
            lidar,
            grid,
            goal,
            goal_point: Vector::new(world.goal.0, world.goal.1),
            repair,
            // Moves are undirected, so the distances from the goal are the distances to it.
            distance: crate::grid::distances_from(grid, goal),
            grow: world.rover.radius + world.rover.margin,
            rover_radius: world.rover.radius,
            step_s: w.max(h) / speed * config.move_time_factor,
            seen: vec![f64::NEG_INFINITY; n],
            plan: plan.to_vec(),
            progress: 0,
            dynamic_points: Vec::new(),
            tracks: Vec::new(),
            occupancy: Occupancy::new(n, config.horizon_steps),
            back: Occupancy::new(n, config.horizon_steps),
            closest: (u32::MAX, 0.0),
            planner: spacetime::Planner::new(),
            waiting: false,
            escaping: false,
            next_scan: 0.0,
            next_replan: config.replan_every_s as f64,
            guard: Guard::Go,
            perception: Perception::default(),
        }
    }

    /// The speed factor of `Guard::Slow`.
    pub fn slow_factor(&self) -> f32 {
        self.config.slow_factor
    }

    /// Whether the waypoints being followed end at the goal (not while escaping).
    pub fn heading_for_goal(&self) -> bool {
        !self.escaping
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
        let position = state.position();
        let here = self.grid.cell_at(state.x, state.y);
        self.follow(here);
        let to_go = self.distance[self.grid.index(here)];
        if to_go < self.closest.0 {
            self.closest = (to_go, t);
        }
        let mut repaired = None;
        let mut due = false;
        let scanned = t + 1e-9 >= self.next_scan;
        if scanned {
            self.next_scan += self.lidar.period();
            let scan = self.lidar.scan(physics);
            self.observe(physics, &scan);
            self.perception.scans.push(scan);
            self.perception.observed.push((t, self.marked_cells(t)));
            self.predict(t);
            due = self.waiting || self.escaping || self.plan_conflicts();
        }
        let periodic = t + 1e-9 >= self.next_replan;
        if periodic {
            self.next_replan += self.config.replan_every_s as f64;
        }
        if due || periodic {
            let reason = if due {
                ReplanReason::Blocked
            } else {
                ReplanReason::Periodic
            };
            repaired = self.replan(t, here, position, state.heading, reason);
        }
        let toward = match &repaired {
            Some(w) => w.points().get(1).copied(),
            None => waypoints.points().get(segment + 1).copied(),
        };
        let mut guard = if self.waiting {
            Guard::Stop
        } else if self.escaping && self.config.escape_ignores_guard {
            Guard::Go
        } else {
            self.guard_for(position, toward)
        };
        // A way out of the way that the guard stops is no way out: at each scan, look for one
        // that keeps out of the cell it was heading into.
        if guard == Guard::Stop
            && scanned
            && self.escaping
            && !self.waiting
            && self.config.reroute_stopped_escape
            && let Some(&next) = self.plan.get(self.progress + 1)
            && let Some(rerouted) = self.escape(t, here, position, Some(next))
        {
            guard = self.guard_for(position, rerouted.points().get(1).copied());
            repaired = Some(rerouted);
        }
        if guard != self.guard {
            self.guard = guard;
            self.perception.guard.push((t, guard));
        }
        (repaired, guard)
    }

    /// Adds the step's time to the stopped total when the guard holds the rover.
    pub fn account(&mut self, dt: f32) {
        if self.guard == Guard::Stop {
            self.perception.stopped_seconds += dt as f64;
        }
    }

    /// Moves `progress` to the rover's cell on the plan.
    fn follow(&mut self, here: Cell) {
        if let Some(k) = self.plan[self.progress..].iter().position(|c| *c == here) {
            self.progress += k;
        } else if let Some(k) = self.plan.iter().position(|c| *c == here) {
            self.progress = k;
        }
    }

    /// Whole steps the rover spends turning in place from `heading` toward the move from
    /// `here` to `next` (the controller turns at up to 2 rad/s; a quarter step is absorbed).
    fn turn_steps(&self, here: Cell, next: Cell, heading: f32) -> usize {
        let dx = f32::from(next.col) - f32::from(here.col);
        let dy = f32::from(next.row) - f32::from(here.row);
        let mut turn = (dy.atan2(dx) - heading).abs() % std::f32::consts::TAU;
        if turn > std::f32::consts::PI {
            turn = std::f32::consts::TAU - turn;
        }
        let seconds = turn / self.config.turn_rate;
        (seconds / self.step_s - 0.25).ceil().max(0.0) as usize
    }

    /// How far off a cell's centre the rover may be while in it, for marking: a fifth of the
    /// cell's shorter side.
    fn slack_m(&self) -> f32 {
        let (w, h) = self.grid.cell_size();
        0.2 * w.min(h)
    }

    /// Finds the returns the static map does not explain, marks the cells near them and
    /// updates the tracks.
    fn observe(&mut self, physics: &Physics, scan: &Scan) {
        self.dynamic_points.clear();
        let range = self.lidar.spec().range;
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
        // A cell is marked when the rover at its centre, or passing a fifth of a cell off it
        // toward the return, would come within its radius and margin of the return.
        let reach = self.grow + self.slack_m();
        for i in 0..self.dynamic_points.len() {
            let p = self.dynamic_points[i];
            self.for_cells_near(p, reach, |navigator, index| navigator.seen[index] = scan.t);
        }
        self.track(scan.t);
    }

    /// Calls `f` with the index of every cell whose centre lies closer than `reach` to `p`.
    fn for_cells_near(&mut self, p: Vector, reach: f32, mut f: impl FnMut(&mut Self, usize)) {
        let low = self.grid.cell_at(p.x - reach, p.y - reach);
        let high = self.grid.cell_at(p.x + reach, p.y + reach);
        for row in low.row..=high.row {
            for col in low.col..=high.col {
                let cell = Cell::new(col, row);
                let (x, y) = self.grid.cell_center(cell);
                let (dx, dy) = (x - p.x, y - p.y);
                if dx * dx + dy * dy < reach * reach {
                    f(self, self.grid.index(cell));
                }
            }
        }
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

    /// Rebuilds the occupancy over the horizon: marked cells for `marked_steps`, and each
    /// track's footprint (its spread, at least a small mover's radius, grown by the rover's
    /// radius and margin) along its straight run both ways (ahead, and back the way it came,
    /// since a patrol turns round at its ends: the rover never trails a mover down a lane),
    /// over each step's window of `time_slack_steps` either side.
    fn predict(&mut self, t: f64) {
        let n = self.seen.len();
        let horizon = self.config.horizon_steps;
        self.occupancy.clear();
        self.back.clear();
        let soft_back =
            self.config.back_run_cost > 0 && t - self.closest.1 > self.config.patience_s as f64;
        let memory = self.config.memory_s as f64;
        for i in 0..n {
            if t - self.seen[i] <= memory {
                for step in 1..=self.config.marked_steps.min(horizon) {
                    self.occupancy.mark(step, i);
                }
            }
        }
        let (w, h) = self.grid.cell_size();
        let spacing = 0.25 * w.min(h);
        let slack = self.config.time_slack_steps * self.step_s;
        let tracks: Vec<Track> = self
            .tracks
            .iter()
            .copied()
            .filter(|tr| tr.hits >= 2 && t - tr.seen <= self.lidar.period() + 1e-6)
            .collect();
        let signs: &[f32] = if self.config.predict_both_ways {
            &[1.0, -1.0]
        } else {
            &[1.0]
        };
        for track in tracks {
            // The returns lie on the near face, so the object reaches a little further than
            // their spread; it occupies the cells whose centre the rover could not hold.
            let reach = track.spread.max(0.2) + self.config.track_margin + self.grow;
            let speed = track.velocity.length();
            // One pass along the run: each sample marks its cells at every step whose window
            // holds the sample's time.
            let end = horizon as f32 * self.step_s + slack;
            let samples = ((speed * end) / spacing).ceil() as usize + 1;
            for &sign in signs {
                let velocity = track.velocity * sign;
                for j in 0..=samples {
                    let tau = end * j as f32 / samples as f32;
                    let first = (((tau - slack) / self.step_s).ceil().max(1.0)) as usize;
                    let last = (((tau + slack) / self.step_s).floor() as usize).min(horizon);
                    if first > last {
                        continue;
                    }
                    let p = track.centre + velocity * tau;
                    self.for_cells_near(p, reach, |navigator, index| {
                        for step in first..=last {
                            if soft_back && sign < 0.0 {
                                navigator.back.mark(step, index);
                            } else {
                                navigator.occupancy.mark(step, index);
                            }
                        }
                    });
                }
            }
        }
    }

    /// The cells marked near recent dynamic returns.
    fn marked_cells(&self, t: f64) -> Vec<Cell> {
        let memory = self.config.memory_s as f64;
        self.seen
            .iter()
            .enumerate()
            .filter(|(_, s)| t - **s <= memory)
            .map(|(i, _)| self.grid.cell_of_index(i))
            .collect()
    }

    /// Whether the plan, one cell per step from the rover's, meets an occupied cell.
    fn plan_conflicts(&self) -> bool {
        self.conflicts(&self.plan[self.progress.min(self.plan.len() - 1)..])
    }

    /// Whether `cells` (the first the rover's, then one per step) meets an occupied cell.
    fn conflicts(&self, cells: &[Cell]) -> bool {
        let horizon = self.config.horizon_steps;
        (1..=horizon).any(|step| {
            let cell = cells[step.min(cells.len() - 1)];
            self.occupancy.at(step, self.grid.index(cell))
        })
    }

    /// Repairs the plan from the rover's cell: the proposal of the [`Repair`] if it meets no
    /// occupied cell, otherwise space-time A*; when neither exists, out of the way of what is
    /// coming. Returns new waypoints when the path changed.
    fn replan(
        &mut self,
        t: f64,
        here: Cell,
        position: Vector,
        heading: f32,
        reason: ReplanReason,
    ) -> Option<Waypoints> {
        let proposal = if self.repair.proposes() {
            let mut snapshot = self.grid.clone();
            for i in 0..self.seen.len() {
                if self.occupancy.at(1, i) {
                    snapshot.set_blocked(self.grid.cell_of_index(i), true);
                }
            }
            snapshot.set_blocked(here, false);
            self.repair
                .propose(&snapshot, here, self.goal)
                .filter(|(cells, _)| !self.conflicts(cells))
        } else {
            None
        };
        let timed = match proposal {
            Some(proposed) => Some(proposed),
            None => {
                let turns: Vec<(Cell, usize)> = self
                    .grid
                    .free_neighbours(here)
                    .map(|next| (next, self.turn_steps(here, next, heading)))
                    .collect();
                let turn_steps = |next: Cell| {
                    turns
                        .iter()
                        .find(|(c, _)| *c == next)
                        .map_or(0, |(_, k)| *k)
                };
                let (seen, back) = (&self.seen, &self.back);
                let (traffic, back_cost) = (self.config.traffic_cost, self.config.back_run_cost);
                let extra = |step: usize, i: usize| {
                    let mut cost = if seen[i].is_finite() { traffic } else { 0 };
                    if back.at(step, i) {
                        cost += back_cost;
                    }
                    cost
                };
                self.planner
                    .plan(
                        self.grid,
                        &self.distance,
                        &self.occupancy,
                        here,
                        self.goal,
                        turn_steps,
                        extra,
                    )
                    .map(|cells| (cells, "astar".to_string()))
            }
        };
        let Some((timed, planner)) = timed else {
            return self.escape(t, here, position, None);
        };
        self.escaping = false;
        // A plan that stays in the rover's cell longer than turning toward its first move
        // takes holds the rover where it is.
        let stay = timed.iter().take_while(|c| **c == here).count() - 1;
        self.waiting = match timed.get(stay + 1) {
            Some(next) => stay > self.turn_steps(here, *next, heading),
            None => false,
        };
        let mut cells = timed.clone();
        cells.dedup();
        let remaining = &self.plan[self.progress.min(self.plan.len())..];
        if cells == remaining {
            return None;
        }
        // A periodic repair of a plan that still works is taken only when it is clearly
        // shorter: equally good plans would otherwise take turns with every scan.
        if reason == ReplanReason::Periodic
            && !self.waiting
            && !self.plan_conflicts()
            && timed.len() + self.config.switch_margin_steps >= remaining.len()
        {
            return None;
        }
        Some(self.adopt(t, here, position, cells, timed, planner, reason))
    }

    /// Follows `cells` (made as `timed`, with its waits, by `planner`) from now on, records
    /// the repair and returns its waypoints: from the rover's position through the cells'
    /// centres, then to the goal point unless the path is an escape (which stops at its end).
    #[allow(clippy::too_many_arguments)]
    fn adopt(
        &mut self,
        t: f64,
        here: Cell,
        position: Vector,
        cells: Vec<Cell>,
        timed: Vec<Cell>,
        planner: String,
        reason: ReplanReason,
    ) -> Waypoints {
        let centres = self.centres_after_here(&cells, position);
        let end = (reason != ReplanReason::Escape).then_some(self.goal_point);
        self.plan = cells;
        self.progress = 0;
        self.perception.replans.push(Replan {
            t,
            from: here,
            cells: timed,
            planner,
            reason,
        });
        Waypoints::from_points(std::iter::once(position).chain(centres).chain(end))
    }

    /// Drives to the nearest cell (breadth-first over the static grid's free cells, kept out
    /// of while predicted occupied) whose centre no track's straight run passes within the
    /// horizon, never through `avoid`, and stops there.
    fn escape(
        &mut self,
        t: f64,
        here: Cell,
        position: Vector,
        avoid: Option<Cell>,
    ) -> Option<Waypoints> {
        let grid = self.grid;
        // Keep going for the cell chosen before while it is still out of the way.
        if self.escaping
            && avoid.is_none()
            && let Some(&target) = self.plan.last()
            && target != here
        {
            let (x, y) = grid.cell_center(target);
            if !self.threatened(Vector::new(x, y), t) && !self.occupancy.at(1, grid.index(target)) {
                return None;
            }
        }
        let n = grid.cols() * grid.rows();
        let start = grid.index(here);
        // First never through a cell predicted occupied when the rover would be in it (one
        // move or wait per step); failing that, only never through a tracked object itself.
        let horizon = self.config.horizon_steps;
        let mut found = None;
        for strict in [true, false] {
            // States are (cell, step), the step counted up to the horizon when strict.
            let steps = if strict && self.config.escape_in_time {
                horizon
            } else {
                0
            };
            let mut came_from = vec![usize::MAX; n * (steps + 1)];
            came_from[start] = start;
            let mut queue = std::collections::VecDeque::from([start]);
            while let Some(s) = queue.pop_front() {
                let (step, cell) = (s / n, grid.cell_of_index(s % n));
                let (x, y) = grid.cell_center(cell);
                if !self.threatened(Vector::new(x, y), t) {
                    found = Some((s, came_from));
                    break;
                }
                let waits = (steps > 0).then_some(cell);
                for next in grid.free_neighbours(cell).chain(waits) {
                    if Some(next) == avoid {
                        continue;
                    }
                    let j = grid.index(next);
                    let passable = if !strict {
                        let (x, y) = grid.cell_center(next);
                        !self.inside_track(Vector::new(x, y), t)
                    } else if steps > 0 {
                        !self.occupancy.at(step + 1, j)
                    } else {
                        !self.occupancy.at(1, j)
                    };
                    let to = (step + 1).min(steps) * n + j;
                    if came_from[to] == usize::MAX && passable {
                        came_from[to] = s;
                        queue.push_back(to);
                    }
                }
            }
            if found.is_some() {
                break;
            }
        }
        let Some((end, came_from)) = found else {
            // Nowhere to go: leave it to the guard.
            self.waiting = false;
            self.escaping = false;
            return None;
        };
        let mut timed = vec![grid.cell_of_index(end % n)];
        let mut at = end;
        while at != start {
            at = came_from[at];
            timed.push(grid.cell_of_index(at % n));
        }
        timed.reverse();
        // Out of the way already, or the way out starts by waiting here: stand still.
        self.waiting = timed.get(1).is_none_or(|c| *c == here);
        if self.waiting {
            return None;
        }
        let mut cells = timed.clone();
        cells.dedup();
        self.escaping = true;
        Some(self.adopt(
            t,
            here,
            position,
            cells,
            timed,
            "escape".to_string(),
            ReplanReason::Escape,
        ))
    }

    /// The waypoints of a repaired path's cells from the rover's `position`: straight for the
    /// next cell's centre when the rover's disc stays inside its own and the next cell all the
    /// way (it is close enough to the line joining their centres), otherwise through its own
    /// cell's centre first, the way the grid's clearance was computed for.
    fn centres_after_here(&self, cells: &[Cell], position: Vector) -> Vec<Vector> {
        let centre = |c: &Cell| {
            let (x, y) = self.grid.cell_center(*c);
            Vector::new(x, y)
        };
        let (w, h) = self.grid.cell_size();
        let direct = match cells {
            [here, next, ..] => {
                let (a, b) = (centre(here), centre(next));
                // Off the line through both centres, across the move.
                let across = if a.x == b.x {
                    (position.x - a.x).abs() + self.rover_radius <= 0.5 * w
                } else {
                    (position.y - a.y).abs() + self.rover_radius <= 0.5 * h
                };
                // Not behind its own cell's centre (the segment would cross back over it).
                across && (b - a).dot(position - a) >= 0.0
            }
            _ => false,
        };
        let skip = usize::from(direct);
        cells[skip..].iter().map(centre).collect()
    }

    /// Whether `position` lies within a current track's footprint grown by the rover's radius
    /// and margin.
    fn inside_track(&self, position: Vector, t: f64) -> bool {
        self.tracks
            .iter()
            .filter(|tr| t - tr.seen <= self.lidar.period() + 1e-6)
            .any(|tr| tr.centre.distance(position) < tr.spread.max(0.2) + 0.1 + self.grow)
    }

    /// Whether a current track's straight run passes within `threat_distance` of `position`
    /// within the horizon.
    fn threatened(&self, position: Vector, t: f64) -> bool {
        let horizon = self.config.horizon_steps as f32 * self.step_s;
        self.tracks
            .iter()
            .filter(|tr| t - tr.seen <= self.lidar.period() + 1e-6)
            .any(|tr| {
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
        let mut guard = Guard::Go;
        for q in &self.dynamic_points {
            let v = *q - position;
            let distance = v.length();
            if v.dot(d) < distance * cos_limit {
                continue;
            }
            let gap = distance - self.rover_radius;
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
