//! The RON schema of a world (docs/world-format.md): metres and radians, origin lower-left, x right, y up.
//! Unknown fields are rejected; rover fields and `start_heading` have defaults.

use serde::{Deserialize, Serialize};

use super::ground::Ground;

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
    /// Moving obstacles (kinematic bodies in the physics world; the grid ignores them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub movers: Vec<Mover>,
    /// The ground wherever no zone lies (none: the rover's ideal ground; see [`Ground`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<Ground>,
    /// Zones of ground; where they overlap, the later one wins.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub terrain: Vec<Zone>,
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
    /// The 2D lidar on the rover's axle centre.
    pub lidar: LidarSpec,
}

/// A planar scanning lidar: `beams` rays spread evenly over `fov` around the heading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarSpec {
    /// Rays per scan.
    pub beams: u32,
    /// Field of view in radians, centred on the heading (2 pi: all around).
    pub fov: f32,
    /// Largest range in metres; a ray that hits nothing closer is a miss.
    pub range: f32,
    /// Scans per simulated second.
    pub rate_hz: f32,
    /// Standard deviation of the Gaussian range noise in metres.
    pub noise_std: f32,
}

impl Default for LidarSpec {
    fn default() -> Self {
        Self {
            beams: 90,
            fov: std::f32::consts::TAU,
            range: 6.0,
            rate_hz: 10.0,
            noise_std: 0.02,
        }
    }
}

/// A moving obstacle: its footprint, where it starts and how it moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mover {
    /// The footprint.
    pub shape: MoverShape,
    /// Where it starts, m: required for `Bounce` and `Wander`; a `Patrol` starts on its path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<(f32, f32)>,
    /// How it moves.
    pub behaviour: Behaviour,
}

/// A mover's footprint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MoverShape {
    /// A disc.
    Circle {
        /// Radius, m.
        radius: f32,
    },
    /// A rectangle whose x axis faces the direction of motion.
    Box {
        /// Half length (along the motion) and half width, m.
        half_extents: (f32, f32),
    },
}

/// How a mover moves. Speeds in m/s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Behaviour {
    /// Along the polyline through `points` at `speed`, back and forth or round.
    Patrol {
        /// At least two points, m.
        points: Vec<(f32, f32)>,
        /// Speed along the path, m/s.
        speed: f32,
        /// What happens at the last point.
        #[serde(default)]
        cycle: Cycle,
    },
    /// Straight lines at a constant velocity, reflected by walls and static obstacles.
    Bounce {
        /// Initial velocity, m/s.
        velocity: (f32, f32),
    },
    /// A new random heading every `turn_every` seconds at `speed`, reflected like `Bounce`.
    Wander {
        /// Speed, m/s.
        speed: f32,
        /// Seconds between heading changes.
        turn_every: f32,
    },
}

/// How a patrol goes on at the end of its path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Cycle {
    /// Turn back along the path.
    #[default]
    PingPong,
    /// Go on from the last point straight to the first.
    Loop,
}

impl Mover {
    /// One line saying what the mover is and does.
    pub fn describe(&self) -> String {
        let shape = match self.shape {
            MoverShape::Circle { radius } => format!("circle r {radius} m"),
            MoverShape::Box { half_extents } => {
                format!("box {} x {} m", 2.0 * half_extents.0, 2.0 * half_extents.1)
            }
        };
        let what = match &self.behaviour {
            Behaviour::Patrol {
                points,
                speed,
                cycle,
            } => format!(
                "patrols {} points at {speed} m/s ({})",
                points.len(),
                match cycle {
                    Cycle::PingPong => "back and forth",
                    Cycle::Loop => "round",
                }
            ),
            Behaviour::Bounce { velocity } => format!(
                "bounces at {:.2} m/s from ({}, {})",
                velocity.0.hypot(velocity.1),
                self.start.unwrap_or_default().0,
                self.start.unwrap_or_default().1
            ),
            Behaviour::Wander { speed, turn_every } => format!(
                "wanders at {speed} m/s, turning every {turn_every} s, from ({}, {})",
                self.start.unwrap_or_default().0,
                self.start.unwrap_or_default().1
            ),
        };
        format!("{shape}, {what}")
    }

    /// The mover's speed, m/s.
    pub fn speed(&self) -> f32 {
        match &self.behaviour {
            Behaviour::Patrol { speed, .. } | Behaviour::Wander { speed, .. } => *speed,
            Behaviour::Bounce { velocity } => velocity.0.hypot(velocity.1),
        }
    }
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
            lidar: LidarSpec::default(),
        }
    }
}

/// A zone of ground: a shape and what it is made of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    /// Its outline (a Box, Circle or convex Polygon, as an obstacle's).
    pub shape: Obstacle,
    /// Its ground.
    pub ground: Ground,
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

#[cfg(test)]
impl World {
    /// Open ground of `cols` x `rows` cells of 1 m with no obstacle or mover and the default
    /// rover facing east from `start` toward `goal`: the unit tests' field.
    pub(crate) fn open_field(
        (cols, rows): (usize, usize),
        start: (f32, f32),
        goal: (f32, f32),
    ) -> World {
        World {
            name: "field".into(),
            size: (cols as f32, rows as f32),
            grid: GridSize { cols, rows },
            start,
            goal,
            start_heading: 0.0,
            rover: RoverSpec::default(),
            obstacles: vec![],
            movers: vec![],
            ground: None,
            terrain: vec![],
        }
    }
}
