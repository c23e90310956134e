//! [`OutLock`]: one writer at a time in an output folder. `train`, `eval` (sweep, shard,
//! held-out benchmark, merge) and `run --out` hold an exclusive advisory lock on
//! `OUT/.rover-sim.lock` for as long as they run; a second command into the same folder is
//! refused at once instead of interleaving its files with the first one's. The lock goes
//! with the process (the kernel drops it on exit, even on a crash); the empty file stays.

use std::fs::File;
use std::path::{Path, PathBuf};

use crate::error::OutLockError;

/// The lock file's name inside the output folder.
pub const LOCK_FILE: &str = ".rover-sim.lock";

/// The held lock; dropping it releases the folder.
#[derive(Debug)]
pub struct OutLock {
    _file: File,
    path: PathBuf,
}

impl OutLock {
    /// Creates `out` if needed and locks it, or says who holds it.
    pub fn acquire(out: &Path) -> Result<OutLock, OutLockError> {
        let path = out.join(LOCK_FILE);
        let failed = |cause: std::io::Error| OutLockError::Io {
            path: path.clone(),
            cause,
        };
        if out.exists() && !out.is_dir() {
            return Err(OutLockError::Io {
                path: out.to_path_buf(),
                cause: std::io::Error::other("it exists and is not a folder"),
            });
        }
        std::fs::create_dir_all(out).map_err(failed)?;
        if std::fs::symlink_metadata(&path).is_ok_and(|m| !m.is_file()) {
            return Err(failed(std::io::Error::other(
                "it is not a regular file (a link?); remove it",
            )));
        }
        let file = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(failed)?;
        match file.try_lock() {
            Ok(()) => Ok(OutLock { _file: file, path }),
            Err(std::fs::TryLockError::WouldBlock) => Err(OutLockError::Held {
                out: out.to_path_buf(),
            }),
            Err(std::fs::TryLockError::Error(cause)) => Err(failed(cause)),
        }
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_writer_is_refused_until_the_first_is_done() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let first = OutLock::acquire(&out).unwrap();
        let err = OutLock::acquire(&out).unwrap_err().to_string();
        assert!(err.contains("another rover-sim"), "{err}");
        drop(first);
        let again = OutLock::acquire(&out).unwrap();
        assert_eq!(again.path(), out.join(LOCK_FILE));
    }
}
