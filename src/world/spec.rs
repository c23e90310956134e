//! The RON schema of a world (docs/world-format.md): metres and radians, origin lower-left, x right, y up.
//! Unknown fields are rejected; rover fields and `start_heading` have defaults.

use serde::{Deserialize, Serialize};

/// A whole world: arena, planner grid, start, goal, rover and obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Short name, used in run directories and reports.
    pub name: String,
    /// Arena width and height in metres.
    pub size: (f32, f32),
    /// Planner grid; a cell is `size / grid`.
    pub grid: GridSize,
    /// Rover start point in metres; its cell is the start cell.
    pub start: (f32, f32),
    /// Goal point in metres; its cell is the goal cell.
    pub goal: (f32, f32),
    /// Initial heading in radians (0 = +x).
    #[serde(default)]
    pub start_heading: f32,
    /// The differential-drive rover.
    #[serde(default)]
    pub rover: RoverSpec,
    /// Static obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
}

/// Whether `name` can be one plain path component (a run folder, a log file): not empty, not
/// `.` or `..`, no `/`, `\\` or control character. World names must be; so must planner names
/// in run folders.
pub fn is_plain_name(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\'])
        && !name.chars().any(char::is_control)
}

/// Planner grid dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSize {
    /// Cells along x.
    pub cols: usize,
    /// Cells along y.
    pub rows: usize,
}

/// The rover's body and drive limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoverSpec {
    /// Body radius in metres (the footprint is a disc).
    pub radius: f32,
    /// Clearance in metres left to the controller when obstacles are grown for the grid.
    pub margin: f32,
    /// Distance between the two wheels in metres.
    pub wheel_base: f32,
    /// Mass in kilograms.
    pub mass: f32,
    /// Wheel rim speed limit in m/s.
    pub max_wheel_speed: f32,
    /// Wheel rim acceleration limit in m/s^2.
    pub max_wheel_accel: f32,
}

impl Default for RoverSpec {
    fn default() -> Self {
        Self {
            radius: 0.3,
            margin: 0.1,
            wheel_base: 0.5,
            mass: 20.0,
            max_wheel_speed: 1.5,
            max_wheel_accel: 3.0,
        }
    }
}

/// A static obstacle. Angles in radians, counter-clockwise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Obstacle {
    /// A rectangle (wall, shed), optionally rotated about its centre.
    Box {
        /// Centre in metres.
        center: (f32, f32),
        /// Half width and half height in metres.
        half_extents: (f32, f32),
        /// Rotation in radians.
        #[serde(default)]
        angle: f32,
    },
    /// A disc (tree).
    Circle {
        /// Centre in metres.
        center: (f32, f32),
        /// Radius in metres.
        radius: f32,
    },
    /// A convex polygon (rock), vertices in either winding.
    Polygon {
        /// Vertices in metres.
        points: Vec<(f32, f32)>,
    },
}
