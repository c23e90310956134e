//! Drawing the path-over-map figures: the cells of a [`MapFigure`] (row 0 at the bottom),
//! the goal, the other seeds' paths thin, the shared greedy path thick in the planner's
//! colour, the start, and column and row axes.

use anyhow::{Result, ensure};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::layout::{
    AXIS_FONT, BLOCKED_CELL, FREE_CELL, Frame, GOAL, MARGIN, MapFigure, START, TICK_FONT,
    X_LABEL_AREA, Y_LABEL_AREA,
};
use super::render::{Figure, Ticked, colour, fail, text_style};
use crate::grid::Cell;

fn centre(cell: Cell) -> (f64, f64) {
    (cell.col as f64, cell.row as f64)
}

impl Figure for MapFigure {
    fn frame(&self) -> &Frame {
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
        // The frame was sized so that every cell is a square of `cell_px`.
        let plot = chart.plotting_area().dim_in_pixel();
        ensure!(
            plot == self.frame.plot_size(),
            "map plot of {plot:?} pixels, laid out for {:?}",
            self.frame.plot_size()
        );
        let x_tick = |v: &f64| x.tick_label(*v);
        let y_tick = |v: &f64| y.tick_label(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x.label.as_str())
            .y_desc(y.label.as_str())
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .label_style(text_style(TICK_FONT))
            .axis_desc_style(text_style(AXIS_FONT))
            .axis_style(BLACK)
            .draw()
            .map_err(fail)?;
        // A one-pixel gap between cells, in cell units.
        let gap = 1.0 / self.cell_px.max(1) as f64;
        let square = |cell: Cell, inset: f64| {
            let (cx, cy) = centre(cell);
            let half = 0.5 - inset;
            [(cx - half, cy - half), (cx + half, cy + half)]
        };
        chart
            .draw_series(self.cells.iter().map(|&(cell, blocked)| {
                let fill = if blocked { BLOCKED_CELL } else { FREE_CELL };
                Rectangle::new(square(cell, gap), colour(fill).filled())
            }))
            .map_err(fail)?;
        let goal = square(self.goal, 1.0 / 6.0);
        chart
            .draw_series([
                Rectangle::new(goal, colour(GOAL).filled()),
                Rectangle::new(goal, BLACK.stroke_width(1)),
            ])
            .map_err(fail)?;
        let line = colour(self.colour);
        chart
            .draw_series(self.others.iter().map(|path| {
                PathElement::new(
                    path.iter().copied().map(centre).collect::<Vec<_>>(),
                    line.mix(0.6).stroke_width(1),
                )
            }))
            .map_err(fail)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                self.path.iter().copied().map(centre).collect::<Vec<_>>(),
                line.stroke_width((self.cell_px / 6).clamp(2, 5)),
            )))
            .map_err(fail)?;
        chart
            .draw_series(std::iter::once(Circle::new(
                centre(self.start),
                (self.cell_px as i32 / 3).max(3),
                colour(START).filled(),
            )))
            .map_err(fail)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![
                    (x.min, y.min),
                    (x.min, y.max),
                    (x.max, y.max),
                    (x.max, y.min),
                    (x.min, y.min),
                ],
                BLACK.stroke_width(1),
            )))
            .map_err(fail)?;
        Ok(())
    }
}
