//! `rover-sim gen`: prints or writes one generated world.

use std::io::Write;

use anyhow::Result;

use crate::cli::GenArgs;
use crate::generate::{GenOptions, generate, to_ron};

/// Generates the world of `args` and prints it, or writes it to `--out`.
pub fn gen_world(args: &GenArgs) -> Result<()> {
    let options = GenOptions {
        size: args.size,
        cells: args.cells,
        density: args.density,
        terrain: args.terrain,
    };
    if let Some(name) = &args.name {
        crate::rundir::RunDir::check_component("world", name)?;
    }
    let mut generated = generate(args.kind, args.seed, &options)?;
    if let Some(name) = &args.name {
        generated.world.name.clone_from(name);
    }
    let text = to_ron(&generated, args.kind, args.seed, &options);
    if generated.world.obstacles.is_empty() {
        eprintln!(
            "rover-sim: warning: this {} world has no obstacles (at --size {}x{} and --cells {}x{} the layout leaves none); a larger --size or another --density gives some",
            args.kind, options.size.0, options.size.1, options.cells.0, options.cells.1
        );
    }
    match &args.out {
        Some(path) => {
            // Its errors name the file.
            crate::atomic_write::write_atomically(path, text.as_bytes())?;
            eprintln!(
                "wrote {} ({} layout, {} obstacles, A* {} moves)",
                path.display(),
                generated.layout.kind(),
                generated.world.obstacles.len(),
                generated.shortest_moves
            );
        }
        None => write!(std::io::stdout(), "{text}")?,
    }
    Ok(())
}
