//! `rover-sim gen`: prints or writes one generated world.

use std::io::Write;

use anyhow::{Context, Result};

use crate::cli::GenArgs;
use crate::generate::{GenOptions, generate, to_ron};

/// Generates the world of `args` and prints it, or writes it to `--out`.
pub fn gen_world(args: &GenArgs) -> Result<()> {
    let options = GenOptions {
        size: args.size,
        cells: args.cells,
        density: args.density,
    };
    let generated = generate(args.kind, args.seed, &options)?;
    let text = to_ron(&generated, args.kind, args.seed, &options);
    match &args.out {
        Some(path) => {
            crate::atomic_write::write_atomically(path, text.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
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
