//! The `Navigator`: one control tick of the closed loop composing the parts (scan when due,
//! update the picture and the prediction, repair the plan when it meets a predicted cell or
//! the periodic repair is due, decide the guard) and what it records (`Perception`).

use rapier2d::prelude::Vector;

use super::config::NavigatorConfig;
use super::guard::guard_for;
use super::perception::{Guard, Perception, Repair, ReplanReason};
use super::prediction::Prediction;
use super::repairs::{Now, Repairs, entry_steps};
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
    /// The fewest static steps to the goal the rover has been at, and since when.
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
                if config.weigh_ground {
                    entry_steps(world, grid, speed)
                } else {
                    vec![1; n]
                },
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
        let to_go = self.repairs.steps_to_goal(here);
        if to_go < self.closest.0 {
            self.closest = (to_go, t);
        }
        self.repairs
            .set_impatient(t - self.closest.1 > self.config.patience_s as f64);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Task;
    use crate::sim::navigator::perception::AstarRepair;
    use crate::sim::physics::PhysicsConfig;
    use crate::world::{Behaviour, Mover, MoverShape};

    /// Open ground of 12 x 7 cells of 1 m, the rover in (1, 3) facing the goal in (10, 3),
    /// with `movers`.
    fn field(movers: Vec<Mover>) -> World {
        World {
            movers,
            ..World::open_field((12, 7), (1.5, 3.5), (10.5, 3.5))
        }
    }

    /// The first tick of a navigator (marked cells never predicted) on `world`, and a second
    /// at the same time; the navigator's record and the first tick's guard.
    fn first_tick(world: &World) -> (Perception, Guard, Option<Waypoints>) {
        let task = Task::new(world).unwrap();
        let physics = Physics::new(world, &PhysicsConfig::default(), 1);
        let waypoints = Waypoints::for_world(world, &task.grid, &task.shortest);
        let mut astar = AstarRepair;
        let config = NavigatorConfig {
            marked_steps: 0,
            ..NavigatorConfig::default()
        };
        let mut navigator = Navigator::new(
            world,
            &task.grid,
            &task.shortest,
            task.goal,
            &mut astar,
            config,
            1.0,
            1,
        );
        assert_eq!(navigator.slow_factor(), 0.5);
        let (repaired, guard) = navigator.tick(&physics, &waypoints, 0);
        navigator.account(0.25);
        // No scan is due again at the same time.
        let again = navigator.tick(&physics, &waypoints, 0);
        assert_eq!(again, (None, guard));
        assert!(navigator.heading_for_goal());
        (navigator.perception, guard, repaired)
    }

    #[test]
    fn with_nothing_about_the_first_tick_scans_once_and_drives_on() {
        let (perception, guard, repaired) = first_tick(&field(vec![]));
        assert_eq!(guard, Guard::Go);
        assert_eq!(repaired, None);
        assert_eq!(perception.scans.len(), 1);
        assert_eq!(perception.observed, vec![(0.0, vec![])]);
        assert!(perception.replans.is_empty() && perception.guard.is_empty());
        assert_eq!(perception.stopped_seconds, 0.0);
    }

    #[test]
    fn a_mover_standing_right_ahead_stops_the_rover_at_the_first_scan() {
        // Its near face 0.85 m ahead of the rover's centre: 0.55 m from its edge.
        let parked = Mover {
            shape: MoverShape::Circle { radius: 0.35 },
            start: Some((2.7, 3.5)),
            behaviour: Behaviour::Bounce {
                velocity: (0.0, 0.0),
            },
        };
        let (perception, guard, repaired) = first_tick(&field(vec![parked]));
        assert_eq!(guard, Guard::Stop);
        assert_eq!(repaired, None, "the plan meets no predicted cell");
        assert_eq!(perception.guard, vec![(0.0, Guard::Stop)]);
        let (t, marked) = &perception.observed[0];
        assert_eq!(*t, 0.0);
        assert!(marked.contains(&Cell::new(2, 3)), "{marked:?}");
        assert!(!marked.contains(&Cell::new(1, 3)), "{marked:?}");
        assert_eq!(perception.stopped_seconds, 0.25);
    }
}
