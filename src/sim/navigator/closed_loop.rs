//! The `Navigator`: one control tick of the closed loop composing the parts (scan when due,
//! update the picture and the prediction, repair the plan when it meets a predicted cell or
//! the periodic repair is due, decide the guard) and what it records (`Perception`).

use rapier2d::prelude::Vector;

use super::config::NavigatorConfig;
use super::guard::guard_for;
use super::perception::{Guard, Perception, Repair, ReplanReason};
use super::prediction::Prediction;
use super::repairs::{Now, Repairs};
use super::tracking::Picture;
use crate::grid::{Cell, OccupancyGrid};
use crate::sim::lidar::Lidar;
use crate::sim::physics::Physics;
use crate::sim::waypoints::Waypoints;
use crate::world::World;

/// The closed loop's state during one drive.
pub struct Navigator<'a> {
    config: NavigatorConfig,
    lidar: Lidar,
    grid: &'a OccupancyGrid,
    rover_radius: f32,
    /// What the scans showed.
    picture: Picture,
    /// What is predicted from it.
    prediction: Prediction,
    /// The plan and its repairs.
    repairs: Repairs<'a>,
    /// The fewest static moves to the goal the rover has been at, and since when.
    closest: (u32, f64),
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
        let grow = world.rover.radius + world.rover.margin;
        let rover_radius = world.rover.radius;
        let step_s = w.max(h) / speed * config.move_time_factor;
        let goal_point = Vector::new(world.goal.0, world.goal.1);
        Navigator {
            config,
            picture: Picture::new(config, n, &lidar, grow, step_s),
            prediction: Prediction::new(config, n, grow, step_s),
            repairs: Repairs::new(
                config,
                grid,
                plan,
                goal,
                goal_point,
                repair,
                rover_radius,
                step_s,
            ),
            lidar,
            grid,
            rover_radius,
            closest: (u32::MAX, 0.0),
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
        !self.repairs.escaping()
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
        let now = Now {
            t,
            here,
            position,
            heading: state.heading,
        };
        self.repairs.follow(here);
        let to_go = self.repairs.moves_to_goal(here);
        if to_go < self.closest.0 {
            self.closest = (to_go, t);
        }
        let mut repaired = None;
        let mut due = false;
        let scanned = t + 1e-9 >= self.next_scan;
        if scanned {
            self.next_scan += self.lidar.period();
            let scan = self.lidar.scan(physics);
            self.picture.observe(self.grid, physics, &scan);
            self.perception.scans.push(scan);
            let marked = self.picture.marked_cells(self.grid, t);
            self.perception.observed.push((t, marked));
            self.prediction
                .predict(self.grid, &self.picture, t, self.closest.1);
            due = self.repairs.waiting()
                || self.repairs.escaping()
                || self.repairs.plan_conflicts(&self.prediction);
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
            if let Some((waypoints, replan)) =
                self.repairs
                    .replan(now, reason, &self.picture, &self.prediction)
            {
                self.perception.replans.push(replan);
                repaired = Some(waypoints);
            }
        }
        let toward = match &repaired {
            Some(w) => w.points().get(1).copied(),
            None => waypoints.points().get(segment + 1).copied(),
        };
        let mut guard = if self.repairs.waiting() {
            Guard::Stop
        } else if self.repairs.escaping() && self.config.escape_ignores_guard {
            Guard::Go
        } else {
            self.guard_for(position, toward)
        };
        // A way out of the way that the guard stops is no way out: at each scan, look for one
        // that keeps out of the cell it was heading into.
        if guard == Guard::Stop
            && scanned
            && self.repairs.escaping()
            && !self.repairs.waiting()
            && self.config.reroute_stopped_escape
            && let Some(next) = self.repairs.next_on_plan()
            && let Some((rerouted, replan)) =
                self.repairs
                    .escape(now, Some(next), &self.picture, &self.prediction)
        {
            self.perception.replans.push(replan);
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

    /// Stop or slow for the last scan's dynamic returns ahead of the rover (toward `toward`).
    fn guard_for(&self, position: Vector, toward: Option<Vector>) -> Guard {
        guard_for(
            &self.config,
            self.picture.dynamic_points(),
            self.rover_radius,
            position,
            toward,
        )
    }
}
