//! The `rover-sim eval` command: from what the user typed (the clap structs in `cli`) to a
//! validated sweep or a merge, and the one summary line on stdout.

use anyhow::{Result, bail};

use super::{Shard, Sweep, SweepOptions, merge, parse_algos};
use crate::cli::{EvalArgs, EvalCommand, EvalMergeArgs};

/// Runs `rover-sim eval` (a sweep, or one shard of it) or `rover-sim eval merge`.
pub fn run_command(args: &EvalArgs) -> Result<()> {
    match &args.command {
        Some(EvalCommand::Merge(merge_args)) => merge_command(merge_args),
        None => sweep_command(args),
    }
}

fn sweep_command(args: &EvalArgs) -> Result<()> {
    let shard = match &args.shard {
        Some(text) => text.parse::<Shard>().map_err(anyhow::Error::msg)?,
        None => Shard::WHOLE,
    };
    let algos = parse_algos(&args.algo)?;
    let sweep = Sweep::new(&args.worlds, &algos, args.seeds, &args.learner, shard)?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let options = SweepOptions {
        jobs,
        out: args.out.clone(),
        rrd: args.rrd,
        resume: args.resume,
    };
    let results = sweep.run(&options)?;
    println!(
        "wrote {}: {} runs (shard {}); results.json, runs.csv, tables.md, figures/, curves.rrd{}",
        options.out.display(),
        results.runs.len(),
        results.sweep.shard,
        if options.rrd {
            ", run.rrd in each run folder"
        } else {
            ""
        }
    );
    Ok(())
}

fn merge_command(args: &EvalMergeArgs) -> Result<()> {
    let Some(out) = &args.out else {
        bail!("eval merge: give --out DIR for the merged output");
    };
    let results = merge(&args.dirs, out)?;
    println!(
        "wrote {}: {} runs merged from {} folders; results.json, runs.csv, tables.md, figures/, curves.rrd",
        out.display(),
        results.runs.len(),
        args.dirs.len()
    );
    Ok(())
}
