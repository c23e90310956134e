//! The PNG figures of a sweep (plotters, bitmap backend): steps and paper return per episode
//! (mean and a ± std band over seeds) like the paper's Figs. 8, 9, 11, 12, 14, 15, and each
//! planner's greedy paths over the map like Figs. 7, 10, 13. The figures hold no text, since
//! plotters cannot draw text without a font; `tables.md` carries their legend ([`FigureNote`]).

use std::collections::HashMap;
use std::path::Path;

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::curves::{Curves, MeanCurve};
use super::results::{Results, WorldMap};
use crate::grid::Cell;

/// What one figure shows, for the legend in `tables.md`.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureNote {
    /// Path relative to the output folder.
    pub file: String,
    /// What is drawn.
    pub shows: String,
    /// The horizontal axis: quantity, range, grid spacing.
    pub x: String,
    /// The vertical axis: quantity, range, grid spacing.
    pub y: String,
}

/// Each planner's colour in the overlay figures: (planner, colour name, hex).
pub const PALETTE: [(&str, &str, &str); 8] = [
    ("dqn", "red", "#e41a1c"),
    ("ddqn", "blue", "#377eb8"),
    ("tls-dqn", "green", "#4daf4a"),
    ("ms-ddqn", "purple", "#984ea3"),
    ("ecms-ddqn", "orange", "#ff7f00"),
    ("iddqn-a", "brown", "#a65628"),
    ("iddqn-b", "pink", "#f781bf"),
    ("iddqn", "black", "#000000"),
];

fn colour_of(algo: &str) -> RGBColor {
    let hex = PALETTE
        .iter()
        .find(|(a, _, _)| *a == algo)
        .map_or("#777777", |p| p.2);
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).unwrap_or(0x77);
    RGBColor(byte(1), byte(3), byte(5))
}

const GRID_LINE: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);
const ZERO_LINE: RGBColor = RGBColor(0x55, 0x55, 0x55);
const OPTIMUM: RGBColor = RGBColor(0x1b, 0x9e, 0x3a);
const FREE: RGBColor = RGBColor(0xe6, 0xe6, 0xe6);
const BLOCKED: RGBColor = RGBColor(0x3b, 0x6f, 0xb6);
const GOAL: RGBColor = RGBColor(0xf2, 0xc2, 0x00);
const START: RGBColor = RGBColor(0xd6, 0x27, 0x28);
const OTHER_PATH: RGBColor = RGBColor(0x80, 0x80, 0x80);

/// A step of 1, 2 or 5 times a power of ten that cuts `span` into about `lines` pieces.
fn grid_step(span: f64, lines: f64) -> f64 {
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

/// Number formatting for the legend: integers as integers.
fn num(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v:.2}")
    }
}

/// Renders through a temporary file in the same folder and a rename, like `write_atomically`;
/// the temporary name ends in `.png` because the backend picks its encoder by extension.
fn draw_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<()>,
) -> Result<()> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("figure");
    let tmp = path.with_file_name(format!(".{name}.tmp{}.png", std::process::id()));
    let result = (|| -> Result<()> {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        draw(&root)?;
        root.present().map_err(|e| anyhow!("{e}"))?;
        drop(root);
        std::fs::rename(&tmp, path)?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot draw {}", path.display()))
}

/// One curve figure's content: bands (drawn translucent) and mean lines.
struct CurvePlot<'a> {
    curves: Vec<(&'a str, &'a MeanCurve)>,
    with_bands: bool,
    optimum: Option<f64>,
    x_max: f64,
    y_range: (f64, f64),
    grid: (f64, f64),
}

const CURVE_SIZE: (u32, u32) = (900, 540);

fn draw_curves(root: &DrawingArea<BitMapBackend, Shift>, plot: &CurvePlot) -> Result<()> {
    let e = |e: DrawingAreaErrorKind<_>| anyhow!("{e}");
    let (y0, y1) = plot.y_range;
    let mut chart = ChartBuilder::on(root)
        .margin(14)
        .build_cartesian_2d(1f64..plot.x_max.max(2.0), y0..y1)
        .map_err(e)?;
    let (gx, gy) = plot.grid;
    let xs = (1..)
        .map(|k| k as f64 * gx)
        .take_while(|x| *x <= plot.x_max);
    chart
        .draw_series(xs.map(|x| PathElement::new(vec![(x, y0), (x, y1)], GRID_LINE)))
        .map_err(e)?;
    let first = (y0 / gy).ceil() as i64;
    let ys = (first..).map(|k| k as f64 * gy).take_while(|y| *y <= y1);
    chart
        .draw_series(ys.map(|y| {
            let style = if y == 0.0 {
                ZERO_LINE.stroke_width(2)
            } else {
                GRID_LINE.stroke_width(1)
            };
            PathElement::new(vec![(1.0, y), (plot.x_max, y)], style)
        }))
        .map_err(e)?;
    if let Some(level) = plot.optimum {
        // Dashes drawn one by one: the dashed series needs a feature we do not otherwise use.
        let dash = plot.x_max / 90.0;
        let dashes = (0..90).step_by(2).map(|k| {
            let x = 1.0 + k as f64 * dash;
            PathElement::new(
                vec![(x, level), ((x + dash).min(plot.x_max), level)],
                OPTIMUM.stroke_width(2),
            )
        });
        chart.draw_series(dashes).map_err(e)?;
    }
    for (algo, band) in &plot.curves {
        let colour = colour_of(algo);
        let x = |i: usize| (i + 1) as f64;
        if plot.with_bands && band.mean.len() > 1 {
            let mut outline: Vec<(f64, f64)> =
                band.high().enumerate().map(|(i, y)| (x(i), y)).collect();
            let low: Vec<(f64, f64)> = band.low().enumerate().map(|(i, y)| (x(i), y)).collect();
            outline.extend(low.into_iter().rev());
            chart
                .draw_series(std::iter::once(Polygon::new(
                    outline,
                    colour.mix(0.25).filled(),
                )))
                .map_err(e)?;
        }
        let mean: Vec<(f64, f64)> = band
            .mean
            .iter()
            .enumerate()
            .map(|(i, y)| (x(i), *y))
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                mean,
                colour.stroke_width(2),
            )))
            .map_err(e)?;
    }
    let frame = [
        (1.0, y0),
        (plot.x_max, y0),
        (plot.x_max, y1),
        (1.0, y1),
        (1.0, y0),
    ];
    chart
        .draw_series(std::iter::once(PathElement::new(frame.to_vec(), BLACK)))
        .map_err(e)?;
    Ok(())
}

/// Draws the map with the greedy paths of one planner's runs.
fn draw_map(
    root: &DrawingArea<BitMapBackend, Shift>,
    map: &WorldMap,
    px: i32,
    margin: i32,
    modal: &[Cell],
    others: &[&[Cell]],
) -> Result<()> {
    let e = |e: DrawingAreaErrorKind<_>| anyhow!("{e}");
    // Row 0 is the southern row, drawn at the bottom.
    let corner = |c: Cell| {
        (
            margin + c.col as i32 * px,
            margin + (map.rows as i32 - 1 - c.row as i32) * px,
        )
    };
    let centre = |c: Cell| {
        let (x, y) = corner(c);
        (x + px / 2, y + px / 2)
    };
    for row in 0..map.rows {
        for col in 0..map.cols {
            let cell = Cell::new(col as u16, row as u16);
            let (x, y) = corner(cell);
            let colour = if map.is_blocked(cell) { BLOCKED } else { FREE };
            // One pixel inset leaves a white grid between the cells.
            root.draw(&Rectangle::new(
                [(x + 1, y + 1), (x + px - 1, y + px - 1)],
                colour.filled(),
            ))
            .map_err(e)?;
        }
    }
    let (gx, gy) = corner(map.goal);
    let inset = (px / 6).max(1);
    root.draw(&Rectangle::new(
        [(gx + inset, gy + inset), (gx + px - inset, gy + px - inset)],
        GOAL.filled(),
    ))
    .map_err(e)?;
    for path in others {
        let points: Vec<(i32, i32)> = path.iter().map(|c| centre(*c)).collect();
        root.draw(&PathElement::new(points, OTHER_PATH.stroke_width(1)))
            .map_err(e)?;
    }
    let points: Vec<(i32, i32)> = modal.iter().map(|c| centre(*c)).collect();
    root.draw(&PathElement::new(
        points,
        BLACK.stroke_width((px / 6).clamp(2, 4) as u32),
    ))
    .map_err(e)?;
    root.draw(&Circle::new(
        centre(map.start),
        (px / 3).max(2),
        START.filled(),
    ))
    .map_err(e)?;
    Ok(())
}

/// The path most runs share (the lowest seed's on a tie), and how many share it.
fn modal_path<'a>(paths: &[&'a [Cell]]) -> Option<(&'a [Cell], usize)> {
    let mut counts: HashMap<&[Cell], (usize, usize)> = HashMap::new();
    for (i, p) in paths.iter().enumerate() {
        counts.entry(p).or_insert((0, i)).0 += 1;
    }
    counts
        .into_iter()
        .max_by_key(|(_, (count, first))| (*count, std::cmp::Reverse(*first)))
        .map(|(path, (count, _))| (path, count))
}

/// Draws every figure of `results` into `out/figures/`; `curves[i]` belongs to
/// `results.runs[i]`. Returns the legend of what was drawn.
pub fn write_figures(out: &Path, results: &Results, curves: &[Curves]) -> Result<Vec<FigureNote>> {
    let dir = out.join("figures");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut notes = Vec::new();
    let seeds_text = |n: usize| format!("{n} seed{}", if n == 1 { "" } else { "s" });
    for world in &results.sweep.worlds {
        // Per planner: the runs' indices into results.runs.
        let groups: Vec<(&str, Vec<usize>)> = results
            .sweep
            .algos
            .iter()
            .map(|algo| (algo.as_str(), results.run_indices_of(&world.name, algo)))
            .filter(|(_, runs): &(&str, Vec<usize>)| !runs.is_empty())
            .collect();
        if groups.is_empty() {
            continue;
        }
        let optimum_return = 0.20 * (world.shortest_path as f64 - 1.0) + 0.70;
        type Pick = fn(&Curves) -> &[f64];
        let metrics: [(&str, &str, Pick, f64, bool); 2] = [
            (
                "steps-vs-episode",
                "steps",
                |c| &c.steps,
                world.shortest_path as f64,
                true,
            ),
            (
                "paper-return-vs-episode",
                "return under the paper's rewards",
                |c| &c.return_paper,
                optimum_return,
                false,
            ),
        ];
        for (slug, quantity, pick, optimum, floor_at_zero) in metrics {
            let bands: Vec<(&str, usize, MeanCurve)> = groups
                .iter()
                .map(|(algo, runs)| {
                    let series: Vec<&[f64]> = runs.iter().map(|&i| pick(&curves[i])).collect();
                    (*algo, runs.len(), MeanCurve::over_runs(series))
                })
                .collect();
            let x_max = bands
                .iter()
                .map(|b| b.2.mean.len())
                .max()
                .unwrap_or(1)
                .max(2) as f64;
            let mut low = bands.iter().flat_map(|b| b.2.low()).fold(optimum, f64::min);
            let mut high = bands
                .iter()
                .flat_map(|b| b.2.high())
                .fold(optimum, f64::max);
            if floor_at_zero {
                low = 0.0;
            }
            let pad = ((high - low) * 0.04).max(0.5);
            high += pad;
            if !floor_at_zero {
                low -= pad;
            }
            let grid = (grid_step(x_max, 8.0), grid_step(high - low, 6.0));
            let x_text = format!("episode 1..{}, grid every {}", num(x_max), num(grid.0));
            let y_text = format!(
                "{quantity} {:.2}..{:.2}, grid every {}",
                low,
                high,
                num(grid.1)
            );
            let mut plot = CurvePlot {
                curves: Vec::new(),
                with_bands: true,
                optimum: Some(optimum),
                x_max,
                y_range: (low, high),
                grid,
            };
            for (algo, n, band) in &bands {
                let file = format!("figures/{}__{}__{slug}.png", world.name, algo);
                plot.curves = vec![(algo, band)];
                draw_png(&out.join(&file), CURVE_SIZE, |root| {
                    draw_curves(root, &plot)
                })?;
                notes.push(FigureNote {
                    file,
                    shows: format!(
                        "{algo} on {}: {quantity} per episode, mean ± std over {}",
                        world.name,
                        seeds_text(*n)
                    ),
                    x: x_text.clone(),
                    y: y_text.clone(),
                });
            }
            let file = format!("figures/{}__all-planners__{slug}.png", world.name);
            plot.curves = bands.iter().map(|(a, _, b)| (*a, b)).collect();
            plot.with_bands = false;
            draw_png(&out.join(&file), CURVE_SIZE, |root| {
                draw_curves(root, &plot)
            })?;
            notes.push(FigureNote {
                file,
                shows: format!(
                    "every planner on {}: mean {quantity} per episode (colours below)",
                    world.name
                ),
                x: x_text,
                y: y_text,
            });
        }
        let px = (720 / world.cols.max(world.rows).max(1) as i32).clamp(6, 40);
        let margin = 10;
        let size = (
            (world.cols as i32 * px + 2 * margin) as u32,
            (world.rows as i32 * px + 2 * margin) as u32,
        );
        for (algo, runs) in &groups {
            let paths: Vec<&[Cell]> = runs
                .iter()
                .filter_map(|&i| results.runs[i].planner.as_ref())
                .map(|p| p.path.as_slice())
                .collect();
            let Some((modal, shared)) = modal_path(&paths) else {
                continue;
            };
            let others: Vec<&[Cell]> = paths.iter().copied().filter(|p| *p != modal).collect();
            let file = format!("figures/{}__{}__greedy-paths-on-map.png", world.name, algo);
            draw_png(&out.join(&file), size, |root| {
                draw_map(root, world, px, margin, modal, &others)
            })?;
            let moves = modal.len().saturating_sub(1);
            let reaches = modal.last() == Some(&world.goal);
            notes.push(FigureNote {
                file,
                shows: format!(
                    "{algo} on {}: thick path shared by {shared} of {} ({moves} moves, {})",
                    world.name,
                    seeds_text(paths.len()),
                    if reaches && moves == world.shortest_path {
                        "optimal"
                    } else if reaches {
                        "reaches the goal"
                    } else {
                        "does not reach the goal"
                    }
                ),
                x: format!(
                    "column 0..{} left to right, one square per cell",
                    world.cols - 1
                ),
                y: format!("row 0..{} bottom to top", world.rows - 1),
            });
        }
    }
    Ok(notes)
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

    #[test]
    fn the_modal_path_is_the_most_shared_then_the_earliest() {
        let a = [Cell::new(0, 0), Cell::new(0, 1)];
        let b = [Cell::new(0, 0), Cell::new(1, 0)];
        let (path, n) = modal_path(&[&a, &b, &b]).unwrap();
        assert_eq!((path, n), (&b[..], 2));
        let (path, n) = modal_path(&[&a, &b]).unwrap();
        assert_eq!((path, n), (&a[..], 1));
    }
}
