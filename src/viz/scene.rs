//! The static scene of a world: arena and obstacle outlines in metres, the occupancy grid,
//! the terrain (when the world has some), start and goal, and the A* path.

use rerun::{LineStrips2D, Points2D, Radius, RecordingStream, RecordingStreamResult};

use super::frame::{
    ARENA, ASTAR, GOAL, OBSTACLE, START, blocked_pixels, cell_image, cell_point, cell_transform,
    map, obstacle_outline,
};
use super::terrain::log_terrain;
use crate::grid::Task;
use crate::world::World;

/// Logs what never changes: the arena and obstacle outlines in metres, the occupancy grid,
/// start and goal, and the A* path.
pub fn log_scene(rec: &RecordingStream, world: &World, task: &Task) -> RecordingStreamResult<()> {
    let grid = &task.grid;
    let astar = &task.shortest;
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
    if task.terrain.is_some() {
        log_terrain(rec, world, task)?;
    }
    let (start, goal) = (task.start, task.goal);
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
