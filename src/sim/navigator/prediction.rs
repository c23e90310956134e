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

#[cfg(test)]
mod tests {
    use rapier2d::prelude::Vector;

    use super::*;
    use crate::sim::lidar::Lidar;
    use crate::world::LidarSpec;

    /// Open ground of 20 x 5 cells of 1 m.
    fn open() -> OccupancyGrid {
        OccupancyGrid::from_blocked(20, 5, 1.0, vec![false; 100])
    }

    /// A picture and a prediction for a rover grown by 0.3 m whose moves take 1 s.
    fn parts(config: NavigatorConfig) -> (Picture, Prediction) {
        let lidar = Lidar::new(LidarSpec::default(), 0);
        (
            Picture::new(config, 100, &lidar, 0.3, 1.0),
            Prediction::new(config, 100, 0.3, 1.0),
        )
    }

    fn short() -> NavigatorConfig {
        NavigatorConfig {
            horizon_steps: 8,
            marked_steps: 3,
            ..NavigatorConfig::default()
        }
    }

    #[test]
    fn marked_cells_are_occupied_for_marked_steps_and_not_after() {
        let grid = open();
        let (mut picture, mut prediction) = parts(short());
        // One scan: a return, no track with a velocity yet.
        picture.scanned(&grid, &[Vector::new(5.5, 2.5)], 0.0);
        prediction.predict(&grid, &picture, 0.0, 0.0);
        let (cell, next) = (grid.index(Cell::new(5, 2)), grid.index(Cell::new(6, 2)));
        let occupancy = prediction.occupancy();
        for step in 0..=8 {
            assert_eq!(occupancy.at(step, cell), (1..=3).contains(&step), "{step}");
            assert!(!occupancy.at(step, next), "{step}");
        }
        // Forgotten after memory_s.
        prediction.predict(&grid, &picture, 1.5, 0.0);
        assert!(!prediction.occupancy().at(1, cell));
    }

    #[test]
    fn a_path_conflicts_when_it_is_in_an_occupied_cell_at_its_step() {
        let grid = open();
        let (mut picture, mut prediction) = parts(short());
        picture.scanned(&grid, &[Vector::new(5.5, 2.5)], 0.0);
        prediction.predict(&grid, &picture, 0.0, 0.0);
        let path = |cols: &[u16]| cols.iter().map(|&c| Cell::new(c, 2)).collect::<Vec<_>>();
        // In (5, 2) at step 2, and at step 1.
        assert!(prediction.conflicts(&grid, &path(&[3, 4, 5, 6])));
        assert!(prediction.conflicts(&grid, &path(&[4, 5])));
        // There at step 4, once it is free; never there; ending next to it (and staying).
        assert!(!prediction.conflicts(&grid, &path(&[3, 3, 3, 4, 5, 6])));
        assert!(!prediction.conflicts(&grid, &path(&[6, 7, 8])));
        assert!(!prediction.conflicts(&grid, &path(&[3, 4])));
    }

    /// The prediction at 0.5 s of a track east at 1 m/s along row 2, in column 9 then; no
    /// marked cells, a footprint of 0.2 + 0.3 m, windows of half a step either side.
    fn eastward(both_ways: bool, closer_at: f64) -> Prediction {
        let grid = open();
        let config = NavigatorConfig {
            horizon_steps: 8,
            marked_steps: 0,
            time_slack_steps: 0.5,
            track_margin: 0.0,
            predict_both_ways: both_ways,
            ..NavigatorConfig::default()
        };
        let (mut picture, mut prediction) = parts(config);
        picture.scanned(&grid, &[Vector::new(9.0, 2.5)], 0.0);
        picture.scanned(&grid, &[Vector::new(9.5, 2.5)], 0.5);
        prediction.predict(&grid, &picture, 0.5, closer_at);
        prediction
    }

    #[test]
    fn a_track_occupies_the_cells_ahead_step_by_step_and_behind_only_both_ways() {
        let grid = open();
        let at = |o: &Occupancy, step: usize, col: u16| o.at(step, grid.index(Cell::new(col, 2)));
        let ahead = eastward(false, 0.5);
        let o = ahead.occupancy();
        for k in 1..=8u16 {
            let step = usize::from(k);
            // At step k it is k m on: column 9 + k, not the columns either side of that.
            assert!(at(o, step, 9 + k), "step {k}");
            assert!(!at(o, step, 7 + k) && !at(o, step, 11 + k), "step {k}");
            // Nothing behind it, and nothing in the rows beside its run.
            for col in 0..=8 {
                assert!(!at(o, step, col), "step {k}, column {col}");
            }
            assert!(!o.at(step, grid.index(Cell::new(9 + k, 1))), "step {k}");
        }
        // Both ways: also column 9 - k at step k, forbidden while the rover keeps coming
        // closer to the goal...
        let both = eastward(true, 0.5);
        for k in 1..=8u16 {
            let step = usize::from(k);
            assert!(at(both.occupancy(), step, 9 + k), "step {k}");
            assert!(at(both.occupancy(), step, 9 - k), "step {k}");
            assert!(!at(both.back(), step, 9 - k), "step {k}");
        }
        // ... and only a cost once it has come no closer for patience_s (20 s).
        let patient = eastward(true, 0.5 - 21.0);
        for k in 1..=8u16 {
            let step = usize::from(k);
            assert!(at(patient.occupancy(), step, 9 + k), "step {k}");
            assert!(!at(patient.occupancy(), step, 9 - k), "step {k}");
            assert!(at(patient.back(), step, 9 - k), "step {k}");
        }
    }
}
