//! The world file: its RON schema (terrain included), loading with validation, and the worlds
//! bundled into the binary.
pub use bundled::{BUNDLED, bundled};
pub use ground::{Ground, GroundProps};
pub use load::MAX_MOVERS;
pub use load::{MAX_OBSTACLES, MAX_WORLD_FILE_BYTES};
pub use shape::MAX_POLYGON_POINTS;
pub use spec::{
    Behaviour, Cycle, GridSize, LidarSpec, Mover, MoverShape, Obstacle, RoverSpec, World, Zone,
    is_plain_name,
};
pub use terrain::TerrainMap;
pub use terrain_check::MAX_ZONES;

mod bundled;
mod ground;
mod load;
mod obstacle_index;
mod shape;
mod spec;
mod terrain;
mod terrain_check;
