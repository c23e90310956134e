//! `rover-sim worlds`: the worlds bundled into the binary, one line each.

use std::io::Write;

use anyhow::Result;

use crate::report::Report;
use crate::world::BUNDLED;

/// Lists the bundled worlds with their figures.
pub fn worlds() -> Result<()> {
    let mut out = std::io::stdout().lock();
    for (name, _) in BUNDLED {
        let (world, task) = crate::generate::resolve(name)?;
        let r = Report::new(&world.name, &task);
        writeln!(
            out,
            "{name:<19} {} x {} m, {} x {} cells, {} blocked ({:.0}%), shortest path {}{}",
            world.size.0,
            world.size.1,
            r.cols,
            r.rows,
            r.blocked,
            100.0 * r.obstacle_ratio,
            r.shortest_path,
            match world.movers.len() {
                0 => String::new(),
                1 => ", 1 mover".to_string(),
                n => format!(", {n} movers"),
            }
        )?;
    }
    Ok(())
}
