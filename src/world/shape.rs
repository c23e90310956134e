//! Obstacles as parry shapes with their poses: the one geometric description that both the
//! rasteriser and the physics world use, so the grid and the colliders cannot disagree.

use rapier2d::parry::math::{Pose, Vector};
use rapier2d::parry::shape::{ConvexPolygon, SharedShape};

use super::{Mover, MoverShape, Obstacle};
use crate::error::WorldProblem;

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

impl Obstacle {
    /// Checks that the outline is one parry can build faithfully: a polygon of at most
    /// [`MAX_POLYGON_POINTS`] points that is convex and not degenerate (boxes and discs always
    /// are). The reason names what is wrong.
    pub fn check_outline(&self) -> Result<(), &'static str> {
        if let Obstacle::Polygon { points } = self {
            if points.len() > MAX_POLYGON_POINTS {
                return Err("has more than 1024 points");
            }
            check_convex(points)?;
        }
        self.checked_shape().map(|_| ())
    }

    /// Appends the outline's numbers that must be finite to `finite` and those that must be
    /// positive to `positive`, each named `prefix.field` as a world file spells it.
    pub fn number_fields(
        &self,
        prefix: &str,
        finite: &mut Vec<(String, f32)>,
        positive: &mut Vec<(String, f32)>,
    ) {
        match self {
            Obstacle::Box {
                center,
                half_extents,
                angle,
            } => {
                finite.push((format!("{prefix}.center.0"), center.0));
                finite.push((format!("{prefix}.center.1"), center.1));
                finite.push((format!("{prefix}.angle"), *angle));
                positive.push((format!("{prefix}.half_extents.0"), half_extents.0));
                positive.push((format!("{prefix}.half_extents.1"), half_extents.1));
            }
            Obstacle::Circle { center, radius } => {
                finite.push((format!("{prefix}.center.0"), center.0));
                finite.push((format!("{prefix}.center.1"), center.1));
                positive.push((format!("{prefix}.radius"), *radius));
            }
            Obstacle::Polygon { points } => {
                for (j, p) in points.iter().enumerate() {
                    finite.push((format!("{prefix}.points[{j}].0"), p.0));
                    finite.push((format!("{prefix}.points[{j}].1"), p.1));
                }
            }
        }
    }
}

/// The first of the named `fields` (as [`Obstacle::number_fields`] lists them) that is not a
/// finite number, as the world's error.
pub(super) fn check_finite<'a>(
    fields: impl IntoIterator<Item = &'a (String, f32)>,
) -> Result<(), WorldProblem> {
    match fields.into_iter().find(|(_, v)| !v.is_finite()) {
        Some((field, value)) => Err(WorldProblem::NotFinite {
            field: field.clone(),
            value: f64::from(*value),
        }),
        None => Ok(()),
    }
}

/// The first of the named `fields` that is not strictly positive, as the world's error.
pub(super) fn check_positive<'a>(
    fields: impl IntoIterator<Item = &'a (String, f32)>,
) -> Result<(), WorldProblem> {
    match fields.into_iter().find(|(_, v)| *v <= 0.0) {
        Some((field, value)) => Err(WorldProblem::NotPositive {
            field: field.clone(),
            value: f64::from(*value),
        }),
        None => Ok(()),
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

/// A polygon is accepted when it has at least three distinct vertices, turns the same way at
/// every vertex (either winding) and encloses a non-zero area.
fn check_convex(points: &[(f32, f32)]) -> Result<(), &'static str> {
    let n = points.len();
    if n < 3 {
        return Err("needs at least 3 points");
    }
    let mut sign = 0.0f32;
    let mut area2 = 0.0f32;
    for i in 0..n {
        let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
        if (a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6 {
            return Err("has two equal consecutive points (degenerate)");
        }
        let cross = (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0);
        if cross.abs() > 1e-9 {
            if sign != 0.0 && cross.signum() != sign {
                return Err("is not convex (the turns change direction)");
            }
            sign = cross.signum();
        }
        area2 += a.0 * b.1 - b.0 * a.1;
    }
    if area2.abs() < 1e-6 {
        return Err("encloses no area (degenerate: all points on a line)");
    }
    // Equal turn signs also hold for a star that winds twice; its |winding| sum exposes it.
    let mut turning = 0.0f32;
    for i in 0..n {
        let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
        let d1 = (b.1 - a.1).atan2(b.0 - a.0);
        let d2 = (c.1 - b.1).atan2(c.0 - b.0);
        let mut turn = d2 - d1;
        while turn > std::f32::consts::PI {
            turn -= 2.0 * std::f32::consts::PI;
        }
        while turn < -std::f32::consts::PI {
            turn += 2.0 * std::f32::consts::PI;
        }
        turning += turn;
    }
    if turning.abs() > 3.0 * std::f32::consts::PI {
        return Err("is not convex (it winds around more than once)");
    }
    Ok(())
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

    #[test]
    fn convexity_check_accepts_both_windings_and_rejects_concave_and_degenerate() {
        let ccw = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)];
        let cw: Vec<_> = ccw.iter().rev().copied().collect();
        assert!(check_convex(&ccw).is_ok());
        assert!(check_convex(&cw).is_ok());
        assert!(
            check_convex(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.5), (2.0, 2.0), (0.0, 2.0)]).is_err()
        );
        assert!(check_convex(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]).is_err());
        assert!(check_convex(&[(0.0, 0.0), (1.0, 1.0)]).is_err());
        let bowtie = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)];
        assert!(check_convex(&bowtie).is_err());
    }
}
