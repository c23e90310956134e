//! The terrain in the viewer: each cell tinted by the ground covering most of it
//! (`grid/ground`, under the blocked cells), the cell costs as a grey image (`grid/cost`:
//! white the fastest cell, darker the slower, at most 8 times slower black) and each zone's
//! outline in its ground's colour (`world/terrain`).

use rerun::{Color, LineStrips2D, Radius, RecordingStream, RecordingStreamResult};

use super::frame::{cell_image, obstacle_outline, pixel_index};
use crate::grid::Task;
use crate::world::{Ground, World};

/// The tint of a ground in the viewer.
fn ground_rgb(ground: Ground) -> [u8; 3] {
    match ground {
        Ground::Asphalt => [70, 70, 78],
        Ground::Gravel => [165, 150, 125],
        Ground::Grass => [105, 160, 75],
        Ground::Mud => [115, 80, 45],
        Ground::Sand => [225, 200, 140],
        Ground::Water => [65, 125, 205],
        Ground::Custom(..) => [180, 120, 200],
    }
}

/// Logs the ground tint, the cost image and the zone outlines of a task with terrain.
pub(super) fn log_terrain(
    rec: &RecordingStream,
    world: &World,
    task: &Task,
) -> RecordingStreamResult<()> {
    let Some(plan) = &task.terrain else {
        return Ok(());
    };
    let grid = &task.grid;
    let cells = grid.cols() * grid.rows();
    let (mut tint, mut cost) = (vec![0u8; 4 * cells], vec![0u8; 4 * cells]);
    let fastest = plan.costs.quickest_pace();
    for i in 0..cells {
        let p = 4 * pixel_index(grid, grid.cell_of_index(i));
        if let Some(g) = plan.costs.ground(i) {
            let [r, gr, b] = ground_rgb(g);
            tint[p..p + 4].copy_from_slice(&[r, gr, b, 150]);
        }
        let spm = plan.costs.seconds_per_metre(i);
        if spm.is_finite() {
            // 1 at the fastest cell, 0 at 8 times its pace or slower.
            let level = 1.0 - (spm / fastest - 1.0) / 7.0;
            let v = (255.0 * level.clamp(0.0, 1.0)) as u8;
            cost[p..p + 4].copy_from_slice(&[v, v, v, 255]);
        }
    }
    rec.log_static("grid/ground", &cell_image(grid, tint, -30.0))?;
    rec.log_static("grid/cost", &cell_image(grid, cost, -40.0))?;
    let outlines: Vec<Vec<[f32; 2]>> = world
        .terrain
        .iter()
        .map(|z| obstacle_outline(&z.shape))
        .collect();
    let colors: Vec<Color> = world
        .terrain
        .iter()
        .map(|z| {
            let [r, g, b] = ground_rgb(z.ground);
            Color::from_rgb(r, g, b)
        })
        .collect();
    let labels: Vec<String> = world
        .terrain
        .iter()
        .enumerate()
        .map(|(i, z)| format!("terrain {i}: {}", z.ground.name()))
        .collect();
    rec.log_static(
        "world/terrain",
        &LineStrips2D::new(outlines)
            .with_colors(colors)
            .with_radii([Radius::new_ui_points(1.0)])
            .with_labels(labels)
            .with_show_labels(false)
            .with_draw_order(2.0),
    )?;
    Ok(())
}
