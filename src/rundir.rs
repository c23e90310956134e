//! The run folder `<world>__<algo>__<seed>/` that `train`, `run --out` and every `eval` run
//! write: its name, its files (config.json, episodes.csv, policy.safetensors, report.json,
//! each written atomically, report.json last; a world-set run writes set.json last instead)
//! and reading a finished run back.

use std::path::{Path, PathBuf};

use crate::atomic_write::{create_folder, write_atomically};
use crate::error::RunDirError;
use crate::input_file::{MAX_RUN_FILE_BYTES, read_regular_text};
use crate::report::Report;
use crate::rl::{EpisodeRecord, Policy, TrainOutcome};
use crate::world::is_plain_name;

/// The files of a run folder, in the order they are written.
pub const RUN_FILES: [&str; 4] = [
    "config.json",
    "episodes.csv",
    "policy.safetensors",
    "report.json",
];

/// A run folder inside an output folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunDir {
    path: PathBuf,
}

impl RunDir {
    /// The folder name of a run: `<world>__<algo>__<seed>`.
    ///
    /// ```
    /// assert_eq!(rover_sim::rundir::RunDir::name("complex", "iddqn", 3), "complex__iddqn__3");
    /// ```
    pub fn name(world: &str, algo: &str, seed: u64) -> String {
        format!("{world}__{algo}__{seed}")
    }

    /// The run folder of (world, algo, seed) under `out`. A world or planner name that could
    /// not be one plain path component (empty, `.`/`..`, a separator, a control character) is
    /// an error, so no name can write outside `out`.
    pub fn under(out: &Path, world: &str, algo: &str, seed: u64) -> Result<RunDir, RunDirError> {
        for (what, name) in [("world", world), ("planner", algo)] {
            RunDir::check_component(what, name)?;
        }
        Ok(RunDir {
            path: out.join(RunDir::name(world, algo, seed)),
        })
    }

    /// The run folder at `path` (to read a finished run back from a folder already named).
    pub fn at(path: PathBuf) -> RunDir {
        RunDir { path }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Checks, before any training, that the run can be written: the output folder exists or
    /// can be created and takes a file, and the run folder, if there, is a folder and no
    /// symbolic link.
    pub fn check_writable(&self) -> Result<(), RunDirError> {
        let out = crate::atomic_write::folder_of(&self.path);
        let failed = |path: &Path, cause| RunDirError::CreateFolder {
            path: path.to_path_buf(),
            cause,
        };
        // The output folder may be a link the user chose; what is inside it may not.
        if out.exists() && !out.is_dir() {
            let cause = std::io::Error::other("it exists and is not a folder");
            return Err(failed(out, cause));
        }
        std::fs::create_dir_all(out).map_err(|cause| failed(out, cause))?;
        let (_, probe) = crate::atomic_write::create_temporary(&out.join("probe"))
            .map_err(|cause| failed(out, cause))?;
        let _ = std::fs::remove_file(probe);
        crate::atomic_write::check_folder(&self.path)
            .map(|_| ())
            .map_err(|cause| failed(&self.path, cause))
    }

    /// Whether the folder is a symbolic link (never read or written through).
    pub fn is_link(&self) -> bool {
        std::fs::symlink_metadata(&self.path).is_ok_and(|m| m.file_type().is_symlink())
    }

    /// Writes the run's files; `grid` (cols, rows) and `world` go into the policy's metadata.
    pub fn write(
        &self,
        outcome: &TrainOutcome,
        report: &Report,
        grid: (usize, usize),
    ) -> Result<(), RunDirError> {
        self.write_training(outcome, grid, &report.world)?;
        self.write_last("report.json", report)
    }

    /// Writes a world-set run: config.json, episodes.csv, policy.safetensors (`label` as its
    /// world) and, last, `set.json` holding `summary`.
    pub fn write_set(
        &self,
        outcome: &TrainOutcome,
        summary: &serde_json::Value,
        grid: (usize, usize),
        label: &str,
    ) -> Result<(), RunDirError> {
        self.write_training(outcome, grid, label)?;
        self.write_last("set.json", summary)
    }

    /// The folder, config.json, episodes.csv and policy.safetensors.
    fn write_training(
        &self,
        outcome: &TrainOutcome,
        grid: (usize, usize),
        world: &str,
    ) -> Result<(), RunDirError> {
        create_folder(&self.path).map_err(|cause| RunDirError::CreateFolder {
            path: self.path.clone(),
            cause,
        })?;
        let io = RunDirError::Write;
        let config = serde_json::to_string_pretty(outcome.policy.config())?;
        write_atomically(&self.path.join("config.json"), config.as_bytes()).map_err(io)?;
        write_atomically(
            &self.path.join("episodes.csv"),
            episodes_csv(&outcome.episodes).as_bytes(),
        )
        .map_err(io)?;
        outcome
            .policy
            .save(&self.path.join("policy.safetensors"), grid, world)?;
        Ok(())
    }

    /// The file that marks the run finished, written after every other.
    fn write_last(&self, file: &str, value: &impl serde::Serialize) -> Result<(), RunDirError> {
        let text = serde_json::to_string_pretty(value)?;
        write_atomically(&self.path.join(file), text.as_bytes()).map_err(RunDirError::Write)
    }

    /// The report of a finished run (report.json is the last file a run writes; every other
    /// file must be there and whole), or `None` when the folder holds no finished run.
    pub fn finished_report(&self) -> Option<Report> {
        if self.is_link() || !RUN_FILES.iter().all(|f| self.path.join(f).is_file()) {
            return None;
        }
        let read = |file| read_regular_text(&self.path.join(file), MAX_RUN_FILE_BYTES).ok();
        let text = read("report.json")?;
        let report: Report = serde_json::from_str(&text).ok()?;
        // The other files must be whole too: one row per episode, a policy that loads.
        let episodes = read("episodes.csv")?;
        let rows = episodes.lines().count().saturating_sub(1);
        // The policy must be this run's: one copied in from another world, planner or seed,
        // or cut short, does not have the digest the report recorded.
        let policy = Policy::load(&self.path.join("policy.safetensors")).ok();
        let complete = report.planner.as_ref().is_some_and(|p| {
            p.episodes == rows
                && p.policy_digest.is_some()
                && p.policy_digest == policy.map(|(policy, _)| policy.digest())
        });
        complete.then_some(report)
    }
}

impl RunDir {
    /// Refuses a `what` (world, planner) name that cannot be one plain path component.
    pub fn check_component(what: &'static str, name: &str) -> Result<(), RunDirError> {
        if !is_plain_name(name) {
            return Err(RunDirError::BadName {
                what,
                name: name.escape_debug().to_string(),
            });
        }
        Ok(())
    }
}

/// The episode records as CSV (header + one row per episode).
pub fn episodes_csv(episodes: &[EpisodeRecord]) -> String {
    let mut csv = String::from(
        "episode,steps,return_train,return_paper,reached_goal,epsilon,mean_loss,greedy_path_length\n",
    );
    for e in episodes {
        let greedy = e
            .greedy_path_length
            .map(|g| g.to_string())
            .unwrap_or_default();
        let loss = if e.mean_loss.is_finite() {
            format!("{:.6}", e.mean_loss)
        } else {
            String::new()
        };
        csv.push_str(&format!(
            "{},{},{:.4},{:.4},{},{:.4},{},{}\n",
            e.episode,
            e.steps,
            e.return_train,
            e.return_paper,
            e.reached_goal,
            e.epsilon,
            loss,
            greedy
        ));
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_are_not_one_path_component_are_refused() {
        let out = Path::new("runs");
        let ok = RunDir::under(out, "complex", "iddqn", 2).unwrap();
        assert_eq!(ok.path(), Path::new("runs/complex__iddqn__2"));
        for bad in ["", ".", "..", "../escape", "a/b", "a\\b", "tab\there"] {
            assert!(
                matches!(
                    RunDir::under(out, bad, "iddqn", 1),
                    Err(RunDirError::BadName { what: "world", .. })
                ),
                "{bad:?}"
            );
        }
    }

    #[test]
    fn episodes_csv_has_one_row_per_episode_and_blank_loss_before_learning() {
        let record = |episode, loss| EpisodeRecord {
            episode,
            steps: 7,
            return_train: -0.35,
            return_paper: 1.25,
            reached_goal: true,
            epsilon: 0.5,
            mean_loss: loss,
            greedy_path_length: (episode == 2).then_some(6),
        };
        let csv = episodes_csv(&[record(1, f64::NAN), record(2, 0.125)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[1], "1,7,-0.3500,1.2500,true,0.5000,,");
        assert_eq!(lines[2], "2,7,-0.3500,1.2500,true,0.5000,0.125000,6");
    }
}
