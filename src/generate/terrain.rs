//! Terrain for generated worlds (`gen --terrain`): a meadow of grass with a sandy band, mud
//! patches, now and then a pond, and one or two gravel tracks laid over them last, all drawn
//! from the seed's own random stream (the obstacles, start and goal are those of the same
//! seed without terrain) and kept inside the arena. A pond that would swallow the start or the
//! goal or cut them apart is dropped.

use rand::Rng;

use crate::grid::Task;
use crate::world::{Ground, Obstacle, World, Zone};

/// Rounds to millimetres, as the generators' obstacles are.
fn mm(v: f32) -> f32 {
    (v * 1000.0).round() / 1000.0
}

/// An axis-aligned band across the arena: along x when `horizontal`, `width` metres wide, its
/// centre line drawn at random.
fn band(world: &World, horizontal: bool, width: f32, rng: &mut impl Rng) -> Obstacle {
    let (w, h) = world.size;
    let (long, short) = if horizontal { (w, h) } else { (h, w) };
    let half = (0.5 * width).min(0.25 * short);
    let at = rng.random_range(half..short - half);
    let (center, half_extents) = if horizontal {
        ((0.5 * long, at), (0.5 * long, half))
    } else {
        ((at, 0.5 * long), (half, 0.5 * long))
    };
    Obstacle::Box {
        center: (mm(center.0), mm(center.1)),
        half_extents: (mm(half_extents.0) - 0.001, mm(half_extents.1) - 0.001),
        angle: 0.0,
    }
}

/// A disc of radius between `r0` and `r1` (of the shorter side) wholly inside the arena.
fn patch(world: &World, (r0, r1): (f32, f32), rng: &mut impl Rng) -> Obstacle {
    let (w, h) = world.size;
    let radius = rng.random_range(r0..r1) * w.min(h);
    Obstacle::Circle {
        center: (
            mm(rng.random_range(radius..w - radius)),
            mm(rng.random_range(radius..h - radius)),
        ),
        radius: mm(radius),
    }
}

/// Lays terrain over `world` (its obstacles, start and goal already drawn and solvable).
pub(super) fn grow_terrain(world: &mut World, rng: &mut impl Rng) {
    world.ground = Some(Ground::Grass);
    let mut zones = Vec::new();
    let sandy = band(world, rng.random_bool(0.5), rng.random_range(3.0..6.0), rng);
    zones.push(Zone {
        shape: sandy,
        ground: Ground::Sand,
    });
    for _ in 0..rng.random_range(2..=4) {
        zones.push(Zone {
            shape: patch(world, (0.06, 0.15), rng),
            ground: Ground::Mud,
        });
    }
    let pond = rng
        .random_bool(0.5)
        .then(|| patch(world, (0.04, 0.09), rng));
    let tracks: Vec<Obstacle> = (0..rng.random_range(1..=2))
        .map(|_| band(world, rng.random_bool(0.5), rng.random_range(1.5..2.5), rng))
        .collect();
    // The pond goes under the tracks (a track over it is a causeway).
    let (at, has_pond) = (zones.len(), pond.is_some());
    if let Some(water) = pond {
        zones.push(Zone {
            shape: water,
            ground: Ground::Water,
        });
    }
    zones.extend(tracks.into_iter().map(|shape| Zone {
        shape,
        ground: Ground::Gravel,
    }));
    world.terrain = zones;
    if has_pond && (world.validate().is_err() || Task::new(world).is_err()) {
        world.terrain.remove(at);
    }
}
