//! Loading a world: read, parse RON, then validate numbers, grid sizes, polygons and where the
//! start and goal lie. What depends on the rasterised grid (start or goal in a blocked cell, an
//! unreachable goal) is checked where the grid is built, by `grid::Task::new`.

use std::path::{Path, PathBuf};

use rapier2d::parry::math::{Pose, Vector};
use rapier2d::parry::query::{self, ShapeCastOptions};
use rapier2d::parry::shape::{Ball, Shape};

use super::obstacle_index::ObstacleIndex;
use super::shape::{check_finite, check_positive};
use super::{Behaviour, Mover, World, bundled};
use crate::error::{MoverProblem, WorldError, WorldProblem};

/// The largest world file read (a world of the largest grid and many obstacles is far smaller).
pub const MAX_WORLD_FILE_BYTES: u64 = 16 << 20;
/// The most obstacles a world may have (rasterising is linear in cells x obstacles).
pub const MAX_OBSTACLES: usize = 10_000;
/// The most movers a world may have (each is a body stepped and measured every physics step).
pub const MAX_MOVERS: usize = 256;
/// The most points of a patrol path.
const MAX_PATROL_POINTS: usize = 1024;
/// The most lidar beams per scan.
const MAX_LIDAR_BEAMS: u32 = 4096;

impl World {
    /// Reads, parses and validates a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let fail = |problem| WorldError {
            path: path.to_path_buf(),
            problem,
        };
        let size = std::fs::metadata(path)
            .map_err(|e| fail(WorldProblem::Io(e)))?
            .len();
        if size > MAX_WORLD_FILE_BYTES {
            return Err(fail(WorldProblem::TooLarge {
                bytes: size,
                limit: MAX_WORLD_FILE_BYTES,
            }));
        }
        let bytes = crate::input_file::read_regular(path, MAX_WORLD_FILE_BYTES)
            .map_err(|e| fail(WorldProblem::Io(e)))?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| fail(WorldProblem::NotText(e.valid_up_to())))?;
        // Editors on Windows may start a UTF-8 file with a byte-order mark; it is not RON.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        World::from_ron(text, path)
    }

    /// A world from a path; or, when no such file exists and `name` is a bare file name
    /// (no folder part), the bundled world of that name. A path with a folder part that does
    /// not exist is an error, never silently a bundled world. (Generated worlds, `gen:KIND:S`,
    /// are resolved a layer up, by `generate::resolve_world`.)
    pub fn resolve(name: &str) -> Result<World, WorldError> {
        let path = Path::new(name);
        if path.exists() {
            return World::load(path);
        }
        let bare = path.components().count() == 1 && path.file_name().is_some();
        match bundled(name).filter(|_| bare) {
            Some(text) => World::from_ron(text, Path::new(&format!("<bundled>/{name}"))),
            None => Err(WorldError {
                path: path.to_path_buf(),
                problem: WorldProblem::NotFound {
                    bundled: super::BUNDLED
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", "),
                },
            }),
        }
    }

    /// Parses and validates RON text; `origin` names the source in errors.
    pub fn from_ron(text: &str, origin: &Path) -> Result<World, WorldError> {
        let fail = |problem| WorldError {
            path: PathBuf::from(origin),
            problem,
        };
        // `start: (x, y)` of a mover is an optional field written without `Some(...)`.
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let world: World = options.from_str(text).map_err(|e| {
            fail(WorldProblem::Syntax {
                line: e.position.line,
                col: e.position.col,
                message: e.code.to_string(),
            })
        })?;
        world.validate().map_err(fail)?;
        Ok(world)
    }

    /// Every check of the world format after parsing (docs/world-format.md), in the order a
    /// reader would fix them.
    pub fn validate(&self) -> Result<(), WorldProblem> {
        self.check_numbers()?;
        for axis in [("cols", self.grid.cols), ("rows", self.grid.rows)] {
            if !(2..=1024).contains(&axis.1) {
                return Err(WorldProblem::CellCount {
                    axis: axis.0,
                    count: axis.1 as u64,
                });
            }
        }
        if !super::is_plain_name(&self.name) {
            return Err(WorldProblem::BadName {
                name: self.name.escape_debug().to_string(),
            });
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(WorldProblem::TooManyObstacles {
                count: self.obstacles.len(),
                limit: MAX_OBSTACLES,
            });
        }
        for (index, obstacle) in self.obstacles.iter().enumerate() {
            obstacle
                .check_outline()
                .map_err(|reason| WorldProblem::BadPolygon { index, reason })?;
        }
        let (width, height) = self.size;
        for (what, (x, y)) in [("start", self.start), ("goal", self.goal)] {
            if !(0.0..width).contains(&x) || !(0.0..height).contains(&y) {
                return Err(WorldProblem::OutsideArena {
                    what,
                    x,
                    y,
                    width,
                    height,
                });
            }
        }
        if 2.0 * self.rover.radius >= width.min(height) {
            return Err(WorldProblem::RoverTooLarge {
                radius: self.rover.radius,
                width,
                height,
            });
        }
        self.check_lidar()?;
        self.check_terrain()?;
        if self.movers.len() > MAX_MOVERS {
            return Err(WorldProblem::BadMover {
                index: MAX_MOVERS,
                reason: MoverProblem::TooMany {
                    got: self.movers.len(),
                    max: MAX_MOVERS,
                },
            });
        }
        let obstacles = ObstacleIndex::new(&self.obstacles);
        for (index, mover) in self.movers.iter().enumerate() {
            self.check_mover(mover, &obstacles)
                .map_err(|reason| WorldProblem::BadMover { index, reason })?;
        }
        Ok(())
    }

    /// What a world allows but a user would want to hear about: movers faster than the
    /// rover can drive.
    pub fn warnings(&self) -> Vec<String> {
        let top = self.rover.max_wheel_speed;
        self.movers
            .iter()
            .enumerate()
            .filter(|(_, m)| m.speed() > top)
            .map(|(i, m)| {
                format!(
                    "movers[{i}] moves at {:.2} m/s, faster than the rover's top speed of {top:.2} m/s: it can run the rover down",
                    m.speed()
                )
            })
            .collect()
    }

    fn check_lidar(&self) -> Result<(), WorldProblem> {
        let lidar = &self.rover.lidar;
        let bad = |field, reason: String| Err(WorldProblem::BadLidar { field, reason });
        if !(1..=MAX_LIDAR_BEAMS).contains(&lidar.beams) {
            return bad(
                "beams",
                format!(
                    "must be between 1 and {MAX_LIDAR_BEAMS}, got {}",
                    lidar.beams
                ),
            );
        }
        let tau = std::f32::consts::TAU;
        if !(lidar.fov.is_finite() && lidar.fov > 0.0 && lidar.fov <= tau + 1e-4) {
            return bad(
                "fov",
                format!("must be in (0, 2 pi] radians, got {}", lidar.fov),
            );
        }
        for (field, value) in [("range", lidar.range), ("rate_hz", lidar.rate_hz)] {
            if !(value.is_finite() && value > 0.0) {
                return bad(field, format!("must be a positive number, got {value}"));
            }
        }
        if !(lidar.noise_std.is_finite() && lidar.noise_std >= 0.0) {
            return bad(
                "noise_std",
                format!("must be zero or positive, got {}", lidar.noise_std),
            );
        }
        Ok(())
    }

    /// One mover's numbers, path and start: finite, positive speeds and sizes, a patrol of
    /// at least two distinct points inside the arena whose footprint never crosses a static
    /// obstacle or the rover's start, a start (Bounce, Wander) with its footprint inside the
    /// arena, clear of every obstacle and of the rover.
    fn check_mover(&self, mover: &Mover, obstacles: &ObstacleIndex) -> Result<(), MoverProblem> {
        self.check_mover_numbers(mover)?;
        match (&mover.behaviour, mover.start) {
            (Behaviour::Patrol { points, cycle, .. }, _) => {
                let mut legs: Vec<((f32, f32), (f32, f32))> =
                    points.windows(2).map(|w| (w[0], w[1])).collect();
                if *cycle == super::Cycle::Loop
                    && let (Some(first), Some(last)) = (points.first(), points.last())
                {
                    legs.push((*last, *first));
                }
                legs.into_iter()
                    .try_for_each(|leg| self.check_patrol_leg(mover, leg, obstacles))
            }
            (_, None) => Err(MoverProblem::NoStart),
            (behaviour, Some(start)) => self.check_mover_start(mover, behaviour, start, obstacles),
        }
    }

    /// A mover's numbers: finite, positive sizes and speeds, a patrol's point count, its
    /// points inside the arena and no two in a row the same.
    fn check_mover_numbers(&self, mover: &Mover) -> Result<(), MoverProblem> {
        let finite = |field: &str, v: f32| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(MoverProblem::NotFinite {
                    field: field.to_string(),
                    value: v,
                })
            }
        };
        let positive = |field: &str, v: f32| {
            finite(field, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(MoverProblem::NotPositive {
                    field: field.to_string(),
                    value: v,
                })
            }
        };
        match mover.shape {
            super::MoverShape::Circle { radius } => positive("shape.radius", radius)?,
            super::MoverShape::Box { half_extents } => {
                positive("shape.half_extents.0", half_extents.0)?;
                positive("shape.half_extents.1", half_extents.1)?;
            }
        }
        if let Some((x, y)) = mover.start {
            finite("start.0", x)?;
            finite("start.1", y)?;
        }
        let (width, height) = self.size;
        let inside = |(x, y): (f32, f32)| (0.0..=width).contains(&x) && (0.0..=height).contains(&y);
        match &mover.behaviour {
            Behaviour::Patrol { points, speed, .. } => {
                positive("behaviour.speed", *speed)?;
                if mover.start.is_some() {
                    return Err(MoverProblem::PatrolWithStart);
                }
                if points.len() < 2 {
                    return Err(MoverProblem::PatrolPoints {
                        needs: "needs at least 2".into(),
                        got: points.len(),
                    });
                }
                if points.len() > MAX_PATROL_POINTS {
                    return Err(MoverProblem::PatrolPoints {
                        needs: format!("has at most {MAX_PATROL_POINTS}"),
                        got: points.len(),
                    });
                }
                for (j, p) in points.iter().enumerate() {
                    finite(&format!("behaviour.points[{j}].0"), p.0)?;
                    finite(&format!("behaviour.points[{j}].1"), p.1)?;
                    if !inside(*p) {
                        return Err(MoverProblem::PointOutside {
                            index: j,
                            point: *p,
                            arena: (width, height),
                        });
                    }
                }
                for (j, w) in points.windows(2).enumerate() {
                    if (w[0].0 - w[1].0).hypot(w[0].1 - w[1].1) < 1e-4 {
                        return Err(MoverProblem::RepeatedPoint { index: j });
                    }
                }
            }
            Behaviour::Bounce { velocity } => {
                finite("behaviour.velocity.0", velocity.0)?;
                finite("behaviour.velocity.1", velocity.1)?;
                if velocity.0.hypot(velocity.1) <= 0.0 {
                    return Err(MoverProblem::ZeroVelocity);
                }
            }
            Behaviour::Wander { speed, turn_every } => {
                positive("behaviour.speed", *speed)?;
                positive("behaviour.turn_every", *turn_every)?;
            }
        }
        Ok(())
    }

    /// One leg of a patrol, from `a` to `b`: the mover's footprint swept along it passes over
    /// neither the rover's start nor a static obstacle.
    fn check_patrol_leg(
        &self,
        mover: &Mover,
        (a, b): ((f32, f32), (f32, f32)),
        obstacles: &ObstacleIndex,
    ) -> Result<(), MoverProblem> {
        let shape = mover.shape.shape();
        let rover = Ball::new(self.rover.radius);
        let rover_at = Pose::translation(self.start.0, self.start.1);
        let heading = (b.1 - a.1).atan2(b.0 - a.0);
        let from = Mover::pose_at(a.0, a.1, heading);
        let motion = Vector::new(b.0 - a.0, b.1 - a.1);
        if sweep_hits(&from, motion, &*shape, &rover_at, &rover) {
            return Err(MoverProblem::LegBlocked {
                from: a,
                to: b,
                what: "passes over the rover's start".into(),
            });
        }
        // The footprint at any point of the leg, with a margin for rounding.
        let r = mover.shape.bounding_radius() + 1e-3;
        let leg = (
            a.0.min(b.0) - r,
            a.1.min(b.1) - r,
            a.0.max(b.0) + r,
            a.1.max(b.1) + r,
        );
        for (k, (pose, obstacle_shape)) in obstacles.near(leg) {
            if sweep_hits(&from, motion, &*shape, pose, &**obstacle_shape) {
                return Err(MoverProblem::LegBlocked {
                    from: a,
                    to: b,
                    what: format!("runs into obstacle {k}"),
                });
            }
        }
        Ok(())
    }

    /// A Bounce's or Wander's start: its footprint inside the arena, off the rover's start
    /// and off every static obstacle.
    fn check_mover_start(
        &self,
        mover: &Mover,
        behaviour: &Behaviour,
        (x, y): (f32, f32),
        obstacles: &ObstacleIndex,
    ) -> Result<(), MoverProblem> {
        let (width, height) = self.size;
        let shape = mover.shape.shape();
        let rover = Ball::new(self.rover.radius);
        let rover_at = Pose::translation(self.start.0, self.start.1);
        let r = mover.shape.bounding_radius();
        if x - r < 0.0 || y - r < 0.0 || x + r > width || y + r > height {
            return Err(MoverProblem::StartOffArena { at: (x, y) });
        }
        let heading = match behaviour {
            Behaviour::Bounce { velocity } => velocity.1.atan2(velocity.0),
            _ => 0.0,
        };
        let at = Mover::pose_at(x, y, heading);
        if overlaps(&at, &*shape, &rover_at, &rover) {
            return Err(MoverProblem::StartBlocked {
                at: (x, y),
                what: "on top of the rover's start".into(),
            });
        }
        for (k, (pose, obstacle_shape)) in
            obstacles.near((x - r - 1e-3, y - r - 1e-3, x + r + 1e-3, y + r + 1e-3))
        {
            if overlaps(&at, &*shape, pose, &**obstacle_shape) {
                return Err(MoverProblem::StartBlocked {
                    at: (x, y),
                    what: format!("inside obstacle {k}"),
                });
            }
        }
        Ok(())
    }

    /// The rover's disc at its start lies inside the arena and touches no obstacle. Checked
    /// by `grid::Task::new` after the start cell, whose message is the more telling one for
    /// a start inside a rock.
    pub fn check_rover_start(&self) -> Result<(), WorldProblem> {
        let r = self.rover.radius;
        let (width, height) = self.size;
        let (x, y) = self.start;
        if x - r < 0.0 || y - r < 0.0 || x + r > width || y + r > height {
            return Err(WorldProblem::RoverOverlaps {
                x,
                y,
                radius: r,
                what: "an arena wall".into(),
            });
        }
        let disc = Ball::new(r);
        let at = Pose::translation(x, y);
        for (index, obstacle) in self.obstacles.iter().enumerate() {
            let (pose, shape) = obstacle.shape();
            let hit = query::intersection_test(&at, &disc, &pose, &*shape).map(|t| t.intersecting);
            if hit.unwrap_or(true) {
                return Err(WorldProblem::RoverOverlaps {
                    x,
                    y,
                    radius: r,
                    what: format!("obstacle {index}"),
                });
            }
        }
        Ok(())
    }

    fn check_numbers(&self) -> Result<(), WorldProblem> {
        let mut finite: Vec<(String, f32)> = vec![
            ("size.0".into(), self.size.0),
            ("size.1".into(), self.size.1),
            ("start.0".into(), self.start.0),
            ("start.1".into(), self.start.1),
            ("goal.0".into(), self.goal.0),
            ("goal.1".into(), self.goal.1),
            ("start_heading".into(), self.start_heading),
            ("rover.margin".into(), self.rover.margin),
        ];
        let r = &self.rover;
        let positive: Vec<(String, f32)> = vec![
            ("size.0".into(), self.size.0),
            ("size.1".into(), self.size.1),
            ("rover.radius".into(), r.radius),
            ("rover.wheel_base".into(), r.wheel_base),
            ("rover.mass".into(), r.mass),
            ("rover.max_wheel_speed".into(), r.max_wheel_speed),
            ("rover.max_wheel_accel".into(), r.max_wheel_accel),
        ];
        finite.extend(positive.iter().cloned());
        let mut positive_obstacle = Vec::new();
        for (i, obstacle) in self.obstacles.iter().enumerate() {
            obstacle.number_fields(
                &format!("obstacles[{i}]"),
                &mut finite,
                &mut positive_obstacle,
            );
        }
        finite.extend(positive_obstacle.iter().cloned());
        check_finite(&finite)?;
        if self.rover.margin < 0.0 {
            return Err(WorldProblem::NotPositive {
                field: "rover.margin".into(),
                value: self.rover.margin as f64,
            });
        }
        check_positive(positive.iter().chain(&positive_obstacle))
    }
}

/// Whether two placed shapes overlap (a failed query counts as overlapping).
fn overlaps(pose1: &Pose, shape1: &dyn Shape, pose2: &Pose, shape2: &dyn Shape) -> bool {
    query::intersection_test(pose1, shape1, pose2, shape2).map_or(true, |t| t.intersecting)
}

/// Whether `shape1` moved from `from` by `motion` touches the fixed `shape2` on the way.
fn sweep_hits(
    from: &Pose,
    motion: Vector,
    shape1: &dyn Shape,
    pose2: &Pose,
    shape2: &dyn Shape,
) -> bool {
    let options = ShapeCastOptions {
        max_time_of_impact: 1.0,
        target_distance: 0.0,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    query::cast_shapes(from, motion, shape1, pose2, Vector::ZERO, shape2, options)
        .map_or(true, |hit| hit.is_some())
}
