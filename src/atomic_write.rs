//! Writing an output so that no reader ever sees it half-written and no planted link redirects
//! it: the bytes go to a hidden temporary file beside the target, created exclusively under an
//! unpredictable name (so a symbolic link planted at that name is refused, never followed),
//! and renamed over the target only once complete. On any failure the temporary file is
//! removed. A target that exists but is not a regular file (a folder, a link, a device, a
//! pipe) is refused rather than replaced, and so is a folder rover-sim creates inside an
//! output folder when something already there is a link ([`create_folder`]).

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Tries at an unused temporary name before giving up (each name is random, so a clash
/// means something is planting files at the names as fast as they are drawn).
const NAME_TRIES: usize = 16;

/// The folder a file is written in (`.` for a bare file name).
pub fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Refuses a target that exists and is not a regular file (a symbolic link included).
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

/// Creates the folder `path` (and its parents) for rover-sim's outputs, refusing when `path`
/// is a symbolic link or something other than a folder: a run folder or `figures/` that is a
/// link would have every file written through it, outside the output folder.
pub fn create_folder(path: &Path) -> std::io::Result<()> {
    if check_folder(path)? {
        return Ok(());
    }
    std::fs::create_dir_all(path)
}

/// Whether the folder `path` exists (`false`: not yet); an error when a symbolic link or
/// something other than a folder stands there.
pub fn check_folder(path: &Path) -> std::io::Result<bool> {
    let refused = |why| Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, why));
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => {
            refused("it is a symbolic link; refusing to write through it")
        }
        Ok(meta) if !meta.is_dir() => refused("it exists and is not a folder"),
        Ok(_) => Ok(true),
        Err(_) => Ok(false),
    }
}

/// Creates the temporary file for `path`: `.<name>.<random>.tmp` in the same folder (the same
/// file system, so the rename is atomic), opened exclusively: an existing file or link at the
/// name is refused, and another name drawn.
pub fn create_temporary(path: &Path) -> std::io::Result<(File, PathBuf)> {
    create_temporary_ending(path, ".tmp")
}

/// [`create_temporary`] with the name ending in `ending` (`.tmp.png` for a writer that picks
/// its format by extension).
pub fn create_temporary_ending(path: &Path, ending: &str) -> std::io::Result<(File, PathBuf)> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let folder = folder_of(path);
    let mut last = None;
    for _ in 0..NAME_TRIES {
        let tmp = folder.join(format!(".{name}.{:016x}{ending}", rand::random::<u64>()));
        match File::options().write(true).create_new(true).open(&tmp) {
            Ok(file) => return Ok((file, tmp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no temporary name")))
}

/// Writes `bytes` to `path` through a temporary file and a rename (creating the folder).
/// Errors name the path.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_through(path, bytes, create_temporary)
}

/// [`write_atomically`] with the temporary file made by `create`.
fn write_through(
    path: &Path,
    bytes: &[u8],
    create: impl FnOnce(&Path) -> std::io::Result<(File, PathBuf)>,
) -> std::io::Result<()> {
    let with_path = |e: std::io::Error| {
        std::io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display()))
    };
    check_target(path)?;
    std::fs::create_dir_all(folder_of(path)).map_err(with_path)?;
    let (mut file, tmp) = create(path).map_err(with_path)?;
    let renamed = file
        .write_all(bytes)
        .and_then(|()| file.sync_data())
        .and_then(|()| std::fs::rename(&tmp, path));
    if renamed.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    renamed.map_err(with_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names_in(dir: &Path) -> Vec<String> {
        let mut names: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn writes_through_a_temporary_file_and_leaves_only_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("sub/report.json");
        write_atomically(&target, b"first").unwrap();
        write_atomically(&target, b"second").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"second");
        assert_eq!(names_in(&dir.path().join("sub")), ["report.json"]);
    }

    #[test]
    fn temporary_names_are_unpredictable_and_never_follow_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("x.ron");
        let (_, a) = create_temporary(&target).unwrap();
        let (_, b) = create_temporary(&target).unwrap();
        assert_ne!(a, b);
        let name = a.file_name().unwrap().to_str().unwrap();
        assert!(
            name.starts_with(".x.ron.") && name.ends_with(".tmp"),
            "{name}"
        );
        // A link planted at a name is refused by the exclusive create, not written through.
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"keep").unwrap();
        let planted = dir.path().join(".planted.tmp");
        std::os::unix::fs::symlink(&victim, &planted).unwrap();
        let err = File::options()
            .write(true)
            .create_new(true)
            .open(&planted)
            .unwrap_err();
        assert_eq!(err.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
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
        assert_eq!(names_in(dir.path()), ["taken"]);
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(target.join("inside"), &link).unwrap();
        let err = write_atomically(&link, b"bytes").unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
        assert_eq!(std::fs::read(target.join("inside")).unwrap(), b"x");
    }

    #[test]
    fn a_folder_that_is_a_link_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let elsewhere = dir.path().join("elsewhere");
        std::fs::create_dir(&elsewhere).unwrap();
        let run = dir.path().join("out/run");
        std::fs::create_dir(dir.path().join("out")).unwrap();
        std::os::unix::fs::symlink(&elsewhere, &run).unwrap();
        let err = create_folder(&run).unwrap_err();
        assert!(err.to_string().contains("symbolic link"), "{err}");
        create_folder(&dir.path().join("out/fresh/deeper")).unwrap();
        assert!(dir.path().join("out/fresh/deeper").is_dir());
    }

    #[test]
    fn a_write_that_fails_midway_leaves_no_temporary_file() {
        // /dev/full accepts the open and fails every write with ENOSPC, as a full disk does.
        let full = Path::new("/dev/full");
        if !full.exists() {
            eprintln!("skipped: no /dev/full on this machine");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.bin");
        let err = write_through(&target, &[0u8; 4096], |path| {
            let (_, tmp) = create_temporary(path)?;
            Ok((File::options().write(true).open(full)?, tmp))
        })
        .unwrap_err();
        assert!(err.to_string().contains("out.bin"), "{err}");
        assert!(
            names_in(dir.path()).is_empty(),
            "{:?}",
            names_in(dir.path())
        );
    }
}
