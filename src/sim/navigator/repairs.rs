//! The plan being followed and its repairs (`Repairs`): where the rover is on it, the repair
//! from the rover's cell (the proposal of a [`Repair`] when it meets no predicted cell,
//! otherwise space-time A* with the picture's traffic and the prediction's runs back as
//! costs), the way out of the way when no repair exists, and the waypoints of a new path.
//! It reads the picture and the prediction it is given and returns each repair as a
//! [`Replan`] with its waypoints. On a world with terrain a move into a cell takes the steps
//! its ground allows ([`entry_steps`]): the repairs, the check that the plan meets nothing
//! and the cost to go all count them, so a repair weighs the ground as the static plan does;
//! but once the rover has come no closer to the goal for `patience_s`, the repairs count
//! moves (any way out of the movers' way will do) until it comes closer again.

use rapier2d::prelude::Vector;

use super::config::NavigatorConfig;
use super::perception::{Repair, Replan, ReplanReason};
use super::prediction::Prediction;
use super::tracking::Picture;
use crate::grid::{Cell, CellCosts, OccupancyGrid};
use crate::sim::spacetime;
use crate::sim::waypoints::Waypoints;
use crate::world::World;

/// The steps of a move into each cell (row-major) for a rover cruising at `speed` (m/s) whose
/// moves take one step on ground that allows that speed: the cell's seconds per metre times
/// `speed`, rounded, at least one; one everywhere on a world without terrain.
pub(super) fn entry_steps(world: &World, grid: &OccupancyGrid, speed: f32) -> Vec<u32> {
    let n = grid.cols() * grid.rows();
    match CellCosts::of(world, grid) {
        None => vec![1; n],
        Some(costs) => (0..n)
            .map(|i| {
                let steps = (costs.seconds_per_metre(i) * speed).round();
                if steps.is_finite() {
                    steps.max(1.0) as u32
                } else {
                    1
                }
            })
            .collect(),
    }
}

/// The moment of a repair: the time, the rover's cell, position and heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Now {
    /// Simulated time, s.
    pub(super) t: f64,
    /// The rover's cell.
    pub(super) here: Cell,
    /// The rover's position, m.
    pub(super) position: Vector,
    /// The rover's heading, rad.
    pub(super) heading: f32,
}

/// A repair that changed the plan: the waypoints to follow and its record.
pub(super) type Repaired = (Waypoints, Replan);

/// What a move costs the repairs, in steps: entering each cell (row-major), and the static
/// steps to the goal from every cell.
struct Steps {
    enter: Vec<u32>,
    distance: Vec<u32>,
}

impl Steps {
    fn new(grid: &OccupancyGrid, goal: Cell, enter: Vec<u32>) -> Steps {
        Steps {
            distance: crate::grid::entry_costs_to(grid, goal, &enter),
            enter,
        }
    }
}

/// The plan and what repairs it.
pub(super) struct Repairs<'a> {
    config: NavigatorConfig,
    grid: &'a OccupancyGrid,
    goal: Cell,
    goal_point: Vector,
    repair: &'a mut dyn Repair,
    /// Steps weighed by the ground ([`entry_steps`]).
    weighed: Steps,
    /// Every move one step, for an impatient rover.
    moves: Steps,
    /// The rover has come no closer to the goal for `patience_s`: the repairs count moves.
    impatient: bool,
    rover_radius: f32,
    /// Seconds per move of the plan.
    step_s: f32,
    /// The cells being followed (waits removed).
    plan: Vec<Cell>,
    /// Index in `plan` of the rover's cell when last found.
    progress: usize,
    planner: spacetime::Planner,
    /// The plan waits in the rover's cell.
    waiting: bool,
    /// Driving out of the way (the waypoints end short of the goal).
    escaping: bool,
}

impl<'a> Repairs<'a> {
    /// Following `plan` on the static `grid` to `goal` (whose point is `goal_point`), repairs
    /// proposed by `repair`, for a rover of radius `rover_radius` (m) whose moves take
    /// `step_s` (s) on the quickest ground and `enter[j]` steps into cell `j`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        config: NavigatorConfig,
        grid: &'a OccupancyGrid,
        plan: &[Cell],
        goal: Cell,
        goal_point: Vector,
        repair: &'a mut dyn Repair,
        rover_radius: f32,
        step_s: f32,
        enter: Vec<u32>,
    ) -> Repairs<'a> {
        Repairs {
            config,
            grid,
            goal,
            goal_point,
            repair,
            plan: plan.to_vec(),
            moves: Steps::new(grid, goal, vec![1; enter.len()]),
            weighed: Steps::new(grid, goal, enter),
            impatient: false,
            rover_radius,
            step_s,
            progress: 0,
            planner: spacetime::Planner::new(),
            waiting: false,
            escaping: false,
        }
    }

    /// Whether the repairs count moves instead of the ground's steps (the rover has come no
    /// closer to the goal for `patience_s`).
    pub(super) fn set_impatient(&mut self, impatient: bool) {
        self.impatient = impatient;
    }

    /// The steps the repairs count: the ground's, or moves when impatient.
    fn steps(&self) -> &Steps {
        if self.impatient {
            &self.moves
        } else {
            &self.weighed
        }
    }

    /// Whether the plan waits in the rover's cell.
    pub(super) fn waiting(&self) -> bool {
        self.waiting
    }

    /// Whether the rover is driving out of the way.
    pub(super) fn escaping(&self) -> bool {
        self.escaping
    }

    /// Static steps from `cell` to the goal.
    pub(super) fn steps_to_goal(&self, cell: Cell) -> u32 {
        self.weighed.distance[self.grid.index(cell)]
    }

    /// The cell of the plan after the rover's.
    pub(super) fn next_on_plan(&self) -> Option<Cell> {
        self.plan.get(self.progress + 1).copied()
    }

    /// Moves `progress` to the rover's cell on the plan.
    pub(super) fn follow(&mut self, here: Cell) {
        if let Some(k) = self.plan[self.progress..].iter().position(|c| *c == here) {
            self.progress += k;
        } else if let Some(k) = self.plan.iter().position(|c| *c == here) {
            self.progress = k;
        }
    }

    /// The plan from the rover's cell on, one entry per step: each cell after the rover's for
    /// the steps of entering it.
    fn remaining(&self) -> Vec<Cell> {
        let cells = &self.plan[self.progress.min(self.plan.len() - 1)..];
        timed(self.grid, &self.steps().enter, cells)
    }

    /// Whether the plan, from the rover's cell, meets an occupied cell.
    pub(super) fn plan_conflicts(&self, prediction: &Prediction) -> bool {
        prediction.conflicts(self.grid, &self.remaining())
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

    /// Repairs the plan from the rover's cell: the proposal of the [`Repair`] if it meets no
    /// occupied cell, otherwise space-time A*; when neither exists, out of the way of what is
    /// coming. Returns new waypoints when the path changed.
    pub(super) fn replan(
        &mut self,
        now: Now,
        reason: ReplanReason,
        picture: &Picture,
        prediction: &Prediction,
    ) -> Option<Repaired> {
        let here = now.here;
        let proposal = if self.repair.proposes() {
            let mut snapshot = self.grid.clone();
            for i in 0..picture.seen().len() {
                if prediction.occupancy().at(1, i) {
                    snapshot.set_blocked(self.grid.cell_of_index(i), true);
                }
            }
            snapshot.set_blocked(here, false);
            self.repair
                .propose(&snapshot, here, self.goal)
                .map(|(cells, planner)| (timed(self.grid, &self.steps().enter, &cells), planner))
                .filter(|(cells, _)| !prediction.conflicts(self.grid, cells))
        } else {
            None
        };
        let timed = match proposal {
            Some(proposed) => Some(proposed),
            None => self
                .space_time(here, now.heading, picture, prediction)
                .map(|cells| (cells, "astar".to_string())),
        };
        let Some((timed, planner)) = timed else {
            return self.escape(now, None, picture, prediction);
        };
        self.escaping = false;
        // A plan that stays in the rover's cell longer than turning toward its first move
        // takes holds the rover where it is.
        let stay = timed.iter().take_while(|c| **c == here).count() - 1;
        self.waiting = match timed.get(stay + 1) {
            Some(next) => stay > self.turn_steps(here, *next, now.heading),
            None => false,
        };
        let mut cells = timed.clone();
        cells.dedup();
        let remaining = &self.plan[self.progress.min(self.plan.len())..];
        if cells == remaining {
            return None;
        }
        // A periodic repair of a plan that still works is taken only when it is clearly
        // quicker: equally good plans would otherwise take turns with every scan.
        if reason == ReplanReason::Periodic
            && !self.waiting
            && !self.plan_conflicts(prediction)
            && timed.len() + self.config.switch_margin_steps >= self.remaining().len()
        {
            return None;
        }
        Some(self.adopt(now, cells, timed, planner, reason))
    }

    /// Space-time A* from `here` (the rover facing `heading`) to the goal, keeping out of the
    /// predicted cells, each step costing `traffic_cost` more in a cell where a dynamic
    /// return has been seen and `back_run_cost` more on a track's run back.
    fn space_time(
        &mut self,
        here: Cell,
        heading: f32,
        picture: &Picture,
        prediction: &Prediction,
    ) -> Option<Vec<Cell>> {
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
        let (seen, back) = (picture.seen(), prediction.back());
        let (traffic, back_cost) = (self.config.traffic_cost, self.config.back_run_cost);
        let extra = |step: usize, i: usize| {
            let mut cost = if seen[i].is_finite() { traffic } else { 0 };
            if back.at(step, i) {
                cost += back_cost;
            }
            cost
        };
        let steps = if self.impatient {
            &self.moves
        } else {
            &self.weighed
        };
        let enter = &steps.enter;
        self.planner.plan(
            self.grid,
            &steps.distance,
            prediction.occupancy(),
            here,
            self.goal,
            turn_steps,
            |j| enter[j] as usize,
            extra,
        )
    }

    /// Follows `cells` (made as `timed`, with its waits, by `planner`) from now on and returns
    /// its waypoints, from the rover's position through the cells' centres, then to the goal
    /// point unless the path is an escape (which stops at its end), with the repair's record.
    fn adopt(
        &mut self,
        now: Now,
        cells: Vec<Cell>,
        timed: Vec<Cell>,
        planner: String,
        reason: ReplanReason,
    ) -> Repaired {
        let centres = self.centres_after_here(&cells, now.position);
        let end = (reason != ReplanReason::Escape).then_some(self.goal_point);
        self.plan = cells;
        self.progress = 0;
        let replan = Replan {
            t: now.t,
            from: now.here,
            cells: timed,
            planner,
            reason,
        };
        let waypoints =
            Waypoints::from_points(std::iter::once(now.position).chain(centres).chain(end));
        (waypoints, replan)
    }

    /// Drives to the nearest cell (breadth-first over the static grid's free cells, kept out
    /// of while predicted occupied) whose centre no track's straight run passes within the
    /// horizon, never through `avoid`, and stops there.
    pub(super) fn escape(
        &mut self,
        now: Now,
        avoid: Option<Cell>,
        picture: &Picture,
        prediction: &Prediction,
    ) -> Option<Repaired> {
        let grid = self.grid;
        let (t, here) = (now.t, now.here);
        // Keep going for the cell chosen before while it is still out of the way.
        if self.escaping
            && avoid.is_none()
            && let Some(&target) = self.plan.last()
            && target != here
        {
            let (x, y) = grid.cell_center(target);
            if !picture.threatened(Vector::new(x, y), t)
                && !prediction.occupancy().at(1, grid.index(target))
            {
                return None;
            }
        }
        let Some(timed) = self.way_out(now, avoid, picture, prediction) else {
            // Nowhere to go: leave it to the guard.
            self.waiting = false;
            self.escaping = false;
            return None;
        };
        // Out of the way already, or the way out starts by waiting here: stand still.
        self.waiting = timed.get(1).is_none_or(|c| *c == here);
        if self.waiting {
            return None;
        }
        let mut cells = timed.clone();
        cells.dedup();
        self.escaping = true;
        Some(self.adopt(
            now,
            cells,
            timed,
            "escape".to_string(),
            ReplanReason::Escape,
        ))
    }

    /// The way out of `escape`, the rover's cell first, one cell per step (a wait repeats a
    /// cell): first never through a cell predicted occupied when the rover would be in it
    /// (one move or wait per step); failing that, only never through a tracked object itself.
    fn way_out(
        &self,
        now: Now,
        avoid: Option<Cell>,
        picture: &Picture,
        prediction: &Prediction,
    ) -> Option<Vec<Cell>> {
        let grid = self.grid;
        let (t, here) = (now.t, now.here);
        let occupancy = prediction.occupancy();
        let n = grid.cols() * grid.rows();
        let start = grid.index(here);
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
                if !picture.threatened(Vector::new(x, y), t) {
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
                        !picture.inside_track(Vector::new(x, y), t)
                    } else if steps > 0 {
                        !occupancy.at(step + 1, j)
                    } else {
                        !occupancy.at(1, j)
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
        let (end, came_from) = found?;
        Some(path_to(grid, &came_from, start, end))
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
}

/// `cells` one entry per step: the first once, each after it for the `enter` steps of
/// entering it (row-major).
fn timed(grid: &OccupancyGrid, enter: &[u32], cells: &[Cell]) -> Vec<Cell> {
    let mut timed: Vec<Cell> = cells.first().copied().into_iter().collect();
    for cell in cells.iter().skip(1) {
        timed.extend(std::iter::repeat_n(
            *cell,
            enter[grid.index(*cell)] as usize,
        ));
    }
    timed
}

/// The cells of the breadth-first states from `start` to `end` (states `step * n + cell`),
/// `start`'s first, following `came_from`.
fn path_to(grid: &OccupancyGrid, came_from: &[usize], start: usize, end: usize) -> Vec<Cell> {
    let n = grid.cols() * grid.rows();
    let mut timed = vec![grid.cell_of_index(end % n)];
    let mut at = end;
    while at != start {
        at = came_from[at];
        timed.push(grid.cell_of_index(at % n));
    }
    timed.reverse();
    timed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::lidar::Lidar;
    use crate::sim::navigator::perception::AstarRepair;
    use crate::world::LidarSpec;

    /// Repairs on `grid` of a plan along `plan` to its last cell, for a rover of radius 0.3 m
    /// whose moves take `step_s`.
    fn repairs<'a>(
        config: NavigatorConfig,
        grid: &'a OccupancyGrid,
        plan: &[Cell],
        repair: &'a mut AstarRepair,
        step_s: f32,
    ) -> Repairs<'a> {
        let goal = *plan.last().unwrap();
        let (x, y) = grid.cell_center(goal);
        Repairs::new(
            config,
            grid,
            plan,
            goal,
            Vector::new(x, y),
            repair,
            0.3,
            step_s,
            vec![1; grid.cols() * grid.rows()],
        )
    }

    /// A picture of the returns `scans` (each with its time) and the prediction from it at
    /// the last scan's time, for a rover grown by 0.3 m whose moves take 1 s.
    fn sensed(
        config: NavigatorConfig,
        grid: &OccupancyGrid,
        scans: &[(f64, Vec<Vector>)],
    ) -> (Picture, Prediction) {
        let n = grid.cols() * grid.rows();
        let lidar = Lidar::new(LidarSpec::default(), 0);
        let mut picture = Picture::new(config, n, &lidar, 0.3, 1.0);
        for (t, points) in scans {
            picture.scanned(grid, points, *t);
        }
        let t = scans.last().map_or(0.0, |s| s.0);
        let mut prediction = Prediction::new(config, n, 0.3, 1.0);
        prediction.predict(grid, &picture, t, t);
        (picture, prediction)
    }

    fn row(cols: std::ops::RangeInclusive<u16>, row: u16) -> Vec<Cell> {
        cols.map(|c| Cell::new(c, row)).collect()
    }

    fn open(cols: usize, rows: usize) -> OccupancyGrid {
        OccupancyGrid::from_blocked(cols, rows, 1.0, vec![false; cols * rows])
    }

    fn now(here: Cell, grid: &OccupancyGrid) -> Now {
        let (x, y) = grid.cell_center(here);
        Now {
            t: 0.0,
            here,
            position: Vector::new(x, y),
            heading: 0.0,
        }
    }

    #[test]
    fn turn_steps_are_the_turn_at_turn_rate_in_moves_less_a_quarter_rounded_up() {
        let grid = open(5, 5);
        let mut astar = AstarRepair;
        let plan = row(0..=4, 2);
        let config = NavigatorConfig::default();
        let here = Cell::new(2, 2);
        let (up, left, right) = (Cell::new(2, 3), Cell::new(1, 2), Cell::new(3, 2));
        let r = repairs(config, &grid, &plan, &mut astar, 1.2);
        // A quarter turn at 2 rad/s is 0.785 s, 0.654 moves of 1.2 s: ceil(0.404) = 1.
        assert_eq!(r.turn_steps(here, up, 0.0), 1);
        // A half turn, 1.571 s, 1.309 moves: ceil(1.059) = 2.
        assert_eq!(r.turn_steps(here, left, 0.0), 2);
        // Facing it, or 0.1 rad off it the long way round the circle: none.
        assert_eq!(r.turn_steps(here, right, 0.0), 0);
        assert_eq!(r.turn_steps(here, right, std::f32::consts::TAU - 0.1), 0);
        // From facing down, up is a half turn too.
        assert_eq!(r.turn_steps(here, up, -std::f32::consts::FRAC_PI_2), 2);
        // Moves of 0.5 s: a quarter turn ceil(1.321) = 2, a half turn ceil(2.892) = 3.
        let mut astar = AstarRepair;
        let r = repairs(config, &grid, &plan, &mut astar, 0.5);
        assert_eq!(r.turn_steps(here, up, 0.0), 2);
        assert_eq!(r.turn_steps(here, left, 0.0), 3);
    }

    #[test]
    fn the_own_centre_is_skipped_only_when_the_disc_stays_inside_both_cells() {
        let grid = open(5, 5);
        let mut astar = AstarRepair;
        let r = repairs(
            NavigatorConfig::default(),
            &grid,
            &row(0..=4, 2),
            &mut astar,
            1.0,
        );
        let (here, east, north) = (Cell::new(2, 2), Cell::new(3, 2), Cell::new(2, 3));
        let (c_here, c_east, c_north) = (
            Vector::new(2.5, 2.5),
            Vector::new(3.5, 2.5),
            Vector::new(2.5, 3.5),
        );
        let centres =
            |cells: &[Cell], x: f32, y: f32| r.centres_after_here(cells, Vector::new(x, y));
        // On the line, past the centre: 0 + 0.3 m of the 0.5 m half cell.
        assert_eq!(centres(&[here, east], 2.6, 2.5), vec![c_east]);
        assert_eq!(centres(&[here, east], 2.6, 2.35), vec![c_east]);
        // 0.25 m off the line: 0.55 m, the disc would leave the cells.
        assert_eq!(centres(&[here, east], 2.6, 2.75), vec![c_here, c_east]);
        // Behind its own centre.
        assert_eq!(centres(&[here, east], 2.4, 2.5), vec![c_here, c_east]);
        // A move north: the offset that counts is across, along x.
        assert_eq!(centres(&[here, north], 2.5, 2.6), vec![c_north]);
        assert_eq!(centres(&[here, north], 2.75, 2.6), vec![c_here, c_north]);
        // A one-cell path keeps its cell.
        assert_eq!(centres(&[here], 2.6, 2.5), vec![c_here]);
    }

    #[test]
    fn a_repair_goes_around_an_occupied_cell_and_a_free_plan_is_kept() {
        // 7 x 3 open cells, the plan along the middle row.
        let grid = open(7, 3);
        let plan = row(0..=6, 1);
        let config = NavigatorConfig {
            marked_steps: 16,
            ..NavigatorConfig::default()
        };
        let mut astar = AstarRepair;
        let mut r = repairs(config, &grid, &plan, &mut astar, 1.0);
        let start = now(Cell::new(0, 1), &grid);
        // Nothing seen: the repair is the plan itself, so nothing changes.
        let (picture, prediction) = sensed(config, &grid, &[]);
        assert!(!r.plan_conflicts(&prediction));
        let same = r.replan(start, ReplanReason::Blocked, &picture, &prediction);
        assert!(same.is_none(), "{same:?}");
        // A return in (3, 1), marked for the whole horizon.
        let (picture, prediction) = sensed(config, &grid, &[(0.0, vec![Vector::new(3.5, 1.5)])]);
        assert!(r.plan_conflicts(&prediction));
        let (waypoints, replan) = r
            .replan(start, ReplanReason::Blocked, &picture, &prediction)
            .expect("a way around");
        assert_eq!(
            (replan.reason, replan.planner.as_str()),
            (ReplanReason::Blocked, "astar")
        );
        assert_eq!(replan.from, Cell::new(0, 1));
        // Around it through row 0 or row 2: 8 moves, no waits.
        let cells = &replan.cells;
        assert_eq!(cells.len(), 9, "{cells:?}");
        assert_eq!((cells[0], cells[8]), (Cell::new(0, 1), Cell::new(6, 1)));
        assert!(!cells.contains(&Cell::new(3, 1)), "{cells:?}");
        assert!(
            cells.windows(2).all(|w| w[0].manhattan(w[1]) == 1),
            "{cells:?}"
        );
        // The plan is the new path, and it no longer conflicts.
        assert_eq!(r.next_on_plan(), Some(cells[1]));
        assert!(!r.plan_conflicts(&prediction));
        assert!(!r.waiting() && !r.escaping());
        let points = waypoints.points();
        assert_eq!(points.first(), Some(&Vector::new(0.5, 1.5)));
        assert_eq!(points.last(), Some(&Vector::new(6.5, 1.5)));
    }

    #[test]
    fn an_escape_from_a_track_coming_head_on_ends_where_its_run_does_not_pass() {
        // A corridor along row 1 of 16 x 4 cells, with a bay two cells deep above column 4.
        let mut blocked = vec![true; 64];
        for col in 0..16 {
            blocked[16 + col] = false;
        }
        blocked[2 * 16 + 4] = false;
        blocked[3 * 16 + 4] = false;
        let grid = OccupancyGrid::from_blocked(16, 4, 1.0, blocked);
        let config = NavigatorConfig::default();
        let plan = row(2..=15, 1);
        let mut astar = AstarRepair;
        let mut r = repairs(config, &grid, &plan, &mut astar, 1.0);
        // Coming west down the corridor at 1 m/s, 10 m east of the rover in (2, 1).
        let scans = [
            (0.0, vec![Vector::new(13.0, 1.5)]),
            (0.5, vec![Vector::new(12.5, 1.5)]),
        ];
        let (picture, prediction) = sensed(config, &grid, &scans);
        let start = Now {
            t: 0.5,
            ..now(Cell::new(2, 1), &grid)
        };
        let (waypoints, replan) = r
            .escape(start, None, &picture, &prediction)
            .expect("a way out");
        assert_eq!(
            (replan.reason, replan.planner.as_str()),
            (ReplanReason::Escape, "escape")
        );
        // Every corridor cell and the bay's first lie within 1.5 m of its run: the bay's end.
        let end = Cell::new(4, 3);
        let cells = vec![
            Cell::new(2, 1),
            Cell::new(3, 1),
            Cell::new(4, 1),
            Cell::new(4, 2),
            end,
        ];
        assert_eq!(replan.cells, cells);
        for cell in &cells[..4] {
            let (x, y) = grid.cell_center(*cell);
            assert!(picture.threatened(Vector::new(x, y), 0.5), "{cell:?}");
        }
        assert!(!picture.threatened(Vector::new(4.5, 3.5), 0.5));
        assert!(r.escaping() && !r.waiting());
        // It stops there, not at the goal.
        assert_eq!(waypoints.points().last(), Some(&Vector::new(4.5, 3.5)));
        // Still out of the way at the next scan: it keeps going.
        assert!(r.escape(start, None, &picture, &prediction).is_none());
        assert!(r.escaping());
    }
}
