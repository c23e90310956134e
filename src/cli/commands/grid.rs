//! `rover-sim grid`: a world's occupancy grid as ASCII with its figures, or as JSON.

use std::io::Write;

use anyhow::Result;
use clap::ValueEnum;

use crate::cli::GridArgs;
use crate::cli::config::resolve_world;
use crate::env::{RewardPreset, path_return};
use crate::grid::{CellCosts, OccupancyGrid};
use crate::report::Report;
use crate::world::Ground;

/// Prints the grid of `--world`.
pub fn grid(args: &GridArgs) -> Result<()> {
    let (world, task) = resolve_world(&args.world)?;
    let report = Report::new(&world.name, &task);
    let mut out = std::io::stdout().lock();
    if args.json {
        let mut json = serde_json::to_value(&report)?;
        let returns: serde_json::Map<String, serde_json::Value> = RewardPreset::value_variants()
            .iter()
            .map(|p| {
                (
                    p.name().to_string(),
                    path_return(&task, *p, &task.shortest).into(),
                )
            })
            .collect();
        json["astar_path"] = serde_json::to_value(&task.shortest)?;
        json["astar_return"] = returns.into();
        if let Some(plan) = &task.terrain {
            json["fastest_path"] = serde_json::to_value(&plan.fastest)?;
            json["cell_costs"] = cell_costs(&task.grid, &plan.costs);
        }
        writeln!(out, "{json}")?;
        return Ok(());
    }
    let grid = &task.grid;
    let ascii = grid.to_ascii(task.start, task.goal, task.optimum());
    match &task.terrain {
        Some(plan) => write!(out, "{}", paint_grounds(&ascii, grid, &plan.costs))?,
        None => write!(out, "{ascii}")?,
    }
    writeln!(out, "world           {}", report.world)?;
    writeln!(
        out,
        "grid            {} cols x {} rows ({:.2} x {:.2} m cells, obstacles grown by {:.2} m)",
        report.cols,
        report.rows,
        grid.cell_size().0,
        grid.cell_size().1,
        grid.inflation()
    )?;
    writeln!(
        out,
        "blocked cells   {} ({:.1}%)",
        report.blocked,
        100.0 * report.obstacle_ratio
    )?;
    match &report.terrain {
        None => writeln!(
            out,
            "shortest path   {} moves (A*, shown as *)",
            report.shortest_path
        )?,
        Some(t) => {
            writeln!(
                out,
                "fastest path    {} moves, {:.1} s (cost-aware A*, shown as *)",
                t.fastest_path, t.fastest_path_seconds
            )?;
            writeln!(
                out,
                "fewest moves    {} moves, {:.1} s (A* on moves alone)",
                report.shortest_path, t.shortest_path_seconds
            )?;
            writeln!(out, "ground          {}", ground_legend())?;
        }
    }
    if !world.movers.is_empty() {
        writeln!(
            out,
            "movers          {} (not in the grid; they move in the physics world)",
            world.movers.len()
        )?;
        for (i, mover) in world.movers.iter().enumerate() {
            writeln!(out, "  {i:<3} {}", mover.describe())?;
        }
    }
    Ok(())
}

/// The ASCII map with each free cell (`.`) showing the ground that covers most of it, and
/// each blocked cell mostly under impassable ground (`#`) that ground's letter.
fn paint_grounds(ascii: &str, grid: &OccupancyGrid, costs: &CellCosts) -> String {
    let mut out = String::with_capacity(ascii.len());
    for (line, row) in ascii.lines().zip((0..grid.rows()).rev()) {
        for (col, c) in line.chars().enumerate() {
            let ground = costs.ground(row * grid.cols() + col);
            out.push(match (c, ground) {
                ('.', Some(g)) => g.letter(),
                ('#', Some(g)) if g.props().is_impassable() => g.letter(),
                _ => c,
            });
        }
        out.push('\n');
    }
    out
}

/// The letters of the map's grounds.
fn ground_legend() -> String {
    let mut parts: Vec<String> = Ground::BUILT_IN
        .iter()
        .map(|g| format!("{} {}", g.letter(), g.name()))
        .collect();
    parts.push(format!(
        "{} custom",
        Ground::Custom(1.0, 0.0, 1.0, 0.0).letter()
    ));
    parts.push(". the rover's ideal ground".into());
    parts.join(", ")
}

/// The cell costs as JSON: `seconds_per_metre` and `ground` as rows (row 0 at the bottom),
/// null for blocked cells and for the rover's ideal ground.
fn cell_costs(grid: &OccupancyGrid, costs: &CellCosts) -> serde_json::Value {
    let rows = |f: &dyn Fn(usize) -> serde_json::Value| -> Vec<Vec<serde_json::Value>> {
        (0..grid.rows())
            .map(|r| (0..grid.cols()).map(|c| f(r * grid.cols() + c)).collect())
            .collect()
    };
    let seconds = rows(&|i| {
        let s = costs.seconds_per_metre(i);
        if s.is_finite() {
            s.into()
        } else {
            serde_json::Value::Null
        }
    });
    let grounds = rows(&|i| {
        costs
            .ground(i)
            .map_or(serde_json::Value::Null, |g| g.name().into())
    });
    serde_json::json!({ "seconds_per_metre": seconds, "ground": grounds })
}
