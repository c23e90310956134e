//! Failures from outside: a full disk, read-only targets, a file where a folder should be, a
//! device as an output, Ctrl-C and SIGTERM at random moments of every long command, and
//! `--resume` over damaged run folders. Each checks the exit code, that no temporary file is
//! left, and that what was written verifies.
//!
//! The disk tests mount a small tmpfs and so need root; without it they print why they skip.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use super::{dqn_eval_args, rover_sim, spawn_rover_sim, stderr};

/// A tmpfs of `size` mounted at a new folder, unmounted on drop; `None` (with the reason
/// printed) when this process may not mount.
struct Tmpfs {
    dir: tempfile::TempDir,
}

impl Tmpfs {
    fn mount(options: &str) -> Option<Tmpfs> {
        let dir = tempfile::tempdir().unwrap();
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::piped())
            .output();
        match mounted {
            Ok(out) if out.status.success() => Some(Tmpfs { dir }),
            Ok(out) => {
                eprintln!(
                    "skipped: cannot mount a tmpfs (needs root): {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                );
                None
            }
            Err(e) => {
                eprintln!("skipped: no mount command: {e}");
                None
            }
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return found;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        // Symbolic links are not followed (a link to a parent would loop).
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            found.extend(files_under(&path));
        } else {
            found.push(path);
        }
    }
    found
}

/// No hidden temporary file of an atomic write is left anywhere under `dir`.
fn assert_no_temporary_files(dir: &Path) {
    let left: Vec<PathBuf> = files_under(dir)
        .into_iter()
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with('.') && n.contains(".tmp"))
        })
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// Every report.json and results.json under `dir` parses.
fn assert_written_files_parse(dir: &Path) {
    for file in files_under(dir) {
        let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name == "report.json" || name == "results.json" {
            let text = std::fs::read_to_string(&file).unwrap();
            serde_json::from_str::<serde_json::Value>(&text)
                .unwrap_or_else(|e| panic!("{} does not parse: {e}", file.display()));
        }
    }
}

fn assert_failed_cleanly(out: &Output, expect: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(
        err.matches("(os error").count() <= 1,
        "the cause printed once: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{e:?} in {err}");
    }
}

#[test]
fn a_full_disk_fails_with_the_file_named_and_leaves_no_partial_file() {
    let Some(disk) = Tmpfs::mount("size=12k") else {
        return;
    };
    let out_dir = disk.path().join("runs");
    let out = rover_sim(&[
        "train",
        "--world",
        "tiny.ron",
        "--episodes",
        "30",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_failed_cleanly(&out, &["No space left on device", "tiny__iddqn__1"]);
    assert_no_temporary_files(disk.path());
    assert!(!out_dir.join("tiny__iddqn__1/report.json").exists());

    let rrd = disk.path().join("big.rrd");
    let out = rover_sim(&[
        "--world",
        "tiny.ron",
        "--episodes",
        "40",
        "--save",
        rrd.to_str().unwrap(),
    ]);
    assert_failed_cleanly(&out, &["big.rrd"]);
    assert!(!rrd.exists());
    assert_no_temporary_files(disk.path());
}

#[test]
fn read_only_targets_are_refused_cleanly() {
    let Some(disk) = Tmpfs::mount("ro,size=64k") else {
        return;
    };
    let out = rover_sim(&[
        "train",
        "--world",
        "tiny.ron",
        "--episodes",
        "5",
        "--out",
        disk.path().join("runs").to_str().unwrap(),
    ]);
    assert_failed_cleanly(&out, &["Read-only file system"]);
    let rrd = disk.path().join("x.rrd");
    let out = rover_sim(&[
        "--world",
        "tiny.ron",
        "--pretrained",
        "--save",
        rrd.to_str().unwrap(),
    ]);
    assert_failed_cleanly(&out, &["Read-only file system"]);
}

#[test]
fn a_file_where_a_folder_should_be_and_a_device_as_output_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain-file");
    std::fs::write(&file, b"keep me").unwrap();
    let out = rover_sim(&[
        "train",
        "--world",
        "tiny.ron",
        "--episodes",
        "5",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_failed_cleanly(&out, &["plain-file"]);
    let out = rover_sim(&dqn_eval_args("tiny.ron", "1", "5", file.to_str().unwrap()));
    assert_failed_cleanly(&out, &["plain-file"]);
    assert_eq!(std::fs::read(&file).unwrap(), b"keep me");

    let out = rover_sim(&["--world", "tiny.ron", "--pretrained", "--save", "/dev/null"]);
    assert_failed_cleanly(&out, &["/dev/null", "not a regular file"]);
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    let left: Vec<_> = std::fs::read_dir("/dev")
        .unwrap()
        .flatten()
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with(".null.") && name.ends_with(".tmp")
        })
        .collect();
    assert!(left.is_empty(), "temporary files left in /dev: {left:?}");
}

/// A small xorshift generator seeded from the clock, so every test run tries other moments;
/// the seed is printed to replay a failure.
fn moments(count: usize) -> Vec<Duration> {
    let mut x = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64
        | 1;
    eprintln!("signal moments seed {x}");
    (0..count)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            Duration::from_millis(50 + x % 1500)
        })
        .collect()
}

#[test]
fn sigint_and_sigterm_at_random_moments_keep_what_finished_and_leave_no_partial_file() {
    let rerun = std::env::var_os("RERUN_BIN").map(PathBuf::from);
    let mut delays = moments(6).into_iter();
    for signal in ["INT", "TERM"] {
        for command in ["train", "run", "eval"] {
            let dir = tempfile::tempdir().unwrap();
            let out_dir = dir.path().join("out");
            let rrd = dir.path().join("log.rrd");
            let mut args: Vec<String> = match command {
                "train" => vec!["train", "--world", "tiny.ron", "--episodes", "100000"],
                "run" => vec!["--world", "tiny.ron", "--episodes", "100000", "--json"],
                _ => vec![
                    "eval",
                    "--world",
                    "tiny.ron",
                    "--algo",
                    "dqn,ddqn",
                    "--seeds",
                    "3",
                    "--episodes",
                    "300",
                    "--jobs",
                    "2",
                ],
            }
            .into_iter()
            .map(String::from)
            .collect();
            args.extend(["--out".to_string(), out_dir.display().to_string()]);
            if command == "run" {
                args.extend(["--save".to_string(), rrd.display().to_string()]);
            }
            let child = spawn_rover_sim(&args.iter().map(String::as_str).collect::<Vec<_>>());
            let delay = delays.next().unwrap();
            std::thread::sleep(delay);
            let _ = Command::new("kill")
                .args([&format!("-{signal}"), &child.id().to_string()])
                .status();
            let started = std::time::Instant::now();
            let out = child.wait_with_output().unwrap();
            let what = format!("{command} after SIG{signal} at {delay:?}");
            let err = stderr(&out);
            assert!(
                started.elapsed() < Duration::from_secs(20),
                "{what}: took {:?} to stop",
                started.elapsed()
            );
            assert!(!err.contains("panicked"), "{what}: {err}");
            // 130 when the signal came while working; 0 if the work had already finished.
            assert!(
                matches!(out.status.code(), Some(130) | Some(0)),
                "{what}: exit {:?}: {err}",
                out.status.code()
            );
            assert_no_temporary_files(dir.path());
            assert_written_files_parse(dir.path());
            if let (Some(bin), true) = (&rerun, rrd.exists()) {
                let verified = Command::new(bin)
                    .args(["rrd", "verify"])
                    .arg(&rrd)
                    .output()
                    .unwrap();
                assert!(verified.status.success(), "{what}: {}", stderr(&verified));
            }
        }
    }
}

fn eval_tiny(out: &Path, world: &str, resume: bool) -> Output {
    let mut args = dqn_eval_args(world, "3", "25", out.to_str().unwrap());
    if resume {
        args.push("--resume");
    }
    rover_sim(&args)
}

/// results.json without the wall-clock figures, which differ between runs.
fn results_without_times(dir: &Path) -> serde_json::Value {
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    for run in value["runs"].as_array_mut().unwrap() {
        run["planner"]["train_seconds"] = serde_json::Value::Null;
    }
    value
}

#[test]
fn resume_retrains_every_kind_of_damaged_run_and_matches_an_undamaged_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean");
    let out = eval_tiny(&clean, "tiny.ron", false);
    assert!(out.status.success(), "{}", stderr(&out));
    let expected = results_without_times(&clean);

    let damaged = dir.path().join("damaged");
    let out = eval_tiny(&damaged, "tiny.ron", false);
    assert!(out.status.success(), "{}", stderr(&out));
    let run = |seed: u64| damaged.join(format!("tiny__dqn__{seed}"));
    std::fs::remove_file(run(1).join("episodes.csv")).unwrap();
    let report = std::fs::read(run(2).join("report.json")).unwrap();
    std::fs::write(run(2).join("report.json"), &report[..report.len() / 2]).unwrap();
    std::fs::write(run(3).join("policy.safetensors"), b"not a policy").unwrap();
    let out = eval_tiny(&damaged, "tiny.ron", true);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        !err.contains("kept by --resume"),
        "every run was damaged: {err}"
    );
    assert_eq!(results_without_times(&damaged), expected);
    assert!(damaged.join("tables.md").is_file());

    // The same world name and the same summary figures, but a different map: the runs
    // trained on the old map must not be kept.
    let text = std::fs::read_to_string(super::repo("worlds/tiny.ron")).unwrap();
    let world = dir.path().join("tiny.ron");
    std::fs::write(&world, &text).unwrap();
    let out = eval_tiny(&damaged, world.to_str().unwrap(), true);
    assert!(
        stderr(&out).contains("kept by --resume"),
        "{}",
        stderr(&out)
    );
    let moved = mirror_obstacles(&text);
    assert_ne!(moved, text, "the edit changes the world");
    std::fs::write(&world, &moved).unwrap();
    let grid = |path: &Path| {
        let out = rover_sim(&["grid", "--world", path.to_str().unwrap(), "--json"]);
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    assert_eq!(
        grid(&world),
        grid(&super::repo("worlds/tiny.ron")),
        "the mirrored world has the same summary figures"
    );
    let out = eval_tiny(&damaged, world.to_str().unwrap(), true);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        !err.contains("kept by --resume"),
        "the world changed: {err}"
    );
}

/// The world mirrored across its diagonal: every `(x, y)` pair becomes `(y, x)`. Tiny's start
/// and goal lie on the diagonal and its arena is square, so the mirrored task has the same
/// blocked count and A* length (the same summary figures) on a different map.
fn mirror_obstacles(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find('(') {
        out.push_str(&rest[..=open]);
        rest = &rest[open + 1..];
        let pair = rest
            .find(')')
            .map(|close| &rest[..close])
            .and_then(|inside| {
                let (x, y) = inside.split_once(", ")?;
                (x.trim().parse::<f32>().is_ok() && y.trim().parse::<f32>().is_ok())
                    .then(|| format!("{}, {}", y.trim(), x.trim()))
            });
        if let Some(swapped) = pair {
            let close = rest.find(')').unwrap();
            out.push_str(&swapped);
            rest = &rest[close..];
        }
    }
    out.push_str(rest);
    out
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_stdout_is_an_error() {
    // `rover-sim grid | head -c 0`: the reader goes away before the map is written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_rover-sim"))
        .args(["grid", "--world", "complex.ron"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stderr(&out).is_empty(), "quietly: {}", stderr(&out));

    let Ok(full) = std::fs::File::create("/dev/full") else {
        eprintln!("skipped: no /dev/full on this machine");
        return;
    };
    for args in [
        &["grid", "--world", "tiny.ron", "--json"][..],
        &[
            "plan",
            "--world",
            "tiny.ron",
            "--policy",
            "assets/policies/tiny.safetensors",
            "--json",
        ],
        &[
            "train",
            "--world",
            "tiny.ron",
            "--episodes",
            "3",
            "--json",
            "--out",
        ],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut args: Vec<&str> = args.to_vec();
        let out_dir = dir.path().to_str().unwrap().to_string();
        if args.last() == Some(&"--out") {
            args.push(&out_dir);
        }
        let out = Command::new(env!("CARGO_BIN_EXE_rover-sim"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(full.try_clone().unwrap())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_failed_cleanly(&out, &["No space left on device"]);
    }
}
