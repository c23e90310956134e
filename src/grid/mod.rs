//! The planner's grid: `OccupancyGrid` rasterised from a world with parry queries,
//! cell <-> metre conversion, the ASCII map, A* for the shortest cell path, `Task`, and the
//! movers' cells move by move (`GridMovers`).
pub use astar::{distances_from, shortest_path};
pub use movers::{GridMovers, MoverDraw, TRAINING_SEEDS_FROM, TRAINING_VARIANTS};
pub use occupancy::{Cell, OccupancyGrid};
pub use task::Task;

mod astar;
mod movers;
mod occupancy;
mod task;
