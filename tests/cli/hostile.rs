//! Hostile input, round two, through the real binary: links planted in output folders, a
//! second writer in the same folder, a merge into its own input, the Slurm script's arguments,
//! inputs that are not regular files, and options without bounds.

use std::path::Path;
use std::process::Command;

use super::{assert_refused, ctrl_c, dqn_eval_args, repo, rover_sim, spawn_rover_sim, stderr};

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn a_run_folder_that_is_a_link_is_refused_before_training_and_its_target_kept() {
    let dir = tempfile::tempdir().unwrap();
    let (out, elsewhere) = (dir.path().join("o"), dir.path().join("v"));
    std::fs::create_dir_all(&out).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::write(elsewhere.join("report.json"), b"someone else's").unwrap();
    std::os::unix::fs::symlink(&elsewhere, out.join("tiny__dqn__1")).unwrap();
    let train = [
        "train",
        "--world",
        "tiny",
        "--algo",
        "dqn",
        "--episodes",
        "20",
        "--out",
        s(&out),
    ];
    assert_refused(&train, "symbolic link");
    let mut eval = dqn_eval_args("tiny", "1", "20", s(&out));
    eval.push("--resume");
    assert_refused(&eval, "symbolic link");
    let names: Vec<_> = std::fs::read_dir(&elsewhere).unwrap().flatten().collect();
    assert_eq!(names.len(), 1, "nothing written through the link");
    assert_eq!(
        std::fs::read(elsewhere.join("report.json")).unwrap(),
        b"someone else's"
    );
}

#[test]
fn an_output_that_is_a_link_is_refused_and_its_target_kept() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, b"keep").unwrap();
    let link = dir.path().join("x.ron");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    assert_refused(&["gen", "rocks", "--out", s(&link)], "not a regular file");
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
}

#[test]
fn a_file_as_the_output_folder_is_refused_before_any_training() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f");
    std::fs::write(&file, b"").unwrap();
    // A budget that would train for hours: the refusal has to come before it.
    assert_refused(
        &[
            "train",
            "--world",
            "complex",
            "--algo",
            "iddqn",
            "--episodes",
            "10000000",
            "--out",
            s(&file),
        ],
        "not a folder",
    );
}

#[test]
fn a_second_writer_into_one_output_folder_is_refused_while_the_first_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shared");
    let first = spawn_rover_sim(&[
        "eval",
        "--world",
        "complex",
        "--algo",
        "iddqn",
        "--seeds",
        "2",
        "--jobs",
        "1",
        "--out",
        s(&out),
    ]);
    // Wait until the first holds the lock (its first line says it started its runs).
    let lock = out.join(".rover-sim.lock");
    for _ in 0..200 {
        if lock.exists() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(25));
    }
    let second = dqn_eval_args("tiny", "1", "5", s(&out));
    let refused = rover_sim(&second);
    let first_out = ctrl_c(first);
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    assert!(
        stderr(&refused).contains("another rover-sim"),
        "{}",
        stderr(&refused)
    );
    assert_eq!(first_out.status.code(), Some(130), "{}", stderr(&first_out));
    // Once the first is gone the folder is free again.
    let after = rover_sim(&second);
    assert!(after.status.success(), "{}", stderr(&after));
}

#[test]
fn a_merge_into_one_of_its_shards_is_refused_and_the_shard_kept() {
    let dir = tempfile::tempdir().unwrap();
    let (a1, a2) = two_shards(dir.path());
    let before = std::fs::read(a1.join("results.json")).unwrap();
    for into in [a1.clone(), a1.join("inner")] {
        assert_refused(
            &["eval", "merge", s(&a1), s(&a2), "--out", s(&into)],
            "inside the shard folder",
        );
    }
    assert_eq!(std::fs::read(a1.join("results.json")).unwrap(), before);
    let merged = dir.path().join("merged");
    let out = rover_sim(&["eval", "merge", s(&a1), s(&a2), "--out", s(&merged)]);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// Runs the Slurm script (no Slurm needed for these) and returns (exit code, stderr).
fn slurm_script(args: &[&str], tasks: Option<&str>) -> (Option<i32>, String) {
    let mut command = Command::new("bash");
    command
        .arg(repo("scripts/slurm-eval.sh"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env("ROVER_SIM", "/bin/false");
    if let Some(t) = tasks {
        command.env("TASKS", t);
    }
    let out = command.output().unwrap();
    (out.status.code(), stderr(&out))
}

#[test]
fn the_slurm_script_refuses_an_empty_out_and_bad_arguments_and_helps() {
    let (code, err) = slurm_script(&["local", ""], None);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("OUT is empty"), "{err}");
    for bad in ["-h-not", "--bogus"] {
        let (code, err) = slurm_script(&[bad], None);
        assert_eq!(code, Some(2), "{bad}: {err}");
    }
    let (code, err) = slurm_script(&["local", "runs/x"], Some("abc"));
    assert_eq!(code, Some(2));
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let (code, err) = slurm_script(&[], None);
    assert_eq!(code, Some(2));
    assert!(err.contains("Slurm array task"), "{err}");
    let help = Command::new("bash")
        .arg(repo("scripts/slurm-eval.sh"))
        .arg("--help")
        .output()
        .unwrap();
    assert_eq!(help.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&help.stdout).contains("slurm-eval.sh submit"));
}

#[test]
fn pipes_and_devices_as_inputs_are_refused_without_blocking_or_filling_memory() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    for input in [s(&fifo), "/dev/zero"] {
        assert_refused(&["grid", "--world", input], "not a regular file");
        assert_refused(
            &["plan", "--world", "tiny", "--policy", input],
            "not a regular file",
        );
    }
}

#[test]
fn unbounded_counts_and_sizes_are_refused() {
    let policy = "assets/policies/crossing.safetensors";
    for n in ["0", "4294967296", "18446744073709551615"] {
        assert_refused(
            &[
                "plan",
                "--world",
                "crossing",
                "--policy",
                policy,
                "--among-movers",
                n,
            ],
            "must be between 1 and 100000",
        );
    }
    for coarse in ["2", "1000"] {
        let set = format!(r#"encoding={{"kind":"egocentric","k":9,"coarse":{coarse}}}"#);
        let dir = tempfile::tempdir().unwrap();
        assert_refused(
            &[
                "train",
                "--world",
                "gen:rocks:0..3",
                "--algo",
                "iddqn",
                "--set",
                &set,
                "--out",
                s(dir.path()),
            ],
            "encoding.coarse must be 0 or odd and at most 15",
        );
    }
    for seeds in ["0", "100001"] {
        let dir = tempfile::tempdir().unwrap();
        assert_refused(
            &[
                "eval",
                "--world",
                "gen:rocks:0..2",
                "--test",
                "gen:rocks:1000000..1000002",
                "--algo",
                "iddqn",
                "--seeds",
                seeds,
                "--out",
                s(dir.path()),
            ],
            "--seeds",
        );
    }
}

/// `eval` of `world` with dqn, seeds 1..=2, 10 episodes, into `out` (a shard, or --resume).
fn eval_small(world: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = dqn_eval_args(world, "2", "10", s(out));
    args.extend_from_slice(extra);
    rover_sim(&args)
}

/// The two shards of `eval_small("tiny", ...)` in `dir/s1` and `dir/s2`.
fn two_shards(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let shard = |k: &str| dir.join(format!("s{k}"));
    for k in ["1", "2"] {
        let out = eval_small("tiny", &shard(k), &["--shard", &format!("{k}/2")]);
        assert!(out.status.success(), "{}", stderr(&out));
    }
    (shard("1"), shard("2"))
}

#[test]
fn a_run_folder_holding_another_runs_policy_is_retrained_by_resume_and_refused_by_merge() {
    let dir = tempfile::tempdir().unwrap();
    let (tiny, other) = (dir.path().join("tiny"), dir.path().join("other"));
    assert!(eval_small("tiny", &tiny, &[]).status.success());
    assert!(
        eval_small("tiny", &other, &["--set", "learning_rate=0.002"])
            .status
            .success()
    );
    // Seed 2's policy, and one trained with another learning rate, put into seed 1's folder.
    let run = tiny.join("tiny__dqn__1/policy.safetensors");
    std::fs::copy(tiny.join("tiny__dqn__2/policy.safetensors"), &run).unwrap();
    let resumed = eval_small("tiny", &tiny, &["--resume"]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let log = stderr(&resumed);
    let line = |seed: &str| {
        log.lines()
            .find(|l| l.contains(seed))
            .unwrap_or("")
            .to_string()
    };
    assert!(line("seed 2:").contains("kept by --resume"), "{log}");
    assert!(!line("seed 1:").contains("kept by --resume"), "{log}");
    let fresh = std::fs::read(&run).unwrap();
    assert_ne!(
        fresh,
        std::fs::read(tiny.join("tiny__dqn__2/policy.safetensors")).unwrap()
    );

    two_shards(dir.path());
    std::fs::copy(
        other.join("tiny__dqn__1/policy.safetensors"),
        dir.path().join("s1/tiny__dqn__1/policy.safetensors"),
    )
    .unwrap();
    let (s1, s2, merged) = (
        dir.path().join("s1"),
        dir.path().join("s2"),
        dir.path().join("m"),
    );
    assert_refused(
        &["eval", "merge", s(&s1), s(&s2), "--out", s(&merged)],
        "not the finished run its shard's results.json lists",
    );
    assert!(!merged.join("results.json").exists());
}

/// Sends `signal` to a running child after `after` and returns its exit code and stderr.
fn signalled(args: &[&str], signal: &str, after: std::time::Duration) -> (Option<i32>, String) {
    let child = spawn_rover_sim(args);
    std::thread::sleep(after);
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    (out.status.code(), stderr(&out))
}

#[test]
fn a_signal_during_any_command_exits_with_130() {
    let policy = "assets/policies/crossing.safetensors";
    let long_plan = [
        "plan",
        "--world",
        "crossing",
        "--policy",
        policy,
        "--among-movers",
        "100000",
    ];
    for signal in ["-TERM", "-HUP", "-INT"] {
        let (code, err) = signalled(&long_plan, signal, std::time::Duration::from_millis(700));
        assert_eq!(code, Some(130), "{signal}: {err}");
        assert!(err.contains("interrupted"), "{err}");
    }
}

#[test]
fn an_interrupted_held_out_benchmark_exits_with_130() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "eval",
        "--world",
        "gen:rocks:0..4",
        "--test",
        "gen:rocks:1000000..1000004",
        "--algo",
        "iddqn",
        "--seeds",
        "50",
        "--jobs",
        "1",
        "--out",
        s(dir.path()),
    ];
    let (code, err) = signalled(&args, "-INT", std::time::Duration::from_millis(1500));
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(!dir.path().join("held-out.json").exists());
}

#[test]
fn options_that_would_have_no_effect_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = s(dir.path());
    for key in [
        "max_episode_steps=7",
        "exploring_starts=0.5",
        "grid_movers=true",
    ] {
        assert_refused(
            &[
                "train",
                "--world",
                "gen:rocks:0..3",
                "--set",
                key,
                "--out",
                out,
            ],
            "world-set training does not use it",
        );
    }
    assert_refused(
        &[
            "train",
            "--world",
            "tiny",
            "--random-endpoints",
            "NaN",
            "--out",
            out,
        ],
        "--random-endpoints is for a world set",
    );
    assert_refused(
        &[
            "train",
            "--world",
            "tiny",
            "--set",
            "grid_movers=true",
            "--out",
            out,
        ],
        "tiny has no movers",
    );
    for flag in [["--random-endpoints", "0.3"], ["--drive-sample", "3"]] {
        assert_refused(
            &[
                "eval", "--world", "tiny", "--algo", "dqn", flag[0], flag[1], "--out", out,
            ],
            "is for the held-out benchmark",
        );
    }
    assert_refused(
        &[
            "drive",
            "--world",
            "tiny",
            "--replan",
            "--nav",
            "memory_s=2",
        ],
        "has no movers",
    );
}

#[test]
fn another_map_under_a_bundled_name_is_not_planned_with_the_bundled_policy() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("worlds/tiny.ron")).unwrap();
    let moved = text.replace("start: (0.5, 0.5)", "start: (1.5, 1.5)");
    assert_ne!(moved, text, "the start moved");
    let file = dir.path().join("tiny.ron");
    std::fs::write(&file, moved).unwrap();
    let rrd = dir.path().join("t.rrd");
    let out = rover_sim(&["--world", s(&file), "--pretrained", "--save", s(&rrd)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("not the bundled world"),
        "{}",
        stderr(&out)
    );
    assert!(
        stderr(&out).contains("whole-map planner"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_generated_world_without_obstacles_is_said_to_be_one() {
    let out = rover_sim(&["gen", "rooms", "--size", "4x4", "--cells", "8x8"]);
    assert!(out.status.success());
    assert!(
        stderr(&out).contains("has no obstacles"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn messages_name_the_setting_the_file_and_the_range() {
    for (kv, expect) in [
        (
            r#"horizon_steps="ten""#,
            r#"--nav horizon_steps="ten": invalid value"#,
        ),
        ("memory_s=1e308", "outside the range of a 32-bit number"),
        ("memory_s=1e-300", "outside the range of a 32-bit number"),
    ] {
        assert_refused(
            &["drive", "--world", "corridor.ron", "--replan", "--nav", kv],
            expect,
        );
    }
    let dir = tempfile::tempdir().unwrap();
    assert_refused(
        &[
            "train",
            "--world",
            "tiny",
            "--set",
            r#"learning_rate="x""#,
            "--out",
            s(dir.path()),
        ],
        r#"--set learning_rate="x": invalid value"#,
    );
    assert_refused(
        &[
            "plan",
            "--world",
            "simple",
            "--policy",
            "assets/policies/tiny.safetensors",
        ],
        "--policy assets/policies/tiny.safetensors: policy was trained on a 8x8 grid",
    );
    assert_refused(
        &["gen", "rocks", "--density", "-0.1"],
        "--density must be between 0 and 1",
    );
    assert_refused(
        &[
            "eval",
            "--world",
            "tiny",
            "--test",
            "",
            "--out",
            s(dir.path()),
        ],
        r#"--test "": no world given"#,
    );
    // An unwritable output says "cannot write" once.
    let file = dir.path().join("plain");
    std::fs::write(&file, b"").unwrap();
    let target = file.join("x.ron");
    let out = rover_sim(&["gen", "rocks", "--out", s(&target)]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out).matches("cannot write").count(),
        1,
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_long_detour_is_said_plainly_and_driven_to_its_end() {
    // The shipped generalist's greedy path on this held-out rooms world is 240 moves against
    // A*'s 60, the longest a greedy rollout may take (4 x A*): 243 m to drive, over 380 s.
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("r.rrd");
    let policy = repo("assets/policies/generalist.safetensors");
    let out = rover_sim(&[
        "--world",
        "gen:rooms:1000028",
        "--policy",
        s(&policy),
        "--save",
        s(&rrd),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = super::stdout(&out);
    assert!(text.contains("by a detour of 4.0x the A* length"), "{text}");
    assert!(text.contains("drive      reached"), "{text}");
}

#[test]
fn merge_refuses_a_run_folder_that_is_a_link() {
    let dir = tempfile::tempdir().unwrap();
    two_shards(dir.path());
    let shard = |k: &str| dir.path().join(format!("s{k}"));
    let run = shard("1").join("tiny__dqn__1");
    let moved = dir.path().join("moved");
    std::fs::rename(&run, &moved).unwrap();
    std::os::unix::fs::symlink(&moved, &run).unwrap();
    let merged = dir.path().join("m");
    assert_refused(
        &[
            "eval",
            "merge",
            s(&shard("1")),
            s(&shard("2")),
            "--out",
            s(&merged),
        ],
        "symbolic link",
    );
}
