//! `Task`: the grid task of one world, built once (rasterise, find start and goal cells, check
//! them, run A*) and passed down to the environment, the learner, the planners and the reports.

use std::sync::Arc;

use super::{Cell, CellCosts, OccupancyGrid, fastest_path, shortest_path};
use crate::error::WorldProblem;
use crate::world::World;

/// A world's planning problem on its occupancy grid: where the rover starts, where it must go,
/// and the A* optimum every planner is judged against.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// The rasterised world.
    pub grid: OccupancyGrid,
    /// The start cell (the cell of the world's `start`).
    pub start: Cell,
    /// The goal cell (the cell of the world's `goal`).
    pub goal: Cell,
    /// An A* shortest cell path from `start` to `goal`, both included.
    pub shortest: Vec<Cell>,
    /// The world, when it has movers: what a grid environment with movers steps them from
    /// ([`crate::sim::GridMovers`]). The grid and A* above stay the static ones.
    pub movers_of: Option<Arc<World>>,
    /// The ground's cell costs and a fastest path under them (the cost-aware A*'s), when the
    /// world has terrain: "optimal" then means as fast as it.
    pub terrain: Option<TerrainPlan>,
}

/// The cell costs of a world with terrain and the cost-aware A* path on them.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainPlan {
    /// Seconds per metre of each cell.
    pub costs: Arc<CellCosts>,
    /// A fastest cell path from start to goal, both included.
    pub fastest: Vec<Cell>,
    /// Its seconds.
    pub seconds: f64,
}

impl Task {
    /// Rasterises `world` and checks that it can be planned: start and goal in free cells,
    /// distinct, joined by a 4-connected path of free cells, and the rover's disc at its start
    /// clear of every obstacle and wall.
    ///
    /// ```
    /// let world = rover_sim::world::World::resolve("tiny.ron").unwrap();
    /// let task = rover_sim::grid::Task::new(&world).unwrap();
    /// assert_eq!(task.shortest.first(), Some(&task.start));
    /// assert_eq!(task.shortest.last(), Some(&task.goal));
    /// ```
    pub fn new(world: &World) -> Result<Task, WorldProblem> {
        let mut task = Task::on_grid(OccupancyGrid::from_world(world), world.start, world.goal)?;
        world.check_rover_start()?;
        task.movers_of = (!world.movers.is_empty()).then(|| Arc::new(world.clone()));
        if let Some(costs) = CellCosts::of(world, &task.grid) {
            task.set_costs(Arc::new(costs));
        }
        Ok(task)
    }

    /// Weighs the task's moves by `costs` (of its grid): plans the fastest path.
    pub fn set_costs(&mut self, costs: Arc<CellCosts>) {
        // The goal is reachable (the task has a shortest path), so a fastest path exists.
        let fastest = fastest_path(&self.grid, &costs, self.start, self.goal)
            .unwrap_or_else(|| self.shortest.clone());
        let seconds = costs.path_seconds(&self.grid, &fastest);
        self.terrain = Some(TerrainPlan {
            costs,
            fastest,
            seconds,
        });
    }

    /// The task of going from the cell of `start` to the cell of `goal` (metres) on `grid`.
    pub fn on_grid(
        grid: OccupancyGrid,
        start: (f32, f32),
        goal: (f32, f32),
    ) -> Result<Task, WorldProblem> {
        let start_cell = grid.cell_at(start.0, start.1);
        let goal_cell = grid.cell_at(goal.0, goal.1);
        for (what, (x, y), cell) in [("start", start, start_cell), ("goal", goal, goal_cell)] {
            if grid.is_blocked(cell) {
                return Err(WorldProblem::InBlockedCell {
                    what,
                    x,
                    y,
                    col: cell.col as usize,
                    row: cell.row as usize,
                });
            }
        }
        if start_cell == goal_cell {
            return Err(WorldProblem::StartIsGoal {
                col: start_cell.col as usize,
                row: start_cell.row as usize,
            });
        }
        let shortest =
            shortest_path(&grid, start_cell, goal_cell).ok_or(WorldProblem::Unreachable {
                start: (start_cell.col as usize, start_cell.row as usize),
                goal: (goal_cell.col as usize, goal_cell.row as usize),
            })?;
        Ok(Task {
            grid,
            start: start_cell,
            goal: goal_cell,
            shortest,
            movers_of: None,
            terrain: None,
        })
    }

    /// Moves on the A* path: the optimum a planner's path is compared with.
    pub fn shortest_moves(&self) -> usize {
        self.shortest.len() - 1
    }

    /// A fingerprint of the task (grid size, every blocked cell, start and goal, the cell
    /// costs of terrain): 64-bit
    /// FNV-1a as 16 hex digits. Two tasks with the same digest train the same way, so a run
    /// folder records it and `eval --resume` keeps a run only when it matches.
    pub fn digest(&self) -> String {
        let mut hash = crate::digest::Fnv1a::default();
        let mut eat = |bytes: &[u8]| hash.eat(bytes);
        eat(&(self.grid.cols() as u64).to_le_bytes());
        eat(&(self.grid.rows() as u64).to_le_bytes());
        for &blocked in self.grid.blocked_flags() {
            eat(&[u8::from(blocked)]);
        }
        for cell in [self.start, self.goal] {
            eat(&cell.col.to_le_bytes());
            eat(&cell.row.to_le_bytes());
        }
        // Terrain changes what training optimises; a task without it keeps its digest.
        if let Some(plan) = &self.terrain {
            for cost in plan.costs.all_seconds_per_metre() {
                eat(&cost.to_le_bytes());
            }
        }
        hash.hex()
    }

    /// The grid's (cols, rows).
    pub fn grid_size(&self) -> (usize, usize) {
        (self.grid.cols(), self.grid.rows())
    }

    /// Whether a cell path from the start ends at the goal.
    pub fn reaches_goal(&self, path: &[Cell]) -> bool {
        path.last() == Some(&self.goal)
    }

    /// The path planners are judged against: the fastest one on terrain, else the
    /// fewest-moves A* path.
    pub fn optimum(&self) -> &[Cell] {
        self.terrain.as_ref().map_or(&self.shortest, |t| &t.fastest)
    }

    /// The seconds a cell path from the start takes on the ground (`None` without terrain).
    pub fn path_seconds(&self, path: &[Cell]) -> Option<f64> {
        let plan = self.terrain.as_ref()?;
        Some(plan.costs.path_seconds(&self.grid, path))
    }

    /// Whether a cell path from the start reaches the goal optimally: in exactly the A*
    /// length, or on terrain as fast as the cost-aware A* path (to a part in a million).
    pub fn is_optimal(&self, path: &[Cell]) -> bool {
        match &self.terrain {
            None => self.reaches_goal(path) && path.len() == self.shortest.len(),
            Some(plan) => {
                let seconds = plan.costs.path_seconds(&self.grid, path);
                self.reaches_goal(path) && seconds <= plan.seconds * (1.0 + 1e-6)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open_grid(blocked: &[(u16, u16)]) -> OccupancyGrid {
        let mut flags = vec![false; 16];
        for &(c, r) in blocked {
            flags[r as usize * 4 + c as usize] = true;
        }
        OccupancyGrid::from_blocked(4, 4, 1.0, flags)
    }

    #[test]
    fn a_task_holds_the_a_star_optimum_and_judges_paths_by_it() {
        let task = Task::on_grid(open_grid(&[]), (0.5, 0.5), (3.5, 0.5)).unwrap();
        assert_eq!(task.shortest_moves(), 3);
        let straight: Vec<Cell> = (0..4).map(|c| Cell::new(c, 0)).collect();
        assert!(task.is_optimal(&straight));
        let detour = [
            Cell::new(0, 0),
            Cell::new(0, 1),
            Cell::new(1, 1),
            Cell::new(2, 1),
            Cell::new(3, 1),
            Cell::new(3, 0),
        ];
        assert!(task.reaches_goal(&detour) && !task.is_optimal(&detour));
        assert!(!task.reaches_goal(&straight[..3]));
    }

    #[test]
    fn blocked_equal_and_cut_off_ends_are_rejected() {
        let walled = open_grid(&[(1, 0), (1, 1), (1, 2), (1, 3)]);
        assert!(matches!(
            Task::on_grid(walled, (0.5, 0.5), (3.5, 0.5)),
            Err(WorldProblem::Unreachable { .. })
        ));
        assert!(matches!(
            Task::on_grid(open_grid(&[(3, 0)]), (0.5, 0.5), (3.5, 0.5)),
            Err(WorldProblem::InBlockedCell { what: "goal", .. })
        ));
        assert!(matches!(
            Task::on_grid(open_grid(&[]), (0.2, 0.2), (0.7, 0.7)),
            Err(WorldProblem::StartIsGoal { .. })
        ));
    }
}
