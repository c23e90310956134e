//! The training story on the `episode` timeline: each planner's curves (steps, returns,
//! epsilon, loss, greedy path length), the A* optimum line, Q-map snapshots and the
//! convergence events.

use rerun::{
    Arrows2D, Color, LineStrips2D, Radius, RecordingStream, RecordingStreamResult, Scalars,
    SeriesLines, TextLog, TextLogLevel, TimeColumn,
};

use super::EPISODE;
use super::frame::{
    ASTAR, PATH, blocked_pixels, cell_image, cell_point, cell_transform, map, pale, pixel_index,
    planner_color,
};
use crate::grid::OccupancyGrid;
use crate::report::PlannerReport;
use crate::rl::{EpisodeRecord, QMap};

/// Static styling of one planner's training series and the frame of its Q-map, once before
/// its first episode (or before the Q-map of a loaded policy).
pub fn log_training_series(
    rec: &RecordingStream,
    algo: &str,
    grid: &OccupancyGrid,
) -> RecordingStreamResult<()> {
    let color = planner_color(algo);
    // The second series of a shared plot in a paler shade of the planner's colour.
    let pale = pale(color);
    for (leaf, name, color) in [
        ("steps", "steps", color),
        ("greedy_path_length", "greedy path length", pale),
        ("return", "return (training reward)", color),
        ("return_paper", "return (paper reward)", pale),
        ("epsilon", "epsilon", color),
        ("loss", "mean loss", color),
    ] {
        rec.log_static(
            format!("train/{algo}/{leaf}"),
            &SeriesLines::new()
                .with_names([format!("{algo} {name}")])
                .with_colors([color]),
        )?;
    }
    rec.log_static(format!("train/{algo}/q_map"), &cell_transform(grid))?;
    Ok(())
}

/// The A* length as a flat reference line on the steps plot, over `episodes` episodes.
pub fn log_optimum(
    rec: &RecordingStream,
    shortest: usize,
    episodes: usize,
) -> RecordingStreamResult<()> {
    rec.log_static(
        "train/optimum",
        &SeriesLines::new()
            .with_names([format!("A* optimum ({shortest} moves)")])
            .with_colors([ASTAR]),
    )?;
    rec.send_columns(
        "train/optimum",
        [TimeColumn::new_sequence(
            EPISODE,
            [1, episodes.max(2) as i64],
        )],
        Scalars::new([shortest as f64, shortest as f64]).columns_of_unit_batches()?,
    )
}

/// One finished training episode: steps, returns, epsilon, loss (when learning ran) and the
/// greedy path length (when an evaluation ran), at `episode = record.episode`.
pub fn log_episode(
    rec: &RecordingStream,
    algo: &str,
    record: &EpisodeRecord,
) -> RecordingStreamResult<()> {
    rec.set_time_sequence(EPISODE, record.episode as i64);
    let scalar = |leaf: &str, value: f64| -> RecordingStreamResult<()> {
        // A NaN would break the line; before learning starts there is simply no loss.
        if value.is_finite() {
            rec.log(format!("train/{algo}/{leaf}"), &Scalars::single(value))?;
        }
        Ok(())
    };
    scalar("steps", record.steps as f64)?;
    scalar("return", record.return_train)?;
    scalar("return_paper", record.return_paper)?;
    scalar("epsilon", record.epsilon as f64)?;
    scalar("loss", record.mean_loss)?;
    if let Some(len) = record.greedy_path_length {
        scalar("greedy_path_length", len as f64)?;
    }
    Ok(())
}

/// The policy's view of the map at `episode`: max-Q per free cell as a colour image
/// (`train/<algo>/q_map`), the greedy action per cell as arrows (`train/<algo>/greedy_action`)
/// and the greedy rollout from the start (`train/<algo>/greedy_path`). Each cell is valued as
/// the agent's first arrival there (only that cell visited); see [`QMap`].
pub fn log_q_map(
    rec: &RecordingStream,
    algo: &str,
    episode: usize,
    grid: &OccupancyGrid,
    qmap: &QMap,
) -> RecordingStreamResult<()> {
    rec.set_time_sequence(EPISODE, episode as i64);
    let (lo, hi) = qmap.range();
    let mut pixels = blocked_pixels(grid);
    for v in &qmap.values {
        let t = if hi > lo {
            (v.max_q - lo) / (hi - lo)
        } else {
            0.5
        };
        let p = pixel_index(grid, v.cell);
        let [r, g, b] = colormap(t);
        pixels[4 * p..4 * p + 4].copy_from_slice(&[r, g, b, 255]);
    }
    // Laid over the cells by the static transform of `log_training_series`.
    rec.log(
        format!("train/{algo}/q_map"),
        &cell_image(grid, pixels, -15.0),
    )?;
    let (cw, ch) = grid.cell_size();
    let len = 0.35 * cw.min(ch);
    let (origins, vectors): (Vec<[f32; 2]>, Vec<[f32; 2]>) = qmap
        .values
        .iter()
        .map(|v| {
            let (dc, dr) = v.greedy.delta();
            let c = cell_point(grid, v.cell);
            let d = map(dc as f32 * len, dr as f32 * len);
            ([c[0] - 0.5 * d[0], c[1] - 0.5 * d[1]], d)
        })
        .unzip();
    rec.log(
        format!("train/{algo}/greedy_action"),
        &Arrows2D::from_vectors(vectors)
            .with_origins(origins)
            .with_colors([Color::from_unmultiplied_rgba(20, 20, 20, 220)])
            .with_radii([Radius::new_ui_points(1.0)])
            .with_draw_order(-10.0),
    )?;
    let path = &qmap.rollout;
    rec.log(
        format!("train/{algo}/greedy_path"),
        &LineStrips2D::new([path
            .cells
            .iter()
            .map(|c| cell_point(grid, *c))
            .collect::<Vec<_>>()])
        .with_colors([PATH])
        .with_radii([Radius::new_ui_points(2.0)])
        .with_labels([format!(
            "{algo} greedy, episode {episode}: {} moves{}",
            path.moves(),
            if path.reached_goal {
                ""
            } else {
                ", goal not reached"
            }
        )])
        .with_draw_order(12.0),
    )?;
    Ok(())
}

/// A perceptual dark-blue -> teal -> yellow ramp (viridis' end points and middle), t in [0, 1].
pub(super) fn colormap(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f32;
    let mix = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    [mix(0), mix(1), mix(2)]
}

/// The convergence episodes of a finished run as events on the `episode` timeline.
pub fn log_convergence(
    rec: &RecordingStream,
    planner: &PlannerReport,
) -> RecordingStreamResult<()> {
    let algo = &planner.algo;
    let mut any = false;
    for (what, episode) in [
        ("step", planner.step_convergence_episode),
        ("reward", planner.reward_convergence_episode),
    ] {
        if let Some(episode) = episode {
            any = true;
            rec.set_time_sequence(EPISODE, episode as i64);
            rec.log(
                format!("train/{algo}/events"),
                &TextLog::new(format!("{algo}: {what} convergence at episode {episode}"))
                    .with_level(TextLogLevel::INFO),
            )?;
        }
    }
    rec.set_time_sequence(EPISODE, planner.episodes.max(1) as i64);
    let verdict = planner.verdict();
    rec.log(
        format!("train/{algo}/events"),
        &TextLog::new(format!(
            "{algo}: {} episodes, greedy path {} moves, {verdict}{}",
            planner.episodes,
            planner.path_length,
            if any { "" } else { ", never converged" }
        ))
        .with_level(if planner.reached_goal {
            TextLogLevel::INFO
        } else {
            TextLogLevel::WARN
        }),
    )?;
    Ok(())
}
