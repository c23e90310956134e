//! The recording of one command, opened at the edge and passed down as `&RecordingStream`:
//! where it goes (a spawned viewer, a running one, an .rrd file, nowhere) and, for a file,
//! writing it to a temporary file that is renamed only when the command succeeded.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use rerun::sink::SinkFlushError;
use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::atomic_write::{check_target, create_temporary, folder_of};
use crate::error::Interrupted;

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
    /// The viewer's address, for a streamed log.
    viewer: Option<String>,
    stop: Option<Arc<AtomicBool>>,
}

/// How long the final flush may wait for a viewer before the log is given up.
pub const VIEWER_TIMEOUT: Duration = Duration::from_secs(10);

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
                // Created exclusively here (no planted link is followed); the stream then
                // writes the file it names.
                let (_, tmp) = create_temporary(path)
                    .with_context(|| format!("cannot write {}", path.display()))?;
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
                    .map_err(|e| {
                        anyhow::anyhow!("cannot write {}: {}", path.display(), innermost(&e))
                    })?;
                (stream, Some(pending))
            }
        };
        // The wall-clock timelines would only clutter the time panel and the file.
        stream.set_log_time_enabled(false);
        stream.set_log_tick_enabled(false);
        let viewer = match target {
            LogTarget::Spawn => Some("the spawned viewer".to_string()),
            LogTarget::Connect(url) => Some(url.clone()),
            LogTarget::Save(_) | LogTarget::Off => None,
        };
        Ok(Recording {
            stream,
            file,
            viewer,
            stop: None,
        })
    }

    /// The stream to log to (the `log_*` functions of this module take it).
    pub fn stream(&self) -> &RecordingStream {
        &self.stream
    }

    /// Gives up waiting for a viewer in [`Recording::finish`] as soon as `flag` is set.
    pub fn stop_on(mut self, flag: Arc<AtomicBool>) -> Recording {
        self.stop = Some(flag);
        self
    }

    fn stopped(&self) -> bool {
        self.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst))
    }

    /// Flushes everything (a saved file gets its footer), then moves a saved file into place;
    /// returns its path. A viewer that takes in nothing for [`VIEWER_TIMEOUT`] (none listens
    /// at the address, say), or Ctrl-C while waiting for it, ends the wait with an error.
    pub fn finish(mut self) -> Result<Option<PathBuf>> {
        if let Some(viewer) = self.viewer.take() {
            let started = Instant::now();
            loop {
                match self.stream.flush_with_timeout(Duration::from_millis(200)) {
                    Ok(()) => break,
                    Err(SinkFlushError::Timeout)
                        if started.elapsed() < VIEWER_TIMEOUT && !self.stopped() =>
                    {
                        continue;
                    }
                    Err(e) => {
                        let stopped = self.stopped();
                        // Dropping the stream would wait for the viewer again, without end.
                        std::mem::forget(self.stream);
                        if stopped {
                            return Err(Interrupted(format!(
                                "interrupted while the Rerun log was delivered to {viewer}"
                            ))
                            .into());
                        }
                        bail!(
                            "the Rerun log could not be delivered to {viewer} ({e}; waited {:.0} s): is a viewer running there?",
                            started.elapsed().as_secs_f64()
                        );
                    }
                }
            }
        }
        if let Err(e) = self.stream.flush_blocking() {
            let target = self.file.as_ref().map_or("the Rerun log".to_string(), |f| {
                f.path.display().to_string()
            });
            bail!("cannot write {target}: {e} (is the disk full?)");
        }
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

/// The innermost cause of an error: Rerun's sink errors repeat their cause at every level.
fn innermost(error: &(dyn std::error::Error + 'static)) -> String {
    let mut cause = error;
    while let Some(next) = cause.source() {
        cause = next;
    }
    cause.to_string()
}
