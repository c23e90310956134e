//! `merge`: the outputs of `eval --shard k/n` (k = 1..n) put back together into the folder a
//! single unsharded run would have written: the run folders copied in, then `results.json`,
//! `runs.csv`, the figures and `tables.md` written from the union in the sweep's order.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use super::Shard;
use super::results::{Results, RunKey, SweepHeader};
use super::sweep::write_outputs;
use crate::atomic_write::{create_folder, write_atomically};
use crate::input_file::MAX_RUN_FILE_BYTES;
use crate::report::Report;
use crate::rundir::RunDir;

/// Merges the shard folders `dirs` into `out` (which may hold them, but not be or lie inside
/// one: the merge would replace that shard's results) and returns the merged results.
/// Refuses shards of different sweeps, missing or repeated shards, and shards whose runs do
/// not match their slice.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Results> {
    if dirs.is_empty() {
        bail!("eval merge: no folders given (eval merge DIR... --out DIR)");
    }
    let shards: Vec<Results> = dirs
        .iter()
        .map(|d| Results::load(d))
        .collect::<Result<_>>()?;
    check_out_outside(dirs, out)?;
    let header = check_shards(dirs, &shards)?;
    let runs = collect_runs(dirs, &shards, &header)?;
    let _lock = crate::out_lock::OutLock::acquire(out)?;
    for (key, (report, dir)) in &runs {
        let name = header.run_dir_name(*key);
        let from = dir.join(&name);
        check_run_dir(&from, report)?;
        copy_run_dir(&from, &out.join(&name))?;
    }
    let mut baselines: Vec<super::BaselineDrive> = shards
        .iter()
        .flat_map(|s| s.baselines.iter().cloned())
        .collect();
    let world_order = |name: &str| header.worlds.iter().position(|w| w.name == name);
    baselines.sort_by(|a, b| {
        // The order of an unsharded sweep: world, seed, then blind before closed-loop.
        (world_order(&a.world), a.seed, &a.planner).cmp(&(
            world_order(&b.world),
            b.seed,
            &b.planner,
        ))
    });
    let results = Results {
        baselines,
        sweep: header,
        runs: runs.into_values().map(|(r, _)| r).collect(),
    };
    write_outputs(out, &results)?;
    Ok(results)
}

/// The sweep the shards are parts of (as one unsharded sweep): refuses shards of different
/// sweeps or shard counts, a shard given twice and missing shards.
fn check_shards(dirs: &[PathBuf], shards: &[Results]) -> Result<SweepHeader> {
    let first_dir = &dirs[0];
    let mut header = shards[0].sweep.clone();
    header.shard = Shard::WHOLE;
    let count = shards[0].sweep.shard.count;
    let mut seen: BTreeMap<usize, &Path> = BTreeMap::new();
    for (dir, shard) in dirs.iter().zip(shards) {
        let mut other = shard.sweep.clone();
        other.shard = Shard::WHOLE;
        if other != header {
            bail!(
                "{}: from a different sweep than {} (worlds, planners, seeds, flags or version differ)",
                dir.display(),
                first_dir.display()
            );
        }
        if shard.sweep.shard.count != count {
            bail!(
                "{}: shard {} does not belong with {} (shard {})",
                dir.display(),
                shard.sweep.shard,
                first_dir.display(),
                shards[0].sweep.shard
            );
        }
        if let Some(previous) = seen.insert(shard.sweep.shard.index, dir) {
            bail!(
                "shard {} given twice: {} and {}",
                shard.sweep.shard,
                previous.display(),
                dir.display()
            );
        }
    }
    let missing: Vec<String> = (1..=count)
        .filter(|k| !seen.contains_key(k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        bail!("eval merge: missing shard {}", missing.join(", "));
    }
    Ok(header)
}

/// Every run of the sweep by key, with the shard folder holding it: refuses a run outside its
/// shard's slice and a sweep with a run missing.
fn collect_runs<'a>(
    dirs: &'a [PathBuf],
    shards: &[Results],
    header: &SweepHeader,
) -> Result<BTreeMap<RunKey, (Report, &'a Path)>> {
    let mut runs: BTreeMap<RunKey, (Report, &Path)> = BTreeMap::new();
    for (dir, shard) in dirs.iter().zip(shards) {
        let expected = shard.sweep.shard_keys();
        for report in &shard.runs {
            let key = header
                .key_of(report)
                .filter(|k| expected.contains(k))
                .with_context(|| {
                    format!(
                        "{}: a run ({} {}) that is not in shard {}",
                        dir.display(),
                        report.world,
                        report.planner.as_ref().map_or("?", |p| p.algo.as_str()),
                        shard.sweep.shard
                    )
                })?;
            runs.insert(key, (report.clone(), dir));
        }
    }
    if let Some(key) = header
        .run_keys()
        .into_iter()
        .find(|k| !runs.contains_key(k))
    {
        bail!(
            "eval merge: run {} is missing (was a shard interrupted?)",
            header.run_dir_name(key)
        );
    }

    Ok(runs)
}

/// Refuses a run folder that is not the finished run its shard's results.json lists: files
/// missing or cut short, or a policy from another run (its digest differs).
fn check_run_dir(from: &Path, report: &Report) -> Result<()> {
    let run = RunDir::at(from.to_path_buf());
    if run.is_link() {
        bail!(
            "{} is a symbolic link; refusing to read a run through it",
            from.display()
        );
    }
    let stored = run.finished_report();
    let digest = |r: &Report| r.planner.as_ref().and_then(|p| p.policy_digest.clone());
    match stored {
        Some(stored) if digest(&stored).is_some() && digest(&stored) == digest(report) => Ok(()),
        _ => bail!(
            "{}: not the finished run its shard's results.json lists (a file missing, cut short, or from another run); rerun that shard with --resume",
            from.display()
        ),
    }
}

/// Refuses an `out` that is one of the shard folders `dirs` or lies inside one.
fn check_out_outside(dirs: &[PathBuf], out: &Path) -> Result<()> {
    // `out` may not exist yet: its nearest existing ancestor decides.
    let resolved = out
        .ancestors()
        .find_map(|a| a.canonicalize().ok().map(|c| (a, c)))
        .map(|(a, c)| c.join(out.strip_prefix(a).unwrap_or(Path::new(""))));
    let Some(resolved) = resolved else {
        return Ok(());
    };
    for dir in dirs {
        if let Ok(input) = dir.canonicalize()
            && resolved.starts_with(&input)
        {
            bail!(
                "eval merge: --out {} is inside the shard folder {}; the merge would replace its results (choose another --out)",
                out.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

/// Copies the files of one run folder (each atomically); nothing to do when both are the same.
fn copy_run_dir(from: &Path, to: &Path) -> Result<()> {
    let same = match (from.canonicalize(), to.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return Ok(());
    }
    let entries = std::fs::read_dir(from)
        .with_context(|| format!("cannot read run folder {}", from.display()))?;
    create_folder(to).with_context(|| format!("cannot create {}", to.display()))?;
    for entry in entries {
        let entry = entry?;
        if !entry.file_type()?.is_file() {
            continue;
        }
        let name = entry.file_name();
        // Leftover temporary files of an interrupted write are not part of the run.
        if name.to_string_lossy().starts_with('.') {
            continue;
        }
        let bytes = crate::input_file::read_regular(&entry.path(), MAX_RUN_FILE_BYTES)
            .with_context(|| format!("cannot read {}", entry.path().display()))?;
        write_atomically(&to.join(&name), &bytes)?;
    }
    Ok(())
}
