//! What is predicted over the horizon (`Prediction`): which cells are occupied at each step
//! of the plan, rebuilt from the picture at each scan (the marked cells for `marked_steps`,
//! each track's footprint along its straight run), the tracks' runs back the way they came
//! when those are a cost rather than forbidden, and whether a cell path meets an occupied
//! cell.

use super::config::NavigatorConfig;
use super::tracking::{Picture, for_cells_near};
use crate::grid::{Cell, OccupancyGrid};
use crate::sim::spacetime::Occupancy;

/// The cells predicted occupied over the horizon.
pub(super) struct Prediction {
    config: NavigatorConfig,
    /// The rover's radius and margin, m.
    grow: f32,
    /// Seconds per move of the plan.
    step_s: f32,
    occupancy: Occupancy,
    /// The tracks' runs back, when they are a cost (`back_run_cost`).
    back: Occupancy,
}

impl Prediction {
    /// Nothing predicted, on a grid of `cells` cells, for a rover whose radius and margin are
    /// `grow` (m) and whose moves take `step_s` (s).
    pub(super) fn new(config: NavigatorConfig, cells: usize, grow: f32, step_s: f32) -> Prediction {
        Prediction {
            config,
            grow,
            step_s,
            occupancy: Occupancy::new(cells, config.horizon_steps),
            back: Occupancy::new(cells, config.horizon_steps),
        }
    }

    /// The cells forbidden at each step.
    pub(super) fn occupancy(&self) -> &Occupancy {
        &self.occupancy
    }

    /// The cells of the tracks' runs back, when they are a cost.
    pub(super) fn back(&self) -> &Occupancy {
        &self.back
    }

    /// Rebuilds the occupancy over the horizon at `t` from `picture`: marked cells for
    /// `marked_steps`, and each track's footprint (its spread, at least a small mover's
    /// radius, grown by the rover's radius and margin) along its straight run both ways
    /// (ahead, and back the way it came, since a patrol turns round at its ends: the rover
    /// never trails a mover down a lane), over each step's window of `time_slack_steps` either
    /// side. The run back is a cost (`back`) instead when the rover has come no closer to the
    /// goal since `closer_at` for `patience_s`.
    pub(super) fn predict(
        &mut self,
        grid: &OccupancyGrid,
        picture: &Picture,
        t: f64,
        closer_at: f64,
    ) {
        let horizon = self.config.horizon_steps;
        self.occupancy.clear();
        self.back.clear();
        let soft_back =
            self.config.back_run_cost > 0 && t - closer_at > self.config.patience_s as f64;
        let memory = self.config.memory_s as f64;
        for (i, seen) in picture.seen().iter().enumerate() {
            if t - *seen <= memory {
                for step in 1..=self.config.marked_steps.min(horizon) {
                    self.occupancy.mark(step, i);
                }
            }
        }
        let (w, h) = grid.cell_size();
        let spacing = 0.25 * w.min(h);
        let slack = self.config.time_slack_steps * self.step_s;
        let signs: &[f32] = if self.config.predict_both_ways {
            &[1.0, -1.0]
        } else {
            &[1.0]
        };
        for track in picture.current(t).filter(|tr| tr.hits >= 2) {
            // The returns lie on the near face, so the object reaches a little further than
            // their spread; it occupies the cells whose centre the rover could not hold.
            let reach = track.spread.max(0.2) + self.config.track_margin + self.grow;
            let speed = track.velocity.length();
            // One pass along the run: each sample marks its cells at every step whose window
            // holds the sample's time.
            let end = horizon as f32 * self.step_s + slack;
            let samples = ((speed * end) / spacing).ceil() as usize + 1;
            for &sign in signs {
                let velocity = track.velocity * sign;
                for j in 0..=samples {
                    let tau = end * j as f32 / samples as f32;
                    let first = (((tau - slack) / self.step_s).ceil().max(1.0)) as usize;
                    let last = (((tau + slack) / self.step_s).floor() as usize).min(horizon);
                    if first > last {
                        continue;
                    }
                    let p = track.centre + velocity * tau;
                    let (occupancy, back) = (&mut self.occupancy, &mut self.back);
                    for_cells_near(grid, p, reach, |index| {
                        for step in first..=last {
                            if soft_back && sign < 0.0 {
                                back.mark(step, index);
                            } else {
                                occupancy.mark(step, index);
                            }
                        }
                    });
                }
            }
        }
    }

    /// Whether `cells` (the first the rover's, then one per step) meets an occupied cell.
    pub(super) fn conflicts(&self, grid: &OccupancyGrid, cells: &[Cell]) -> bool {
        let horizon = self.config.horizon_steps;
        (1..=horizon).any(|step| {
            let cell = cells[step.min(cells.len() - 1)];
            self.occupancy.at(step, grid.index(cell))
        })
    }
}
