//! The world file: its RON schema, loading with validation, and the worlds bundled into the binary.
pub use bundled::{BUNDLED, bundled};
pub use load::MAX_MOVERS;
pub use load::{MAX_OBSTACLES, MAX_WORLD_FILE_BYTES};
pub use shape::MAX_POLYGON_POINTS;
pub use spec::{
    Behaviour, Cycle, GridSize, LidarSpec, Mover, MoverShape, Obstacle, RoverSpec, World,
    is_plain_name,
};

mod bundled;
mod load;
mod obstacle_index;
mod shape;
mod spec;
