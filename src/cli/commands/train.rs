//! `rover-sim train`: one planner trained on one world with a progress bar, written to its
//! run folder, with a one-line summary (or the JSON report); or on a set of worlds, with the
//! policy's score on the worlds it trained on.

use crate::out_lock::OutLock;
use std::ops::ControlFlow;

use std::io::Write;

use anyhow::{Result, bail};

use crate::cli::TrainArgs;
use crate::cli::progress::{TrainingProgress, interrupted};
use crate::error::Interrupted;
use crate::eval::check_set_sizes;
use crate::generate::{WorldName, expand_world_set, resolve_set, set_label, test_seed_warning};
use crate::grid::Task;
use crate::report::{PlannerReport, Report};
use crate::rl::{SetDraw, SetSummary, TaskScore, TrainOutcome, score, train_on_set, train_until};
use crate::rundir::RunDir;

/// Trains `--algo` on `--world` into `--out/<world>__<algo>__<seed>/`.
pub fn train(args: &TrainArgs) -> Result<()> {
    let parts: Vec<&str> = args.world.split(',').map(str::trim).collect();
    let names = expand_world_set(&parts).map_err(|e| anyhow::anyhow!("--world: {e}"))?;
    let is_set = names.len() > 1
        || parts
            .iter()
            .any(|p| p.starts_with("gen:") && p.contains(".."));
    if is_set {
        return train_set(args, &parts, &names);
    }
    warn_test_seeds(&names);
    if args.random_endpoints.is_some() {
        bail!(
            "--random-endpoints is for a world set; one world trains from its start (--set exploring_starts=SHARE starts episodes elsewhere)"
        );
    }
    let (world, task) = crate::generate::resolve(&args.world)?;
    let config = args.learner.config_for(args.algo, &task)?;
    if config.grid_movers && task.movers_of.is_none() {
        bail!("--set grid_movers: {} has no movers", world.name);
    }
    let dir = RunDir::under(&args.out, &world.name, args.algo.name(), args.seed)?;
    let _lock = OutLock::acquire(&args.out)?;
    dir.check_writable()?;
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
    finished(&trained.outcome, &dir)
}

/// Trains `--algo` on the world set of `--world` into `--out/<set>__<algo>__<seed>/`.
fn train_set(args: &TrainArgs, parts: &[&str], names: &[WorldName]) -> Result<()> {
    let config = args.learner.set_config(args.algo)?;
    let draw = SetDraw {
        random_endpoints: args.random_endpoints.unwrap_or(SetDraw::RANDOM_ENDPOINTS),
        ..SetDraw::default()
    };
    draw.validate()?;
    warn_test_seeds(names);
    let label = set_label(parts);
    let dir = RunDir::under(&args.out, &label, args.algo.name(), args.seed)?;
    let _lock = OutLock::acquire(&args.out)?;
    dir.check_writable()?;
    eprintln!("rover-sim: building {} worlds", names.len());
    let named = resolve_set(names)?;
    check_set_sizes(std::slice::from_ref(&config), &named)?;
    let tasks: Vec<Task> = named.into_iter().map(|t| t.task).collect();
    let mut progress = TrainingProgress::new(config.episodes, &format!("{label} {}", config.algo));
    let outcome = train_on_set(&tasks, &config, draw, args.seed, interrupted(), |record| {
        progress.episode(record);
        ControlFlow::Continue(())
    });
    progress.bar.finish_and_clear();
    // How the policy does on (up to 200 of) the worlds it trained on, from their own starts.
    let sample: Vec<TaskScore> = tasks
        .iter()
        .take(200)
        .map(|task| score(&outcome.policy, task))
        .collect();
    let on_training = SetSummary::of(&sample);
    let steps_per_second = outcome.env_steps as f64 / outcome.train_seconds.max(1e-9);
    let summary = serde_json::json!({
        "worlds": parts,
        "world_count": names.len(),
        "algo": config.algo,
        "seed": args.seed,
        "draw": draw,
        "episodes": outcome.episodes.len(),
        "env_steps": outcome.env_steps,
        "gradient_steps": outcome.gradient_steps,
        "train_seconds": outcome.train_seconds,
        "env_steps_per_second": steps_per_second,
        "on_training_worlds": on_training,
        "config": config,
    });
    let grid = tasks[0].grid_size();
    dir.write_set(&outcome, &summary, grid, &label)?;
    if args.json {
        writeln!(std::io::stdout(), "{}", serde_json::to_string(&summary)?)?;
    } else {
        writeln!(
            std::io::stdout(),
            "{} on {} worlds ({label}): {} episodes, {} env steps in {:.1} s ({:.0} steps/s); greedy success on {} of its training worlds: {}/{} (mean length {:.3} x A*)\nwrote {}",
            config.algo,
            names.len(),
            outcome.episodes.len(),
            outcome.env_steps,
            outcome.train_seconds,
            steps_per_second,
            on_training.tasks,
            on_training.successes,
            on_training.tasks,
            on_training.mean_ratio.unwrap_or(f64::NAN),
            dir.path().display()
        )?;
    }
    finished(&outcome, &dir)
}

/// Warns when a training world is a generated one of the held-out test range.
fn warn_test_seeds(names: &[WorldName]) {
    if let Some(warning) = test_seed_warning(names) {
        eprintln!("rover-sim: warning: {warning}");
    }
}

/// Ok for a run that ran to its end; the interruption, saying where the run is, otherwise.
fn finished(outcome: &TrainOutcome, dir: &RunDir) -> Result<()> {
    if outcome.stopped_early {
        return Err(Interrupted(format!(
            "interrupted after {} episodes; what was trained is saved in {}",
            outcome.episodes.len(),
            dir.path().display()
        ))
        .into());
    }
    Ok(())
}
