//! `rover-sim drive`: a planned path (A*, or a saved policy's) driven in rapier2d, with the
//! execution report as text or JSON.

use std::io::Write;

use anyhow::{Result, bail};

use crate::cli::config::load_policy;
use crate::cli::{DriveArgs, DrivePlanner};
use crate::grid::Task;
use crate::plan::{drive as drive_path, plan_path};
use crate::report::{PlannerReport, Report};

/// Drives the path of `--planner` on `--world` and prints the report.
pub fn drive(args: &DriveArgs) -> Result<()> {
    let (world, task) = Task::resolve(&args.world)?;
    let policy = match (args.planner, &args.policy) {
        (None | Some(DrivePlanner::Policy), Some(path)) => Some(load_policy(path, &task)?),
        (Some(DrivePlanner::Policy), None) => bail!("--planner policy needs --policy FILE"),
        (Some(DrivePlanner::Astar), Some(_)) => {
            bail!("--policy FILE drives a policy's path; it cannot go with --planner astar")
        }
        (None | Some(DrivePlanner::Astar), None) => None,
    };
    let (path, plan_seconds) = plan_path(&task, policy.as_ref());
    let driven = drive_path(&world, &task, &path.cells, args.smooth);
    let mut report = Report::new(&world.name, &task);
    report.planner = Some(match &policy {
        Some(policy) => PlannerReport::loaded(policy, &path, 0, plan_seconds)?,
        None => PlannerReport::astar(&task, plan_seconds),
    });
    let execution = driven.report()?;
    let mut out = std::io::stdout().lock();
    if args.json {
        report.execution = Some(execution);
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
        return Ok(());
    }
    let planner_name = policy
        .as_ref()
        .map_or("A*".to_string(), |p| p.config().algo.clone());
    let e = &execution;
    let trajectory = &driven.trajectory;
    writeln!(out, "world           {}", report.world)?;
    writeln!(
        out,
        "path            {} moves ({planner_name}), {} waypoints, {:.2} m{}",
        path.moves(),
        driven.waypoints.points().len(),
        driven.waypoints.length(),
        if args.smooth { ", smoothed" } else { "" }
    )?;
    writeln!(out, "outcome         {}", e.outcome)?;
    writeln!(out, "collisions      {}", e.collisions)?;
    for c in &trajectory.contacts {
        let what = c
            .obstacle
            .map_or("arena wall".to_string(), |i| format!("obstacle {i}"));
        writeln!(out, "  at {:7.2} s   ({:.2}, {:.2}) {what}", c.t, c.x, c.y)?;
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
