//! The curves of an evaluation sweep (`curves.rrd`): every run's per-episode series and each
//! planner's mean, on the `episode` timeline.

use rerun::{RecordingStream, RecordingStreamResult, Scalars, SeriesLines, TimeColumn};

use super::EPISODE;
use super::frame::{pale, planner_color};

/// One curve of an evaluation sweep on the `episode` timeline, at
/// `curves/<world>/<metric>/<algo>/<series>`: `series` is `seed<k>` (a thin, pale line) or
/// `mean` (the planner's colour, thick). The planner's colour is the figures' (`crate::palette`).
pub fn log_sweep_curve(
    rec: &RecordingStream,
    world: &str,
    metric: &str,
    algo: &str,
    series: &str,
    values: &[f64],
) -> RecordingStreamResult<()> {
    if values.is_empty() {
        return Ok(());
    }
    let path = format!("curves/{world}/{metric}/{algo}/{series}");
    let color = planner_color(algo);
    let (color, width) = if series == "mean" {
        (color, 2.5)
    } else {
        (pale(color), 0.75)
    };
    rec.log_static(
        path.as_str(),
        &SeriesLines::new()
            .with_names([format!("{algo} {series}")])
            .with_colors([color])
            .with_widths([width]),
    )?;
    rec.send_columns(
        path.as_str(),
        [TimeColumn::new_sequence(EPISODE, 1..=values.len() as i64)],
        Scalars::new(values.iter().copied()).columns_of_unit_batches()?,
    )
}
