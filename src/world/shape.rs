//! Obstacles as parry shapes with their poses: the one geometric description that both the
//! rasteriser and the physics world use, so the grid and the colliders cannot disagree.

use rapier2d::parry::math::{Pose, Vector};
use rapier2d::parry::shape::{ConvexPolygon, SharedShape};

use super::{Mover, MoverShape, Obstacle};

/// Most vertices a polygon obstacle may have (parry's convex polygon tests are linear in them).
pub const MAX_POLYGON_POINTS: usize = 1024;

impl Obstacle {
    /// The obstacle as a parry shape placed in the world frame.
    ///
    /// Worlds are validated with [`Obstacle::checked_shape`], so every obstacle of a loaded
    /// world has its faithful shape; this never substitutes another one.
    pub fn shape(&self) -> (Pose, SharedShape) {
        match self.checked_shape() {
            Ok(shape) => shape,
            // Unreachable for a validated world; an empty-area sliver keeps it inert.
            Err(_) => (
                Pose::identity(),
                SharedShape::segment(Vector::ZERO, Vector::ZERO),
            ),
        }
    }

    /// The obstacle as a parry shape, or why parry cannot build it faithfully (a polygon
    /// whose parry shape would not enclose the area the file gives).
    pub fn checked_shape(&self) -> Result<(Pose, SharedShape), &'static str> {
        match self {
            Obstacle::Box {
                center,
                half_extents,
                angle,
            } => Ok((
                Pose::new(Vector::new(center.0, center.1), *angle),
                SharedShape::cuboid(half_extents.0, half_extents.1),
            )),
            Obstacle::Circle { center, radius } => Ok((
                Pose::translation(center.0, center.1),
                SharedShape::ball(*radius),
            )),
            Obstacle::Polygon { points } => {
                let mut pts: Vec<Vector> = points.iter().map(|p| Vector::new(p.0, p.1)).collect();
                // parry's convex polyline expects counter-clockwise vertices; the file allows both.
                let area2 = twice_area(&pts);
                if area2 < 0.0 {
                    pts.reverse();
                }
                // The points were checked convex on loading, so they are used as given:
                // parry's own constructors drop vertices whose edges turn by less than about
                // 0.026 rad, which leaves nothing of a smooth polygon of a few hundred points.
                let shape = ConvexPolygon::from_convex_polyline_unmodified(pts)
                    .map(SharedShape::new)
                    .ok_or("parry cannot build this convex polygon (an edge of zero length)")?;
                let built = shape
                    .as_convex_polygon()
                    .map(|p| twice_area(p.points()))
                    .ok_or("parry cannot build this convex polygon")?;
                if (built - area2.abs()).abs() > 1e-3 * area2.abs() {
                    return Err(
                        "parry's convex polygon would not cover the area the points enclose",
                    );
                }
                Ok((Pose::identity(), shape))
            }
        }
    }
}

impl MoverShape {
    /// The footprint as a parry shape in the mover's own frame (x along its motion).
    pub fn shape(&self) -> SharedShape {
        match *self {
            MoverShape::Circle { radius } => SharedShape::ball(radius),
            MoverShape::Box { half_extents } => SharedShape::cuboid(half_extents.0, half_extents.1),
        }
    }

    /// The radius of the smallest disc about the centre that holds the footprint, m.
    pub fn bounding_radius(&self) -> f32 {
        match *self {
            MoverShape::Circle { radius } => radius,
            MoverShape::Box { half_extents } => half_extents.0.hypot(half_extents.1),
        }
    }
}

impl Mover {
    /// Where a mover's footprint is when its centre is at `(x, y)` moving along `heading`
    /// (a disc's heading changes nothing).
    pub fn pose_at(x: f32, y: f32, heading: f32) -> Pose {
        Pose::new(Vector::new(x, y), heading)
    }
}

/// Twice the signed area of a polygon (positive counter-clockwise).
fn twice_area(points: &[Vector]) -> f32 {
    (0..points.len())
        .map(|i| points[i].perp_dot(points[(i + 1) % points.len()]))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_many_sided_polygon_keeps_its_area() {
        for n in [3, 16, 300, 1000] {
            let points: Vec<(f32, f32)> = (0..n)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / n as f32;
                    (10.0 + 2.0 * a.cos(), 10.0 + 2.0 * a.sin())
                })
                .collect();
            let (_, shape) = Obstacle::Polygon { points }
                .checked_shape()
                .unwrap_or_else(|e| panic!("{n} vertices: {e}"));
            let polygon = shape.as_convex_polygon().unwrap();
            let area = 0.5 * twice_area(polygon.points());
            let exact = 0.5 * n as f32 * 4.0 * (std::f32::consts::TAU / n as f32).sin();
            assert!(
                (area - exact).abs() < 1e-3 * exact,
                "{n}: {area} vs {exact}"
            );
        }
    }
}
