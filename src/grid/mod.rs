//! The planner's grid: `OccupancyGrid` rasterised from a world with parry queries,
//! cell <-> metre conversion, the ASCII map, A* for the shortest cell path and `Task`. (The
//! movers' cells move by move, read from the physics' mover clock, are `sim::GridMovers`.)
pub use astar::{distances_from, shortest_path};
pub use occupancy::{Cell, OccupancyGrid};
pub use task::Task;

mod astar;
mod occupancy;
mod task;
