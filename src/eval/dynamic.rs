//! Sweeps in worlds with movers: every trained run's path driven closed-loop (the policy
//! repairing where its input sees the observed cells, A* otherwise), the A* baselines per seed
//! (blind, and closed-loop), and the table per world in `tables.md`: success (reached with no
//! collision of any kind), collisions, time, distance and repairs.

use std::fmt::Write as _;

use anyhow::Result;

use super::results::{BaselineDrive, Results, WorldMap};
use super::spread::Spread;
use crate::grid::Task;
use crate::plan::{DriveSettings, drive_with};
use crate::report::ExecutionReport;
use crate::rl::Policy;
use crate::world::World;

/// The baseline planners' names in `results.json` and the tables: the same two names as the
/// grid's baselines, here driven in physics (blind, and repaired while driving).
pub use crate::rl::{ASTAR_BLIND, ASTAR_REPLAN};

/// The closed-loop drive of a trained run's path, seeded with the run's seed.
pub fn drive_trained(
    world: &World,
    task: &Task,
    cells: &[crate::grid::Cell],
    policy: &Policy,
    seed: u64,
) -> Result<ExecutionReport> {
    let settings = DriveSettings {
        replan: true,
        seed,
        ..DriveSettings::default()
    };
    Ok(drive_with(world, task, cells, &settings, Some(policy)).report()?)
}

/// The blind and the closed-loop A* drive of `world` for `seed`.
pub fn baseline_drives(world: &World, task: &Task, seed: u64) -> Result<Vec<BaselineDrive>> {
    let mut drives = Vec::new();
    for (planner, replan) in [(ASTAR_BLIND, false), (ASTAR_REPLAN, true)] {
        let settings = DriveSettings {
            replan,
            seed,
            ..DriveSettings::default()
        };
        let driven = drive_with(world, task, &task.shortest, &settings, None);
        drives.push(BaselineDrive {
            world: world.name.clone(),
            planner: planner.to_string(),
            seed,
            execution: driven.report()?,
        });
    }
    Ok(drives)
}

/// Reached the goal with no collision of any kind.
pub fn succeeded(e: &ExecutionReport) -> bool {
    e.reached && e.collisions == 0 && e.mover_collisions == 0
}

/// The table of a world with movers, one row per planner: A* blind, A* closed-loop, then
/// each trained planner driven closed-loop.
pub fn dynamic_table(md: &mut String, results: &Results, world: &WorldMap) {
    let name = world.name.as_str();
    let mut rows: Vec<(String, Vec<&ExecutionReport>)> = Vec::new();
    for planner in [ASTAR_BLIND, ASTAR_REPLAN] {
        let drives: Vec<&ExecutionReport> = results
            .baselines
            .iter()
            .filter(|b| b.world == name && b.planner == planner)
            .map(|b| &b.execution)
            .collect();
        if !drives.is_empty() {
            rows.push((planner.to_string(), drives));
        }
    }
    for algo in &results.sweep.algos {
        let drives: Vec<&ExecutionReport> = results
            .runs_of(name, algo)
            .filter_map(|r| r.execution.as_ref())
            .collect();
        if !drives.is_empty() {
            rows.push((format!("{algo} (closed loop)"), drives));
        }
    }
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "### {name}: driving among {} mover{}\n\nEach seed sets the movers' phases and headings \
         and the lidar noise. Success: reached the goal with no collision of any kind. Time and \
         distance are over the drives that reached the goal; collisions and repairs are totals \
         over all drives. A one-hot policy cannot see the observed cells, so its repairs are \
         A*'s (`planner_repairs` in `results.json`).\n",
        world.movers,
        if world.movers == 1 { "" } else { "s" }
    );
    let _ = writeln!(
        md,
        "| planner | success | reached | mover collisions | static collisions | time to goal s | distance m | replans | stopped s | closest mover m |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for (planner, drives) in rows {
        let n = drives.len();
        let reached: Vec<&&ExecutionReport> = drives.iter().filter(|e| e.reached).collect();
        let cell = |s: Option<Spread>, d| s.map_or("-".to_string(), |s| s.cell(d));
        let _ = writeln!(
            md,
            "| {planner} | {} of {n} | {} of {n} | {} | {} | {} | {} | {} | {} | {} |",
            drives.iter().filter(|e| succeeded(e)).count(),
            reached.len(),
            drives.iter().map(|e| e.mover_collisions).sum::<usize>(),
            drives.iter().map(|e| e.collisions).sum::<usize>(),
            cell(Spread::of(reached.iter().map(|e| e.sim_seconds)), 1),
            cell(Spread::of(reached.iter().map(|e| e.distance_m)), 1),
            drives.iter().map(|e| e.replans).sum::<usize>(),
            cell(Spread::of(drives.iter().map(|e| e.stopped_seconds)), 1),
            drives
                .iter()
                .filter_map(|e| e.min_mover_clearance_m)
                .reduce(f64::min)
                .map_or("-".to_string(), |c| format!("{c:.2} (min)")),
        );
    }
    let _ = writeln!(md);
}
