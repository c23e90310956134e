//! Drawing the per-episode figures (steps, paper return): the axes with their ticks and
//! labels, the ± std bands, the mean curves and the dashed optimum of a [`CurveFigure`].

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::layout::{
    AXIS_FONT, CurveFigure, GRID_LINE, MARGIN, TICK_FONT, X_LABEL_AREA, Y_LABEL_AREA, ZERO_LINE,
};
use super::render::{Figure, Ticked, colour, fail, text_style};

impl Figure for CurveFigure {
    fn frame(&self) -> &super::layout::Frame {
        &self.frame
    }

    fn draw_plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let (x, y) = (&self.x, &self.y);
        let mut chart = ChartBuilder::on(area)
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(Ticked::of(x), Ticked::of(y))
            .map_err(fail)?;
        let x_tick = |v: &f64| x.tick_label(*v);
        let y_tick = |v: &f64| y.tick_label(*v);
        chart
            .configure_mesh()
            .x_desc(x.label.as_str())
            .y_desc(y.label.as_str())
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .label_style(text_style(TICK_FONT))
            .axis_desc_style(text_style(AXIS_FONT))
            .bold_line_style(colour(GRID_LINE))
            .axis_style(BLACK)
            .draw()
            .map_err(fail)?;
        if self.zero_line {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x.min, 0.0), (x.max, 0.0)],
                    colour(ZERO_LINE).stroke_width(1),
                )))
                .map_err(fail)?;
        }
        for series in &self.series {
            if series.band.len() > 1 {
                let mut outline: Vec<(f64, f64)> =
                    series.band.iter().map(|(e, _, high)| (*e, *high)).collect();
                outline.extend(series.band.iter().rev().map(|(e, low, _)| (*e, *low)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        outline,
                        colour(series.colour).mix(0.25).filled(),
                    )))
                    .map_err(fail)?;
            }
        }
        for series in &self.series {
            chart
                .draw_series(LineSeries::new(
                    series.mean.iter().copied(),
                    colour(series.colour).stroke_width(2),
                ))
                .map_err(fail)?;
        }
        // The optimum over the curves, which often run along it.
        if let Some((level, rgb)) = self.optimum {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x.min, level), (x.max, level)],
                    10,
                    6,
                    colour(rgb).stroke_width(2),
                ))
                .map_err(fail)?;
        }
        // Close the frame: the mesh draws only the left and bottom axes.
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x.min, y.max), (x.max, y.max), (x.max, y.min)],
                BLACK.stroke_width(1),
            )))
            .map_err(fail)?;
        Ok(())
    }
}
