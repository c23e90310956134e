//! The map frame and the look every entity shares: positions in Rerun's 2D frame (y flipped),
//! the cell image laid over the grid, and the colours of the scene and of each planner.
//!
//! Rerun's 2D view draws +y downward and ignores view coordinates in 2D (rerun-io/rerun#1387),
//! so every map position is logged as `(x, -y)`: the map then reads with y up, as in the
//! world file, and a hovered point shows its y negated.

use rerun::{Color, Image, Transform3D};

use crate::grid::{Cell, OccupancyGrid};

/// Segments of the polygon that stands for a disc (obstacles, the rover's footprint).
pub(super) const CIRCLE_SEGMENTS: usize = 40;
pub(super) const ARENA: Color = rgb(200, 200, 200);
pub(super) const OBSTACLE: Color = rgb(230, 140, 50);
pub(super) const BLOCKED: [u8; 4] = [90, 90, 110, 200];
pub(super) const START: Color = rgb(60, 200, 90);
pub(super) const GOAL: Color = rgb(230, 60, 60);
pub(super) const ASTAR: Color = rgb(120, 170, 255);
pub(super) const PATH: Color = rgb(255, 220, 60);
pub(super) const WAYPOINT: Color = rgb(255, 255, 255);
pub(super) const ROVER: Color = rgb(40, 220, 230);
pub(super) const TRAIL: Color = rgb(230, 80, 200);

pub(super) const fn rgb(r: u8, g: u8, b: u8) -> Color {
    Color(rerun::datatypes::Rgba32::from_rgb(r, g, b))
}

/// A map position in Rerun's 2D frame (see the module doc for the y flip).
pub(super) fn map(x: f32, y: f32) -> [f32; 2] {
    [x, -y]
}

pub(super) fn cell_point(grid: &OccupancyGrid, cell: Cell) -> [f32; 2] {
    let (x, y) = grid.cell_center(cell);
    map(x, y)
}

/// Halfway between `color` and white.
pub(super) fn pale(color: Color) -> Color {
    let [r, g, b, _] = color.0.to_array();
    rgb(r / 2 + 128, g / 2 + 128, b / 2 + 128)
}

/// A planner's colour, the same as in the figures (`crate::palette`).
pub(super) fn planner_color(algo: &str) -> Color {
    let [r, g, b] = crate::palette::planner_rgb(algo);
    rgb(r, g, b)
}

/// RGBA pixels of the blocked cells, image row 0 = the top grid row.
pub(super) fn blocked_pixels(grid: &OccupancyGrid) -> Vec<u8> {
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

pub(super) fn pixel_index(grid: &OccupancyGrid, cell: Cell) -> usize {
    (grid.rows() - 1 - cell.row as usize) * grid.cols() + cell.col as usize
}

/// A cols x rows RGBA image of the grid, image row 0 = the top grid row.
pub(super) fn cell_image(grid: &OccupancyGrid, rgba: Vec<u8>, draw_order: f32) -> Image {
    Image::from_rgba32(rgba, [grid.cols() as u32, grid.rows() as u32]).with_draw_order(draw_order)
}

/// The transform that lays a [`cell_image`] over the cells in metres: a pixel scaled to a
/// cell, the image's top-left corner moved to (0, H).
pub(super) fn cell_transform(grid: &OccupancyGrid) -> Transform3D {
    let (cw, ch) = grid.cell_size();
    let top = map(0.0, ch * grid.rows() as f32);
    Transform3D::from_translation_scale([top[0], top[1], 0.0], [cw, ch, 1.0])
}

/// The outline of an obstacle from the same parry shape the rasteriser and the physics use.
pub(super) fn obstacle_outline(obstacle: &crate::world::Obstacle) -> Vec<[f32; 2]> {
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
