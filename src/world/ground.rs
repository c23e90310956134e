//! Grounds: what the rover drives on. A world may give a default `ground` and a list of
//! `terrain` zones, each a shape (the obstacles' Box, Circle or convex Polygon) with a ground;
//! where zones overlap, the later one wins. A world with neither keeps the rover's ideal
//! ground of before terrain existed (the physics' one traction coefficient, no rolling
//! resistance, no speed cap, perfect grip below the traction limit), bit for bit.
//!
//! Each ground is four numbers, [`GroundProps`]:
//! - `traction` mu: the peak tyre-ground friction coefficient; a wheel's ground force is at
//!   most mu N, with N = m g / 2 its share of the weight;
//! - `rolling_resistance` C_rr: a force C_rr N against each hub's rolling direction;
//! - `max_speed`, m/s: the fastest the rover's wheels turn on it (0: impassable, like water);
//! - `slip` k: the slip curve's constant. The force a wheel gets at slip ratio s is
//!   F = mu N (1 - exp(-s / k)): a firm ground (small k) grips at once, a soft one needs slip.
//!   k = 0 is the ideal ground's step: the full force at any slip.
//!
//! From these, the speed a ground lets the rover hold on a straight run at wheel speed v
//! (`top`, capped by `max_speed`) is v (1 - s*), where s* = -k ln(1 - C_rr / mu) is the slip
//! at which the wheels' force balances the rolling resistance; where C_rr >= mu the rover
//! stalls. The grid's cell costs and the physics use these same numbers
//! ([`GroundProps::speed`]).
//!
//! The built-in grounds (docs/world-format.md gives the table):
//! - traction: dry asphalt 0.65, gravel and dirt road 0.35, wet grassy field 0.20 (Noon,
//!   *Engineering Analysis of Vehicular Accidents*, 1994); mud 0.25 and loose sand 0.30 are
//!   this project's choice inside the 0.15-0.40 that traction tables give for mud;
//! - rolling resistance: new asphalt 0.01, loose worn gravel 0.04, medium hard soil 0.08,
//!   sand 0.1-0.2 (Carvill, *Mechanical Engineer's Data Handbook*, 1993); gravel 0.02
//!   (between rolled and loose), grass 0.06, mud 0.15, sand 0.15;
//! - speed caps and slip constants are the rover model's: what a small wheeled rover holds
//!   without bogging down, like the speed limits of a costmap's speed filter.

use serde::{Deserialize, Serialize};

/// A kind of ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Ground {
    /// Dry asphalt: full grip, no speed cap beyond the rover's.
    Asphalt,
    /// A gravel or dirt track.
    Gravel,
    /// A wet grassy field.
    Grass,
    /// Mud: slow, and the wheels slip.
    Mud,
    /// Loose sand: slow, and the wheels slip.
    Sand,
    /// Open water: impassable.
    Water,
    /// Any other ground: `Custom(traction, rolling_resistance, max_speed, slip)`; a
    /// `max_speed` of 0 makes it impassable.
    Custom(f32, f32, f32, f32),
}

/// The four numbers of a ground (see the module's docs for the model).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundProps {
    /// Peak friction coefficient mu.
    pub traction: f32,
    /// Rolling resistance coefficient C_rr.
    pub rolling_resistance: f32,
    /// Top wheel speed on this ground, m/s (0: impassable; infinite: the rover's own).
    pub max_speed: f32,
    /// Slip curve constant k (0: the full force at any slip).
    pub slip: f32,
}

impl Ground {
    /// Every built-in ground with its name, in the order of the docs' table.
    pub const BUILT_IN: [Ground; 6] = [
        Ground::Asphalt,
        Ground::Gravel,
        Ground::Grass,
        Ground::Mud,
        Ground::Sand,
        Ground::Water,
    ];

    /// The ground's numbers.
    pub fn props(self) -> GroundProps {
        let (traction, rolling_resistance, max_speed, slip) = match self {
            Ground::Asphalt => (0.65, 0.01, f32::INFINITY, 0.05),
            Ground::Gravel => (0.35, 0.02, 0.9, 0.08),
            Ground::Grass => (0.20, 0.06, 0.8, 0.10),
            Ground::Mud => (0.25, 0.15, 0.35, 0.20),
            Ground::Sand => (0.30, 0.15, 0.45, 0.20),
            Ground::Water => (0.10, 0.0, 0.0, 0.0),
            Ground::Custom(traction, rolling_resistance, max_speed, slip) => {
                (traction, rolling_resistance, max_speed, slip)
            }
        };
        GroundProps {
            traction,
            rolling_resistance,
            max_speed,
            slip,
        }
    }

    /// One lower-case word for maps and reports (`custom` for every custom ground).
    pub fn name(self) -> &'static str {
        match self {
            Ground::Asphalt => "asphalt",
            Ground::Gravel => "gravel",
            Ground::Grass => "grass",
            Ground::Mud => "mud",
            Ground::Sand => "sand",
            Ground::Water => "water",
            Ground::Custom(..) => "custom",
        }
    }

    /// The letter that marks this ground in the grid's ASCII map.
    pub fn letter(self) -> char {
        match self {
            Ground::Asphalt => 'a',
            Ground::Gravel => 'g',
            Ground::Grass => ',',
            Ground::Mud => 'm',
            Ground::Sand => 's',
            Ground::Water => '~',
            Ground::Custom(..) => 'c',
        }
    }
}

impl GroundProps {
    /// The ideal ground of a world without terrain: `traction`, and nothing else.
    pub fn ideal(traction: f32) -> GroundProps {
        GroundProps {
            traction,
            rolling_resistance: 0.0,
            max_speed: f32::INFINITY,
            slip: 0.0,
        }
    }

    /// Whether the rover cannot drive on it (a speed cap of 0).
    pub fn is_impassable(&self) -> bool {
        self.max_speed <= 0.0
    }

    /// The slip ratio at which the wheels' force balances the rolling resistance,
    /// s* = -k ln(1 - C_rr / mu); `None` where the rolling resistance is at least the traction
    /// (the rover stalls).
    pub fn cruise_slip(&self) -> Option<f32> {
        let ratio = self.rolling_resistance / self.traction;
        (ratio < 1.0).then(|| -self.slip * (1.0 - ratio).ln())
    }

    /// The speed this ground lets the rover hold on a straight run when its wheels turn at
    /// most at `top` m/s: `min(top, max_speed) (1 - s*)`, 0 where it is impassable or stalls.
    pub fn speed(&self, top: f32) -> f32 {
        match self.cruise_slip() {
            Some(s) if !self.is_impassable() => top.min(self.max_speed) * (1.0 - s).max(0.0),
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cruise_speed_follows_the_slip_balance() {
        // Mud: s* = -0.2 ln(1 - 0.15 / 0.25) = -0.2 ln 0.4 = 0.18326.
        let mud = Ground::Mud.props();
        let s = mud.cruise_slip().unwrap();
        assert!((s - 0.183_258).abs() < 1e-5, "{s}");
        assert!((mud.speed(1.0) - 0.35 * (1.0 - 0.183_258)).abs() < 1e-5);
        // The ideal ground holds the rover's own speed; water holds none.
        assert_eq!(GroundProps::ideal(0.8).speed(1.5), 1.5);
        assert_eq!(Ground::Water.props().speed(1.5), 0.0);
        // Rolling resistance above the traction stalls the rover.
        assert_eq!(Ground::Custom(0.1, 0.2, 1.0, 0.1).props().speed(1.0), 0.0);
    }
}
