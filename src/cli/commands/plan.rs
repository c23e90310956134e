//! `rover-sim plan`: a saved policy's greedy cell path on a world.

use std::io::Write;

use anyhow::{Result, bail};
use serde_json::json;

use crate::cli::PlanArgs;
use crate::cli::config::load_policy;
use crate::grid::Task;
use crate::plan::plan_path;
use crate::report::{PlannerReport, Report};
use crate::rl::{
    ASTAR_BLIND, ASTAR_REPLAN, MoverRun, Policy, astar_blind_among_movers,
    astar_replanning_among_movers, policy_among_movers, summarise,
};

/// Prints the greedy path of `--policy` on `--world`.
pub fn plan(args: &PlanArgs) -> Result<()> {
    let (world, task) = crate::generate::resolve(&args.world)?;
    let policy = load_policy(&args.policy, &task)?;
    if let Some(seeds) = args.among_movers {
        return among_movers(args, &world.name, &task, &policy, seeds);
    }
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

/// `--among-movers N`: the policy and A* walked among the movers of seeds 1..=N.
fn among_movers(args: &PlanArgs, world: &str, task: &Task, policy: &Policy, n: u64) -> Result<()> {
    if task.movers_of.is_none() {
        bail!("--among-movers: {} has no movers", args.world);
    }
    let max = crate::eval::MAX_SEEDS;
    if !(1..=max).contains(&n) {
        bail!("--among-movers: N must be between 1 and {max}, got {n}");
    }
    let policy_runs: Vec<MoverRun> = (1..=n)
        .map(|seed| policy_among_movers(policy, task, seed))
        .collect();
    let astar_runs: Vec<MoverRun> = (1..=n)
        .map(|seed| astar_blind_among_movers(task, seed))
        .collect();
    let replanning_runs: Vec<MoverRun> = (1..=n)
        .map(|seed| astar_replanning_among_movers(task, seed))
        .collect();
    let planner = policy.config().algo.clone();
    let mut out = std::io::stdout();
    if args.json {
        let entry = |name: &str, runs: &[MoverRun]| {
            let (reached, hits, mean) = summarise(runs);
            json!({"planner": name, "reached": reached, "mover_hits": hits,
                   "mean_moves_reached": mean, "runs": runs})
        };
        let value = json!({
            "world": world,
            "shortest_path": task.shortest_moves(),
            "seeds": n,
            "grid_movers_in_training": policy.config().grid_movers,
            "planners": [
                entry(&planner, &policy_runs),
                entry(ASTAR_BLIND, &astar_runs),
                entry(ASTAR_REPLAN, &replanning_runs),
            ],
        });
        writeln!(out, "{value}")?;
        return Ok(());
    }
    writeln!(
        out,
        "{world}: seeds 1..={n} on the grid among the movers (A* {} moves)",
        task.shortest_moves()
    )?;
    for (name, runs) in [
        (planner.as_str(), &policy_runs),
        (ASTAR_BLIND, &astar_runs),
        (ASTAR_REPLAN, &replanning_runs),
    ] {
        let (reached, hits, mean) = summarise(runs);
        let mean = mean.map_or("-".to_string(), |m| format!("{m:.1}"));
        writeln!(
            out,
            "  {name:<16} reached {reached}/{n}, met a mover {hits}/{n}, mean moves when reached {mean}"
        )?;
    }
    Ok(())
}
