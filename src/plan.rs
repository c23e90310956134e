//! From a task to a driven path: the cell path of a planner (A* or a policy's greedy rollout),
//! then the one drive pipeline used by `drive` and the main job: cells -> waypoints ->
//! (optionally) any-angle smoothing -> the rapier2d drive -> the execution report.

use std::time::Instant;

use crate::grid::{Cell, Task};
use crate::report::{ExecutionReport, json_as_written};
use crate::rl::{GreedyPath, Policy};
use crate::sim::{ExecuteOptions, Trajectory, WaypointController, Waypoints, execute};
use crate::world::World;

/// The cell path of a saved policy, or of A* when there is none, with the seconds it took.
pub fn plan_path(task: &Task, policy: Option<&Policy>) -> (GreedyPath, f64) {
    let clock = Instant::now();
    let path = match policy {
        Some(policy) => policy.greedy_on(task),
        None => GreedyPath::judged(task, task.shortest.clone()),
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
    let mut waypoints = Waypoints::for_world(world, &task.grid, cells);
    if smooth {
        waypoints = waypoints.smoothed(world);
    }
    let controller = WaypointController::default();
    let options = ExecuteOptions::default();
    let trajectory = execute(world, &waypoints, &controller, &options);
    Drive {
        waypoints,
        trajectory,
        smooth,
        controller,
        options,
    }
}

impl Drive {
    /// The `execution` part of the report, with the settings the drive ran with.
    pub fn report(&self) -> serde_json::Result<ExecutionReport> {
        let config = serde_json::json!({
            "smooth": self.smooth,
            "waypoints": self.waypoints.points().len(),
            "controller": json_as_written(&self.controller)?,
            "options": json_as_written(&self.options)?,
        });
        Ok(ExecutionReport::new(&self.trajectory, Some(config)))
    }
}
