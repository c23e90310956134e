//! `rover-sim train`: one planner trained on one world with a progress bar, written to its
//! run folder, with a one-line summary (or the JSON report).

use std::ops::ControlFlow;

use std::io::Write;

use anyhow::Result;

use crate::cli::TrainArgs;
use crate::cli::progress::{TrainingProgress, interrupted};
use crate::error::Interrupted;
use crate::grid::Task;
use crate::report::{PlannerReport, Report};
use crate::rl::train_until;
use crate::rundir::RunDir;

/// Trains `--algo` on `--world` into `--out/<world>__<algo>__<seed>/`.
pub fn train(args: &TrainArgs) -> Result<()> {
    let (world, task) = Task::resolve(&args.world)?;
    let config = args.learner.config(args.algo)?.for_task(&task);
    let dir = RunDir::under(&args.out, &world.name, args.algo.name(), args.seed)?;
    let mut progress =
        TrainingProgress::new(config.episodes, &format!("{} {}", world.name, config.algo));
    // The learner polls `stop` every environment step.
    let trained = train_until(&task, &config, args.seed, interrupted(), |record, _| {
        progress.episode(record);
        ControlFlow::Continue(())
    });
    progress.bar.finish_and_clear();
    let planner = PlannerReport::trained(&trained, args.seed)?;
    let mut report = Report::new(&world.name, &task);
    let convergence = |e: Option<usize>| e.map_or("none".into(), |e: usize| e.to_string());
    let summary = format!(
        "{} on {}: path {} moves (A* {}), {}, step convergence {}, reward convergence {}, {:.1} s",
        planner.algo,
        world.name,
        planner.path_length,
        report.shortest_path,
        planner.verdict(),
        convergence(planner.step_convergence_episode),
        convergence(planner.reward_convergence_episode),
        planner.train_seconds
    );
    report.planner = Some(planner);
    dir.write(&trained.outcome, &report, task.grid_size())?;
    if args.json {
        writeln!(std::io::stdout(), "{}", serde_json::to_string(&report)?)?;
    } else {
        writeln!(
            std::io::stdout(),
            "{summary}\nwrote {}",
            dir.path().display()
        )?;
    }
    if trained.outcome.stopped_early {
        return Err(Interrupted(format!(
            "interrupted after {} episodes; what was trained is saved in {}",
            trained.outcome.episodes.len(),
            dir.path().display()
        ))
        .into());
    }
    Ok(())
}
