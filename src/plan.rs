//! From a task to a driven path: the cell path of a planner (A* or a policy's greedy rollout),
//! then the one drive pipeline used by `drive` and the main job: cells -> waypoints ->
//! (optionally) any-angle smoothing -> the rapier2d drive, blind, closed-loop with repairs by
//! A* or the policy, or piloted by the policy cell by cell -> the execution report.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::env::GridEnv;
use crate::grid::{Cell, OccupancyGrid, Task, shortest_path};
use crate::report::{ExecutionReport, json_as_written};
use crate::rl::{GreedyPath, Policy, rollout_cap};
use crate::sim::{
    AstarRepair, ExecuteOptions, Navigator, NavigatorConfig, Physics, Repair, Trajectory,
    WaypointController, Waypoints, execute, execute_closed_loop, execute_piloted,
};
use crate::world::World;

/// The cell path of a saved policy, or of A* when there is none (the fastest on terrain), with
/// the seconds it took.
pub fn plan_path(task: &Task, policy: Option<&Policy>) -> (GreedyPath, f64) {
    let clock = Instant::now();
    let path = match policy {
        Some(policy) => policy.greedy_on(task),
        None => GreedyPath::judged(task, task.optimum().to_vec()),
    };
    (path, clock.elapsed().as_secs_f64())
}

/// A driven path: the waypoints given to the controller, the drive, and its settings.
#[derive(Clone, Debug)]
pub struct Drive {
    /// The metric waypoints (smoothed when asked).
    pub waypoints: Waypoints,
    /// The drive in rapier2d.
    pub trajectory: Trajectory,
    /// Whether the waypoints were smoothed any-angle.
    pub smooth: bool,
    /// The controller's gains.
    pub controller: WaypointController,
    /// The physics and stopping settings.
    pub options: ExecuteOptions,
    /// The closed loop's settings, when the plan was repaired while driving.
    pub navigator: Option<NavigatorConfig>,
    /// Decisions a policy pilot took (one per cell entered), when one drove.
    pub pilot_decisions: Option<usize>,
}

/// A policy pilot decides when the rover is within this share of a cell's short side of the
/// centre of a cell it had not just decided in.
pub const PILOT_REACH: f32 = 0.4;

/// How to drive a path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DriveSettings {
    /// Smooth the waypoints any-angle first.
    pub smooth: bool,
    /// Close the loop: sense, guard and repair the plan while driving.
    pub replan: bool,
    /// Seed of the movers and the lidar noise.
    pub seed: u64,
    /// The closed loop's settings.
    pub navigator: NavigatorConfig,
    /// Let the policy decide at every cell the rover enters (from where the rover really is
    /// and the cells it has been in), instead of driving its first path.
    pub policy_pilot: bool,
}

/// Proposes repairs by a policy's greedy rollout where its input shows the observed cells
/// and the rollout reaches the goal; the navigator takes a proposal that meets no predicted
/// mover, and repairs with space-time A* otherwise (always, for a one-hot policy, which
/// cannot see the observed cells).
pub struct PolicyRepair<'a> {
    policy: &'a Policy,
}

impl<'a> PolicyRepair<'a> {
    /// Repairs with `policy`.
    pub fn new(policy: &'a Policy) -> PolicyRepair<'a> {
        PolicyRepair { policy }
    }

    /// Whether the policy itself can repair (its encoding sees the grid); otherwise every
    /// repair is A*'s.
    pub fn policy_repairs(&self) -> bool {
        self.policy.config().encoding.sees_grid()
    }
}

impl Repair for PolicyRepair<'_> {
    fn proposes(&self) -> bool {
        self.policy_repairs()
    }

    fn propose(
        &mut self,
        grid: &OccupancyGrid,
        from: Cell,
        goal: Cell,
    ) -> Option<(Vec<Cell>, String)> {
        if !self.policy_repairs() {
            return None;
        }
        let shortest = shortest_path(grid, from, goal)?;
        let task = Task {
            grid: grid.clone(),
            start: from,
            goal,
            shortest,
            movers_of: None,
            terrain: None,
        };
        let path = self.policy.greedy_on(&task);
        path.reached_goal
            .then(|| (path.cells, self.policy.config().algo.clone()))
    }
}

/// Drives `cells` of `task` in `world` with the default controller and physics.
///
/// ```
/// let world = rover_sim::world::World::resolve("tiny.ron").unwrap();
/// let task = rover_sim::grid::Task::new(&world).unwrap();
/// let drive = rover_sim::plan::drive(&world, &task, &task.shortest, false);
/// assert!(drive.trajectory.reached());
/// assert_eq!(drive.trajectory.collisions(), 0);
/// ```
pub fn drive(world: &World, task: &Task, cells: &[Cell], smooth: bool) -> Drive {
    let settings = DriveSettings {
        smooth,
        ..DriveSettings::default()
    };
    drive_with(world, task, cells, &settings, None)
}

/// Drives `cells` with `settings`; closed-loop repairs use `policy` where it can repair
/// (see [`PolicyRepair`]) and A* otherwise.
pub fn drive_with(
    world: &World,
    task: &Task,
    cells: &[Cell],
    settings: &DriveSettings,
    policy: Option<&Policy>,
) -> Drive {
    let mut waypoints = Waypoints::for_world(world, &task.grid, cells);
    if settings.smooth {
        waypoints = waypoints.smoothed(world);
    }
    let controller = WaypointController::default();
    // The time limit grows with the path: a detour many times A*'s length still has the time
    // to be driven at a quarter of the top speed (a path of up to about 130 m keeps 600 s).
    let (cw, ch) = task.grid.cell_size();
    let metres = cells.len() as f64 * f64::from(cw.max(ch));
    let speed = f64::from(world.rover.max_wheel_speed).max(1e-3);
    let options = ExecuteOptions {
        seed: settings.seed,
        max_sim_seconds: ExecuteOptions::default()
            .max_sim_seconds
            .max(4.0 * metres / speed + 60.0),
        ..ExecuteOptions::default()
    };
    let mut pilot_decisions = None;
    let trajectory = if let (true, Some(policy)) = (settings.policy_pilot, policy) {
        let mut env = GridEnv::for_task(task, policy.config().reward);
        let limit = rollout_cap(task.shortest_moves());
        let (mut last, mut decisions) = (task.start, 0);
        let trajectory = {
            let (cw, ch) = task.grid.cell_size();
            let reach = PILOT_REACH * cw.min(ch);
            let mut pilot = |physics: &Physics| {
                let state = physics.rover_state();
                let cell = task.grid.cell_at(state.x, state.y);
                let (cx, cy) = task.grid.cell_center(cell);
                // A cell counts as reached near its centre, so that grazing a corner or
                // riding a cell boundary is no decision.
                let near = (state.x - cx).hypot(state.y - cy) <= reach;
                if cell == last || !near || task.grid.is_blocked(cell) {
                    return None;
                }
                last = cell;
                if cell == task.goal {
                    // Arrived: only the last metres to the goal's point are left.
                    return Some(Waypoints::for_world(world, &task.grid, &[cell]));
                }
                decisions += 1;
                env.enter(cell);
                let cells = policy.greedy_from_here(&mut env.clone(), limit);
                Some(Waypoints::for_world(world, &task.grid, &cells))
            };
            execute_piloted(
                world,
                &task.grid,
                task.goal,
                &waypoints,
                &controller,
                &options,
                &mut pilot,
            )
        };
        pilot_decisions = Some(decisions);
        trajectory
    } else if settings.replan {
        let mut astar = AstarRepair;
        let mut by_policy = policy.map(PolicyRepair::new);
        let repair: &mut dyn Repair = match &mut by_policy {
            Some(p) => p,
            None => &mut astar,
        };
        let navigator = Navigator::new(
            world,
            &task.grid,
            cells,
            task.goal,
            repair,
            settings.navigator,
            controller.cruise_speed,
            settings.seed,
        );
        execute_closed_loop(world, &waypoints, &controller, &options, navigator)
    } else {
        execute(world, &waypoints, &controller, &options)
    };
    Drive {
        waypoints,
        trajectory,
        smooth: settings.smooth,
        controller,
        options,
        navigator: (settings.replan && pilot_decisions.is_none()).then_some(settings.navigator),
        pilot_decisions,
    }
}

impl Drive {
    /// The `execution` part of the report, with the settings the drive ran with.
    pub fn report(&self) -> serde_json::Result<ExecutionReport> {
        let config = serde_json::json!({
            "smooth": self.smooth,
            "replan": self.navigator.is_some(),
            "waypoints": self.waypoints.points().len(),
            "controller": json_as_written(&self.controller)?,
            "options": json_as_written(&self.options)?,
            "navigator": self.navigator.map(|n| json_as_written(&n)).transpose()?,
            "policy_pilot_decisions": self.pilot_decisions,
        });
        Ok(ExecutionReport::new(&self.trajectory, Some(config)))
    }
}
