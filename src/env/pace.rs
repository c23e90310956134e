//! The ground's pace around the agent, for the egocentric input's terrain layer: each cell of
//! the k x k patch as the quickest cell's seconds per metre over its own (1 on the fastest
//! ground, less on slower, 0 where blocked or off the grid, 1 on every free cell of a world
//! without terrain).

use super::grid_env::GridEnv;
use crate::grid::Cell;

/// Writes the k x k pace patch around the agent into `out` (row by row from the bottom).
pub(super) fn encode_pace(env: &GridEnv, k: usize, out: &mut [f32]) {
    let grid = env.grid();
    let a = env.agent();
    let half = (k / 2) as i32;
    let costs = env.costs();
    let mut i = 0;
    for dr in -half..=half {
        for dc in -half..=half {
            let (c, r) = (a.col as i32 + dc, a.row as i32 + dr);
            let cell = Cell::new(c as u16, r as u16);
            out[i] = match costs {
                _ if !grid.contains(c, r) || grid.is_blocked(cell) => 0.0,
                Some(costs) => costs.quickest_pace() / costs.seconds_per_metre(grid.index(cell)),
                None => 1.0,
            };
            i += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::env::{Encoding, GridEnv, RewardPreset};
    use crate::grid::Task;
    use crate::world::World;

    #[test]
    fn the_layer_shows_slow_ground_walls_and_the_edge() {
        let world = World::resolve("meadow.ron").unwrap();
        let task = Task::new(&world).unwrap();
        let encoding = Encoding::Egocentric {
            k: 3,
            coarse: 0,
            movers: false,
            counts: 0,
            terrain: true,
        };
        assert_eq!(encoding.dim(24, 12), 4 * 9 + 12);
        // The rover on the mud's west edge, (4, 4): grass behind it, mud ahead.
        let mut env = GridEnv::for_task(&task, RewardPreset::Steps);
        env.place_agent(crate::grid::Cell::new(5, 4));
        let mut out = vec![0.0; encoding.dim(24, 12)];
        encoding.encode(&env, &mut out);
        let layer = &out[3 * 9 + 12..];
        let costs = &task.terrain.as_ref().unwrap().costs;
        let pace = |c: u16, r: u16| {
            costs.quickest_pace()
                / costs.seconds_per_metre(task.grid.index(crate::grid::Cell::new(c, r)))
        };
        // Row 4, columns 4, 5, 6: grass, then mud.
        assert!(
            (layer[3] - pace(4, 4)).abs() < 1e-6 && layer[3] > 0.8,
            "{layer:?}"
        );
        assert!(
            (layer[4] - pace(5, 4)).abs() < 1e-6 && layer[4] < 0.4,
            "{layer:?}"
        );
        // Without terrain every free cell is 1.
        let tiny = Task::new(&World::resolve("tiny.ron").unwrap()).unwrap();
        let env = GridEnv::for_task(&tiny, RewardPreset::Steps);
        let mut out = vec![0.0; encoding.dim(8, 8)];
        encoding.encode(&env, &mut out);
        // The start (0, 0) is a corner: the row and column below and left are off the grid.
        let layer = &out[3 * 9 + 12..];
        assert_eq!(&layer[..3], &[0.0, 0.0, 0.0]);
        assert_eq!(layer[4], 1.0);
    }
}
