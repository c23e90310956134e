//! What moves and what the rover senses, on the `sim_time` timeline: each mover's footprint
//! and trail (`movers/footprints`, `movers/trails`), the lidar's returns every scan
//! (`rover/lidar/points`) and its beams at a lower rate (`rover/lidar/beams`), the observed
//! dynamic cells (`rover/observed`), the current plan (`plan/current`, one entity that
//! changes at each repair, with a text line per repair in `rover/events`) and the guard
//! (`rover/guard`: 0 go, 1 slow, 2 stop).

use rerun::{
    Boxes2D, LineStrips2D, Points2D, Radius, RecordingStream, RecordingStreamResult, Scalars,
    SeriesLines, TextLog, TextLogLevel, TimeColumn,
};

use super::SIM_TIME;
use super::frame::{CIRCLE_SEGMENTS, cell_point, map, rgb};
use crate::grid::{Cell, OccupancyGrid};
use crate::sim::{Guard, MoverPose, Replan, Scan, Trajectory};
use crate::world::{MoverShape, World};

/// Mover footprints are logged every this many samples (20 Hz at the default 60 Hz step).
const MOVER_EVERY: usize = 3;
/// Beams are drawn every this many scans (the returns every scan).
const BEAMS_EVERY: usize = 5;
/// At most this many trail updates per drive.
const TRAIL_UPDATES: usize = 200;
const MOVER: rerun::Color = rgb(240, 90, 90);
const LIDAR: rerun::Color = rgb(120, 255, 140);
const BEAM: rerun::Color = rgb(60, 120, 70);
const OBSERVED: rerun::Color = rgb(255, 60, 160);
const CURRENT_PLAN: rerun::Color = rgb(255, 160, 40);

/// Logs the movers, scans, observed cells, repairs and guard of a drive (nothing for a
/// world without movers driven blind).
pub fn log_dynamic(
    rec: &RecordingStream,
    world: &World,
    grid: &OccupancyGrid,
    trajectory: &Trajectory,
    first_plan: &[Cell],
) -> RecordingStreamResult<()> {
    rec.reset_time();
    log_movers(rec, world, trajectory)?;
    log_perception(rec, grid, trajectory, first_plan)?;
    rec.reset_time();
    Ok(())
}

/// Where a scan's beams hit, in map coordinates.
pub(super) fn lidar_hits(scan: &Scan) -> Vec<[f32; 2]> {
    scan.beams
        .iter()
        .filter(|b| b.hit)
        .map(|b| {
            let p = scan.point(b);
            map(p.x, p.y)
        })
        .collect()
}

/// The outline of a mover's footprint at `pose`, in map coordinates.
pub(super) fn footprint(shape: &MoverShape, pose: &MoverPose) -> Vec<[f32; 2]> {
    let (sin, cos) = pose.heading.sin_cos();
    let at = |fx: f32, fy: f32| map(pose.x + fx * cos - fy * sin, pose.y + fx * sin + fy * cos);
    match *shape {
        MoverShape::Circle { radius } => (0..=CIRCLE_SEGMENTS)
            .map(|i| {
                let a = std::f32::consts::TAU * i as f32 / CIRCLE_SEGMENTS as f32;
                at(radius * a.cos(), radius * a.sin())
            })
            .collect(),
        MoverShape::Box {
            half_extents: (hx, hy),
        } => {
            vec![
                at(hx, hy),
                at(-hx, hy),
                at(-hx, -hy),
                at(hx, -hy),
                at(hx, hy),
            ]
        }
    }
}

fn log_movers(
    rec: &RecordingStream,
    world: &World,
    trajectory: &Trajectory,
) -> RecordingStreamResult<()> {
    let n = world.movers.len();
    if n == 0 || trajectory.movers.is_empty() {
        return Ok(());
    }
    rec.log_static(
        "movers/footprints",
        &LineStrips2D::update_fields()
            .with_colors([MOVER])
            .with_radii([Radius::new_ui_points(2.0)])
            .with_labels((0..n).map(|i| format!("mover {i}")))
            .with_draw_order(38.0),
    )?;
    rec.log_static(
        "movers/trails",
        &LineStrips2D::update_fields()
            .with_colors([super::frame::pale(MOVER)])
            .with_radii([Radius::new_ui_points(1.0)])
            .with_draw_order(34.0),
    )?;
    let kept: Vec<usize> = (0..trajectory.movers.len()).step_by(MOVER_EVERY).collect();
    for part in kept.chunks(512) {
        let times =
            TimeColumn::new_duration_secs(SIM_TIME, part.iter().map(|&i| trajectory.samples[i].t));
        let strips: Vec<Vec<[f32; 2]>> = part
            .iter()
            .flat_map(|&i| {
                trajectory.movers[i]
                    .iter()
                    .zip(&world.movers)
                    .map(|(pose, mover)| footprint(&mover.shape, pose))
            })
            .collect();
        rec.send_columns(
            "movers/footprints",
            [times],
            LineStrips2D::new(strips).columns(std::iter::repeat_n(n, part.len()))?,
        )?;
    }
    // Trails: every mover's path so far, re-logged at most TRAIL_UPDATES times.
    let every = (trajectory.movers.len() / TRAIL_UPDATES).max(1);
    let mut trails: Vec<Vec<[f32; 2]>> = vec![Vec::new(); n];
    for (i, poses) in trajectory.movers.iter().enumerate() {
        if i % MOVER_EVERY == 0 {
            for (trail, pose) in trails.iter_mut().zip(poses) {
                trail.push(map(pose.x, pose.y));
            }
        }
        if i % every == 0 || i + 1 == trajectory.movers.len() {
            rec.set_duration_secs(SIM_TIME, trajectory.samples[i].t);
            rec.log("movers/trails", &LineStrips2D::new(trails.clone()))?;
        }
    }
    Ok(())
}

fn log_perception(
    rec: &RecordingStream,
    grid: &OccupancyGrid,
    trajectory: &Trajectory,
    first_plan: &[Cell],
) -> RecordingStreamResult<()> {
    let seen = &trajectory.perception;
    if seen.scans.is_empty() {
        return Ok(());
    }
    log_scans(rec, &seen.scans)?;
    log_observed(rec, grid, &seen.observed)?;
    log_repairs(rec, grid, first_plan, &seen.replans)?;
    log_guard(rec, trajectory)
}

/// Each scan's hit points, and its beams at every `BEAMS_EVERY`-th scan.
fn log_scans(rec: &RecordingStream, scans: &[Scan]) -> RecordingStreamResult<()> {
    rec.log_static(
        "rover/lidar/points",
        &Points2D::update_fields()
            .with_colors([LIDAR])
            .with_radii([Radius::new_ui_points(2.0)])
            .with_draw_order(45.0),
    )?;
    rec.log_static(
        "rover/lidar/beams",
        &LineStrips2D::update_fields()
            .with_colors([BEAM])
            .with_radii([Radius::new_ui_points(0.5)])
            .with_draw_order(30.0),
    )?;
    for (k, scan) in scans.iter().enumerate() {
        rec.set_duration_secs(SIM_TIME, scan.t);
        rec.log("rover/lidar/points", &Points2D::new(lidar_hits(scan)))?;
        if k % BEAMS_EVERY == 0 {
            let o = map(scan.origin.x, scan.origin.y);
            let beams: Vec<[[f32; 2]; 2]> = scan
                .beams
                .iter()
                .map(|b| {
                    let p = scan.point(b);
                    [o, map(p.x, p.y)]
                })
                .collect();
            rec.log("rover/lidar/beams", &LineStrips2D::new(beams))?;
        }
    }
    Ok(())
}

/// The cells marked near dynamic returns, after each scan.
fn log_observed(
    rec: &RecordingStream,
    grid: &OccupancyGrid,
    observed: &[(f64, Vec<Cell>)],
) -> RecordingStreamResult<()> {
    rec.log_static(
        "rover/observed",
        &Boxes2D::update_fields()
            .with_colors([OBSERVED])
            .with_draw_order(6.0),
    )?;
    let (w, h) = grid.cell_size();
    for (t, cells) in observed {
        rec.set_duration_secs(SIM_TIME, *t);
        let centres: Vec<[f32; 2]> = cells.iter().map(|c| cell_point(grid, *c)).collect();
        rec.log(
            "rover/observed",
            &Boxes2D::from_centers_and_half_sizes(centres, [(0.5 * w, 0.5 * h)]),
        )?;
    }
    Ok(())
}

/// The plan being followed, from the first to each repair, and a line per repair.
fn log_repairs(
    rec: &RecordingStream,
    grid: &OccupancyGrid,
    first_plan: &[Cell],
    replans: &[Replan],
) -> RecordingStreamResult<()> {
    rec.log_static(
        "plan/current",
        &LineStrips2D::update_fields()
            .with_colors([CURRENT_PLAN])
            .with_radii([Radius::new_ui_points(2.0)])
            .with_draw_order(12.0),
    )?;
    let strip =
        |cells: &[Cell]| -> Vec<[f32; 2]> { cells.iter().map(|c| cell_point(grid, *c)).collect() };
    rec.set_duration_secs(SIM_TIME, 0.0);
    rec.log("plan/current", &LineStrips2D::new([strip(first_plan)]))?;
    for (i, replan) in replans.iter().enumerate() {
        rec.set_duration_secs(SIM_TIME, replan.t);
        rec.log("plan/current", &LineStrips2D::new([strip(&replan.cells)]))?;
        rec.log(
            "rover/events",
            &TextLog::new(format!(
                "replan {} by {} ({:?}): {} moves from [{}, {}]",
                i + 1,
                replan.planner,
                replan.reason,
                replan.cells.len().saturating_sub(1),
                replan.from.col,
                replan.from.row
            ))
            .with_level(TextLogLevel::INFO),
        )?;
    }
    Ok(())
}

/// The guard as a step function over the drive (0 go, 1 slow, 2 stop).
fn log_guard(rec: &RecordingStream, trajectory: &Trajectory) -> RecordingStreamResult<()> {
    let seen = &trajectory.perception;
    rec.log_static(
        "rover/guard",
        &SeriesLines::new().with_names(["guard (0 go, 1 slow, 2 stop)"]),
    )?;
    let value = |g: Guard| match g {
        Guard::Go => 0.0,
        Guard::Slow => 1.0,
        Guard::Stop => 2.0,
    };
    let mut changes = vec![(0.0, Guard::Go)];
    changes.extend(seen.guard.iter().copied());
    if let Some(last) = trajectory.samples.last() {
        let end = changes.last().map_or(Guard::Go, |c| c.1);
        changes.push((last.t, end));
    }
    // A step function: each value is logged at its start and just before the next change.
    let mut times = Vec::new();
    let mut values = Vec::new();
    for pair in changes.windows(2) {
        times.extend([pair[0].0, (pair[1].0 - 1e-6).max(pair[0].0)]);
        values.extend([value(pair[0].1), value(pair[0].1)]);
    }
    rec.send_columns(
        "rover/guard",
        [TimeColumn::new_duration_secs(SIM_TIME, times)],
        Scalars::new(values).columns_of_unit_batches()?,
    )?;
    Ok(())
}
