//! Every Rerun call of the product: the static scene (arena, obstacles, grid, start, goal,
//! A*), the training curves and Q-maps on the `episode` timeline, the plan, and the drive on
//! the `sim_time` timeline, plus the blueprint the viewer opens on. Callers create one
//! `RecordingStream` at the edge and pass `&RecordingStream` here; no other module builds
//! archetypes.
//!
//! Rerun's 2D view draws +y downward and ignores view coordinates in 2D (rerun-io/rerun#1387),
//! so every map position is logged as `(x, -y)`: the map then reads with y up, as in the
//! world file, and a hovered point shows its y negated.

use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView, Tabs,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::{
    Arrows2D, Color, Image, LineStrips2D, Points2D, Radius, RecordingStream, RecordingStreamResult,
    Scalars, SeriesLines, TextLog, TextLogLevel, TimeColumn, Transform3D,
};

use crate::env::{Action, GridEnv};
use crate::grid::{Cell, OccupancyGrid};
use crate::report::PlannerReport;
use crate::rl::{EpisodeRecord, Policy};
use crate::sim::{Trajectory, Waypoints};
use crate::world::World;

/// The application id every recording and blueprint of the product shares.
pub const APP_ID: &str = "rover-sim";
/// The training timeline: one tick per episode (1-based).
pub const EPISODE: &str = "episode";
/// The drive timeline: simulated seconds.
pub const SIM_TIME: &str = "sim_time";
/// Q-maps are drawn for grids up to this many cells: each map builds one environment per
/// cell (the only way to place the agent), which is quadratic in the cell count.
pub const MAX_Q_MAP_CELLS: usize = 64 * 64;

/// Segments of the polygon that stands for a disc (obstacles, the rover's footprint).
const CIRCLE_SEGMENTS: usize = 40;
/// At most this many trail updates per drive, and this many points per trail, so a long
/// (timed-out) drive costs a bounded number of bytes: the trail is re-logged whole each time.
const TRAIL_UPDATES: usize = 200;
const TRAIL_POINTS: usize = 2000;
/// Rows per chunk of the drive's columns (Rerun's own compaction target is 4096 rows).
const DRIVE_CHUNK_ROWS: usize = 1024;

const ARENA: Color = rgb(200, 200, 200);
const OBSTACLE: Color = rgb(230, 140, 50);
const BLOCKED: [u8; 4] = [90, 90, 110, 200];
const START: Color = rgb(60, 200, 90);
const GOAL: Color = rgb(230, 60, 60);
const ASTAR: Color = rgb(120, 170, 255);
const PATH: Color = rgb(255, 220, 60);
const WAYPOINT: Color = rgb(255, 255, 255);
const ROVER: Color = rgb(40, 220, 230);
const TRAIL: Color = rgb(230, 80, 200);
/// One colour per trained planner, in `--algo` order.
const PLANNER_COLORS: [Color; 8] = [
    rgb(255, 160, 40),
    rgb(80, 160, 255),
    rgb(120, 220, 90),
    rgb(230, 80, 200),
    rgb(240, 230, 80),
    rgb(160, 110, 255),
    rgb(80, 220, 210),
    rgb(240, 90, 90),
];

const fn rgb(r: u8, g: u8, b: u8) -> Color {
    Color(rerun::datatypes::Rgba32::from_rgb(r, g, b))
}

/// A map position in Rerun's 2D frame (see the module doc for the y flip).
fn map(x: f32, y: f32) -> [f32; 2] {
    [x, -y]
}

fn cell_point(grid: &OccupancyGrid, cell: Cell) -> [f32; 2] {
    let (x, y) = grid.cell_center(cell);
    map(x, y)
}

/// Halfway between `color` and white.
fn pale(color: Color) -> Color {
    let [r, g, b, _] = color.0.to_array();
    rgb(r / 2 + 128, g / 2 + 128, b / 2 + 128)
}

/// The colour of the `index`-th trained planner.
fn planner_color(index: usize) -> Color {
    PLANNER_COLORS[index % PLANNER_COLORS.len()]
}

/// The layout the viewer opens on: the 2D map on the left, the time series on the right
/// (training above, the drive below), and the event log; the side panels start collapsed.
/// `algos` are the trained planners' names; `timeline` is the timeline selected at start
/// (`episode` or `sim_time`).
pub fn blueprint(algos: &[String], timeline: &str) -> Blueprint {
    let series = |name: &str, leaf: &[&str]| -> ContainerLike {
        let mut contents: Vec<String> = algos
            .iter()
            .flat_map(|a| leaf.iter().map(move |l| format!("/train/{a}/{l}")))
            .collect();
        if leaf.contains(&"steps") {
            contents.push("/train/optimum".into());
        }
        TimeSeriesView::new(name)
            .with_origin("/train")
            .with_contents(contents)
            .into()
    };
    let map_view = Spatial2DView::new("map").with_origin("/").with_contents([
        "/world/**",
        "/grid/**",
        "/plan/**",
        "/rover/**",
        "/train/**",
    ]);
    let training = Tabs::new([
        series("steps per episode", &["steps", "greedy_path_length"]),
        series("return", &["return", "return_paper"]),
        series("loss", &["loss"]),
        series("epsilon", &["epsilon"]),
    ]);
    let drive = Tabs::new([
        TimeSeriesView::new("wheel speeds (m/s)")
            .with_origin("/rover/wheels")
            .into(),
        TimeSeriesView::new("cross-track error (m)")
            .with_origin("/rover")
            .with_contents(["/rover/cross_track"])
            .into(),
    ]);
    let events = TextLogView::new("events")
        .with_origin("/")
        .with_contents(["/rover/events", "/train/**"]);
    let right = Vertical::new([training.into(), drive.into(), events.into()])
        .with_row_shares([2.0, 2.0, 1.0]);
    with_panels(
        Blueprint::new(
            Horizontal::new([map_view.into(), right.into()]).with_column_shares([3.0, 2.0]),
        ),
        timeline,
    )
}

/// The layout of an evaluation sweep's `curves.rrd`: one tab per world, steps per episode
/// above and return per episode (paper reward) below, every planner's seeds and mean in each.
pub fn sweep_blueprint(worlds: &[String]) -> Blueprint {
    let tabs: Vec<ContainerLike> = worlds
        .iter()
        .map(|w| {
            Vertical::new([
                TimeSeriesView::new(format!("{w}: steps per episode"))
                    .with_origin(format!("/curves/{w}/steps"))
                    .into(),
                TimeSeriesView::new(format!("{w}: return per episode (paper reward)"))
                    .with_origin(format!("/curves/{w}/return"))
                    .into(),
            ])
            .into()
        })
        .collect();
    with_panels(Blueprint::new(Tabs::new(tabs)), EPISODE)
}

/// Side panels collapsed and the time panel on `timeline`, for every layout of the product.
fn with_panels(blueprint: Blueprint, timeline: &str) -> Blueprint {
    blueprint
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        // A saved run opens on its end state (full curves, full trail); play rewinds it. The
        // time panel starts as its one-line bar (timeline, play controls, time cursor).
        .with_time_panel(
            TimePanel::new()
                .with_state(PanelState::Collapsed)
                .with_timeline(timeline)
                .with_play_state(PlayState::Following),
        )
}

/// Logs what never changes: the arena and obstacle outlines in metres, the occupancy grid,
/// start and goal, and the A* path.
pub fn log_scene(
    rec: &RecordingStream,
    world: &World,
    grid: &OccupancyGrid,
    astar: &[Cell],
) -> RecordingStreamResult<()> {
    let (w, h) = world.size;
    rec.log_static(
        "world/arena",
        &LineStrips2D::new([[
            map(0.0, 0.0),
            map(w, 0.0),
            map(w, h),
            map(0.0, h),
            map(0.0, 0.0),
        ]])
        .with_colors([ARENA])
        .with_radii([Radius::new_ui_points(1.0)]),
    )?;
    let outlines: Vec<Vec<[f32; 2]>> = world.obstacles.iter().map(obstacle_outline).collect();
    let labels: Vec<String> = (0..outlines.len())
        .map(|i| format!("obstacle {i}"))
        .collect();
    rec.log_static(
        "world/obstacles",
        &LineStrips2D::new(outlines)
            .with_colors([OBSTACLE])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_labels(labels)
            .with_show_labels(false)
            .with_draw_order(5.0),
    )?;
    rec.log_static("grid", &cell_transform(grid))?;
    rec.log_static("grid", &cell_image(grid, blocked_pixels(grid), -20.0))?;
    let start = grid.cell_at(world.start.0, world.start.1);
    let goal = grid.cell_at(world.goal.0, world.goal.1);
    rec.log_static(
        "world/start",
        &Points2D::new([map(world.start.0, world.start.1)])
            .with_colors([START])
            .with_radii([0.25 * grid.cell_size().0.min(grid.cell_size().1) + 0.1])
            .with_labels([format!("start [{},{}]", start.col, start.row)])
            .with_draw_order(30.0),
    )?;
    rec.log_static(
        "world/goal",
        &Points2D::new([map(world.goal.0, world.goal.1)])
            .with_colors([GOAL])
            .with_radii([0.25 * grid.cell_size().0.min(grid.cell_size().1) + 0.1])
            .with_labels([format!("goal [{},{}]", goal.col, goal.row)])
            .with_draw_order(30.0),
    )?;
    rec.log_static(
        "plan/astar",
        &LineStrips2D::new([astar
            .iter()
            .map(|c| cell_point(grid, *c))
            .collect::<Vec<_>>()])
        .with_colors([ASTAR])
        .with_radii([Radius::new_ui_points(1.5)])
        .with_labels([format!("A* {} moves", astar.len().saturating_sub(1))])
        .with_draw_order(10.0),
    )?;
    Ok(())
}

/// The outline of an obstacle from the same parry shape the rasteriser and the physics use.
fn obstacle_outline(obstacle: &crate::world::Obstacle) -> Vec<[f32; 2]> {
    use rapier2d::parry::math::Vector;
    let (pose, shape) = obstacle.shape();
    let local: Vec<Vector> = if let Some(cuboid) = shape.as_cuboid() {
        let e = cuboid.half_extents;
        vec![
            Vector::new(-e.x, -e.y),
            Vector::new(e.x, -e.y),
            Vector::new(e.x, e.y),
            Vector::new(-e.x, e.y),
        ]
    } else if let Some(ball) = shape.as_ball() {
        (0..CIRCLE_SEGMENTS)
            .map(|i| {
                let a = std::f32::consts::TAU * i as f32 / CIRCLE_SEGMENTS as f32;
                Vector::new(ball.radius * a.cos(), ball.radius * a.sin())
            })
            .collect()
    } else if let Some(polygon) = shape.as_convex_polygon() {
        polygon.points().to_vec()
    } else {
        Vec::new()
    };
    let mut points: Vec<[f32; 2]> = local
        .iter()
        .map(|p| {
            let q = pose.transform_point(*p);
            map(q.x, q.y)
        })
        .collect();
    if let Some(first) = points.first().copied() {
        points.push(first);
    }
    points
}

/// RGBA pixels of the blocked cells, image row 0 = the top grid row.
fn blocked_pixels(grid: &OccupancyGrid) -> Vec<u8> {
    let mut pixels = vec![0u8; 4 * grid.cols() * grid.rows()];
    for (i, &blocked) in grid.blocked_flags().iter().enumerate() {
        if blocked {
            let cell = grid.cell_of_index(i);
            let p = pixel_index(grid, cell);
            pixels[4 * p..4 * p + 4].copy_from_slice(&BLOCKED);
        }
    }
    pixels
}

fn pixel_index(grid: &OccupancyGrid, cell: Cell) -> usize {
    (grid.rows() - 1 - cell.row as usize) * grid.cols() + cell.col as usize
}

/// A cols x rows RGBA image of the grid, image row 0 = the top grid row.
fn cell_image(grid: &OccupancyGrid, rgba: Vec<u8>, draw_order: f32) -> Image {
    Image::from_rgba32(rgba, [grid.cols() as u32, grid.rows() as u32]).with_draw_order(draw_order)
}

/// The transform that lays a [`cell_image`] over the cells in metres: a pixel scaled to a
/// cell, the image's top-left corner moved to (0, H).
fn cell_transform(grid: &OccupancyGrid) -> Transform3D {
    let (cw, ch) = grid.cell_size();
    let top = map(0.0, ch * grid.rows() as f32);
    Transform3D::from_translation_scale([top[0], top[1], 0.0], [cw, ch, 1.0])
}

/// Static styling of one planner's training series and the frame of its Q-map, once before
/// its first episode (or before the Q-map of a loaded policy).
pub fn log_training_series(
    rec: &RecordingStream,
    algo: &str,
    index: usize,
    grid: &OccupancyGrid,
) -> RecordingStreamResult<()> {
    let color = planner_color(index);
    // The second series of a shared plot in a paler shade of the planner's colour.
    let pale = pale(color);
    for (leaf, name, color) in [
        ("steps", "steps", color),
        ("greedy_path_length", "greedy path length", pale),
        ("return", "return (training reward)", color),
        ("return_paper", "return (paper reward)", pale),
        ("epsilon", "epsilon", color),
        ("loss", "mean loss", color),
    ] {
        rec.log_static(
            format!("train/{algo}/{leaf}"),
            &SeriesLines::new()
                .with_names([format!("{algo} {name}")])
                .with_colors([color]),
        )?;
    }
    rec.log_static(format!("train/{algo}/q_map"), &cell_transform(grid))?;
    Ok(())
}

/// The A* length as a flat reference line on the steps plot, over `episodes` episodes.
pub fn log_optimum(
    rec: &RecordingStream,
    shortest: usize,
    episodes: usize,
) -> RecordingStreamResult<()> {
    rec.log_static(
        "train/optimum",
        &SeriesLines::new()
            .with_names([format!("A* optimum ({shortest} moves)")])
            .with_colors([ASTAR]),
    )?;
    rec.send_columns(
        "train/optimum",
        [TimeColumn::new_sequence(
            EPISODE,
            [1, episodes.max(2) as i64],
        )],
        Scalars::new([shortest as f64, shortest as f64]).columns_of_unit_batches()?,
    )
}

/// One finished training episode: steps, returns, epsilon, loss (when learning ran) and the
/// greedy path length (when an evaluation ran), at `episode = record.episode`.
pub fn log_episode(
    rec: &RecordingStream,
    algo: &str,
    record: &EpisodeRecord,
) -> RecordingStreamResult<()> {
    rec.set_time_sequence(EPISODE, record.episode as i64);
    let scalar = |leaf: &str, value: f64| -> RecordingStreamResult<()> {
        // A NaN would break the line; before learning starts there is simply no loss.
        if value.is_finite() {
            rec.log(format!("train/{algo}/{leaf}"), &Scalars::single(value))?;
        }
        Ok(())
    };
    scalar("steps", record.steps as f64)?;
    scalar("return", record.return_train)?;
    scalar("return_paper", record.return_paper)?;
    scalar("epsilon", record.epsilon as f64)?;
    scalar("loss", record.mean_loss)?;
    if let Some(len) = record.greedy_path_length {
        scalar("greedy_path_length", len as f64)?;
    }
    Ok(())
}

/// One curve of an evaluation sweep on the `episode` timeline, at
/// `curves/<world>/<metric>/<algo>/<series>`: `series` is `seed<k>` (a thin, pale line) or
/// `mean` (the planner's colour, thick). `algo_index` picks the colour, as in `--algo` order.
pub fn log_sweep_curve(
    rec: &RecordingStream,
    world: &str,
    metric: &str,
    (algo, algo_index): (&str, usize),
    series: &str,
    values: &[f64],
) -> RecordingStreamResult<()> {
    if values.is_empty() {
        return Ok(());
    }
    let path = format!("curves/{world}/{metric}/{algo}/{series}");
    let color = planner_color(algo_index);
    let (color, width) = if series == "mean" {
        (color, 2.5)
    } else {
        (pale(color), 0.75)
    };
    rec.log_static(
        path.as_str(),
        &SeriesLines::new()
            .with_names([format!("{algo} {series}")])
            .with_colors([color])
            .with_widths([width]),
    )?;
    rec.send_columns(
        path.as_str(),
        [TimeColumn::new_sequence(EPISODE, 1..=values.len() as i64)],
        Scalars::new(values.iter().copied()).columns_of_unit_batches()?,
    )
}

/// The policy's view of the map at `episode`: max-Q per free cell as a colour image
/// (`train/<algo>/q_map`), the greedy action per cell as arrows (`train/<algo>/greedy_action`)
/// and the greedy rollout from the start (`train/<algo>/greedy_path`). Each cell is valued as
/// the agent's first arrival there (only that cell visited). Skipped above
/// [`MAX_Q_MAP_CELLS`] cells.
pub fn log_q_map(
    rec: &RecordingStream,
    algo: &str,
    episode: usize,
    env: &GridEnv,
    policy: &Policy,
) -> RecordingStreamResult<()> {
    let grid = env.grid();
    if grid.cols() * grid.rows() > MAX_Q_MAP_CELLS {
        return Ok(());
    }
    rec.set_time_sequence(EPISODE, episode as i64);
    let preset = policy.config().reward;
    let mut values: Vec<(Cell, f32, usize)> = Vec::new();
    for (i, &blocked) in grid.blocked_flags().iter().enumerate() {
        let cell = grid.cell_of_index(i);
        if blocked || cell == env.goal() {
            continue;
        }
        let here = GridEnv::new(grid.clone(), cell, env.goal(), preset);
        let q = policy.q_values(&here);
        let (best, max_q) =
            q.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f32::NEG_INFINITY),
                    |acc, (a, v)| {
                        if v > acc.1 { (a, v) } else { acc }
                    },
                );
        values.push((cell, max_q, best));
    }
    let (lo, hi) = values
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v.1), hi.max(v.1))
        });
    let mut pixels = blocked_pixels(grid);
    for &(cell, q, _) in &values {
        let t = if hi > lo { (q - lo) / (hi - lo) } else { 0.5 };
        let p = pixel_index(grid, cell);
        let [r, g, b] = colormap(t);
        pixels[4 * p..4 * p + 4].copy_from_slice(&[r, g, b, 255]);
    }
    // Laid over the cells by the static transform of `log_training_series`.
    rec.log(
        format!("train/{algo}/q_map"),
        &cell_image(grid, pixels, -15.0),
    )?;
    let (cw, ch) = grid.cell_size();
    let len = 0.35 * cw.min(ch);
    let (origins, vectors): (Vec<[f32; 2]>, Vec<[f32; 2]>) = values
        .iter()
        .map(|&(cell, _, a)| {
            let (dc, dr) = Action::from_index(a).delta();
            let c = cell_point(grid, cell);
            let v = map(dc as f32 * len, dr as f32 * len);
            ([c[0] - 0.5 * v[0], c[1] - 0.5 * v[1]], v)
        })
        .unzip();
    rec.log(
        format!("train/{algo}/greedy_action"),
        &Arrows2D::from_vectors(vectors)
            .with_origins(origins)
            .with_colors([Color::from_unmultiplied_rgba(20, 20, 20, 220)])
            .with_radii([Radius::new_ui_points(1.0)])
            .with_draw_order(-10.0),
    )?;
    let mut rollout = GridEnv::new(grid.clone(), env.start(), env.goal(), preset);
    let path = policy.greedy_path(&mut rollout);
    let reached = path.last() == Some(&env.goal());
    rec.log(
        format!("train/{algo}/greedy_path"),
        &LineStrips2D::new([path
            .iter()
            .map(|c| cell_point(grid, *c))
            .collect::<Vec<_>>()])
        .with_colors([PATH])
        .with_radii([Radius::new_ui_points(2.0)])
        .with_labels([format!(
            "{algo} greedy, episode {episode}: {} moves{}",
            path.len().saturating_sub(1),
            if reached { "" } else { ", goal not reached" }
        )])
        .with_draw_order(12.0),
    )?;
    Ok(())
}

/// A perceptual dark-blue -> teal -> yellow ramp (viridis' end points and middle), t in [0, 1].
fn colormap(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f32;
    let mix = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    [mix(0), mix(1), mix(2)]
}

/// The convergence episodes of a finished run as events on the `episode` timeline.
pub fn log_convergence(
    rec: &RecordingStream,
    planner: &PlannerReport,
) -> RecordingStreamResult<()> {
    let algo = &planner.algo;
    let mut any = false;
    for (what, episode) in [
        ("step", planner.step_convergence_episode),
        ("reward", planner.reward_convergence_episode),
    ] {
        if let Some(episode) = episode {
            any = true;
            rec.set_time_sequence(EPISODE, episode as i64);
            rec.log(
                format!("train/{algo}/events"),
                &TextLog::new(format!("{algo}: {what} convergence at episode {episode}"))
                    .with_level(TextLogLevel::INFO),
            )?;
        }
    }
    rec.set_time_sequence(EPISODE, planner.episodes.max(1) as i64);
    let verdict = if planner.optimal {
        "optimal".to_string()
    } else if planner.reached_goal {
        "reaches the goal, not optimal".to_string()
    } else {
        "does not reach the goal".to_string()
    };
    rec.log(
        format!("train/{algo}/events"),
        &TextLog::new(format!(
            "{algo}: {} episodes, greedy path {} moves, {verdict}{}",
            planner.episodes,
            planner.path_length,
            if any { "" } else { ", never converged" }
        ))
        .with_level(if planner.reached_goal {
            TextLogLevel::INFO
        } else {
            TextLogLevel::WARN
        }),
    )?;
    Ok(())
}

/// The cell path that is driven (`plan/path`) and its metric waypoints (`plan/waypoints`).
pub fn log_plan(
    rec: &RecordingStream,
    grid: &OccupancyGrid,
    algo: &str,
    cells: &[Cell],
    waypoints: &Waypoints,
) -> RecordingStreamResult<()> {
    rec.log_static(
        "plan/path",
        &LineStrips2D::new([cells
            .iter()
            .map(|c| cell_point(grid, *c))
            .collect::<Vec<_>>()])
        .with_colors([PATH])
        .with_radii([Radius::new_ui_points(2.5)])
        .with_labels([format!(
            "{algo} path {} moves",
            cells.len().saturating_sub(1)
        )])
        .with_draw_order(11.0),
    )?;
    let points: Vec<[f32; 2]> = waypoints.points().iter().map(|p| map(p.x, p.y)).collect();
    rec.log_static(
        "plan/waypoints",
        &Points2D::new(points)
            .with_colors([WAYPOINT])
            .with_radii([Radius::new_ui_points(4.0)])
            .with_draw_order(13.0),
    )?;
    Ok(())
}

/// The drive on the `sim_time` timeline: one pose per trajectory sample (`rover/body`, the
/// disc footprint with its two wheels, and `rover/heading`), the trail so far (`rover/trail`),
/// wheel speeds (`rover/wheels/*`), cross-track error (`rover/cross_track`) and every contact
/// as a warning in `rover/events`.
pub fn log_drive(
    rec: &RecordingStream,
    world: &World,
    trajectory: &Trajectory,
) -> RecordingStreamResult<()> {
    rec.reset_time();
    let samples = &trajectory.samples;
    rec.log_static(
        "rover/body",
        &LineStrips2D::update_fields()
            .with_colors([ROVER])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_draw_order(40.0),
    )?;
    rec.log_static(
        "rover/heading",
        &Arrows2D::update_fields()
            .with_colors([ROVER])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_draw_order(41.0),
    )?;
    const SERIES: [(&str, &str); 5] = [
        ("wheels/left", "left wheel"),
        ("wheels/right", "right wheel"),
        ("wheels/left_command", "left command"),
        ("wheels/right_command", "right command"),
        ("cross_track", "cross-track error"),
    ];
    for (leaf, name) in SERIES {
        rec.log_static(
            format!("rover/{leaf}"),
            &SeriesLines::new().with_names([name]),
        )?;
    }
    // Sent as columns, a chunk of rows at a time: one huge chunk per entity makes Rerun
    // re-split it on load, which costs far more than the logging itself.
    for part in samples.chunks(DRIVE_CHUNK_ROWS) {
        let times = || TimeColumn::new_duration_secs(SIM_TIME, part.iter().map(|s| s.t));
        let (strips, arrows) = rover_poses(world, part);
        rec.send_columns(
            "rover/body",
            [times()],
            LineStrips2D::new(strips).columns(std::iter::repeat_n(3, part.len()))?,
        )?;
        let (origins, vectors): (Vec<_>, Vec<_>) = arrows.into_iter().unzip();
        rec.send_columns(
            "rover/heading",
            [times()],
            Arrows2D::from_vectors(vectors)
                .with_origins(origins)
                .columns_of_unit_batches()?,
        )?;
        for (leaf, _) in SERIES {
            let value = |s: &crate::sim::Sample| match leaf {
                "wheels/left" => s.left_wheel,
                "wheels/right" => s.right_wheel,
                "wheels/left_command" => s.left_command,
                "wheels/right_command" => s.right_command,
                _ => s.cross_track,
            };
            rec.send_columns(
                format!("rover/{leaf}"),
                [times()],
                Scalars::new(part.iter().map(|s| f64::from(value(s)))).columns_of_unit_batches()?,
            )?;
        }
    }
    log_trail(rec, trajectory)?;
    if let Some(first) = samples.first() {
        rec.set_duration_secs(SIM_TIME, first.t);
        rec.log(
            "rover/events",
            &TextLog::new(format!("drive starts at ({:.2}, {:.2})", first.x, first.y))
                .with_level(TextLogLevel::INFO),
        )?;
    }
    for c in &trajectory.contacts {
        rec.set_duration_secs(SIM_TIME, c.t);
        let what = c
            .obstacle
            .map_or("the arena wall".to_string(), |i| format!("obstacle {i}"));
        rec.log(
            "rover/events",
            &TextLog::new(format!("collision with {what} at ({:.2}, {:.2})", c.x, c.y))
                .with_level(TextLogLevel::WARN),
        )?;
    }
    if let Some(last) = samples.last() {
        rec.set_duration_secs(SIM_TIME, last.t);
        let report = trajectory.report();
        rec.log(
            "rover/events",
            &TextLog::new(format!(
                "drive ends: {} after {:.2} s, {:.2} m, {} collisions",
                report.outcome, report.sim_seconds, report.distance_m, report.collisions
            ))
            .with_level(if report.reached {
                TextLogLevel::INFO
            } else {
                TextLogLevel::WARN
            }),
        )?;
    }
    rec.reset_time();
    Ok(())
}

/// A polyline in map coordinates.
type Strip = Vec<[f32; 2]>;
/// An arrow in map coordinates: origin and vector.
type Arrow = ([f32; 2], [f32; 2]);

/// The rover at each sample: its footprint (the disc and its two wheels, three strips) and
/// its heading arrow, in map coordinates.
fn rover_poses(world: &World, samples: &[crate::sim::Sample]) -> (Vec<Strip>, Vec<Arrow>) {
    let r = world.rover.radius;
    let half_base = 0.5 * world.rover.wheel_base;
    let wheel_half = 0.6 * r;
    let mut strips = Vec::with_capacity(3 * samples.len());
    let mut arrows = Vec::with_capacity(samples.len());
    for s in samples {
        let (sin, cos) = s.heading.sin_cos();
        let at = |forward: f32, left: f32| {
            map(
                s.x + forward * cos - left * sin,
                s.y + forward * sin + left * cos,
            )
        };
        strips.push(
            (0..=CIRCLE_SEGMENTS)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / CIRCLE_SEGMENTS as f32;
                    at(r * a.cos(), r * a.sin())
                })
                .collect(),
        );
        strips.push(vec![at(-wheel_half, half_base), at(wheel_half, half_base)]);
        strips.push(vec![
            at(-wheel_half, -half_base),
            at(wheel_half, -half_base),
        ]);
        let (o, tip) = (map(s.x, s.y), at(r + 0.25, 0.0));
        arrows.push((o, [tip[0] - o[0], tip[1] - o[1]]));
    }
    (strips, arrows)
}

/// The trail as a polyline re-logged at most [`TRAIL_UPDATES`] times with at most
/// [`TRAIL_POINTS`] points (points are kept every `distance / TRAIL_POINTS` metres), so its
/// cost stays bounded however long the drive.
fn log_trail(rec: &RecordingStream, trajectory: &Trajectory) -> RecordingStreamResult<()> {
    let samples = &trajectory.samples;
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return Ok(());
    };
    let spacing = (trajectory.distance_m() as f32 / TRAIL_POINTS as f32).max(0.02);
    let interval = ((last.t - first.t) / TRAIL_UPDATES as f64).max(0.1);
    rec.log_static(
        "rover/trail",
        &LineStrips2D::update_fields()
            .with_colors([TRAIL])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_draw_order(35.0),
    )?;
    let mut kept: Vec<[f32; 2]> = vec![map(first.x, first.y)];
    let mut kept_xy = (first.x, first.y);
    let mut next_update = first.t;
    for (i, s) in samples.iter().enumerate() {
        if (s.x - kept_xy.0).hypot(s.y - kept_xy.1) >= spacing {
            kept.push(map(s.x, s.y));
            kept_xy = (s.x, s.y);
        }
        if s.t >= next_update || i + 1 == samples.len() {
            let mut strip = kept.clone();
            strip.push(map(s.x, s.y));
            rec.set_duration_secs(SIM_TIME, s.t);
            rec.log("rover/trail", &LineStrips2D::new([strip]))?;
            next_update = s.t + interval;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::shortest_path;
    use crate::sim::{ExecuteOptions, WaypointController, execute};
    use rerun::log::{Chunk, LogMsg};
    use std::collections::BTreeMap;

    /// Rows per entity path in what a memory recording received.
    fn rows_by_entity(msgs: &[LogMsg]) -> BTreeMap<String, usize> {
        let mut rows = BTreeMap::new();
        for msg in msgs {
            if let LogMsg::ArrowMsg(_, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(arrow).expect("a valid chunk");
                *rows.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows();
            }
        }
        rows
    }

    #[test]
    fn the_scene_plan_and_drive_land_under_their_entity_paths() {
        let world = World::resolve("tiny.ron").unwrap();
        let grid = OccupancyGrid::from_world(&world);
        let start = grid.cell_at(world.start.0, world.start.1);
        let goal = grid.cell_at(world.goal.0, world.goal.1);
        let cells = shortest_path(&grid, start, goal).unwrap();
        let waypoints = Waypoints::for_world(&world, &grid, &cells);
        let drive = execute(
            &world,
            &waypoints,
            &WaypointController::default(),
            &ExecuteOptions::default(),
        );
        let (rec, storage) = rerun::RecordingStreamBuilder::new(APP_ID).memory().unwrap();
        log_scene(&rec, &world, &grid, &cells).unwrap();
        log_plan(&rec, &grid, "astar", &cells, &waypoints).unwrap();
        log_drive(&rec, &world, &drive).unwrap();
        rec.flush_blocking().unwrap();
        let rows = rows_by_entity(&storage.take());
        for entity in [
            "/world/arena",
            "/world/obstacles",
            "/world/start",
            "/world/goal",
            "/grid",
            "/plan/astar",
            "/plan/path",
            "/plan/waypoints",
            "/rover/trail",
            "/rover/cross_track",
            "/rover/wheels/left",
            "/rover/events",
        ] {
            assert!(rows.contains_key(entity), "{entity} missing from {rows:?}");
        }
        // One pose per sample, plus the static style row.
        assert_eq!(rows["/rover/body"], drive.samples.len() + 1);
        assert_eq!(rows["/rover/heading"], drive.samples.len() + 1);
        assert!(rows["/rover/trail"] <= TRAIL_UPDATES + 3);
    }

    #[test]
    fn a_q_map_values_every_free_cell_but_the_goal() {
        use crate::rl::{Algo, Learner};
        let world = World::resolve("tiny.ron").unwrap();
        let config = Algo::Iddqn.config();
        let env = GridEnv::from_world(&world, config.reward);
        let policy = Learner::new(config, &env, 1).policy_view();
        let (rec, storage) = rerun::RecordingStreamBuilder::new(APP_ID).memory().unwrap();
        log_training_series(&rec, "iddqn", 0, env.grid()).unwrap();
        log_q_map(&rec, "iddqn", 7, &env, &policy).unwrap();
        rec.flush_blocking().unwrap();
        let vectors = Arrows2D::descriptor_vectors().component;
        let mut arrows = 0;
        let mut images = 0;
        for msg in storage.take() {
            if let LogMsg::ArrowMsg(_, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                match chunk.entity_path().to_string().as_str() {
                    "/train/iddqn/greedy_action" => {
                        arrows += chunk
                            .components()
                            .get_array(vectors)
                            .map_or(0, |a| a.values().len());
                    }
                    "/train/iddqn/q_map" => images += chunk.num_rows(),
                    _ => {}
                }
            }
        }
        let grid = env.grid();
        let free = grid.cols() * grid.rows() - grid.blocked_count();
        assert_eq!(arrows, free - 1, "one arrow per free cell but the goal");
        // The static frame, and the image at episode 7.
        assert_eq!(images, 2);
    }

    #[test]
    fn obstacle_outlines_follow_the_parry_shapes_with_y_flipped() {
        use crate::world::Obstacle;
        let b = Obstacle::Box {
            center: (5.0, 2.0),
            half_extents: (1.0, 0.5),
            angle: 0.0,
        };
        let outline = obstacle_outline(&b);
        assert_eq!(outline.len(), 5, "four corners, closed");
        assert_eq!(outline.first(), outline.last());
        for p in &outline[..4] {
            assert!(((p[0] - 5.0).abs() - 1.0).abs() < 1e-5, "{p:?}");
            assert!(((-p[1] - 2.0).abs() - 0.5).abs() < 1e-5, "{p:?}");
        }
        let c = Obstacle::Circle {
            center: (3.0, 4.0),
            radius: 1.5,
        };
        for p in obstacle_outline(&c) {
            assert!(((p[0] - 3.0).hypot(-p[1] - 4.0) - 1.5).abs() < 1e-4);
        }
    }

    #[test]
    fn the_colormap_runs_from_dark_to_bright() {
        let lum = |c: [u8; 3]| c.iter().map(|v| *v as u32).sum::<u32>();
        assert!(lum(colormap(0.0)) < lum(colormap(0.5)));
        assert!(lum(colormap(0.5)) < lum(colormap(1.0)));
        assert_eq!(colormap(-1.0), colormap(0.0));
        assert_eq!(colormap(2.0), [253, 231, 37]);
    }
}
