//! `rover-sim drive`: a planned path (A*, or a saved policy's) driven in rapier2d, blind or
//! closed-loop, with the execution report as text or JSON and, with `--save`, the drive's
//! Rerun log.

use std::io::Write;

use anyhow::{Result, bail};

use crate::cli::config::{load_policy, navigator_config, resolve_world};
use crate::cli::{DriveArgs, DrivePlanner};
use crate::plan::{DriveSettings, drive_with, plan_path};
use crate::report::{PlannerReport, Report};
use crate::viz::{self, LogTarget, Recording};

/// Drives the path of `--planner` on `--world` and prints the report.
pub fn drive(args: &DriveArgs) -> Result<()> {
    let (world, task) = resolve_world(&args.world)?;
    if let Some(path) = &args.save
        && path.is_dir()
    {
        bail!("--save {}: is a folder, expected FILE.rrd", path.display());
    }
    let policy = match (args.planner, &args.policy) {
        (None | Some(DrivePlanner::Policy), Some(path)) => Some(load_policy(path, &task)?),
        (Some(DrivePlanner::Policy), None) => bail!("--planner policy needs --policy FILE"),
        (Some(DrivePlanner::Astar), Some(_)) => {
            bail!("--policy FILE drives a policy's path; it cannot go with --planner astar")
        }
        (None | Some(DrivePlanner::Astar), None) => None,
    };
    if !args.nav.is_empty() && world.movers.is_empty() {
        bail!(
            "--nav: {} has no movers, so the drive has nothing to repair around",
            world.name
        );
    }
    let (path, plan_seconds) = plan_path(&task, policy.as_ref());
    let settings = DriveSettings {
        smooth: args.smooth,
        replan: args.replan,
        seed: args.seed,
        navigator: navigator_config(&args.nav)?,
        policy_pilot: args.closed_loop,
    };
    let driven = drive_with(&world, &task, &path.cells, &settings, policy.as_ref());
    let mut report = Report::new(&world.name, &task);
    let planner = match &policy {
        Some(policy) => PlannerReport::loaded(policy, &path, args.seed, plan_seconds)?,
        None => PlannerReport::astar(&task, plan_seconds),
    };
    if let Some(file) = &args.save {
        let names = vec![planner.algo.clone()];
        let recording = Recording::open(
            &LogTarget::Save(file.clone()),
            &world.name,
            viz::blueprint(&names, viz::SIM_TIME),
        )?;
        let rec = recording.stream();
        viz::log_scene(rec, &world, &task)?;
        viz::log_plan(
            rec,
            &task.grid,
            &planner.algo,
            &path.cells,
            &driven.waypoints,
        )?;
        viz::log_drive(rec, &world, &driven.trajectory)?;
        viz::log_dynamic(rec, &world, &task.grid, &driven.trajectory, &path.cells)?;
        report.rrd = recording.finish()?.map(|p| p.display().to_string());
    }
    report.planner = Some(planner);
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
    list(&mut out, false)?;
    if let Some(clearance) = e.min_mover_clearance_m {
        writeln!(out, "mover contacts  {}", e.mover_collisions)?;
        list(&mut out, true)?;
        writeln!(out, "closest mover   {clearance:.3} m")?;
    }
    if args.replan {
        writeln!(
            out,
            "replans         {}{}",
            e.replans,
            e.repairs_by_planner()
        )?;
        writeln!(out, "stopped         {:.2} s", e.stopped_seconds)?;
        if let Some(policy) = &policy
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
