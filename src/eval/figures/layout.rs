//! The figures' layout as plain data, computed apart from any drawing: canvas sizes, axis
//! ranges and ticks, the series and cells to draw, and the legend entries with their
//! colours from [`crate::palette`]. `curves.rs` and `maps.rs` only turn these into pixels.

use crate::eval::{MeanCurve, WorldMap};
use crate::grid::Cell;
use crate::palette;

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// Height of the title strip at the top of every figure, in pixels.
pub const TITLE_HEIGHT: u32 = 44;
/// Space around the plotting area (and between it and the legend), in pixels.
pub const MARGIN: u32 = 14;
/// Height of the area under the plot for the x tick labels and the x axis label.
pub const X_LABEL_AREA: u32 = 62;
/// Width of the area left of the plot for the y tick labels and the y axis label.
pub const Y_LABEL_AREA: u32 = 88;
/// Font sizes (plotters' size units) of the title, axis labels, tick labels and legend.
pub const TITLE_FONT: f64 = 24.0;
/// See [`TITLE_FONT`].
pub const AXIS_FONT: f64 = 20.0;
/// See [`TITLE_FONT`].
pub const TICK_FONT: f64 = 16.0;
/// See [`TITLE_FONT`].
pub const LEGEND_FONT: f64 = 16.0;
/// Height of one legend row, in pixels.
pub const LEGEND_ROW: u32 = 26;
/// Width of a legend entry's mark (line, band, square), in pixels.
pub const LEGEND_MARK: u32 = 34;
/// The plotting area of a curve figure, in pixels.
pub const CURVE_PLOT: (u32, u32) = (760, 430);

/// Light grey grid lines at the ticks.
pub const GRID_LINE: Rgb = [0xdd, 0xdd, 0xdd];
/// The y = 0 line of return figures.
pub const ZERO_LINE: Rgb = [0x55, 0x55, 0x55];
/// Map cells and markers.
pub const FREE_CELL: Rgb = [0xf0, 0xf0, 0xf0];
/// See [`FREE_CELL`].
pub const BLOCKED_CELL: Rgb = [0x55, 0x55, 0x55];
/// See [`FREE_CELL`].
pub const START: Rgb = [0x00, 0x00, 0x00];
/// See [`FREE_CELL`].
pub const GOAL: Rgb = [0xff, 0xd7, 0x00];

/// A step of 1, 2 or 5 times a power of ten that cuts `span` into about `lines` pieces.
pub fn grid_step(span: f64, lines: f64) -> f64 {
    if span.is_nan() || span <= 0.0 {
        return 1.0;
    }
    let raw = span / lines;
    let magnitude = 10f64.powf(raw.log10().floor());
    let scaled = raw / magnitude;
    let nice = if scaled <= 1.0 {
        1.0
    } else if scaled <= 2.0 {
        2.0
    } else if scaled <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * magnitude
}

/// The multiples of `step` in `min..=max`.
pub fn ticks(min: f64, max: f64, step: f64) -> Vec<f64> {
    let slack = step * 1e-9;
    let first = ((min - slack) / step).ceil() as i64;
    (first..)
        .map(|k| k as f64 * step)
        .take_while(|v| *v <= max + slack)
        .collect()
}

/// One axis: its label (quantity and unit), range, tick spacing and ticks.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// What is measured, in what unit: "episode", "steps per episode", "column".
    pub label: String,
    /// Lower end of the range.
    pub min: f64,
    /// Upper end of the range.
    pub max: f64,
    /// Spacing of the ticks (and grid lines).
    pub step: f64,
    /// Tick values, every multiple of `step` in the range.
    pub ticks: Vec<f64>,
}

impl Axis {
    /// An axis over `min..max` with about `lines` round ticks.
    pub fn new(label: impl Into<String>, min: f64, max: f64, lines: f64) -> Axis {
        Axis::stepped(label, min, max, grid_step(max - min, lines))
    }

    /// An axis over `min..max` with ticks every `step`.
    pub fn stepped(label: impl Into<String>, min: f64, max: f64, step: f64) -> Axis {
        Axis {
            label: label.into(),
            min,
            max,
            step,
            ticks: ticks(min, max, step),
        }
    }

    /// An axis over `n` cells, cell `i` spanning `i - 0.5..i + 0.5`, with whole-cell ticks.
    pub fn cells(label: impl Into<String>, n: usize) -> Axis {
        let (min, max) = (-0.5, n as f64 - 0.5);
        let step = grid_step(n as f64, 10.0).max(1.0);
        Axis {
            label: label.into(),
            min,
            max,
            step,
            ticks: ticks(0.0, max, step),
        }
    }

    /// A tick's label, with as many decimals as the spacing needs.
    pub fn tick_label(&self, value: f64) -> String {
        let decimals = (-self.step.log10().floor()).max(0.0) as usize;
        // No "-0" for a tick that is zero up to rounding.
        let value = if value.abs() < self.step * 1e-6 {
            0.0
        } else {
            value
        };
        format!("{value:.decimals$}")
    }

    /// The axis in words for the legend table: "episode 1..600, ticks every 100".
    pub fn describe(&self) -> String {
        let end = |v: f64| {
            if (v - v.round()).abs() < 1e-9 {
                format!("{}", v.round() as i64)
            } else {
                format!("{v:.2}")
            }
        };
        format!(
            "{} {}..{}, ticks every {}",
            self.label,
            end(self.min),
            end(self.max),
            self.tick_label(self.step)
        )
    }
}

/// How a legend entry is marked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A thick line (a mean curve, the greedy path most seeds share).
    Line,
    /// A thin translucent line (the other seeds' paths).
    ThinLine,
    /// A dashed line (the optimum).
    Dashed,
    /// A translucent block (the ± std band).
    Band,
    /// A filled square with an outline (map cells, the goal).
    Square,
    /// A filled disc (the start).
    Disc,
}

/// One row of a legend.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// The text beside the mark.
    pub label: String,
    /// The mark's colour.
    pub colour: Rgb,
    /// What the mark looks like.
    pub mark: Mark,
}

impl LegendEntry {
    fn new(label: impl Into<String>, colour: Rgb, mark: Mark) -> LegendEntry {
        LegendEntry {
            label: label.into(),
            colour,
            mark,
        }
    }
}

/// What every figure has around its plot: size, title and a legend column at the right
/// (outside the plot, so it never covers data).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Canvas size in pixels.
    pub size: (u32, u32),
    /// The title above the plot.
    pub title: String,
    /// Width of the legend column, in pixels.
    pub legend_width: u32,
    /// The legend, top to bottom.
    pub legend: Vec<LegendEntry>,
}

impl Frame {
    /// The frame around a plotting area of `plot` pixels: the legend column is as wide as
    /// its longest label, and the canvas as wide as the title needs.
    fn around(plot: (u32, u32), title: String, legend: Vec<LegendEntry>) -> Frame {
        let longest = legend
            .iter()
            .map(|e| e.label.chars().count())
            .max()
            .unwrap_or(0);
        let mut legend_width = LEGEND_MARK + 10 + text_width(longest, LEGEND_FONT) + MARGIN;
        let chart_width = Y_LABEL_AREA + plot.0 + 2 * MARGIN;
        let title_width = text_width(title.chars().count(), TITLE_FONT) + 2 * MARGIN;
        legend_width = legend_width.max(title_width.saturating_sub(chart_width));
        let legend_height = TITLE_HEIGHT + 2 * MARGIN + LEGEND_ROW * legend.len() as u32;
        let height = (TITLE_HEIGHT + X_LABEL_AREA + plot.1 + 2 * MARGIN).max(legend_height);
        Frame {
            size: (chart_width + legend_width, height),
            title,
            legend_width,
            legend,
        }
    }

    /// The plotting area inside the frame (canvas less title, margins, label areas, legend).
    pub fn plot_size(&self) -> (u32, u32) {
        (
            self.size.0 - self.legend_width - Y_LABEL_AREA - 2 * MARGIN,
            self.size.1 - TITLE_HEIGHT - X_LABEL_AREA - 2 * MARGIN,
        )
    }
}

/// A generous estimate of the width in pixels of `chars` characters of DejaVu Sans.
fn text_width(chars: usize, font: f64) -> u32 {
    (chars as f64 * font * 0.52).ceil() as u32
}

/// A quantity plotted per episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Metric {
    /// The file name part: `steps-vs-episode`.
    pub slug: &'static str,
    /// The y axis label, with its unit.
    pub y_label: &'static str,
    /// Whether the y axis starts at 0 (counts) rather than below the data (returns).
    pub floor_at_zero: bool,
}

/// Steps per episode.
pub const STEPS: Metric = Metric {
    slug: "steps-vs-episode",
    y_label: "steps per episode",
    floor_at_zero: true,
};

/// The return per episode under the paper's reward table.
pub const PAPER_RETURN: Metric = Metric {
    slug: "paper-return-vs-episode",
    y_label: "return (paper reward table)",
    floor_at_zero: false,
};

/// The optimum a curve figure shows as a dashed line.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimum {
    /// Its value on the y axis.
    pub value: f64,
    /// Its legend label.
    pub label: String,
}

/// One planner's curve: the mean per episode and, if drawn, its ± std band.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The planner.
    pub planner: String,
    /// Its palette colour.
    pub colour: Rgb,
    /// (episode, mean) points.
    pub mean: Vec<(f64, f64)>,
    /// (episode, mean - std, mean + std), clamped to the y range; empty for no band.
    pub band: Vec<(f64, f64, f64)>,
}

/// A figure of one quantity per episode.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveFigure {
    /// Size, title, legend.
    pub frame: Frame,
    /// The episode axis.
    pub x: Axis,
    /// The quantity's axis.
    pub y: Axis,
    /// Whether to mark y = 0 (when the range crosses it).
    pub zero_line: bool,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// The dashed optimum: its value and colour.
    pub optimum: Option<(f64, Rgb)>,
}

/// The axes shared by all figures of one world and metric, so they compare at a glance: x
/// over the longest curve's episodes, y over every band and the optimum.
pub fn curve_axes(metric: Metric, curves: &[&MeanCurve], optimum: f64) -> (Axis, Axis) {
    let x_max = curves.iter().map(|c| c.len()).max().unwrap_or(1).max(2) as f64;
    let mut low = curves.iter().flat_map(|c| c.low()).fold(optimum, f64::min);
    let mut high = curves.iter().flat_map(|c| c.high()).fold(optimum, f64::max);
    if metric.floor_at_zero {
        low = 0.0;
    }
    let pad = ((high - low) * 0.04).max(0.5);
    high += pad;
    if !metric.floor_at_zero {
        low -= pad;
    }
    // Episodes are whole numbers: no tick between two of them.
    let x_step = grid_step(x_max - 1.0, 8.0).max(1.0);
    (
        Axis::stepped("episode", 1.0, x_max, x_step),
        Axis::new(metric.y_label, low, high, 6.0),
    )
}

/// "10 seeds", or "10 seeds, fewer from episode 501" when some runs ended earlier.
pub fn seeds_text(curve: &MeanCurve) -> String {
    let n = curve.max_runs();
    let seeds = format!("{n} seed{}", if n == 1 { "" } else { "s" });
    match curve.thinning_from() {
        Some(episode) => format!("{seeds}, fewer from episode {episode}"),
        None => seeds,
    }
}

fn series(planner: &str, curve: &MeanCurve, y: &Axis, band: bool) -> Series {
    let x = |i: usize| (i + 1) as f64;
    Series {
        planner: planner.to_string(),
        colour: palette::planner_rgb(planner),
        mean: curve
            .mean
            .iter()
            .enumerate()
            .map(|(i, m)| (x(i), *m))
            .collect(),
        band: if band {
            curve
                .low()
                .zip(curve.high())
                .enumerate()
                .map(|(i, (lo, hi))| (x(i), lo.max(y.min), hi.min(y.max)))
                .collect()
        } else {
            Vec::new()
        },
    }
}

fn curve_figure(
    title: String,
    (x, y): (Axis, Axis),
    series: Vec<Series>,
    optimum: &Optimum,
    mut legend: Vec<LegendEntry>,
) -> CurveFigure {
    legend.push(LegendEntry::new(
        optimum.label.clone(),
        palette::OPTIMUM.rgb,
        Mark::Dashed,
    ));
    CurveFigure {
        frame: Frame::around(CURVE_PLOT, title, legend),
        zero_line: y.min < 0.0 && y.max > 0.0,
        x,
        y,
        series,
        optimum: Some((optimum.value, palette::OPTIMUM.rgb)),
    }
}

/// One planner's figure: its mean curve over seeds, the ± std band, and the optimum.
pub fn planner_curve_figure(
    title: String,
    axes: (Axis, Axis),
    planner: &str,
    curve: &MeanCurve,
    optimum: &Optimum,
) -> CurveFigure {
    let band = curve.max_runs() > 1;
    let one = series(planner, curve, &axes.1, band);
    let mut legend = vec![LegendEntry::new(
        format!("{planner}: mean of {}", seeds_text(curve)),
        one.colour,
        Mark::Line,
    )];
    if band {
        legend.push(LegendEntry::new(
            "± 1 std over seeds",
            one.colour,
            Mark::Band,
        ));
    }
    curve_figure(title, axes, vec![one], optimum, legend)
}

/// Every planner's mean curve (no bands, which would hide each other) and the optimum.
pub fn all_planners_curve_figure(
    title: String,
    axes: (Axis, Axis),
    curves: &[(&str, &MeanCurve)],
    optimum: &Optimum,
) -> CurveFigure {
    let all: Vec<Series> = curves
        .iter()
        .map(|(planner, curve)| series(planner, curve, &axes.1, false))
        .collect();
    let legend = curves
        .iter()
        .zip(&all)
        .map(|((planner, curve), s)| {
            LegendEntry::new(
                format!("{planner} (mean of {})", seeds_text(curve)),
                s.colour,
                Mark::Line,
            )
        })
        .collect();
    curve_figure(title, axes, all, optimum, legend)
}

/// A figure of one planner's greedy paths over the map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapFigure {
    /// Size, title, legend.
    pub frame: Frame,
    /// Columns, left to right.
    pub x: Axis,
    /// Rows, bottom (row 0, south) to top.
    pub y: Axis,
    /// Pixels per cell side (cells are square).
    pub cell_px: u32,
    /// Every cell and whether it is blocked.
    pub cells: Vec<(Cell, bool)>,
    /// The start cell.
    pub start: Cell,
    /// The goal cell.
    pub goal: Cell,
    /// The greedy path most seeds share, drawn thick.
    pub path: Vec<Cell>,
    /// The other seeds' paths, drawn thin.
    pub others: Vec<Vec<Cell>>,
    /// The planner's palette colour.
    pub colour: Rgb,
}

/// The paths of one planner's seeds over `map`: `modal` is the path `shared` of the
/// `seeds` runs took, `others` the rest.
pub fn map_figure(
    title: String,
    map: &WorldMap,
    planner: &str,
    (modal, shared, seeds): (&[Cell], usize, usize),
    others: &[&[Cell]],
) -> MapFigure {
    let colour = palette::planner_rgb(planner);
    let mut legend = vec![LegendEntry::new(
        format!("{planner}: path of {shared} of {seeds} seeds"),
        colour,
        Mark::Line,
    )];
    if !others.is_empty() {
        legend.push(LegendEntry::new(
            format!(
                "other seeds' paths ({} seed{})",
                others.len(),
                if others.len() == 1 { "" } else { "s" }
            ),
            colour,
            Mark::ThinLine,
        ));
    }
    legend.extend([
        LegendEntry::new("start", START, Mark::Disc),
        LegendEntry::new("goal", GOAL, Mark::Square),
        LegendEntry::new("obstacle cell", BLOCKED_CELL, Mark::Square),
        LegendEntry::new("free cell", FREE_CELL, Mark::Square),
    ]);
    let side = map.cols.max(map.rows).max(1) as u32;
    // Cells big enough to see and the plot at least as tall as the legend.
    let rows = map.rows.max(1) as u32;
    let legend_px = (LEGEND_ROW * legend.len() as u32).saturating_sub(X_LABEL_AREA);
    let cell_px = (640 / side).clamp(8, 36).max(legend_px.div_ceil(rows));
    let plot = (map.cols as u32 * cell_px, map.rows as u32 * cell_px);
    let cells = (0..map.rows)
        .flat_map(|row| (0..map.cols).map(move |col| Cell::new(col as u16, row as u16)))
        .map(|c| (c, map.is_blocked(c)))
        .collect();
    MapFigure {
        frame: Frame::around(plot, title, legend),
        x: Axis::cells("column", map.cols),
        y: Axis::cells("row", map.rows),
        cell_px,
        cells,
        start: map.start,
        goal: map.goal,
        path: modal.to_vec(),
        others: others.iter().map(|p| p.to_vec()).collect(),
        colour,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_steps_are_round_numbers() {
        assert_eq!(grid_step(4000.0, 8.0), 500.0);
        assert_eq!(grid_step(600.0, 8.0), 100.0);
        assert_eq!(grid_step(13.0, 6.0), 5.0);
        assert_eq!(grid_step(0.0, 6.0), 1.0);
    }

    /// Every tick is in range, and no end of the range is a whole step away from a tick.
    fn assert_ticks_cover(axis: &Axis) {
        let (first, last) = (axis.ticks[0], *axis.ticks.last().unwrap());
        assert!(axis.ticks.iter().all(|t| (axis.min..=axis.max).contains(t)));
        assert!(first - axis.min < axis.step, "{axis:?}");
        assert!(axis.max - last < axis.step, "{axis:?}");
        assert!(
            axis.ticks
                .windows(2)
                .all(|w| (w[1] - w[0] - axis.step).abs() < 1e-9)
        );
    }

    #[test]
    fn ticks_cover_the_range_at_round_values() {
        let x = Axis::new("episode", 1.0, 600.0, 8.0);
        assert_eq!(x.ticks, [100.0, 200.0, 300.0, 400.0, 500.0, 600.0]);
        assert_ticks_cover(&x);
        let y = Axis::new("return", -394.67, 102.3, 6.0);
        assert_eq!(y.ticks, [-300.0, -200.0, -100.0, 0.0, 100.0]);
        assert_ticks_cover(&y);
        let small = Axis::new("return", -1.3, 1.2, 6.0);
        assert_eq!(small.step, 0.5);
        assert_ticks_cover(&small);
        assert_eq!(small.tick_label(-0.5), "-0.5");
        assert_eq!(small.tick_label(1e-17), "0.0");
        assert_eq!(y.tick_label(-300.0), "-300");
        let cols = Axis::cells("column", 30);
        assert_eq!((cols.min, cols.max, cols.step), (-0.5, 29.5, 5.0));
        assert_eq!(cols.ticks, [0.0, 5.0, 10.0, 15.0, 20.0, 25.0]);
        assert_ticks_cover(&cols);
        let few = Axis::cells("row", 4);
        assert_eq!(few.ticks, [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(x.describe(), "episode 1..600, ticks every 100");
    }

    fn curve(series: &[&[f64]]) -> MeanCurve {
        MeanCurve::over_runs(series.iter().copied())
    }

    #[test]
    fn curve_axes_cover_every_band_and_the_optimum() {
        let a = curve(&[&[10.0, 4.0, 3.0], &[20.0, 6.0]]);
        let b = curve(&[&[8.0; 5]]);
        let (x, y) = curve_axes(STEPS, &[&a, &b], 3.0);
        assert_eq!((x.min, x.max), (1.0, 5.0));
        assert_eq!(x.ticks, [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(y.min, 0.0);
        let top = a.high().fold(f64::MIN, f64::max);
        assert!(y.max > top && y.ticks.contains(&0.0));
        assert_ticks_cover(&x);
        assert_ticks_cover(&y);
        let (_, r) = curve_axes(PAPER_RETURN, &[&a], 30.0);
        assert!(r.min < a.low().fold(f64::MAX, f64::min) && r.max > 30.0);
    }

    #[test]
    fn a_planner_figure_has_its_band_clamped_and_a_legend_in_its_palette_colour() {
        let c = curve(&[&[1.0, 9.0], &[3.0, 1.0]]);
        let axes = curve_axes(STEPS, &[&c], 2.0);
        let optimum = Optimum {
            value: 2.0,
            label: "A* optimum: 2 moves".into(),
        };
        let fig = planner_curve_figure("t".into(), axes, "ddqn", &c, &optimum);
        let orange = palette::planner("ddqn").rgb;
        let marks: Vec<(Mark, Rgb)> = fig
            .frame
            .legend
            .iter()
            .map(|e| (e.mark, e.colour))
            .collect();
        assert_eq!(
            marks,
            [
                (Mark::Line, orange),
                (Mark::Band, orange),
                (Mark::Dashed, palette::OPTIMUM.rgb)
            ]
        );
        assert_eq!(fig.frame.legend[0].label, "ddqn: mean of 2 seeds");
        assert_eq!(fig.series[0].colour, orange);
        assert_eq!(fig.series[0].mean, [(1.0, 2.0), (2.0, 5.0)]);
        // Episode 2: 5 ± sqrt(32); the low side stops at the axis floor, 0.
        assert_eq!(fig.series[0].band[1].1, 0.0);
        assert_eq!(fig.optimum, Some((2.0, palette::OPTIMUM.rgb)));
        assert!(!fig.zero_line);
        assert_eq!(fig.frame.plot_size(), CURVE_PLOT);
    }

    #[test]
    fn one_seed_has_no_band_and_a_thinning_run_count_is_said() {
        let one = curve(&[&[1.0, 2.0]]);
        let axes = curve_axes(PAPER_RETURN, &[&one], 0.5);
        let optimum = Optimum {
            value: 0.5,
            label: "A* path".into(),
        };
        let fig = planner_curve_figure("t".into(), axes, "dqn", &one, &optimum);
        assert!(fig.series[0].band.is_empty());
        assert_eq!(fig.frame.legend.len(), 2);
        let thin = curve(&[&[1.0, 2.0, 3.0], &[1.0]]);
        assert_eq!(seeds_text(&thin), "2 seeds, fewer from episode 2");
    }

    fn map() -> WorldMap {
        WorldMap {
            name: "w".into(),
            source: "w.ron".into(),
            cols: 3,
            rows: 2,
            start: Cell::new(0, 0),
            goal: Cell::new(2, 1),
            shortest_path: 3,
            blocked: vec![".#.".into(), "...".into()],
            movers: 0,
            terrain: None,
        }
    }

    #[test]
    fn a_map_figure_has_square_cells_axes_per_cell_and_a_legend_of_every_mark() {
        let path = [
            Cell::new(0, 0),
            Cell::new(0, 1),
            Cell::new(1, 1),
            Cell::new(2, 1),
        ];
        let other = [Cell::new(0, 0), Cell::new(0, 1)];
        let fig = map_figure("t".into(), &map(), "iddqn", (&path, 2, 3), &[&other[..]]);
        let (w, h) = fig.frame.plot_size();
        assert_eq!((w, h), (3 * fig.cell_px, 2 * fig.cell_px));
        assert_eq!(fig.x.ticks, [0.0, 1.0, 2.0]);
        assert_eq!(
            (fig.x.label.as_str(), fig.y.label.as_str()),
            ("column", "row")
        );
        assert_eq!(fig.cells.iter().filter(|(_, b)| *b).count(), 1);
        assert_eq!(fig.colour, palette::planner("iddqn").rgb);
        let labels: Vec<&str> = fig.frame.legend.iter().map(|e| e.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "iddqn: path of 2 of 3 seeds",
                "other seeds' paths (1 seed)",
                "start",
                "goal",
                "obstacle cell",
                "free cell"
            ]
        );
        // The plot is at least as tall as the legend beside it.
        let legend = LEGEND_ROW * labels.len() as u32;
        assert!(h + X_LABEL_AREA >= legend);
    }
}
