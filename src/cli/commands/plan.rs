//! `rover-sim plan`: a saved policy's greedy cell path on a world.

use std::io::Write;

use anyhow::Result;

use crate::cli::PlanArgs;
use crate::cli::config::load_policy;
use crate::grid::Task;
use crate::plan::plan_path;
use crate::report::{PlannerReport, Report};

/// Prints the greedy path of `--policy` on `--world`.
pub fn plan(args: &PlanArgs) -> Result<()> {
    let (world, task) = Task::resolve(&args.world)?;
    let policy = load_policy(&args.policy, &task)?;
    let (path, _) = plan_path(&task, Some(&policy));
    let mut report = Report::new(&world.name, &task);
    if args.json {
        report.planner = Some(PlannerReport::loaded(&policy, &path, 0, 0.0)?);
        writeln!(std::io::stdout(), "{}", serde_json::to_string(&report)?)?;
        return Ok(());
    }
    let verdict = crate::report::Verdict::of(path.reached_goal, path.optimal);
    write!(
        std::io::stdout(),
        "{}",
        task.grid.to_ascii(task.start, task.goal, &path.cells)
    )?;
    let cells: Vec<String> = path
        .cells
        .iter()
        .map(|c| format!("[{},{}]", c.col, c.row))
        .collect();
    writeln!(
        std::io::stdout(),
        "path ({} moves, A* {}, {verdict}): {}",
        path.moves(),
        report.shortest_path,
        cells.join(" ")
    )?;
    Ok(())
}
