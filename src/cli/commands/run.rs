//! The main job, `rover-sim run` (the default command): one world through the whole product
//! with every stage logged to Rerun. Stages, in order: validate the flags into a
//! [`MainJob`] (world and task, planners or policy, log target) -> open the recording ->
//! static scene -> train (or load) -> plan -> drive -> report -> close the recording (a saved
//! log is written to a temporary file and renamed only when the run succeeded).

use std::io::Write;
use std::ops::ControlFlow;
use std::sync::atomic::Ordering;

use anyhow::{Context, Result};
use rerun::RecordingStream;

use crate::cli::RunArgs;
use crate::cli::config::{MainJob, PlannerSource};
use crate::cli::progress::{TrainingProgress, interrupted};
use crate::error::Interrupted;
use crate::plan::{DriveSettings, drive_with, plan_path};
use crate::report::{PlannerReport, Report};
use crate::rl::{EpisodeRecord, Learner, LearnerConfig, QMap, Trained, train_until};
use crate::rundir::RunDir;
use crate::viz::{self, Recording};

/// What a finished main job produced.
#[derive(Clone, Debug)]
pub struct MainJobOutcome {
    /// The report (docs/report.md); its planner is the driven one.
    pub report: Report,
    /// Every trained planner's report, in `--algo` order (empty with a saved policy).
    pub planners: Vec<PlannerReport>,
    /// Training stopped early by Ctrl-C.
    pub interrupted: bool,
}

/// The `--json` object: the report, plus `planners` when several trained.
#[derive(serde::Serialize)]
struct RunJson<'a> {
    #[serde(flatten)]
    report: &'a Report,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    planners: &'a [PlannerReport],
}

/// `rover-sim run`: validate, run, print the report (text, or JSON with `--json`).
pub fn main_job(args: &RunArgs) -> Result<()> {
    let config = MainJob::from_args(args)?;
    let _lock = match &config.out {
        Some(out) => Some(crate::out_lock::OutLock::acquire(out)?),
        None => None,
    };
    let outcome = execute_main_job(&config)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        // Several planners: all their reports follow the driven one's, under `planners`.
        let planners: &[PlannerReport] = if outcome.planners.len() > 1 {
            &outcome.planners
        } else {
            &[]
        };
        let json = RunJson {
            report: &outcome.report,
            planners,
        };
        writeln!(out, "{}", serde_json::to_string(&json)?)?;
    } else {
        write_summary(&mut out, &outcome)?;
    }
    if outcome.interrupted {
        return Err(Interrupted(
            "training was interrupted; what was trained was planned, driven and logged".into(),
        )
        .into());
    }
    Ok(())
}

/// Runs the validated main job.
pub fn execute_main_job(config: &MainJob) -> Result<MainJobOutcome> {
    let (world, task) = (&config.world, &config.task);
    // Installed before the log opens: Ctrl-C then never kills the process mid-file.
    interrupted();
    let (names, timeline) = match &config.planners {
        PlannerSource::Train(configs) => (
            configs.iter().map(|c| c.algo.clone()).collect::<Vec<_>>(),
            viz::EPISODE,
        ),
        PlannerSource::Policy(policy) => (vec![policy.config().algo.clone()], viz::SIM_TIME),
    };
    let recording = Recording::open(&config.log, &world.name, viz::blueprint(&names, timeline))?
        .stop_on(interrupted());
    let rec = recording.stream();
    viz::log_scene(rec, world, task)?;

    let mut report = Report::new(&world.name, task);
    let mut driven_policy = None;
    let (planner, planners, was_interrupted) = match &config.planners {
        PlannerSource::Train(configs) => {
            if let Some(out) = &config.out {
                for c in configs {
                    RunDir::under(out, &world.name, &c.algo, config.seed)?.check_writable()?;
                }
            }
            let trained = train_all(rec, config, configs)?;
            let interrupted_now = trained.iter().any(|(t, _)| t.outcome.stopped_early);
            if let Some(out) = &config.out {
                for (one, planner) in &trained {
                    let mut r = Report::new(&world.name, task);
                    r.planner = Some(planner.clone());
                    RunDir::under(out, &world.name, &planner.algo, config.seed)?.write(
                        &one.outcome,
                        &r,
                        task.grid_size(),
                    )?;
                }
            }
            driven_policy = trained.first().map(|(t, _)| t.outcome.policy.clone());
            let planners: Vec<PlannerReport> = trained.into_iter().map(|(_, p)| p).collect();
            let first = planners.first().cloned().context("no planner trained")?;
            (first, planners, interrupted_now)
        }
        PlannerSource::Policy(policy) => {
            let algo = &policy.config().algo;
            viz::log_training_series(rec, algo, &task.grid)?;
            if let Some(qmap) = QMap::of(policy, task) {
                viz::log_q_map(rec, algo, policy.config().episodes, &task.grid, &qmap)?;
            }
            let (path, seconds) = plan_path(task, Some(policy));
            let planner = PlannerReport::loaded(policy, &path, config.seed, seconds)?;
            (planner, Vec::new(), false)
        }
    };

    if !planner.reached_goal {
        eprintln!(
            "rover-sim: the {} greedy path does not reach the goal ({} moves); driving it anyway",
            planner.algo, planner.path_length
        );
    }
    let settings = DriveSettings {
        smooth: config.smooth,
        replan: config.replan,
        seed: config.seed,
        policy_pilot: config.closed_loop,
        ..DriveSettings::default()
    };
    let policy = match &config.planners {
        PlannerSource::Policy(policy) => Some(&**policy),
        PlannerSource::Train(_) => driven_policy.as_ref(),
    };
    let driven = drive_with(world, task, &planner.path, &settings, policy);
    viz::log_plan(
        rec,
        &task.grid,
        &planner.algo,
        &planner.path,
        &driven.waypoints,
    )?;
    viz::log_drive(rec, world, &driven.trajectory)?;
    viz::log_dynamic(rec, world, &task.grid, &driven.trajectory, &planner.path)?;
    report.execution = Some(driven.report()?);
    report.planner = Some(planner);
    let saved = recording.finish()?;
    report.rrd = saved.map(|p| p.display().to_string());
    Ok(MainJobOutcome {
        report,
        planners,
        interrupted: was_interrupted,
    })
}

/// Trains every planner in turn with a progress bar, logging each episode and a Q-map every
/// `q_map_every` episodes. Ctrl-C stops the planner in training and skips the rest; what was
/// trained is kept. Each trained planner comes with its report.
fn train_all(
    rec: &RecordingStream,
    config: &MainJob,
    configs: &[LearnerConfig],
) -> Result<Vec<(Trained, PlannerReport)>> {
    let (world, task) = (&config.world, &config.task);
    let stop = interrupted();
    let longest = configs.iter().map(|c| c.episodes).max().unwrap_or(1);
    viz::log_optimum(rec, task.shortest_moves(), longest)?;
    let mut trained = Vec::new();
    for learner_config in configs {
        if stop.load(Ordering::SeqCst) {
            eprintln!(
                "rover-sim: interrupted; {} not trained",
                learner_config.algo
            );
            continue;
        }
        let algo = learner_config.algo.clone();
        viz::log_training_series(rec, &algo, &task.grid)?;
        let mut progress =
            TrainingProgress::new(learner_config.episodes, &format!("{} {algo}", world.name));
        let mut failure: Option<anyhow::Error> = None;
        let mut last_map = 0;
        let log_map =
            |episode: usize, learner: &Learner| match QMap::of(&learner.policy_view(), task) {
                Some(qmap) => viz::log_q_map(rec, &algo, episode, &task.grid, &qmap),
                None => Ok(()),
            };
        let observe = |record: &EpisodeRecord, learner: &Learner| {
            progress.episode(record);
            let mut logged = viz::log_episode(rec, &algo, record);
            let stopping = stop.load(Ordering::SeqCst);
            let last = record.episode == learner_config.episodes || stopping;
            if logged.is_ok() && (record.episode.is_multiple_of(config.q_map_every) || last) {
                logged = log_map(record.episode, learner);
                last_map = record.episode;
            }
            if let Err(e) = logged {
                failure = Some(anyhow::Error::new(e).context("cannot log to Rerun"));
                return ControlFlow::Break(());
            }
            if stopping {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let trained_now = train_until(task, learner_config, config.seed, stop.clone(), observe);
        progress.bar.finish_and_clear();
        if let Some(e) = failure {
            return Err(e);
        }
        if trained_now.outcome.stopped_early {
            eprintln!(
                "rover-sim: interrupted after {} episodes of {algo}; driving what was trained",
                trained_now.outcome.episodes.len()
            );
        }
        if last_map != trained_now.outcome.episodes.len()
            && let Some(qmap) = QMap::of(&trained_now.outcome.policy, task)
        {
            viz::log_q_map(
                rec,
                &algo,
                trained_now.outcome.episodes.len(),
                &task.grid,
                &qmap,
            )?;
        }
        let planner = PlannerReport::trained(&trained_now, config.seed)?;
        viz::log_convergence(rec, &planner)?;
        trained.push((trained_now, planner));
    }
    Ok(trained)
}

fn write_summary(out: &mut impl Write, outcome: &MainJobOutcome) -> Result<()> {
    let r = &outcome.report;
    let fastest = r.terrain.as_ref().map_or(String::new(), |t| {
        format!(
            "; on its ground {:.1} s, the fastest path {} moves, {:.1} s",
            t.shortest_path_seconds, t.fastest_path, t.fastest_path_seconds
        )
    });
    writeln!(
        out,
        "world      {} ({} x {} cells, {} blocked, A* {} moves{fastest})",
        r.world, r.cols, r.rows, r.blocked, r.shortest_path
    )?;
    let shown: Vec<&PlannerReport> = if outcome.planners.is_empty() {
        r.planner.iter().collect()
    } else {
        outcome.planners.iter().collect()
    };
    for p in shown {
        let convergence = |e: Option<usize>| e.map_or("none".to_string(), |e| e.to_string());
        // A path that reaches the goal the long way round is said to be one.
        let optimum = r
            .terrain
            .as_ref()
            .map_or(r.shortest_path, |t| t.fastest_path);
        let ratio = p.path_length as f64 / optimum.max(1) as f64;
        let detour = if p.reached_goal && ratio >= 2.0 {
            format!(" by a detour of {ratio:.1}x the A* length")
        } else {
            String::new()
        };
        let seconds = p
            .path_seconds
            .map_or(String::new(), |s| format!(" ({s:.1} s)"));
        writeln!(
            out,
            "planner    {}: path {} moves{seconds}, {}{detour}; {} episodes, step convergence {}, reward convergence {}, {:.1} s",
            p.algo,
            p.path_length,
            p.verdict(),
            p.episodes,
            convergence(p.step_convergence_episode),
            convergence(p.reward_convergence_episode),
            p.train_seconds
        )?;
    }
    if let Some(e) = &r.execution {
        writeln!(
            out,
            "drive      {}, {} collisions, {:.1} s simulated, {:.2} m, max cross-track {:.3} m",
            e.outcome, e.collisions, e.sim_seconds, e.distance_m, e.max_cross_track_m
        )?;
        if let Some(clearance) = e.min_mover_clearance_m {
            writeln!(
                out,
                "movers     {} mover collisions, closest {clearance:.2} m, {} replans{}, stopped {:.1} s",
                e.mover_collisions,
                e.replans,
                e.repairs_by_planner(),
                e.stopped_seconds
            )?;
        }
    }
    if let Some(path) = &r.rrd {
        writeln!(out, "log        {path} (open it with `rerun {path}`)")?;
    }
    Ok(())
}
