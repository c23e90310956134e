//! The worlds an environment draws its episodes from, resolved once from one name as the
//! command line accepts it (a file, a bundled world, `gen:KIND:S`, `gen:KIND:A..B`, or
//! several joined by commas) and shared by every environment of a batch.

use std::sync::Arc;

use rayon::prelude::*;

use crate::error::GymError;
use crate::generate::expand_world_set;
use crate::grid::Task;
use crate::world::World;

/// One world of a set: its name, the world and its grid task.
#[derive(Clone, Debug)]
pub struct GymWorld {
    /// The name it was given by (`gen:maze:7`, `complex.ron`).
    pub name: String,
    /// The world (the drive's physics is built from it).
    pub world: World,
    /// Its grid task.
    pub task: Task,
}

/// Every world `names` stands for (comma-separated parts), in order; the first that cannot
/// be built is the error, naming it.
pub fn resolve_worlds(names: &str) -> Result<Arc<Vec<GymWorld>>, GymError> {
    let parts: Vec<&str> = names.split(',').collect();
    let expanded = expand_world_set(&parts).map_err(GymError::Names)?;
    let worlds = expanded
        .par_iter()
        .map(|name| {
            let name = name.to_string();
            let (world, task) = crate::generate::resolve(&name)?;
            Ok(GymWorld { name, world, task })
        })
        .collect::<Result<Vec<_>, GymError>>()?;
    Ok(Arc::new(worlds))
}
