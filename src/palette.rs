//! Each planner's colour, looked up by planner name, as plain sRGB bytes: the one palette of
//! the `eval` figures and the Rerun logs, so a planner has the same colour everywhere.
//!
//! The colours are the Tableau 10 set, which reads on white paper and on the viewer's dark
//! background alike; `iddqn`, the paper's method, is the red one.

/// A colour: its sRGB bytes and a name in words (for legends written as text).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Swatch {
    /// A plain name such as `blue`.
    pub name: &'static str,
    /// Red, green and blue, 0..=255.
    pub rgb: [u8; 3],
}

impl Swatch {
    /// `#rrggbb`.
    ///
    /// ```
    /// assert_eq!(rover_sim::palette::planner("iddqn").hex(), "#d62728");
    /// ```
    pub fn hex(self) -> String {
        let [r, g, b] = self.rgb;
        format!("#{r:02x}{g:02x}{b:02x}")
    }
}

const fn swatch(name: &'static str, rgb: [u8; 3]) -> Swatch {
    Swatch { name, rgb }
}

/// The eight planners (by the names `--algo` takes) and their colours, in the order of
/// `rover_sim::rl::Algo::ALL`.
pub const PLANNERS: [(&str, Swatch); 8] = [
    ("dqn", swatch("blue", [0x1f, 0x77, 0xb4])),
    ("ddqn", swatch("orange", [0xff, 0x7f, 0x0e])),
    ("tls-dqn", swatch("green", [0x2c, 0xa0, 0x2c])),
    ("ms-ddqn", swatch("purple", [0x94, 0x67, 0xbd])),
    ("ecms-ddqn", swatch("brown", [0x8c, 0x56, 0x4b])),
    ("iddqn-a", swatch("pink", [0xe3, 0x77, 0xc2])),
    ("iddqn-b", swatch("cyan", [0x17, 0xbe, 0xcf])),
    ("iddqn", swatch("red", [0xd6, 0x27, 0x28])),
];

/// The A* path and the optimum it sets (A* moves, the A* path's return).
pub const OPTIMUM: Swatch = swatch("grey", [0x7f, 0x7f, 0x7f]);

/// A planner whose name is not in [`PLANNERS`].
pub const FALLBACK: Swatch = swatch("olive", [0xbc, 0xbd, 0x22]);

/// The colour of a planner by name ([`FALLBACK`] for an unknown name).
///
/// ```
/// use rover_sim::palette::{self, FALLBACK};
/// assert_eq!(palette::planner("ddqn").name, "orange");
/// assert_eq!(palette::planner("sarsa"), FALLBACK);
/// ```
pub fn planner(name: &str) -> Swatch {
    PLANNERS
        .iter()
        .find(|(planner, _)| *planner == name)
        .map_or(FALLBACK, |(_, swatch)| *swatch)
}

/// The sRGB bytes of a planner's colour by name; short for `planner(name).rgb`.
pub fn planner_rgb(name: &str) -> [u8; 3] {
    planner(name).rgb
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::Algo;

    #[test]
    fn every_planner_has_its_own_colour() {
        let names: Vec<&str> = PLANNERS.iter().map(|(name, _)| *name).collect();
        assert_eq!(names, Algo::ALL.map(Algo::name));
        let mut all: Vec<[u8; 3]> = PLANNERS.iter().map(|(_, s)| s.rgb).collect();
        all.extend([OPTIMUM.rgb, FALLBACK.rgb]);
        let count = all.len();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), count, "two entries share a colour");
    }
}
