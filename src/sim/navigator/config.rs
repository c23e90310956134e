//! The closed loop's settings (`NavigatorConfig`), with the reasons for their defaults and
//! their ranges, and the most scans a track's velocity is measured over.

use serde::{Deserialize, Serialize};

use crate::error::SettingError;

/// The most scans a track's velocity is measured over (`velocity_scans`).
pub(super) const VELOCITY_BASELINE: usize = 8;

/// The closed loop's settings, with the reasons for their defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavigatorConfig {
    /// Seconds a dynamic return keeps its cells marked. One second is ten scans at the
    /// default rate: a mover at 0.8 m/s has left a 1 m cell by then.
    pub memory_s: f32,
    /// Marked cells count as occupied for this many steps of the plan (their object's motion
    /// unknown); a track's cells are predicted instead. Default 3, with `stop_distance` 0.7:
    /// on the tuning seeds 1001-1100 and 2001-2100 of the four bundled dynamic worlds, 792 of
    /// 800 drives succeeded against 786 with 2 and 0.5 (docs/results/navigator-tuning/).
    pub marked_steps: usize,
    /// A return is dynamic when it is this much shorter than the static map predicts, m; three
    /// noise standard deviations are added to it.
    pub dynamic_tolerance: f32,
    /// Dynamic returns of neighbouring beams closer than this are one object, m.
    pub cluster_gap: f32,
    /// Steps of the plan over which tracks are predicted (one step is one move). Eight moves
    /// of 1 m cells is 8-10 s: what a 6 m lidar sees of a mover at 0.8 m/s.
    pub horizon_steps: usize,
    /// A move takes the cell's length over the controller's cruise speed, times this (turns
    /// and braking).
    pub move_time_factor: f32,
    /// A tracked object occupies a cell at step k when its predicted footprint touches the
    /// cell at any time within this many steps of k (slack for timing errors both ways).
    pub time_slack_steps: f32,
    /// The plan is also repaired this often, s, so it returns to the shortest way once the
    /// movers have gone.
    pub replan_every_s: f32,
    /// Stop while a dynamic return lies ahead this close to the rover's edge, m (default 0.7,
    /// chosen with `marked_steps`).
    pub stop_distance: f32,
    /// Slow down while a dynamic return lies ahead this close to the rover's edge, m.
    pub slow_distance: f32,
    /// Fraction of the commanded speed while slowing.
    pub slow_factor: f32,
    /// "Ahead" is within this angle of the direction to the next waypoint, rad.
    pub ahead_half_angle: f32,
    /// The rate the rover turns in place at, for the plan's timing, rad/s (the waypoint
    /// controller's `max_turn_rate`).
    pub turn_rate: f32,
    /// A track's velocity is its displacement over this many scans (at most 8): one scan's
    /// centre jitters by centimetres as the visible face changes.
    pub velocity_scans: usize,
    /// Added to a track's spread for its footprint, m (its returns lie on its near face).
    pub track_margin: f32,
    /// Predict a track back the way it came as well as ahead (a patrol turns round at its
    /// ends), so the rover never trails a mover down a lane.
    pub predict_both_ways: bool,
    /// With `predict_both_ways`, once the rover has come no closer to the goal for
    /// `patience_s`, the run back the way a track came is a cost of this many moves per step
    /// in its cells rather than forbidden, until it comes closer (0: always forbidden).
    pub back_run_cost: u32,
    /// Seconds without coming closer to the goal (in static moves) before `back_run_cost`
    /// applies.
    pub patience_s: f32,
    /// On a world with terrain the repairs count the steps each cell's ground allows, as the
    /// static plan counts its seconds (false: every move one step, whatever the ground). On
    /// four meadow worlds with one mover each, 10 seeds, both reached the goal 40 of 40 times,
    /// in 72 s on average weighing the ground and 96 s without
    /// (docs/results/terrain/movers.md).
    pub weigh_ground: bool,
    /// Getting out of the way is not held up by the guard.
    pub escape_ignores_guard: bool,
    /// When the guard stops the rover getting out of the way, another way out that keeps out
    /// of the cell it was heading into is looked for at each scan.
    pub reroute_stopped_escape: bool,
    /// The way out of the way keeps out of each cell while it is predicted occupied (one move
    /// per step), not only out of what is predicted there next step.
    pub escape_in_time: bool,
    /// A periodic repair replaces a plan that still works only when it is at least this many
    /// steps shorter.
    pub switch_margin_steps: usize,
    /// Extra cost, in moves, of a step in a cell where a dynamic return has been seen during
    /// the drive: of two ways, the one that spends fewer steps where movers go is taken.
    pub traffic_cost: u32,
    /// When no repair exists, a cell counts as out of the way when no track's straight run
    /// passes within this distance of its centre within `horizon_steps`, m.
    pub threat_distance: f32,
}

impl Default for NavigatorConfig {
    fn default() -> Self {
        Self {
            memory_s: 1.0,
            marked_steps: 3,
            dynamic_tolerance: 0.15,
            cluster_gap: 0.6,
            horizon_steps: 16,
            move_time_factor: 1.2,
            time_slack_steps: 1.5,
            replan_every_s: 2.0,
            stop_distance: 0.7,
            slow_distance: 1.5,
            slow_factor: 0.5,
            ahead_half_angle: 0.8,
            turn_rate: 2.0,
            velocity_scans: 8,
            track_margin: 0.5,
            predict_both_ways: true,
            back_run_cost: 8,
            patience_s: 20.0,
            weigh_ground: true,
            escape_ignores_guard: false,
            reroute_stopped_escape: true,
            escape_in_time: true,
            switch_margin_steps: 2,
            threat_distance: 1.5,
            traffic_cost: 4,
        }
    }
}

impl NavigatorConfig {
    /// Every setting in its range, or which one is not.
    pub fn validate(&self) -> Result<(), SettingError> {
        // Each bound keeps the work of a drive bounded: a turn rate near zero makes every
        // move's predicted duration, and with it the space-time search, unbounded.
        let ranges = [
            ("move_time_factor", self.move_time_factor, 0.1, 10.0),
            ("replan_every_s", self.replan_every_s, 0.05, 3600.0),
            ("turn_rate", self.turn_rate, 0.1, 50.0),
            ("cluster_gap", self.cluster_gap, 0.01, 10.0),
            ("memory_s", self.memory_s, 0.0, 60.0),
            ("dynamic_tolerance", self.dynamic_tolerance, 0.0, 10.0),
            ("time_slack_steps", self.time_slack_steps, 0.0, 8.0),
            ("stop_distance", self.stop_distance, 0.0, 20.0),
            ("slow_distance", self.slow_distance, 0.0, 20.0),
            ("track_margin", self.track_margin, 0.0, 10.0),
            ("threat_distance", self.threat_distance, 0.0, 20.0),
            ("patience_s", self.patience_s, 0.0, 3600.0),
        ];
        for (name, v, min, max) in ranges {
            if !(v.is_finite() && (min..=max).contains(&v)) {
                let allowed = format!("between {min} and {max}");
                return Err(SettingError::out_of_range(name, allowed, v));
            }
        }
        if !(0.0..=1.0).contains(&self.slow_factor) {
            return Err(SettingError::out_of_range(
                "slow_factor",
                "in [0, 1]",
                self.slow_factor,
            ));
        }
        if !(0.0..=std::f32::consts::PI).contains(&self.ahead_half_angle) {
            return Err(SettingError::out_of_range(
                "ahead_half_angle",
                "in [0, pi]",
                self.ahead_half_angle,
            ));
        }
        for (name, v) in [
            ("traffic_cost", self.traffic_cost),
            ("back_run_cost", self.back_run_cost),
        ] {
            if v > 64 {
                return Err(SettingError::out_of_range(name, "at most 64", v));
            }
        }
        for (name, v, max) in [
            ("horizon_steps", self.horizon_steps, 64),
            ("marked_steps", self.marked_steps, 64),
            ("velocity_scans", self.velocity_scans, VELOCITY_BASELINE),
            ("switch_margin_steps", self.switch_margin_steps, 64),
        ] {
            if v > max {
                return Err(SettingError::out_of_range(
                    name,
                    format!("at most {max}"),
                    v,
                ));
            }
        }
        if self.velocity_scans == 0 {
            return Err(SettingError::out_of_range(
                "velocity_scans",
                "at least 1",
                0,
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn invalid(config: NavigatorConfig) -> String {
        config.validate().expect_err("out of range").to_string()
    }

    #[test]
    fn the_defaults_are_valid_and_each_bound_is_said() {
        let d = NavigatorConfig::default();
        assert_eq!(d.validate(), Ok(()));
        let config = |f: fn(&mut NavigatorConfig)| {
            let mut c = d;
            f(&mut c);
            c
        };
        assert_eq!(
            invalid(config(|c| c.turn_rate = 0.05)),
            "turn_rate must be between 0.1 and 50, got 0.05"
        );
        assert!(invalid(config(|c| c.memory_s = f32::NAN)).starts_with("memory_s"));
        assert_eq!(
            invalid(config(|c| c.slow_factor = 1.5)),
            "slow_factor must be in [0, 1], got 1.5"
        );
        assert!(invalid(config(|c| c.ahead_half_angle = 3.2)).starts_with("ahead_half_angle"));
        assert_eq!(
            invalid(config(|c| c.traffic_cost = 65)),
            "traffic_cost must be at most 64, got 65"
        );
        assert_eq!(
            invalid(config(|c| c.velocity_scans = VELOCITY_BASELINE + 1)),
            "velocity_scans must be at most 8, got 9"
        );
        assert_eq!(
            invalid(config(|c| c.velocity_scans = 0)),
            "velocity_scans must be at least 1, got 0"
        );
        // The ends of a range are in it.
        assert_eq!(config(|c| c.turn_rate = 0.1).validate(), Ok(()));
        assert_eq!(config(|c| c.velocity_scans = 8).validate(), Ok(()));
    }

    #[test]
    fn a_setting_left_out_takes_its_default_and_an_unknown_one_is_refused() {
        let config: NavigatorConfig = serde_json::from_str(r#"{"memory_s": 2.5}"#).unwrap();
        assert_eq!(
            config,
            NavigatorConfig {
                memory_s: 2.5,
                ..NavigatorConfig::default()
            }
        );
        let unknown = serde_json::from_str::<NavigatorConfig>(r#"{"memory": 2.5}"#);
        assert!(unknown.unwrap_err().to_string().contains("unknown field"));
    }
}
