//! The library's typed errors, all of them: what went wrong, in which file or setting, where
//! in it. Every variant renders as one line; the binary maps all of them to exit code 2.

use std::path::PathBuf;

/// A world file that could not be turned into a usable world.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct WorldError {
    /// The file (or bundled name) the world came from.
    pub path: PathBuf,
    /// What is wrong with it.
    pub problem: WorldProblem,
}

/// The ways a world file can be wrong.
#[derive(Debug, thiserror::Error)]
pub enum WorldProblem {
    /// The file could not be read.
    #[error("cannot read file: {0}")]
    Io(#[from] std::io::Error),
    /// The file is not UTF-8 text (binary garbage, a wrong file).
    #[error("not a text file (invalid UTF-8 at byte {0})")]
    NotText(usize),
    /// RON syntax or schema error, with the position RON reports.
    #[error("line {line}, column {col}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// RON's description (unknown field, unexpected end, ...).
        message: String,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{field} must be a finite number, got {value}")]
    NotFinite {
        /// Which field.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// A size, radius or other strictly positive quantity is zero or negative.
    #[error("{field} must be positive, got {value}")]
    NotPositive {
        /// Which field.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// Too few or too many grid cells on an axis.
    #[error("grid.{axis} must be between 2 and 1024 cells, got {count}")]
    CellCount {
        /// `cols` or `rows`.
        axis: &'static str,
        /// The number given.
        count: u64,
    },
    /// Start or goal lies outside the arena.
    #[error("{what} ({x}, {y}) lies outside the {width} x {height} m arena")]
    OutsideArena {
        /// `start` or `goal`.
        what: &'static str,
        /// x in metres.
        x: f32,
        /// y in metres.
        y: f32,
        /// Arena width.
        width: f32,
        /// Arena height.
        height: f32,
    },
    /// Start or goal falls in a blocked cell after rasterisation.
    #[error(
        "{what} ({x}, {y}) falls in blocked cell [{col}, {row}] (inside or too close to an obstacle or impassable ground)"
    )]
    InBlockedCell {
        /// `start` or `goal`.
        what: &'static str,
        /// x in metres.
        x: f32,
        /// y in metres.
        y: f32,
        /// Cell column.
        col: usize,
        /// Cell row.
        row: usize,
    },
    /// Start and goal are the same cell: there is nothing to plan.
    #[error("start and goal are the same cell [{col}, {row}]")]
    StartIsGoal {
        /// Cell column.
        col: usize,
        /// Cell row.
        row: usize,
    },
    /// A polygon obstacle that is not a convex, non-degenerate polygon.
    #[error("obstacle {index} (Polygon): {reason}")]
    BadPolygon {
        /// Index in `obstacles`.
        index: usize,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A quantity that may be zero but not negative is negative.
    #[error("{field} must be zero or more, got {value}")]
    Negative {
        /// Which field.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// A terrain zone whose outline is not a valid Box, Circle or convex Polygon.
    #[error("terrain[{index}] (its shape): {reason}")]
    BadZone {
        /// Index in `terrain`.
        index: usize,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A terrain zone that reaches outside the arena.
    #[error("terrain[{index}] reaches outside the {width} x {height} m arena (its shape spans x {} to {}, y {} to {})", min.0, max.0, min.1, max.1)]
    ZoneOutsideArena {
        /// Index in `terrain`.
        index: usize,
        /// Lower-left corner of its bounding box, m.
        min: (f32, f32),
        /// Upper-right corner of its bounding box, m.
        max: (f32, f32),
        /// Arena width.
        width: f32,
        /// Arena height.
        height: f32,
    },
    /// More terrain zones than the limit.
    #[error("{count} terrain zones, more than the limit of {limit}")]
    TooManyZones {
        /// How many the file has.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// No 4-connected path joins the start cell to the goal cell.
    #[error("goal unreachable: no path of free cells joins start [{}, {}] to goal [{}, {}]", start.0, start.1, goal.0, goal.1)]
    Unreachable {
        /// Start cell (col, row).
        start: (usize, usize),
        /// Goal cell (col, row).
        goal: (usize, usize),
    },
    /// The file is larger than any world needs.
    #[error("file of {bytes} bytes is larger than the {limit}-byte limit for a world")]
    TooLarge {
        /// File size.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// More obstacles than the limit.
    #[error("{count} obstacles, more than the limit of {limit}")]
    TooManyObstacles {
        /// How many the file has.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// A world name that cannot name a run folder or a log file.
    #[error("name \"{name}\" must be one plain file name (no /, \\, control characters, . or ..)")]
    BadName {
        /// The name, escaped.
        name: String,
    },
    /// The rover's disc does not fit in the arena.
    #[error("rover.radius {radius} m does not fit in the {width} x {height} m arena")]
    RoverTooLarge {
        /// Rover radius.
        radius: f32,
        /// Arena width.
        width: f32,
        /// Arena height.
        height: f32,
    },
    /// The rover's disc at its start overlaps an obstacle or a wall.
    #[error("the rover (radius {radius} m) at start ({x}, {y}) overlaps {what}")]
    RoverOverlaps {
        /// Start x.
        x: f32,
        /// Start y.
        y: f32,
        /// Rover radius.
        radius: f32,
        /// `obstacle i` or `an arena wall`.
        what: String,
    },
    /// A mover that cannot move as written.
    #[error("movers[{index}]: {reason}")]
    BadMover {
        /// Index in `movers`.
        index: usize,
        /// Why it is rejected.
        reason: MoverProblem,
    },
    /// A lidar setting out of range.
    #[error("rover.lidar.{field} {reason}")]
    BadLidar {
        /// Which field.
        field: &'static str,
        /// Why it is rejected.
        reason: String,
    },
    /// A `--world` name that is neither a file nor a bundled world.
    #[error("no such file, and no bundled world of that name (bundled: {bundled})")]
    NotFound {
        /// The names of the bundled worlds.
        bundled: String,
    },
    /// A `gen:` name that is malformed or names a set where one world is wanted.
    #[error(transparent)]
    Name(NameError),
    /// A generator that found no world for the name's seed.
    #[error(transparent)]
    Generator(GenError),
}

/// A setting outside what it accepts (the closed loop's, a generator's, a world set's draw):
/// which setting, what it accepts and what it got.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SettingError {
    /// A value outside its range.
    #[error("{setting} must be {allowed}, got {got}")]
    OutOfRange {
        /// The setting as the user spells it.
        setting: &'static str,
        /// What it accepts, as "between 0.1 and 50" or "at most 64".
        allowed: String,
        /// The value given.
        got: String,
    },
}

impl SettingError {
    /// `setting` must be `allowed` (a phrase), and got `got`.
    pub fn out_of_range(
        setting: &'static str,
        allowed: impl Into<String>,
        got: impl ToString,
    ) -> Self {
        SettingError::OutOfRange {
            setting,
            allowed: allowed.into(),
            got: got.to_string(),
        }
    }
}

/// Why a mover of a world file is rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MoverProblem {
    /// More movers than a world may hold (reported at the first one past the limit).
    #[error("{got} movers, more than the limit of {max}")]
    TooMany {
        /// The movers in the file.
        got: usize,
        /// The limit.
        max: usize,
    },
    /// A number that is NaN or infinite.
    #[error("{field} must be a finite number, got {value}")]
    NotFinite {
        /// The field, as `behaviour.points[2].0`.
        field: String,
        /// Its value.
        value: f32,
    },
    /// A size or speed that is zero or negative.
    #[error("{field} must be positive, got {value}")]
    NotPositive {
        /// The field.
        field: String,
        /// Its value.
        value: f32,
    },
    /// A patrol with a `start` (it starts on its path).
    #[error("a Patrol starts on its path: remove `start`")]
    PatrolWithStart,
    /// A patrol with fewer than two or more than the allowed points.
    #[error("a Patrol {needs} points, got {got}")]
    PatrolPoints {
        /// "needs at least 2" or "has at most N".
        needs: String,
        /// The points given.
        got: usize,
    },
    /// A patrol point outside the arena.
    #[error("patrol point {index} ({}, {}) lies outside the {} x {} m arena", point.0, point.1, arena.0, arena.1)]
    PointOutside {
        /// Its index in `points`.
        index: usize,
        /// The point, m.
        point: (f32, f32),
        /// The arena's width and height, m.
        arena: (f32, f32),
    },
    /// Two patrol points in a row at the same place.
    #[error("patrol points {index} and {} are the same point", index + 1)]
    RepeatedPoint {
        /// The first of the two.
        index: usize,
    },
    /// A Bounce standing still.
    #[error("a Bounce needs a non-zero velocity")]
    ZeroVelocity,
    /// A Bounce or Wander without a start.
    #[error("a Bounce or Wander mover needs `start: (x, y)`")]
    NoStart,
    /// A patrol leg crossing the rover's start or an obstacle.
    #[error("its patrol from ({}, {}) to ({}, {}) {what}", from.0, from.1, to.0, to.1)]
    LegBlocked {
        /// The leg's start, m.
        from: (f32, f32),
        /// The leg's end, m.
        to: (f32, f32),
        /// "passes over the rover's start" or "runs into obstacle k".
        what: String,
    },
    /// A start whose footprint leaves the arena.
    #[error("its footprint at start ({}, {}) crosses the arena's edge", at.0, at.1)]
    StartOffArena {
        /// The start, m.
        at: (f32, f32),
    },
    /// A start on the rover's start or inside an obstacle.
    #[error("it starts at ({}, {}) {what}", at.0, at.1)]
    StartBlocked {
        /// The start, m.
        at: (f32, f32),
        /// "on top of the rover's start" or "inside obstacle k".
        what: String,
    },
}

/// A world name (`gen:KIND:S`, `gen:KIND:A..B`, a list of names) that names no world.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NameError {
    /// `gen:` without `KIND:SEED`.
    #[error("`{name}`: a generated world is gen:KIND:SEED or gen:KIND:A..B (kinds: {kinds})")]
    NotGenForm {
        /// The name.
        name: String,
        /// The generator kinds.
        kinds: String,
    },
    /// An unknown generator kind.
    #[error("`{name}`: no generator `{kind}` (kinds: {kinds})")]
    NoGenerator {
        /// The name.
        name: String,
        /// The kind asked for.
        kind: String,
        /// The generator kinds.
        kinds: String,
    },
    /// A seed that is not a whole number.
    #[error("`{name}`: `{text}` is not a seed (a whole number from 0 to 2^64-1)")]
    BadSeed {
        /// The name.
        name: String,
        /// The text in place of the seed.
        text: String,
    },
    /// `A..B` with B <= A.
    #[error("`{name}`: the range {}..{} is empty (A..B is seeds A to B-1, B > A)", range.0, range.1)]
    EmptyRange {
        /// The name.
        name: String,
        /// The range given.
        range: (u64, u64),
    },
    /// A set larger than the limit.
    #[error("`{name}`: {count} worlds, more than the limit of {max}")]
    TooMany {
        /// The name.
        name: String,
        /// The worlds it names.
        count: u64,
        /// The limit.
        max: u64,
    },
    /// An empty list of names.
    #[error("no world given")]
    NoWorld,
    /// A set where one world is wanted.
    #[error(
        "names a set of {count} generated worlds; this command takes one world (e.g. gen:KIND:{first})"
    )]
    SetForOne {
        /// The worlds in the set.
        count: u64,
        /// Its first seed.
        first: u64,
    },
}

/// Why a generator gave no world.
#[derive(Debug, thiserror::Error)]
pub enum GenError {
    /// An option is out of range.
    #[error(transparent)]
    Option(#[from] SettingError),
    /// The cells are too fine or too coarse for the rover.
    #[error(
        "--cells {}x{} on {}x{} m gives {cell:.3} m cells; the {rover_radius:.2} m rover needs cells of {finest:.3} to {coarsest:.2} m",
        cells.0, cells.1, size.0, size.1
    )]
    CellSize {
        /// The cells asked for (columns, rows).
        cells: (usize, usize),
        /// The arena asked for, m.
        size: (f32, f32),
        /// The cell side they give (the shorter), m.
        cell: f32,
        /// The default rover's radius, m.
        rover_radius: f32,
        /// The finest cell allowed, m.
        finest: f32,
        /// The coarsest cell allowed, m.
        coarsest: f32,
    },
    /// Every layout drawn for the seed failed the solvability check.
    #[error(
        "gen {kind} --seed {seed}: no solvable layout in {attempts} draws (start and goal at least {min_moves} moves apart); try a lower --density or a larger --cells"
    )]
    Unsolvable {
        /// The kind's name.
        kind: &'static str,
        /// The seed.
        seed: u64,
        /// The shortest path asked for between start and goal.
        min_moves: usize,
        /// The layouts drawn.
        attempts: u64,
    },
}

/// A learner setting outside what training accepts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid learner config: {field} {rule}")]
pub struct ConfigError {
    /// The setting (as named in `--set`).
    pub field: &'static str,
    /// What it must be.
    pub rule: String,
}

/// A grid too large for the whole-map planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "the whole-map planner takes grids of at most {max} x {max} cells; this one is {cols} x {rows}"
)]
pub struct MapTooLarge {
    /// The grid's columns.
    pub cols: usize,
    /// The grid's rows.
    pub rows: usize,
    /// The largest side it takes.
    pub max: usize,
}

/// A shard that is not `k/n` with 1 <= k <= n.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("--shard {0}: expected k/n with 1 <= k <= n, e.g. 2/8")]
pub struct ShardError(pub String);

/// A policy file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// Reading or writing failed.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause (in the message; not a separate source, so it prints once).
        cause: std::io::Error,
    },
    /// The file is not a rover-sim policy (truncated, garbage, missing tensors or metadata).
    #[error("{}: corrupt policy file: {why}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The policy was trained on a grid of another size.
    #[error("policy was trained on a {}x{} grid, this world's grid is {}x{}", policy.0, policy.1, world.0, world.1)]
    GridMismatch {
        /// Policy grid (cols, rows).
        policy: (usize, usize),
        /// World grid (cols, rows).
        world: (usize, usize),
    },
    /// The world's grid is larger than the whole-map planner takes.
    #[error("{0}")]
    TooLarge(MapTooLarge),
    /// Writing the file failed (the message names the file).
    #[error("{0}")]
    Write(std::io::Error),
    /// Serialisation failed.
    #[error("cannot encode policy: {0}")]
    Format(String),
}

/// A run folder that cannot be named or written.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// A world or planner name that cannot be one path component.
    #[error(
        "{what} name \"{name}\" cannot name a run folder (it must be one plain path component)"
    )]
    BadName {
        /// `world` or `planner`.
        what: &'static str,
        /// The name, escaped.
        name: String,
    },
    /// The folder could not be created.
    #[error("cannot create {}: {cause}", path.display())]
    CreateFolder {
        /// The folder.
        path: PathBuf,
        /// The cause (in the message; not a separate source, so it prints once).
        cause: std::io::Error,
    },
    /// A file could not be written (the message names it).
    #[error("{0}")]
    Write(std::io::Error),
    /// The policy file could not be written.
    #[error(transparent)]
    Policy(#[from] PolicyError),
    /// A report could not be encoded.
    #[error("cannot encode a report: {0}")]
    Json(#[from] serde_json::Error),
}

/// Why an output folder could not be locked ([`crate::out_lock::OutLock`]).
#[derive(Debug, thiserror::Error)]
pub enum OutLockError {
    /// Another process holds the lock.
    #[error(
        "another rover-sim is writing into {} (it holds {}/.rover-sim.lock); wait for it to finish or choose another --out",
        out.display(),
        out.display()
    )]
    Held {
        /// The output folder.
        out: PathBuf,
    },
    /// The lock file could not be made or locked.
    #[error("cannot lock {}: {cause}", path.display())]
    Io {
        /// The lock file.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
}

/// A command stopped by Ctrl-C or SIGTERM after keeping what had finished (exit code 130).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);

/// An environment of [`crate::gym`] that cannot be made as asked.
#[derive(Debug, thiserror::Error)]
pub enum GymError {
    /// A world of the set cannot be built.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The world names do not parse (an empty list, a bad `gen:` name).
    #[error("world: {0}")]
    Names(NameError),
    /// An option is out of range or does not fit the worlds.
    #[error("{option}: {why}")]
    Option {
        /// The option's name as the caller spells it.
        option: &'static str,
        /// What is wrong, with the value given.
        why: String,
    },
}
