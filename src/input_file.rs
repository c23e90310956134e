//! Reading an input file (a world, a policy, a run folder's files) without trusting it: only a
//! regular file is opened (a pipe would block for ever, a device such as `/dev/zero` never
//! ends), and the size limit holds while reading, not only in the size the file system
//! reports, so a file that grows or lies about its size stops at the limit.

use std::io::Read;
use std::path::Path;

/// The limit on a file of an output folder read back (results.json, a run's report.json and
/// episodes.csv, any file `eval merge` copies): the largest sweeps write a few MiB.
pub const MAX_RUN_FILE_BYTES: u64 = 1 << 30;

/// The bytes of the regular file at `path` (a symbolic link to one is followed), or an error
/// if it is something else or holds more than `limit` bytes.
pub fn read_regular(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a folder, a pipe or a device); give a file",
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len().min(limit) as usize);
    std::fs::File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("more than the {limit}-byte limit"),
        ));
    }
    Ok(bytes)
}

/// [`read_regular`] as UTF-8 text.
pub fn read_regular_text(path: &Path, limit: u64) -> std::io::Result<String> {
    String::from_utf8(read_regular(path, limit)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pipes_devices_and_folders_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let err = read_regular(&fifo, 100).unwrap_err();
            assert!(err.to_string().contains("not a regular file"), "{err}");
        }
        for path in [Path::new("/dev/zero"), dir.path()] {
            let err = read_regular(path, 100).unwrap_err();
            assert!(err.to_string().contains("not a regular file"), "{err}");
        }
    }

    #[test]
    fn the_limit_holds_while_reading() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("f");
        std::fs::write(&file, [7u8; 101]).unwrap();
        assert_eq!(read_regular(&file, 101).unwrap().len(), 101);
        let err = read_regular(&file, 100).unwrap_err();
        assert!(err.to_string().contains("100-byte limit"), "{err}");
    }
}
