//! The checks of a world's ground and terrain zones (docs/world-format.md): every ground's
//! numbers in range, every zone's outline a valid Box, Circle or convex Polygon that lies
//! within the arena, and no more zones than the limit.

use super::shape::{check_finite, check_positive};
use super::{Ground, World, Zone};
use crate::error::WorldProblem;

/// Most terrain zones a world may have.
pub const MAX_ZONES: usize = 10_000;

/// How far past the arena's edge a zone's bounding box may reach (m): rounding, not intent.
const EDGE_SLACK: f32 = 1e-3;

impl World {
    /// The ground and terrain checks, in the order a reader would fix them.
    pub(super) fn check_terrain(&self) -> Result<(), WorldProblem> {
        if self.terrain.len() > MAX_ZONES {
            return Err(WorldProblem::TooManyZones {
                count: self.terrain.len(),
                limit: MAX_ZONES,
            });
        }
        if let Some(ground) = self.ground {
            check_ground("ground", ground)?;
        }
        for (index, zone) in self.terrain.iter().enumerate() {
            check_ground(&format!("terrain[{index}].ground"), zone.ground)?;
            self.check_zone(index, zone)?;
        }
        Ok(())
    }

    fn check_zone(&self, index: usize, zone: &Zone) -> Result<(), WorldProblem> {
        let (mut finite, mut positive) = (Vec::new(), Vec::new());
        let prefix = format!("terrain[{index}].shape");
        zone.shape
            .number_fields(&prefix, &mut finite, &mut positive);
        check_finite(finite.iter().chain(&positive))?;
        check_positive(&positive)?;
        zone.shape
            .check_outline()
            .map_err(|reason| WorldProblem::BadZone { index, reason })?;
        let (pose, shape) = zone.shape.shape();
        let aabb = shape.compute_aabb(&pose);
        let (width, height) = self.size;
        let inside = aabb.mins.x >= -EDGE_SLACK
            && aabb.mins.y >= -EDGE_SLACK
            && aabb.maxs.x <= width + EDGE_SLACK
            && aabb.maxs.y <= height + EDGE_SLACK;
        if !inside {
            return Err(WorldProblem::ZoneOutsideArena {
                index,
                min: (aabb.mins.x, aabb.mins.y),
                max: (aabb.maxs.x, aabb.maxs.y),
                width,
                height,
            });
        }
        Ok(())
    }
}

/// A ground's numbers: traction finite and positive; rolling resistance, speed cap and slip
/// finite and not negative.
fn check_ground(field: &str, ground: Ground) -> Result<(), WorldProblem> {
    let Ground::Custom(traction, rolling_resistance, max_speed, slip) = ground else {
        return Ok(());
    };
    let numbers = [
        ("traction", traction),
        ("rolling_resistance", rolling_resistance),
        ("max_speed", max_speed),
        ("slip", slip),
    ];
    for (name, value) in numbers {
        if !value.is_finite() {
            return Err(WorldProblem::NotFinite {
                field: format!("{field}.{name} (Custom)"),
                value: f64::from(value),
            });
        }
    }
    if traction <= 0.0 {
        return Err(WorldProblem::NotPositive {
            field: format!("{field}.traction (Custom)"),
            value: f64::from(traction),
        });
    }
    if let Some((name, value)) = numbers[1..].iter().find(|(_, v)| *v < 0.0) {
        return Err(WorldProblem::Negative {
            field: format!("{field}.{name} (Custom)"),
            value: f64::from(*value),
        });
    }
    Ok(())
}
