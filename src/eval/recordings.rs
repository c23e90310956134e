//! The Rerun recordings of `rover-sim eval`: with `--rrd`, each run's `run.rrd` (its map and
//! A* path, the training curves on the `episode` timeline, the final Q-map and greedy path),
//! and always the sweep's `curves.rrd`, the viewer's counterpart of the curve figures: every
//! run's steps and return per episode and each planner's mean over seeds (the figures' rule,
//! [`MeanCurve`]). The archetypes themselves are built in `crate::viz`; this module only
//! decides what goes into which file.

use std::path::Path;

use anyhow::Result;

use super::curves::{Curves, MeanCurve};
use super::results::Results;
use crate::grid::Task;
use crate::rl::{QMap, Trained};
use crate::viz::{self, LogTarget, Recording};
use crate::world::World;

/// The file name of a run's recording inside its run folder.
pub const RUN_RRD: &str = "run.rrd";
/// The file name of a sweep's curves recording in the output folder.
pub const CURVES_RRD: &str = "curves.rrd";

/// Writes `path`: one trained run as the main job logs its training (no drive).
pub fn write_run_rrd(
    path: &Path,
    world: &World,
    task: &Task,
    trained: &Trained,
    seed: u64,
) -> Result<()> {
    let outcome = &trained.outcome;
    let algo = outcome.policy.config().algo.clone();
    let recording = Recording::open(
        &LogTarget::Save(path.to_path_buf()),
        &format!("{} {algo} seed {seed}", world.name),
        viz::blueprint(std::slice::from_ref(&algo), viz::EPISODE),
    )?;
    let rec = recording.stream();
    viz::log_scene(rec, world, task)?;
    viz::log_training_series(rec, &algo, &task.grid)?;
    viz::log_optimum(rec, task.shortest_moves(), outcome.episodes.len())?;
    for record in &outcome.episodes {
        viz::log_episode(rec, &algo, record)?;
    }
    if let Some(qmap) = QMap::of(&outcome.policy, task) {
        viz::log_q_map(rec, &algo, outcome.episodes.len(), &task.grid, &qmap)?;
    }
    recording.finish()?;
    Ok(())
}

/// Writes `out/curves.rrd` from the runs' curves (`curves[i]` belongs to `results.runs[i]`).
pub fn write_curves_rrd(out: &Path, results: &Results, curves: &[Curves]) -> Result<()> {
    let worlds: Vec<String> = results
        .sweep
        .worlds
        .iter()
        .map(|w| w.name.clone())
        .collect();
    let recording = Recording::open(
        &LogTarget::Save(out.join(CURVES_RRD)),
        "eval sweep",
        viz::sweep_blueprint(&worlds),
    )?;
    let rec = recording.stream();
    for world in &worlds {
        for algo in &results.sweep.algos {
            let runs: Vec<(u64, &Curves)> = results
                .run_indices_of(world, algo)
                .into_iter()
                .map(|i| {
                    (
                        results.runs[i].planner.as_ref().map_or(0, |p| p.seed),
                        &curves[i],
                    )
                })
                .collect();
            if runs.is_empty() {
                continue;
            }
            type Pick = fn(&Curves) -> &[f64];
            let metrics: [(&str, Pick); 2] =
                [("steps", |c| &c.steps), ("return", |c| &c.return_paper)];
            for (metric, pick) in metrics {
                for (seed, c) in &runs {
                    let series = format!("seed{seed}");
                    viz::log_sweep_curve(rec, world, metric, algo, &series, pick(c))?;
                }
                let mean = MeanCurve::over_runs(runs.iter().map(|(_, c)| pick(c))).mean;
                viz::log_sweep_curve(rec, world, metric, algo, "mean", &mean)?;
            }
        }
    }
    recording.finish()?;
    Ok(())
}
