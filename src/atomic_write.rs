//! Writing an output file so that no reader ever sees it half-written: the bytes go to a hidden
//! temporary file beside the target, which is renamed over it only once complete. On any
//! failure the temporary file is removed, and a target that exists but is not a regular file
//! (a folder, a device, a pipe) is refused rather than replaced.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The hidden temporary file `path` is written through: `.<name>.tmp<pid>` in the same folder
/// (the same file system, so the rename is atomic).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    folder_of(path).join(format!(".{name}.tmp{}", std::process::id()))
}

/// The folder a file is written in (`.` for a bare file name).
pub fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Refuses a target that exists and is not a regular file.
pub fn check_target(path: &Path) -> std::io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if !meta.is_file() => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{} exists and is not a regular file; refusing to replace it",
                path.display()
            ),
        )),
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename (creating the folder).
/// Errors name the path.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let with_path = |e: std::io::Error| {
        std::io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display()))
    };
    check_target(path)?;
    std::fs::create_dir_all(folder_of(path)).map_err(with_path)?;
    let tmp = temporary_path(path);
    let written = std::fs::File::create(&tmp).and_then(|mut file| {
        file.write_all(bytes)?;
        file.sync_data()
    });
    let renamed = written.and_then(|()| std::fs::rename(&tmp, path));
    if renamed.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    renamed.map_err(with_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_through_a_temporary_file_and_leaves_only_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("sub/report.json");
        write_atomically(&target, b"first").unwrap();
        write_atomically(&target, b"second").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(dir.path().join("sub"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["report.json"]);
        assert_eq!(
            temporary_path(&target),
            dir.path()
                .join(format!("sub/.report.json.tmp{}", std::process::id()))
        );
    }

    #[test]
    fn a_target_that_is_not_a_regular_file_is_refused_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("taken");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("inside"), b"x").unwrap();
        let err = write_atomically(&target, b"bytes").unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
        assert!(target.join("inside").is_file());
        assert!(!temporary_path(&target).exists());
    }

    #[test]
    fn a_write_that_fails_midway_leaves_no_temporary_file() {
        // /dev/full accepts the open and fails every write with ENOSPC.
        let full = Path::new("/dev/full");
        if !full.exists() {
            eprintln!("skipped: no /dev/full on this machine");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.bin");
        // Stand the temporary file in for /dev/full through a symlink, so the write fails
        // the way it does on a full disk.
        std::os::unix::fs::symlink(full, temporary_path(&target)).unwrap();
        let err = write_atomically(&target, &[0u8; 4096]).unwrap_err();
        assert!(err.to_string().contains("out.bin"), "{err}");
        assert!(!target.exists());
        assert!(std::fs::symlink_metadata(temporary_path(&target)).is_err());
    }
}
