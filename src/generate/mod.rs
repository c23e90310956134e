//! Seeded world generators: `rocks`, `orchard`, `maze`, `rooms`, `mixed` and the courses
//! (`u-traps`, `serpentine`, `corridor`, `open`, `dense`, `slalom`, `rings`) write ordinary
//! worlds (boxes, circles and convex polygons, not cells) whose rasterised grid is solvable
//! with start and goal far apart; the `gen:KIND:S` and `gen:KIND:A..B` world names; and the
//! seed ranges (training below [`TEST_SEEDS_FROM`], held-out tests from it on).
//! The same kind, seed and options always give the same world, byte for byte.

pub use layouts::Layout;
pub use names::{
    GenSeeds, MAX_SET_SIZE, WorldName, expand_world_set, parse_gen_name, test_seed_warning,
};

mod courses;
mod frame;
mod terrain;

use frame::{Ends, Region};
mod layouts;
mod names;

use std::path::PathBuf;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GenError, NameError, SettingError, WorldError, WorldProblem};
use crate::grid::{Cell, OccupancyGrid, Task};
use crate::world::{GridSize, Obstacle, RoverSpec, World};

/// Seeds from here on are the held-out test range: train below it, report on it.
pub const TEST_SEEDS_FROM: u64 = 1_000_000;
/// Mixed into a world's stream seed for its terrain's draws.
const TERRAIN_STREAM: u64 = 0x7E44_A1B0_5EED_0001;
/// Layouts drawn per world before a generator gives up on a seed (a drawn layout whose grid
/// is not solvable, or has no start and goal far enough apart, is drawn again).
const ATTEMPTS: u64 = 64;

/// The generator families. The numbers seed each kind's random streams: a new kind takes
/// the next one, so that the worlds of the others stay the same.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GenKind {
    /// Scattered convex rocks and round boulders.
    Rocks = 0,
    /// Rows of trees with gaps, a few missing trees and cross aisles.
    Orchard = 1,
    /// A maze of box walls; corridors stay passable after the rover's growth.
    Maze = 2,
    /// Rooms walled by boxes with doorways, some furniture inside.
    Rooms = 3,
    /// One of rocks, orchard, maze and rooms, chosen by the seed.
    Mixed = 4,
    /// U-shaped pens open toward the start, across the way to the goal.
    UTraps = 5,
    /// Walls from side to side with gaps at alternating ends: a zig-zag from south to north.
    Serpentine = 6,
    /// One narrow corridor winding from west to east through blocked ground, with dead ends.
    Corridor = 7,
    /// An open field with a few obstacles, start and goal at opposite corners.
    Open = 8,
    /// Clutter everywhere: small discs and rotated boxes.
    Dense = 9,
    /// Fences from north to south with gates alternating high and low.
    Slalom = 10,
    /// Nested square rings with one opening each, the goal in the middle.
    Rings = 11,
}

impl GenKind {
    /// Every kind, `mixed` last.
    pub const ALL: [GenKind; 12] = [
        GenKind::Rocks,
        GenKind::Orchard,
        GenKind::Maze,
        GenKind::Rooms,
        GenKind::UTraps,
        GenKind::Serpentine,
        GenKind::Corridor,
        GenKind::Open,
        GenKind::Dense,
        GenKind::Slalom,
        GenKind::Rings,
        GenKind::Mixed,
    ];

    /// The lowercase name used on the command line and in `gen:` names.
    pub fn name(self) -> &'static str {
        match self {
            GenKind::Rocks => "rocks",
            GenKind::Orchard => "orchard",
            GenKind::Maze => "maze",
            GenKind::Rooms => "rooms",
            GenKind::Mixed => "mixed",
            GenKind::UTraps => "u-traps",
            GenKind::Serpentine => "serpentine",
            GenKind::Corridor => "corridor",
            GenKind::Open => "open",
            GenKind::Dense => "dense",
            GenKind::Slalom => "slalom",
            GenKind::Rings => "rings",
        }
    }

    /// The kind of a lowercase name.
    pub fn from_name(name: &str) -> Option<GenKind> {
        GenKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The default `--density` (its meaning depends on the kind: see [`GenOptions::density`]).
    pub fn default_density(self) -> f32 {
        match self {
            GenKind::Rocks => 0.22,
            GenKind::Orchard => 0.9,
            GenKind::Maze => 0.9,
            GenKind::Rooms => 0.5,
            GenKind::Mixed => f32::NAN,
            GenKind::UTraps => 0.5,
            GenKind::Serpentine | GenKind::Slalom | GenKind::Rings => 1.0,
            GenKind::Corridor => 0.9,
            GenKind::Open => 0.04,
            GenKind::Dense => 0.3,
        }
    }
}

impl std::fmt::Display for GenKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Size, grid and density of a generated world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenOptions {
    /// Arena width and height, m (default 30 x 30).
    pub size: (f32, f32),
    /// Planner grid, cells (default 30 x 30).
    pub cells: (usize, usize),
    /// How much of the world is obstacle, in [0, 1]; `None` takes the kind's default.
    /// rocks: share of the cells blocked (0.22); orchard: share of the tree positions planted
    /// (0.9); maze: share of the walls a perfect maze has that are kept (0.9; fewer walls
    /// make loops); rooms: share of the walls between rooms that get no extra doorway (0.5);
    /// u-traps: the pens' share of the height (0.5); serpentine, slalom, rings: share of the
    /// walls, fences or rings drawn (1); corridor: share of the links beside it left closed
    /// (0.9); open and dense: share of the cells covered (0.04, 0.3).
    pub density: Option<f32>,
    /// Lay terrain over the world (grass, a sandy band, mud patches, maybe a pond, gravel
    /// tracks); the obstacles, start and goal stay those of the same seed without it.
    pub terrain: bool,
}

impl Default for GenOptions {
    fn default() -> Self {
        Self {
            size: (30.0, 30.0),
            cells: (30, 30),
            density: None,
            terrain: false,
        }
    }
}

impl GenOptions {
    /// Checks the options; the error names the bad one.
    pub fn validate(&self) -> Result<(), GenError> {
        let (w, h) = self.size;
        if !(w.is_finite()
            && h.is_finite()
            && (4.0..=1000.0).contains(&w)
            && (4.0..=1000.0).contains(&h))
        {
            let got = format!("{w}x{h}");
            let allowed = "between 4x4 and 1000x1000 m";
            return Err(SettingError::out_of_range("--size", allowed, got).into());
        }
        let (c, r) = self.cells;
        if !(8..=256).contains(&c) || !(8..=256).contains(&r) {
            let got = format!("{c}x{r}");
            let allowed = "between 8x8 and 256x256";
            return Err(SettingError::out_of_range("--cells", allowed, got).into());
        }
        let rover = RoverSpec::default();
        let cell = (w / c as f32).min(h / r as f32);
        let (finest, coarsest) = (0.25 * rover.radius, 8.0 * (rover.radius + rover.margin));
        if cell < finest || cell > coarsest {
            return Err(GenError::CellSize {
                cells: self.cells,
                size: self.size,
                cell,
                rover_radius: rover.radius,
                finest,
                coarsest,
            });
        }
        if let Some(d) = self.density
            && !(d.is_finite() && (0.0..=1.0).contains(&d))
        {
            return Err(SettingError::out_of_range("--density", "between 0 and 1", d).into());
        }
        Ok(())
    }
}

/// A generated world and what produced it.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The world (valid, solvable).
    pub world: World,
    /// The layout drawn (for `mixed`, the kind the seed chose).
    pub layout: Layout,
    /// Moves of the A* path between its start and goal.
    pub shortest_moves: usize,
}

/// The world of `kind` and `seed` under `options`: the same arguments give the same world.
pub fn generate(kind: GenKind, seed: u64, options: &GenOptions) -> Result<Generated, GenError> {
    options.validate()?;
    let min_moves = options.cells.0;
    for attempt in 0..ATTEMPTS {
        let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(kind, seed, attempt));
        let layout = match kind {
            GenKind::Mixed => Layout::MIXED[rng.random_range(0..Layout::MIXED.len())],
            other => Layout::of(other),
        };
        let density = options
            .density
            .unwrap_or_else(|| layout.kind().default_density());
        let frame = frame::Frame::new(options);
        let obstacles = layout.draw(&frame, density, &mut rng);
        let mut world = World {
            name: format!("gen-{}-{seed}", kind.name()),
            size: options.size,
            grid: GridSize {
                cols: options.cells.0,
                rows: options.cells.1,
            },
            start: (0.0, 0.0),
            goal: (0.0, 0.0),
            start_heading: 0.0,
            rover: RoverSpec::default(),
            obstacles: obstacles.into_iter().map(round_obstacle).collect(),
            movers: Vec::new(),
            ground: None,
            terrain: Vec::new(),
        };
        let grid = OccupancyGrid::from_world(&world);
        let Some((start, goal)) = pick_endpoints(&grid, layout.ends(), min_moves, &mut rng) else {
            continue;
        };
        world.start = grid.cell_center(start);
        world.goal = grid.cell_center(goal);
        world.start_heading = round3(rng.random_range(-3.0..3.0f32));
        if world.validate().is_err() {
            continue;
        }
        if Task::new(&world).is_err() {
            continue;
        }
        if options.terrain {
            // A stream of its own, so the layout's draws are those of the world without it.
            let stream = stream_seed(kind, seed, attempt) ^ TERRAIN_STREAM;
            terrain::grow_terrain(&mut world, &mut ChaCha8Rng::seed_from_u64(stream));
            world.name.push_str("-terrain");
        }
        if let Ok(task) = Task::new(&world) {
            return Ok(Generated {
                shortest_moves: task.shortest_moves(),
                world,
                layout,
            });
        }
    }
    Err(GenError::Unsolvable {
        kind: kind.name(),
        seed,
        min_moves,
        attempts: ATTEMPTS,
    })
}

/// The world of one name: a file, a bundled world ([`World::resolve`]) or `gen:KIND:S`, the
/// generated world of that seed with the default options (`rover-sim gen`). A set
/// (`gen:KIND:A..B`) is an error here: see [`expand_world_set`].
pub fn resolve_world(name: &str) -> Result<World, WorldError> {
    let fail = |problem: WorldProblem| WorldError {
        path: PathBuf::from(name),
        problem,
    };
    match parse_gen_name(name).map_err(|e| fail(WorldProblem::Name(e)))? {
        Some((kind, GenSeeds::One(seed))) => generate(kind, seed, &GenOptions::default())
            .map(|generated| generated.world)
            .map_err(|e| fail(WorldProblem::Generator(e))),
        Some((_, GenSeeds::Range(a, b))) => Err(fail(WorldProblem::Name(NameError::SetForOne {
            count: b - a,
            first: a,
        }))),
        None => World::resolve(name),
    }
}

/// The world of one name ([`resolve_world`]) and its grid task; an error names the world.
pub fn resolve(name: &str) -> Result<(World, Task), WorldError> {
    let world = resolve_world(name)?;
    let task = Task::new(&world).map_err(|problem| WorldError {
        path: PathBuf::from(name),
        problem,
    })?;
    Ok((world, task))
}

/// A world of a set, by name, with its grid task.
#[derive(Clone, Debug)]
pub struct NamedTask {
    /// The name it was given by (`gen:maze:7`, `complex.ron`).
    pub name: WorldName,
    /// Its grid task.
    pub task: Task,
}

/// The tasks of every world of `names` (see [`expand_world_set`]), built in parallel; the
/// first world that cannot be built is the error.
pub fn resolve_set(names: &[WorldName]) -> Result<Vec<NamedTask>, WorldError> {
    use rayon::prelude::*;
    names
        .par_iter()
        .map(|name| {
            let (_, task) = resolve(&name.to_string())?;
            Ok(NamedTask {
                name: name.clone(),
                task,
            })
        })
        .collect()
}

/// A short plain label for a set of world names, usable as a folder name:
/// `gen:mixed:0..2000` becomes `mixed-0-2000`, several parts are joined by `+`; a label
/// longer than [`LABEL_CHARS`] is cut and ends in a digest of the whole.
pub fn set_label<S: AsRef<str>>(parts: &[S]) -> String {
    let label: Vec<String> = parts
        .iter()
        .map(|p| {
            let p = p.as_ref().trim();
            let p = match p.strip_prefix("gen:") {
                Some(generated) => generated.to_string(),
                None => std::path::Path::new(p)
                    .file_stem()
                    .map_or(p.to_string(), |s| s.to_string_lossy().into_owned()),
            };
            p.replace("..", "-").replace([':', '/', '\\', ' '], "-")
        })
        .collect();
    let label = label.join("+");
    if label.chars().count() <= LABEL_CHARS {
        return label;
    }
    // Cut, the label keeps a digest of the whole, so two long sets that differ only past the
    // cut do not train into one run folder.
    let head: String = label.chars().take(LABEL_CHARS - 17).collect();
    format!("{head}-{}", crate::digest::Fnv1a::of(label.as_bytes()))
}

/// The longest set label (a run folder's name holds it).
pub const LABEL_CHARS: usize = 80;

/// The RON text of a generated world, with a header saying how to make it again.
pub fn to_ron(generated: &Generated, kind: GenKind, seed: u64, options: &GenOptions) -> String {
    let world = &generated.world;
    let mut flags = options
        .density
        .map_or(String::new(), |d| format!(" --density {d}"));
    let suffix = if options.terrain { "-terrain" } else { "" };
    if options.terrain {
        flags.push_str(" --terrain");
    }
    if world.name != format!("gen-{}-{seed}{suffix}", kind.name()) {
        flags.push_str(&format!(" --name {}", world.name));
    }
    let mut text = format!(
        "// {}: generated by `rover-sim gen {kind} --seed {seed} --size {}x{} --cells {}x{}{flags}`.\n\
         // Layout {}, {} obstacles, A* {} moves from start to goal; the default rover.\n\
         World(\n    name: {},\n    size: {:?},\n    grid: (cols: {}, rows: {}),\n    start: {:?},\n    goal: {:?},\n    start_heading: {:?},\n    obstacles: [\n",
        world.name,
        world.size.0,
        world.size.1,
        options.cells.0,
        options.cells.1,
        generated.layout.kind(),
        world.obstacles.len(),
        generated.shortest_moves,
        inline_ron(&world.name),
        world.size,
        world.grid.cols,
        world.grid.rows,
        world.start,
        world.goal,
        world.start_heading,
    );
    for obstacle in &world.obstacles {
        text.push_str(&format!("        {},\n", inline_ron(obstacle)));
    }
    text.push_str("    ],\n");
    if let Some(ground) = &world.ground {
        text.push_str(&format!(
            "    ground: {},\n    terrain: [\n",
            inline_ron(ground)
        ));
        for zone in &world.terrain {
            text.push_str(&format!("        {},\n", inline_ron(zone)));
        }
        text.push_str("    ],\n");
    }
    text.push_str(")\n");
    text
}

/// RON text of one value on one line (the name and the obstacles of [`to_ron`]).
fn inline_ron<T: serde::Serialize>(value: &T) -> String {
    let config = ron::ser::PrettyConfig::new().depth_limit(0);
    ron::ser::to_string_pretty(value, config).unwrap_or_else(|e| format!("/* cannot write: {e} */"))
}

/// One random stream per (kind, seed, attempt): splitmix-style mixing so that neighbouring
/// seeds share nothing.
fn stream_seed(kind: GenKind, seed: u64, attempt: u64) -> u64 {
    let mut z = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((kind as u64 + 1) << 56)
        .wrapping_add(attempt.wrapping_mul(0xBF58_476D_1CE4_E5B9));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A start and a goal at least `min_moves` moves apart by the grid's 4-connected paths, each
/// in its region of `ends` (anywhere free for [`Ends::Anywhere`]); `None` when no two such
/// cells are that far apart.
fn pick_endpoints(
    grid: &OccupancyGrid,
    ends: Ends,
    min_moves: usize,
    rng: &mut ChaCha8Rng,
) -> Option<(Cell, Cell)> {
    let (cols, rows) = (grid.cols(), grid.rows());
    let within = |region: Option<Region>, c: &Cell| {
        region.is_none_or(|r| r.holds(c.col as usize, c.row as usize, cols, rows))
    };
    let (from, to) = match ends {
        Ends::Anywhere => (None, None),
        Ends::Between(a, b) => (Some(a), Some(b)),
    };
    let free: Vec<Cell> = (0..cols * rows)
        .map(|i| grid.cell_of_index(i))
        .filter(|c| !grid.is_blocked(*c))
        .collect();
    let starts: Vec<Cell> = free.iter().copied().filter(|c| within(from, c)).collect();
    if starts.is_empty() {
        return None;
    }
    for _ in 0..16 {
        let start = starts[rng.random_range(0..starts.len())];
        let distances = crate::grid::distances_from(grid, start);
        let far: Vec<Cell> = free
            .iter()
            .copied()
            .filter(|c| {
                let d = distances[grid.index(*c)];
                d != u32::MAX && d as usize >= min_moves && within(to, c)
            })
            .collect();
        if !far.is_empty() {
            return Some((start, far[rng.random_range(0..far.len())]));
        }
    }
    None
}

fn round3(v: f32) -> f32 {
    (v * 1000.0).round() / 1000.0
}

/// Coordinates to millimetres, so the RON text is short and reads back to the same numbers.
fn round_obstacle(obstacle: Obstacle) -> Obstacle {
    let p = |(x, y): (f32, f32)| (round3(x), round3(y));
    match obstacle {
        Obstacle::Box {
            center,
            half_extents,
            angle,
        } => Obstacle::Box {
            center: p(center),
            half_extents: p(half_extents),
            angle: round3(angle),
        },
        Obstacle::Circle { center, radius } => Obstacle::Circle {
            center: p(center),
            radius: round3(radius),
        },
        Obstacle::Polygon { points } => Obstacle::Polygon {
            points: points.into_iter().map(p).collect(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_set_labels_that_differ_past_the_cut_stay_apart() {
        assert_eq!(set_label(&["gen:mixed:0..2000"]), "mixed-0-2000");
        let set = |last: u32| -> Vec<String> {
            (0..39)
                .map(|i| format!("gen:rocks:{i}"))
                .chain([format!("gen:rocks:{last}")])
                .collect()
        };
        let (a, b) = (set_label(&set(100)), set_label(&set(101)));
        assert_ne!(a, b);
        assert_eq!(a.chars().count(), LABEL_CHARS);
        assert!(a.starts_with("rocks-0+rocks-1+"), "{a}");
        assert_eq!(a, set_label(&set(100)), "the same set, the same label");
    }

    /// A sample of seeds per kind (scripts/check-generators.sh runs 1,000 of each): valid,
    /// solvable with start and goal at least the grid's width apart, the same bytes twice,
    /// and the RON text reads back to the same world.
    #[test]
    fn generated_worlds_are_solvable_deterministic_and_read_back() {
        let options = GenOptions::default();
        for kind in GenKind::ALL {
            for seed in [
                0,
                1,
                2,
                3,
                17,
                999_999,
                TEST_SEEDS_FROM,
                TEST_SEEDS_FROM + 41,
            ] {
                let a = generate(kind, seed, &options).unwrap();
                let text = to_ron(&a, kind, seed, &options);
                let b = generate(kind, seed, &options).unwrap();
                assert_eq!(text, to_ron(&b, kind, seed, &options), "{kind} {seed}");
                let read = World::from_ron(&text, std::path::Path::new("gen.ron")).unwrap();
                assert_eq!(read, a.world, "{kind} {seed}");
                let task = Task::new(&read).unwrap();
                assert!(task.shortest_moves() >= options.cells.0, "{kind} {seed}");
                assert_eq!(task.shortest_moves(), a.shortest_moves);
            }
        }
    }

    /// Each course is what its name says, on the default 30 x 30 grid, over eight seeds: the
    /// blocked share of the clutter kinds, where the start and goal lie, and how much longer
    /// than the arena's width the way is where a course makes it long.
    #[test]
    fn each_course_is_what_it_says() {
        let options = GenOptions::default();
        let width = options.cells.0;
        for seed in 0..8 {
            let task = |kind| {
                let g = generate(kind, seed, &options).unwrap();
                let task = Task::new(&g.world).unwrap();
                let cells = task.grid.cols() * task.grid.rows();
                let blocked = (0..cells)
                    .filter(|&i| task.grid.is_blocked(task.grid.cell_of_index(i)))
                    .count() as f32
                    / cells as f32;
                (task, blocked)
            };
            let (open, blocked) = task(GenKind::Open);
            assert!(blocked < 0.1, "open {seed}: {blocked}");
            assert!(open.start.col < 6 && open.start.row < 6, "open {seed}");
            assert!(open.goal.col >= 24 && open.goal.row >= 24, "open {seed}");
            let (_, blocked) = task(GenKind::Dense);
            assert!(blocked > 0.2, "dense {seed}: {blocked}");
            let (_, blocked) = task(GenKind::Corridor);
            assert!(blocked > 0.6, "corridor {seed}: {blocked}");
            let (serpentine, _) = task(GenKind::Serpentine);
            assert!(serpentine.shortest_moves() > 4 * width, "serpentine {seed}");
            let (slalom, _) = task(GenKind::Slalom);
            assert!(slalom.shortest_moves() > 2 * width, "slalom {seed}");
            let (rings, _) = task(GenKind::Rings);
            assert!(rings.shortest_moves() > 2 * width, "rings {seed}");
            assert!(
                (13..17).contains(&rings.goal.col),
                "rings {seed}: goal in the middle"
            );
            let (traps, _) = task(GenKind::UTraps);
            assert!(
                traps.start.col < 6 && traps.goal.col >= 24,
                "u-traps {seed}"
            );
            // Walking straight east from the start runs into a pen's back wall.
            let row = traps.start.row;
            let wall = (traps.start.col..width as u16)
                .any(|col| traps.grid.is_blocked(Cell::new(col, row)));
            assert!(wall, "u-traps {seed}: the straight way east is walled");
        }
    }

    #[test]
    fn kinds_differ_and_seeds_differ() {
        let options = GenOptions::default();
        let world = |kind, seed| generate(kind, seed, &options).unwrap().world.obstacles;
        assert_ne!(world(GenKind::Maze, 1), world(GenKind::Maze, 2));
        assert_ne!(world(GenKind::Rocks, 1), world(GenKind::Orchard, 1));
        // Mixed draws every layout over a few seeds.
        let layouts: std::collections::HashSet<_> = (0..40)
            .map(|s| {
                format!(
                    "{:?}",
                    generate(GenKind::Mixed, s, &options).unwrap().layout
                )
            })
            .collect();
        assert_eq!(layouts.len(), Layout::MIXED.len(), "{layouts:?}");
    }

    #[test]
    fn other_sizes_and_fine_cells_stay_solvable() {
        for (size, cells) in [
            ((20.0, 12.0), (40, 24)),
            ((50.0, 50.0), (25, 25)),
            ((30.0, 30.0), (60, 60)),
        ] {
            let options = GenOptions {
                size,
                cells,
                ..GenOptions::default()
            };
            for kind in GenKind::ALL {
                let g = generate(kind, 5, &options).unwrap();
                assert!(Task::new(&g.world).is_ok(), "{kind} {size:?} {cells:?}");
            }
        }
        let bad = GenOptions {
            density: Some(1.5),
            ..GenOptions::default()
        };
        assert!(matches!(
            generate(GenKind::Rocks, 0, &bad),
            Err(GenError::Option(_) | GenError::CellSize { .. })
        ));
    }
}
