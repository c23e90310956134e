//! `rover-sim eval`: from the flags to a validated sweep (or one shard of it) or a merge of
//! shards, and the one summary line on stdout.

use std::io::Write;

use anyhow::{Result, bail};

use crate::cli::progress::{episode_progress, interrupted};
use crate::cli::{EvalArgs, EvalCommand, EvalMergeArgs};
use crate::eval::{HeldOut, Shard, Sweep, SweepOptions, merge, parse_algos};
use crate::rl::SetDraw;

/// Runs `rover-sim eval` (a sweep, or one shard of it) or `rover-sim eval merge`.
pub fn eval(args: &EvalArgs) -> Result<()> {
    match &args.command {
        Some(EvalCommand::Merge(merge_args)) => merge_command(merge_args),
        None if !args.tests.is_empty() => held_out_command(args),
        None => sweep_command(args),
    }
}

fn held_out_command(args: &EvalArgs) -> Result<()> {
    if args.shard.is_some() || args.resume || args.rrd {
        bail!("--test (the held-out benchmark) does not take --shard, --resume or --rrd");
    }
    let configs = parse_algos(&args.algo)?
        .into_iter()
        .map(|algo| args.learner.set_config(algo))
        .collect::<Result<Vec<_>>>()?;
    let draw = SetDraw {
        random_endpoints: args.random_endpoints.unwrap_or(SetDraw::RANDOM_ENDPOINTS),
        ..SetDraw::default()
    };
    draw.validate()?;
    let tests: Vec<Vec<String>> = args
        .tests
        .iter()
        .map(|t| t.split(',').map(|s| s.trim().to_string()).collect())
        .collect();
    let held_out = HeldOut {
        train: args.worlds.clone(),
        tests,
        configs,
        seeds: args.seeds,
        draw,
        drive_sample: args.drive_sample.unwrap_or(DRIVE_SAMPLE),
        jobs: args
            .jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        out: args.out.clone(),
        stop: interrupted(),
        progress: episode_progress(0, "eval --test"),
    };
    let runs = held_out.run()?;
    writeln!(
        std::io::stdout(),
        "wrote {}: {} runs; held-out.json, held-out.md, scores.csv",
        args.out.display(),
        runs.len()
    )?;
    Ok(())
}

/// Held-out benchmark: greedy paths driven per test set and run, unless `--drive-sample`.
const DRIVE_SAMPLE: usize = 10;

fn sweep_command(args: &EvalArgs) -> Result<()> {
    for (flag, given) in [
        ("--random-endpoints", args.random_endpoints.is_some()),
        ("--drive-sample", args.drive_sample.is_some()),
    ] {
        if given {
            bail!(
                "{flag} is for the held-out benchmark (--test SET); a sweep trains each world from its start"
            );
        }
    }
    let shard = match &args.shard {
        Some(text) => text.parse::<Shard>()?,
        None => Shard::WHOLE,
    };
    let configs = parse_algos(&args.algo)?
        .into_iter()
        .map(|algo| args.learner.config(algo))
        .collect::<Result<Vec<_>>>()?;
    let sweep = Sweep::new(
        &args.worlds,
        configs,
        args.seeds,
        args.learner.flags(),
        shard,
    )?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let options = SweepOptions {
        jobs,
        out: args.out.clone(),
        rrd: args.rrd,
        resume: args.resume,
        stop: interrupted(),
        progress: episode_progress(0, "eval"),
    };
    let results = sweep.run(&options)?;
    writeln!(
        std::io::stdout(),
        "wrote {}: {} runs (shard {}); results.json, runs.csv, tables.md, figures/, curves.rrd{}",
        options.out.display(),
        results.runs.len(),
        results.sweep.shard,
        if options.rrd {
            ", run.rrd in each run folder"
        } else {
            ""
        }
    )?;
    Ok(())
}

fn merge_command(args: &EvalMergeArgs) -> Result<()> {
    let Some(out) = &args.out else {
        bail!("eval merge: give --out DIR for the merged output");
    };
    let results = merge(&args.dirs, out)?;
    writeln!(
        std::io::stdout(),
        "wrote {}: {} runs merged from {} folders; results.json, runs.csv, tables.md, figures/, curves.rrd",
        out.display(),
        results.runs.len(),
        args.dirs.len()
    )?;
    Ok(())
}
