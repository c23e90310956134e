//! The planner's grid: `OccupancyGrid` rasterised from a world with parry queries,
//! cell <-> metre conversion, the ASCII map, the ground's cell costs, A* for the fewest-moves
//! and the fastest cell path, and `Task`. (The
//! movers' cells move by move, read from the physics' mover clock, are `sim::GridMovers`.)
pub use astar::{distances_from, entry_costs_to, fastest_path, shortest_path};
pub use costs::CellCosts;
pub use occupancy::{Cell, OccupancyGrid};
pub use task::{Task, TerrainPlan};

mod astar;
mod costs;
mod occupancy;
mod task;
