//! The recording of one command, opened at the edge and passed down as `&RecordingStream`:
//! where it goes (a spawned viewer, a running one, an .rrd file, nowhere) and, for a file,
//! writing it to a temporary file that is renamed only when the command succeeded.

use std::path::PathBuf;

use anyhow::{Context, Result};
use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::atomic_write::{check_target, folder_of, temporary_path};

/// Where the Rerun log goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LogTarget {
    /// Spawn a viewer (the `rerun` executable on PATH) and stream to it.
    Spawn,
    /// Stream to a running viewer or server at this URL.
    Connect(String),
    /// Write an .rrd file.
    Save(PathBuf),
    /// No log at all.
    Off,
}

/// The recording of one run, opened at the edge of a command (the main job, `eval`'s
/// recordings). A saved log goes to a hidden temporary file beside its target, renamed by
/// [`Recording::finish`]; dropped unfinished (an error), the file is removed.
pub struct Recording {
    stream: RecordingStream,
    file: Option<PendingFile>,
}

struct PendingFile {
    tmp: PathBuf,
    path: PathBuf,
    done: bool,
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl Recording {
    /// Opens a log named `name` (the world, or an eval run) with the viewer layout
    /// `blueprint`.
    pub fn open(
        target: &LogTarget,
        name: &str,
        blueprint: rerun::blueprint::Blueprint,
    ) -> Result<Recording> {
        let builder = RecordingStreamBuilder::new(super::APP_ID)
            .recording_name(name)
            .with_blueprint(blueprint);
        let (stream, file) = match target {
            LogTarget::Off => (RecordingStream::disabled(), None),
            LogTarget::Spawn => (
                builder
                    .spawn()
                    .context("cannot spawn the Rerun viewer (`rerun` on PATH)")?,
                None,
            ),
            LogTarget::Connect(url) => (
                builder
                    .connect_grpc_opts(url.clone())
                    .with_context(|| format!("--connect {url}"))?,
                None,
            ),
            LogTarget::Save(path) => {
                let dir = folder_of(path);
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                path.file_name()
                    .and_then(|n| n.to_str())
                    .with_context(|| format!("{}: not a file name", path.display()))?;
                check_target(path)?;
                let tmp = temporary_path(path);
                let pending = PendingFile {
                    tmp: tmp.clone(),
                    path: path.clone(),
                    done: false,
                };
                // Rows wait up to 10 s to share a chunk (the default 200 ms gives one chunk
                // per training episode: most of a long run's file would be chunk headers).
                let stream = builder
                    .batcher_config(rerun::log::ChunkBatcherConfig {
                        flush_tick: std::time::Duration::from_secs(10),
                        ..rerun::log::ChunkBatcherConfig::DEFAULT
                    })
                    .save(&tmp)
                    .with_context(|| format!("cannot write {}", path.display()))?;
                (stream, Some(pending))
            }
        };
        // The wall-clock timelines would only clutter the time panel and the file.
        stream.set_log_time_enabled(false);
        stream.set_log_tick_enabled(false);
        Ok(Recording { stream, file })
    }

    /// The stream to log to (the `log_*` functions of this module take it).
    pub fn stream(&self) -> &RecordingStream {
        &self.stream
    }

    /// Flushes everything (a saved file gets its footer), then moves a saved file into place;
    /// returns its path.
    pub fn finish(mut self) -> Result<Option<PathBuf>> {
        self.stream
            .flush_blocking()
            .context("cannot flush the Rerun log")?;
        self.stream.finalize_deferred_sinks();
        let file = self.file.take();
        drop(self.stream);
        let Some(mut file) = file else {
            return Ok(None);
        };
        std::fs::rename(&file.tmp, &file.path)
            .with_context(|| format!("cannot write {}", file.path.display()))?;
        file.done = true;
        Ok(Some(file.path.clone()))
    }
}
