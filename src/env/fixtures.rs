//! Small worlds for the environment's tests (and others in the crate).

use crate::grid::{Cell, OccupancyGrid, Task};

use super::{GridEnv, RewardPreset};

/// 4 x 3 grid, row 0 at the bottom; `#` at (1, 1). Start (0, 0), goal (3, 2).
pub(crate) fn small_env(preset: RewardPreset) -> GridEnv {
    let mut blocked = vec![false; 12];
    blocked[4 + 1] = true;
    let grid = OccupancyGrid::from_blocked(4, 3, 1.0, blocked);
    GridEnv::new(grid, Cell::new(0, 0), Cell::new(3, 2), preset)
}

/// A 12 x 3 field of 1 m cells, start (0, 1), goal (11, 1), and a mover pacing 0.2 m
/// inside cell (6, 1): it never leaves that cell, so walking the middle row meets it.
pub(crate) fn pacing_field() -> Task {
    field_with_patrol("[(6.4, 1.5), (6.6, 1.5)]", 0.05)
}

/// The 12 x 3 field of [`pacing_field`] with one mover (a disc of 0.3 m) patrolling `points`
/// back and forth at `speed`.
pub(crate) fn field_with_patrol(points: &str, speed: f32) -> Task {
    let text = format!(
        r#"World(
        name: "field",
        size: (12.0, 3.0),
        grid: (cols: 12, rows: 3),
        start: (0.5, 1.5),
        goal: (11.5, 1.5),
        obstacles: [],
        movers: [Mover(
            shape: Circle(radius: 0.3),
            behaviour: Patrol(points: {points}, speed: {speed}, cycle: PingPong),
        )],
    )"#
    );
    let world = crate::world::World::from_ron(&text, std::path::Path::new("field.ron")).unwrap();
    Task::new(&world).unwrap()
}
