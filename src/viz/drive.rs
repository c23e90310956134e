//! The plan and the drive: the driven cell path and its waypoints, then on the `sim_time`
//! timeline the rover's pose, trail, wheel speeds, cross-track error and contacts.

use rerun::{
    Arrows2D, LineStrips2D, Points2D, Radius, RecordingStream, RecordingStreamResult, Scalars,
    SeriesLines, TextLog, TextLogLevel, TimeColumn,
};

use super::SIM_TIME;
use super::frame::{CIRCLE_SEGMENTS, PATH, ROVER, TRAIL, WAYPOINT, cell_point, map};
use crate::grid::{Cell, OccupancyGrid};
use crate::sim::{Sample, Trajectory, Waypoints};
use crate::world::World;

/// At most this many trail updates per drive, and this many points per trail, so a long
/// (timed-out) drive costs a bounded number of bytes: the trail is re-logged whole each time.
pub(super) const TRAIL_UPDATES: usize = 200;
const TRAIL_POINTS: usize = 2000;
/// Rows per chunk of the drive's columns (Rerun's own compaction target is 4096 rows).
const DRIVE_CHUNK_ROWS: usize = 1024;

/// The cell path that is driven (`plan/path`) and its metric waypoints (`plan/waypoints`).
pub fn log_plan(
    rec: &RecordingStream,
    grid: &OccupancyGrid,
    algo: &str,
    cells: &[Cell],
    waypoints: &Waypoints,
) -> RecordingStreamResult<()> {
    rec.log_static(
        "plan/path",
        &LineStrips2D::new([cells
            .iter()
            .map(|c| cell_point(grid, *c))
            .collect::<Vec<_>>()])
        .with_colors([PATH])
        .with_radii([Radius::new_ui_points(2.5)])
        .with_labels([format!(
            "{algo} path {} moves",
            cells.len().saturating_sub(1)
        )])
        .with_draw_order(11.0),
    )?;
    let points: Vec<[f32; 2]> = waypoints.points().iter().map(|p| map(p.x, p.y)).collect();
    rec.log_static(
        "plan/waypoints",
        &Points2D::new(points)
            .with_colors([WAYPOINT])
            .with_radii([Radius::new_ui_points(4.0)])
            .with_draw_order(13.0),
    )?;
    Ok(())
}

/// The drive on the `sim_time` timeline: one pose per trajectory sample (`rover/body`, the
/// disc footprint with its two wheels, and `rover/heading`), the trail so far (`rover/trail`),
/// wheel speeds (`rover/wheels/*`), cross-track error (`rover/cross_track`) and every contact
/// as a warning in `rover/events`.
pub fn log_drive(
    rec: &RecordingStream,
    world: &World,
    trajectory: &Trajectory,
) -> RecordingStreamResult<()> {
    rec.reset_time();
    let samples = &trajectory.samples;
    rec.log_static(
        "rover/body",
        &LineStrips2D::update_fields()
            .with_colors([ROVER])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_draw_order(40.0),
    )?;
    rec.log_static(
        "rover/heading",
        &Arrows2D::update_fields()
            .with_colors([ROVER])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_draw_order(41.0),
    )?;
    for (leaf, name) in SERIES {
        rec.log_static(
            format!("rover/{leaf}"),
            &SeriesLines::new().with_names([name]),
        )?;
    }
    for part in samples.chunks(DRIVE_CHUNK_ROWS) {
        send_drive_rows(rec, world, part)?;
    }
    log_trail(rec, trajectory)?;
    log_drive_events(rec, trajectory)?;
    rec.reset_time();
    Ok(())
}

/// The drive's time series under `rover/`: entity leaf and series name.
const SERIES: [(&str, &str); 7] = [
    ("wheels/left", "left wheel"),
    ("wheels/right", "right wheel"),
    ("wheels/left_command", "left command"),
    ("wheels/right_command", "right command"),
    ("cross_track", "cross-track error"),
    ("speed", "forward speed"),
    ("slip", "wheel slip ratio"),
];

/// One chunk of the drive's samples: poses, heading arrows and the series, sent as columns a
/// chunk of rows at a time (one huge chunk per entity makes Rerun re-split it on load, which
/// costs far more than the logging itself).
fn send_drive_rows(
    rec: &RecordingStream,
    world: &World,
    part: &[Sample],
) -> RecordingStreamResult<()> {
    let times = || TimeColumn::new_duration_secs(SIM_TIME, part.iter().map(|s| s.t));
    let (strips, arrows) = rover_poses(world, part);
    rec.send_columns(
        "rover/body",
        [times()],
        LineStrips2D::new(strips).columns(std::iter::repeat_n(3, part.len()))?,
    )?;
    let (origins, vectors): (Vec<_>, Vec<_>) = arrows.into_iter().unzip();
    rec.send_columns(
        "rover/heading",
        [times()],
        Arrows2D::from_vectors(vectors)
            .with_origins(origins)
            .columns_of_unit_batches()?,
    )?;
    for (leaf, _) in SERIES {
        let value = |s: &Sample| match leaf {
            "wheels/left" => s.left_wheel,
            "wheels/right" => s.right_wheel,
            "wheels/left_command" => s.left_command,
            "wheels/right_command" => s.right_command,
            "speed" => s.speed,
            "slip" => s.slip,
            _ => s.cross_track,
        };
        rec.send_columns(
            format!("rover/{leaf}"),
            [times()],
            Scalars::new(part.iter().map(|s| f64::from(value(s)))).columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

/// The drive's start, each contact (a warning) and its end, in `rover/events`.
fn log_drive_events(rec: &RecordingStream, trajectory: &Trajectory) -> RecordingStreamResult<()> {
    let samples = &trajectory.samples;
    if let Some(first) = samples.first() {
        rec.set_duration_secs(SIM_TIME, first.t);
        rec.log(
            "rover/events",
            &TextLog::new(format!("drive starts at ({:.2}, {:.2})", first.x, first.y))
                .with_level(TextLogLevel::INFO),
        )?;
    }
    for c in &trajectory.contacts {
        rec.set_duration_secs(SIM_TIME, c.t);
        rec.log(
            "rover/events",
            &TextLog::new(format!(
                "collision with {} at ({:.2}, {:.2})",
                c.what(),
                c.x,
                c.y
            ))
            .with_level(TextLogLevel::WARN),
        )?;
    }
    if let Some(last) = samples.last() {
        rec.set_duration_secs(SIM_TIME, last.t);
        rec.log(
            "rover/events",
            &TextLog::new(format!(
                "drive ends: {} after {:.2} s, {:.2} m, {} collisions",
                trajectory.outcome.as_str(),
                trajectory.sim_seconds(),
                trajectory.distance_m(),
                trajectory.collisions()
            ))
            .with_level(if trajectory.reached() {
                TextLogLevel::INFO
            } else {
                TextLogLevel::WARN
            }),
        )?;
    }
    Ok(())
}

/// A polyline in map coordinates.
type Strip = Vec<[f32; 2]>;
/// An arrow in map coordinates: origin and vector.
type Arrow = ([f32; 2], [f32; 2]);

/// The rover at each sample: its footprint (the disc and its two wheels, three strips) and
/// its heading arrow, in map coordinates.
fn rover_poses(world: &World, samples: &[Sample]) -> (Vec<Strip>, Vec<Arrow>) {
    let r = world.rover.radius;
    let half_base = 0.5 * world.rover.wheel_base;
    let wheel_half = 0.6 * r;
    let mut strips = Vec::with_capacity(3 * samples.len());
    let mut arrows = Vec::with_capacity(samples.len());
    for s in samples {
        let (sin, cos) = s.heading.sin_cos();
        let at = |forward: f32, left: f32| {
            map(
                s.x + forward * cos - left * sin,
                s.y + forward * sin + left * cos,
            )
        };
        strips.push(
            (0..=CIRCLE_SEGMENTS)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / CIRCLE_SEGMENTS as f32;
                    at(r * a.cos(), r * a.sin())
                })
                .collect(),
        );
        strips.push(vec![at(-wheel_half, half_base), at(wheel_half, half_base)]);
        strips.push(vec![
            at(-wheel_half, -half_base),
            at(wheel_half, -half_base),
        ]);
        let (o, tip) = (map(s.x, s.y), at(r + 0.25, 0.0));
        arrows.push((o, [tip[0] - o[0], tip[1] - o[1]]));
    }
    (strips, arrows)
}

/// The trail as a polyline re-logged at most [`TRAIL_UPDATES`] times with at most
/// [`TRAIL_POINTS`] points (points are kept every `distance / TRAIL_POINTS` metres), so its
/// cost stays bounded however long the drive.
fn log_trail(rec: &RecordingStream, trajectory: &Trajectory) -> RecordingStreamResult<()> {
    let samples = &trajectory.samples;
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return Ok(());
    };
    let spacing = (trajectory.distance_m() as f32 / TRAIL_POINTS as f32).max(0.02);
    let interval = ((last.t - first.t) / TRAIL_UPDATES as f64).max(0.1);
    rec.log_static(
        "rover/trail",
        &LineStrips2D::update_fields()
            .with_colors([TRAIL])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_draw_order(35.0),
    )?;
    let mut kept: Vec<[f32; 2]> = vec![map(first.x, first.y)];
    let mut kept_xy = (first.x, first.y);
    let mut next_update = first.t;
    for (i, s) in samples.iter().enumerate() {
        if (s.x - kept_xy.0).hypot(s.y - kept_xy.1) >= spacing {
            kept.push(map(s.x, s.y));
            kept_xy = (s.x, s.y);
        }
        if s.t >= next_update || i + 1 == samples.len() {
            let mut strip = kept.clone();
            strip.push(map(s.x, s.y));
            rec.set_duration_secs(SIM_TIME, s.t);
            rec.log("rover/trail", &LineStrips2D::new([strip]))?;
            next_update = s.t + interval;
        }
    }
    Ok(())
}
