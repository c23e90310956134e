//! `rover-sim grid`: a world's occupancy grid as ASCII with its figures, or as JSON.

use std::io::Write;

use anyhow::Result;
use clap::ValueEnum;

use crate::cli::GridArgs;
use crate::cli::config::resolve_world;
use crate::env::{RewardPreset, path_return};
use crate::report::Report;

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
        writeln!(out, "{json}")?;
        return Ok(());
    }
    let grid = &task.grid;
    write!(
        out,
        "{}",
        grid.to_ascii(task.start, task.goal, &task.shortest)
    )?;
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
    writeln!(
        out,
        "shortest path   {} moves (A*, shown as *)",
        report.shortest_path
    )?;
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
