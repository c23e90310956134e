//! `rover-sim drive`: a planned path (A*, or a saved policy's) driven in rapier2d, blind or
//! closed-loop, with the execution report as text or JSON and, with `--save`, the drive's
//! Rerun log.

use std::io::Write;

use anyhow::Result;

use crate::cli::DriveArgs;
use crate::cli::config::DriveJob;
use crate::plan::{Drive, drive_with, plan_path};
use crate::report::{ExecutionReport, PlannerReport, Report};
use crate::rl::GreedyPath;
use crate::viz::{self, LogTarget, Recording};

/// Drives the path of `--planner` on `--world` and prints the report.
pub fn drive(args: &DriveArgs) -> Result<()> {
    let job = DriveJob::from_args(args)?;
    let (world, task, policy) = (&job.world, &job.task, job.policy.as_ref());
    let (path, plan_seconds) = match job.fewest_moves {
        true => (GreedyPath::judged(task, task.shortest.clone()), 0.0),
        false => plan_path(task, policy),
    };
    let driven = drive_with(world, task, &path.cells, &job.settings, policy);
    let mut report = Report::new(&world.name, task);
    let planner = match policy {
        Some(policy) => PlannerReport::loaded(policy, &path, args.seed, plan_seconds)?,
        None if job.fewest_moves => PlannerReport::astar("astar-moves", &path, plan_seconds),
        None => PlannerReport::astar("astar", &path, plan_seconds),
    };
    if let Some(file) = &job.save {
        report.rrd = save_log(&job, file, &planner.algo, &path, &driven)?;
    }
    report.planner = Some(planner);
    let execution = driven.report()?;
    let mut out = std::io::stdout().lock();
    if args.json {
        report.execution = Some(execution);
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
        return Ok(());
    }
    print_drive(&mut out, &job, &report, &path, &driven, &execution)?;
    Ok(())
}

/// Writes the drive's Rerun log to `file`: the scene, the plan, the drive and, with movers,
/// what the rover sensed. Returns the file written.
fn save_log(
    job: &DriveJob,
    file: &std::path::Path,
    algo: &str,
    path: &GreedyPath,
    driven: &Drive,
) -> Result<Option<String>> {
    let (world, task) = (&job.world, &job.task);
    let names = vec![algo.to_string()];
    let recording = Recording::open(
        &LogTarget::Save(file.to_path_buf()),
        &world.name,
        viz::blueprint(&names, viz::SIM_TIME),
    )?;
    let rec = recording.stream();
    viz::log_scene(rec, world, task)?;
    viz::log_plan(rec, &task.grid, algo, &path.cells, &driven.waypoints)?;
    viz::log_drive(rec, world, &driven.trajectory)?;
    viz::log_dynamic(rec, world, &task.grid, &driven.trajectory, &path.cells)?;
    Ok(recording.finish()?.map(|p| p.display().to_string()))
}

/// The drive's report as text, one line per figure.
fn print_drive(
    out: &mut std::io::StdoutLock,
    job: &DriveJob,
    report: &Report,
    path: &GreedyPath,
    driven: &Drive,
    e: &ExecutionReport,
) -> Result<()> {
    let policy = job.policy.as_ref();
    let planner_name = policy.map_or("A*".to_string(), |p| p.config().algo.clone());
    let trajectory = &driven.trajectory;
    writeln!(out, "world           {}", report.world)?;
    writeln!(
        out,
        "path            {} moves ({planner_name}), {} waypoints, {:.2} m{}",
        path.moves(),
        driven.waypoints.points().len(),
        driven.waypoints.length(),
        if job.settings.smooth {
            ", smoothed"
        } else {
            ""
        }
    )?;
    writeln!(out, "outcome         {}", e.outcome)?;
    writeln!(out, "collisions      {}", e.collisions)?;
    let list = |out: &mut std::io::StdoutLock, with_mover: bool| -> std::io::Result<()> {
        for c in trajectory
            .contacts
            .iter()
            .filter(|c| c.mover.is_some() == with_mover)
        {
            writeln!(
                out,
                "  at {:7.2} s   ({:.2}, {:.2}) {}",
                c.t,
                c.x,
                c.y,
                c.what()
            )?;
        }
        Ok(())
    };
    list(out, false)?;
    if let Some(clearance) = e.min_mover_clearance_m {
        writeln!(out, "mover contacts  {}", e.mover_collisions)?;
        list(out, true)?;
        writeln!(out, "closest mover   {clearance:.3} m")?;
    }
    if job.settings.replan {
        writeln!(
            out,
            "replans         {}{}",
            e.replans,
            e.repairs_by_planner()
        )?;
        writeln!(out, "stopped         {:.2} s", e.stopped_seconds)?;
        if let Some(policy) = policy
            && !policy.config().encoding.sees_grid()
        {
            writeln!(
                out,
                "note            a {} policy's input cannot show observed cells; A* made the repairs",
                policy.config().algo
            )?;
        }
    }
    if let Some(rrd) = &report.rrd {
        writeln!(out, "log             {rrd} (open it with `rerun {rrd}`)")?;
    }
    writeln!(out, "distance        {:.2} m", e.distance_m)?;
    writeln!(
        out,
        "cross-track     max {:.3} m, rms {:.3} m",
        e.max_cross_track_m, e.rms_cross_track_m
    )?;
    writeln!(
        out,
        "time            {:.2} s simulated in {:.3} s wall ({:.0}x real time)",
        e.sim_seconds,
        e.wall_seconds,
        trajectory.speed_up()
    )?;
    Ok(())
}
