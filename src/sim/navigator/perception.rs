//! What the closed loop decides and records: the guard (`Guard`), each repair of the plan
//! (`Replan`, `ReplanReason`), all of it over a drive (`Perception`); and the interface of a
//! planner that proposes repairs (`Repair`, `AstarRepair`: none).

use serde::{Deserialize, Serialize};

use crate::grid::{Cell, OccupancyGrid};
use crate::sim::lidar::Scan;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn astar_repair_leaves_every_repair_to_space_time_a_star() {
        let grid = OccupancyGrid::from_blocked(3, 1, 1.0, vec![false; 3]);
        let mut astar = AstarRepair;
        assert!(!astar.proposes());
        assert_eq!(astar.propose(&grid, Cell::new(0, 0), Cell::new(2, 0)), None);
    }

    #[test]
    fn a_repair_proposes_unless_it_says_otherwise() {
        struct Straight;
        impl Repair for Straight {
            fn propose(
                &mut self,
                _: &OccupancyGrid,
                from: Cell,
                goal: Cell,
            ) -> Option<(Vec<Cell>, String)> {
                Some((vec![from, goal], "straight".into()))
            }
        }
        assert!(Straight.proposes());
    }

    #[test]
    fn the_guard_and_the_reasons_are_written_in_snake_case() {
        let guards = [Guard::Go, Guard::Slow, Guard::Stop];
        let reasons = [
            ReplanReason::Blocked,
            ReplanReason::Periodic,
            ReplanReason::Escape,
        ];
        assert_eq!(
            serde_json::to_string(&guards).unwrap(),
            r#"["go","slow","stop"]"#
        );
        assert_eq!(
            serde_json::to_string(&reasons).unwrap(),
            r#"["blocked","periodic","escape"]"#
        );
        let back: Guard = serde_json::from_str(r#""stop""#).unwrap();
        assert_eq!(back, Guard::Stop);
    }
}
