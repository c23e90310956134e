//! `record=`: an environment's episodes logged to Rerun (an .rrd file, or a viewer at a
//! `rerun+http://` address) as they run, through the library's [`EpisodeLog`].

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use rover_sim::gym::{DriveGym, GridGym};
use rover_sim::viz::{EpisodeLog, LogTarget, Recording, blueprint};

/// An open recording and what it keeps between steps.
pub struct Log {
    recording: Recording,
    episodes: EpisodeLog,
}

fn failed(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("record: {e}"))
}

impl Log {
    /// Opens `target` (a file path, or a `rerun+http://` address of a running viewer) for
    /// the world `name`, its views on `timeline`.
    pub fn open(target: &str, name: &str, timeline: &str) -> PyResult<Log> {
        let target = if target.starts_with("rerun+http://") || target.starts_with("rerun://") {
            LogTarget::Connect(target.to_string())
        } else {
            LogTarget::Save(target.into())
        };
        let recording = Recording::open(&target, name, blueprint(&[], timeline))
            .map_err(|e| failed(format!("{e:#}")))?;
        Ok(Log {
            recording,
            episodes: EpisodeLog::new(),
        })
    }

    /// Logs the grid environment now (a new episode when `reset`).
    pub fn grid(&mut self, gym: &GridGym, reset: bool) -> PyResult<()> {
        let rec = self.recording.stream();
        let done = if reset {
            self.episodes.grid_reset(rec, gym)
        } else {
            self.episodes.grid_step(rec, gym)
        };
        done.map_err(failed)
    }

    /// Logs the drive now (a new episode when `reset`).
    pub fn drive(&mut self, gym: &DriveGym, reset: bool) -> PyResult<()> {
        let rec = self.recording.stream();
        let done = if reset {
            self.episodes.drive_reset(rec, gym)
        } else {
            self.episodes.drive_step(rec, gym)
        };
        done.map_err(failed)
    }

    /// Flushes and, for a file, renames it into place.
    pub fn finish(self) -> PyResult<()> {
        self.recording
            .finish()
            .map(|_| ())
            .map_err(|e| failed(format!("{e:#}")))
    }
}
