//! Rendering a laid-out figure on any plotters backend: the bundled font, the title and the
//! legend column every figure shares, and the PNG and SVG files written side by side from
//! the same drawing code (the SVG keeps its text as `<text>` elements).

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Context, Result, anyhow, ensure};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::layout::{
    Axis, Frame, LEGEND_FONT, LEGEND_MARK, LEGEND_ROW, LegendEntry, MARGIN, Mark, Rgb, TITLE_FONT,
    TITLE_HEIGHT,
};
use super::raster::Typeset;
use crate::atomic_write::write_atomically;

/// The font family every text of a figure is set in. The PNGs draw it from the DejaVu Sans
/// bytes bundled in the binary; the SVGs name it, with a generic fallback for viewers that
/// lack it.
pub const FONT: &str = "DejaVu Sans, sans-serif";

/// Registers the bundled font with plotters (once per process), which measures text with it
/// (the PNGs' text itself is set by [`Typeset`]). Plotters' own defaults name `sans-serif`, so
/// that family gets the same font.
fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let bytes = dejavu::sans::regular();
        [FONT, "sans-serif"]
            .iter()
            .all(|name| plotters::style::register_font(name, FontStyle::Normal, bytes).is_ok())
    });
    ensure!(ok, "the bundled DejaVu Sans font cannot be read");
    Ok(())
}

/// A figure that can draw its plot into the area its [`Frame`] leaves for it.
pub trait Figure {
    /// Size, title and legend.
    fn frame(&self) -> &Frame;
    /// Draws the plot (axes, data) into `area`, the canvas less title and legend.
    fn draw_plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// A plotters error as an `anyhow` one.
pub fn fail(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("{e}")
}

/// A palette colour as plotters' type.
pub fn colour(rgb: Rgb) -> RGBColor {
    RGBColor(rgb[0], rgb[1], rgb[2])
}

/// Text in the figures' font.
pub fn text_style(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

/// A linear axis whose ticks (and grid lines) are exactly an [`Axis`]'s, where plotters
/// would pick its own.
pub struct Ticked {
    linear: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ticked {
    /// The coordinate of `axis`.
    pub fn of(axis: &Axis) -> Ticked {
        Ticked {
            linear: (axis.min..axis.max).into(),
            ticks: axis.ticks.clone(),
        }
    }
}

impl Ranged for Ticked {
    // Tick labels come from `Axis::tick_label` through the mesh's label formatter.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        // Only the bold (labelled) grid lines: no light lines between the ticks.
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.linear.range()
    }
}

/// Draws the whole figure (white canvas, title, plot, legend) on `root`.
pub fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &impl Figure) -> Result<()> {
    register_font()?;
    let frame = figure.frame();
    root.fill(&WHITE).map_err(fail)?;
    let (title, body) = root.split_vertically(TITLE_HEIGHT);
    let centre = Pos::new(HPos::Center, VPos::Center);
    title
        .draw_text(
            &frame.title,
            &text_style(TITLE_FONT).pos(centre),
            ((frame.size.0 / 2) as i32, (TITLE_HEIGHT / 2) as i32),
        )
        .map_err(fail)?;
    let (plot, legend) = body.split_horizontally(frame.size.0 - frame.legend_width);
    figure.draw_plot(&plot)?;
    draw_legend(&legend, &frame.legend)
}

/// The legend column: one row per entry, from the top of the plot down.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> Result<()> {
    let left = Pos::new(HPos::Left, VPos::Center);
    let (x0, x1) = (0, LEGEND_MARK as i32);
    let mid = (x0 + x1) / 2;
    for (i, entry) in entries.iter().enumerate() {
        let y = (MARGIN + i as u32 * LEGEND_ROW + LEGEND_ROW / 2) as i32;
        let c = colour(entry.colour);
        let drawn = match entry.mark {
            Mark::Line => area.draw(&PathElement::new(vec![(x0, y), (x1, y)], c.stroke_width(3))),
            Mark::ThinLine => area.draw(&PathElement::new(
                vec![(x0, y), (x1, y)],
                c.mix(0.6).stroke_width(1),
            )),
            Mark::Dashed => area.draw(&DashedPathElement::new(
                vec![(x0, y), (x1, y)],
                8,
                5,
                c.stroke_width(2),
            )),
            Mark::Band => area.draw(&Rectangle::new(
                [(x0, y - 7), (x1, y + 7)],
                c.mix(0.25).filled(),
            )),
            Mark::Square => area
                .draw(&Rectangle::new(
                    [(mid - 8, y - 8), (mid + 8, y + 8)],
                    c.filled(),
                ))
                .and_then(|()| {
                    area.draw(&Rectangle::new(
                        [(mid - 8, y - 8), (mid + 8, y + 8)],
                        BLACK.stroke_width(1),
                    ))
                }),
            Mark::Disc => area.draw(&Circle::new((mid, y), 7, c.filled())),
        };
        drawn.map_err(fail)?;
        area.draw_text(
            &entry.label,
            &text_style(LEGEND_FONT).pos(left),
            (x1 + 10, y),
        )
        .map_err(fail)?;
    }
    Ok(())
}

/// The figure as SVG text.
pub fn svg(figure: &impl Figure) -> Result<String> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, figure.frame().size).into_drawing_area();
        draw(&root, figure)?;
        root.present().map_err(fail)?;
    }
    Ok(text)
}

/// Writes `png` and the SVG beside it (same name, `.svg`), each through a temporary file
/// and a rename; the PNG's temporary name ends in `.png` because the backend picks its
/// encoder by extension.
pub fn write_png_and_svg(png: &Path, figure: &impl Figure) -> Result<()> {
    // Created exclusively under a random name; the backend then writes the file it names.
    let (_, tmp) = crate::atomic_write::create_temporary_ending(png, ".tmp.png")
        .with_context(|| format!("cannot draw {}", png.display()))?;
    let result = (|| -> Result<()> {
        let bitmap = BitMapBackend::new(&tmp, figure.frame().size);
        let root = Typeset::new(bitmap)?.into_drawing_area();
        draw(&root, figure)?;
        root.present().map_err(fail)?;
        drop(root);
        std::fs::rename(&tmp, png)?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot draw {}", png.display()))?;
    let svg_path = png.with_extension("svg");
    // Its errors name the file.
    Ok(write_atomically(&svg_path, svg(figure)?.as_bytes())?)
}
