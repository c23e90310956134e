//! The Rerun logs are real: the binary writes .rrd files headless and Rerun's own CLI
//! (`rerun rrd verify`, `rerun rrd print`) reads them back, finding every entity of the main
//! job and one rover pose per trajectory sample. The CLI comes from `RERUN_BIN` or
//! `.venv/bin/rerun` (`pip install rerun-sdk==0.36.3`); without it these tests fail, unless
//! `ROVER_SIM_SKIP_RERUN=1` says to skip them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use super::eval::eval_test_sweep;
use super::{ctrl_c, repo, rover_sim, spawn_rover_sim, stderr, stdout};

/// The Rerun CLI to check logs with, or `None` when the developer asked to skip.
fn rerun_cli() -> Option<PathBuf> {
    if let Some(bin) = std::env::var_os("RERUN_BIN") {
        let bin = PathBuf::from(bin);
        assert!(
            bin.is_file(),
            "RERUN_BIN={} is not a file; point it at the `rerun` of `pip install rerun-sdk==0.36.3`",
            bin.display()
        );
        return Some(bin);
    }
    let venv = repo(".venv/bin/rerun");
    if venv.is_file() {
        return Some(venv);
    }
    if std::env::var("ROVER_SIM_SKIP_RERUN").as_deref() == Ok("1") {
        eprintln!("ROVER_SIM_SKIP_RERUN=1: skipping the check of the .rrd with Rerun's CLI");
        return None;
    }
    panic!(
        "the Rerun CLI is needed to check the .rrd logs: set RERUN_BIN=/path/to/rerun, or run \
         `python3 -m venv .venv && .venv/bin/pip install rerun-sdk==0.36.3` in the repository \
         (or set ROVER_SIM_SKIP_RERUN=1 to skip these checks)"
    );
}

fn rerun(bin: &Path, args: &[&str]) -> Output {
    let out = Command::new(bin)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the rerun CLI runs");
    assert!(
        out.status.success(),
        "rerun {args:?} failed: {}{}",
        stdout(&out),
        stderr(&out)
    );
    out
}

/// What `rerun rrd print` lists: rows per entity path and data column.
struct Contents {
    rows: BTreeMap<(String, String), usize>,
}

impl Contents {
    fn read(bin: &Path, rrd: &Path) -> Contents {
        let version = rerun(bin, &["--version"]);
        assert!(
            stdout(&version).contains("0.36.3"),
            "the rerun CLI must match the crate (0.36.3): {}",
            stdout(&version)
        );
        let verified = rerun(bin, &["rrd", "verify", rrd.to_str().unwrap()]);
        assert!(
            format!("{}{}", stdout(&verified), stderr(&verified))
                .contains("verified without error"),
            "rerun rrd verify: {}{}",
            stdout(&verified),
            stderr(&verified)
        );
        let printed = rerun(bin, &["rrd", "print", rrd.to_str().unwrap()]);
        let text = format!("{}{}", stdout(&printed), stderr(&printed));
        // Chunk(chunk_…) with 1549 rows (303 KiB) - /rover/body - data columns: [LineStrips2D:strips]
        let mut rows = BTreeMap::new();
        for line in text.lines().filter(|l| l.starts_with("Chunk(")) {
            let n: usize = line
                .split(" with ")
                .nth(1)
                .and_then(|rest| rest.split(' ').next())
                .and_then(|n| n.parse().ok())
                .unwrap_or_else(|| panic!("unexpected chunk line: {line}"));
            let (_, after) = line.split_once(") - ").expect("entity after the size");
            let (entity, columns) = after
                .split_once(" - data columns: [")
                .unwrap_or_else(|| panic!("unexpected chunk line: {line}"));
            for column in columns.trim_end_matches(']').split(' ') {
                *rows
                    .entry((entity.to_string(), column.to_string()))
                    .or_insert(0) += n;
            }
        }
        assert!(
            !rows.is_empty(),
            "rerun rrd print listed no chunks:\n{text}"
        );
        Contents { rows }
    }

    /// Rows of `entity` holding `column` (e.g. `Scalars:scalars`); 0 if none.
    fn count(&self, entity: &str, column: &str) -> usize {
        self.rows
            .get(&(entity.to_string(), column.to_string()))
            .copied()
            .unwrap_or(0)
    }

    fn has(&self, entity: &str) -> bool {
        self.rows.keys().any(|(e, _)| e == entity)
    }
}

fn json(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "run failed: {}", stderr(out));
    serde_json::from_str(stdout(out).trim()).expect("one JSON object on stdout")
}

/// Trajectory samples of a drive: one at t = 0 and one per physics step after it.
fn samples(report: &serde_json::Value) -> usize {
    let e = &report["execution"];
    let dt = e["config"]["options"]["physics"]["dt"].as_f64().unwrap();
    (e["sim_seconds"].as_f64().unwrap() / dt).round() as usize + 1
}

#[test]
fn a_training_run_logs_the_scene_training_plan_and_drive() {
    let Some(bin) = rerun_cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("nested/tiny.rrd");
    let out = rover_sim(&[
        "--world",
        "tiny.ron",
        "--algo",
        "iddqn,dqn",
        "--episodes",
        "60",
        "--q-map-every",
        "20",
        "--save",
        rrd.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&out);
    assert_eq!(report["rrd"], rrd.to_str().unwrap());
    assert_eq!(report["planners"].as_array().map(Vec::len), Some(2));
    assert!(rrd.is_file());
    let leftovers: Vec<_> = std::fs::read_dir(rrd.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        leftovers.len(),
        1,
        "only the .rrd, no temporary file: {leftovers:?}"
    );

    let log = Contents::read(&bin, &rrd);
    for entity in [
        "/world/arena",
        "/world/obstacles",
        "/world/start",
        "/world/goal",
        "/grid",
        "/plan/astar",
        "/plan/path",
        "/plan/waypoints",
        "/rover/trail",
        "/rover/events",
        "/rover/wheels/left",
        "/rover/wheels/right",
        "/train/iddqn/q_map",
        "/train/iddqn/greedy_action",
        "/train/iddqn/events",
        "/train/dqn/q_map",
    ] {
        assert!(log.has(entity), "{entity} is not in the log");
    }
    for algo in ["iddqn", "dqn"] {
        for series in ["steps", "return", "return_paper", "epsilon"] {
            assert_eq!(
                log.count(&format!("/train/{algo}/{series}"), "Scalars:scalars"),
                60,
                "{algo} {series}: one value per episode"
            );
        }
        assert!(log.count(&format!("/train/{algo}/loss"), "Scalars:scalars") > 0);
        // Episodes 20, 40 and 60.
        assert_eq!(
            log.count(&format!("/train/{algo}/q_map"), "Image:buffer"),
            3
        );
    }
    let poses = samples(&report);
    assert!(poses > 100, "a real drive: {poses} samples");
    assert_eq!(log.count("/rover/body", "LineStrips2D:strips"), poses);
    assert_eq!(log.count("/rover/heading", "Arrows2D:vectors"), poses);
    assert_eq!(log.count("/rover/cross_track", "Scalars:scalars"), poses);
    assert_eq!(log.count("/rover/wheels/left", "Scalars:scalars"), poses);
    let trail = log.count("/rover/trail", "LineStrips2D:strips");
    assert!((2..=202).contains(&trail), "trail updates: {trail}");
    let cells = report["planner"]["path"].as_array().unwrap().len();
    assert!(cells > 1);
    assert_eq!(log.count("/plan/path", "LineStrips2D:strips"), 1);
}

#[test]
fn each_collision_is_a_warning_in_the_event_log() {
    // Everything but the contents of the .rrd is checked without Rerun's CLI too.
    let rerun = rerun_cli();
    let dir = tempfile::tempdir().unwrap();
    // A lane 1 m wide for a rover 0.98 m across: it touches the wall and the box at once.
    let world = dir.path().join("tight.ron");
    std::fs::write(
        &world,
        r#"World(
    name: "tight",
    size: (6.0, 3.0),
    grid: (cols: 6, rows: 3),
    start: (0.5, 0.5),
    goal: (5.5, 2.5),
    rover: (radius: 0.49, margin: 0.0),
    obstacles: [Box(center: (2.5, 1.5), half_extents: (2.5, 0.5), angle: 0.0)],
)"#,
    )
    .unwrap();
    let rrd = dir.path().join("tight.rrd");
    let out = rover_sim(&[
        "--world",
        world.to_str().unwrap(),
        "--episodes",
        "30",
        "--save",
        rrd.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&out);
    let collisions = report["execution"]["collisions"].as_u64().unwrap() as usize;
    assert!(collisions > 0, "{report}");
    if let Some(bin) = &rerun {
        let log = Contents::read(bin, &rrd);
        // The start, one warning per contact, and the end.
        assert_eq!(log.count("/rover/events", "TextLog:text"), collisions + 2);
        assert_eq!(log.count("/rover/events", "TextLog:level"), collisions + 2);
    }
}

#[test]
fn with_no_viewer_on_path_the_log_goes_to_runs_and_says_so() {
    // Everything but the contents of the .rrd is checked without Rerun's CLI too.
    let rerun = rerun_cli();
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rover-sim"))
        .args(["--world", "tiny.ron", "--episodes", "20"])
        .current_dir(dir.path())
        .env("PATH", "/usr/bin:/bin")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("saving the log to runs/tiny.rrd"),
        "{}",
        stderr(&out)
    );
    assert!(stdout(&out).contains("runs/tiny.rrd"), "{}", stdout(&out));
    if let Some(bin) = &rerun {
        let log = Contents::read(bin, &dir.path().join("runs/tiny.rrd"));
        assert!(log.has("/rover/body"));
    }
}

#[test]
fn ctrl_c_during_training_still_leaves_a_complete_log() {
    // Everything but the contents of the .rrd is checked without Rerun's CLI too.
    let rerun = rerun_cli();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("interrupted.rrd");
    let child = spawn_rover_sim(&[
        "--world",
        "tiny.ron",
        "--episodes",
        "1000000",
        "--save",
        rrd.to_str().unwrap(),
        "--json",
    ]);
    std::thread::sleep(std::time::Duration::from_secs(3));
    let out = ctrl_c(child);
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let report: serde_json::Value =
        serde_json::from_str(stdout(&out).trim()).expect("one JSON object on stdout");
    assert!(
        stderr(&out).contains("interrupted after"),
        "{}",
        stderr(&out)
    );
    let episodes = report["planner"]["episodes"].as_u64().unwrap() as usize;
    assert!((1..1_000_000).contains(&episodes), "{episodes}");
    if let Some(bin) = &rerun {
        let log = Contents::read(bin, &rrd);
        assert_eq!(log.count("/train/iddqn/steps", "Scalars:scalars"), episodes);
        assert_eq!(
            log.count("/rover/body", "LineStrips2D:strips"),
            samples(&report)
        );
    }
}

#[test]
fn a_run_that_fails_after_the_log_opened_leaves_no_rrd() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("failed.rrd");
    // --out names a file, so writing the run folder fails after training, with the log open.
    let not_a_dir = dir.path().join("file");
    std::fs::write(&not_a_dir, "x").unwrap();
    let out = rover_sim(&[
        "--world",
        "tiny.ron",
        "--episodes",
        "10",
        "--out",
        not_a_dir.to_str().unwrap(),
        "--save",
        rrd.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        stderr(&out).lines().count(),
        1,
        "one line: {}",
        stderr(&out)
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(left, vec!["file".to_string()], "nothing written: {left:?}");
}

#[test]
fn bad_run_flags_are_one_line_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("x.rrd");
    let save = rrd.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["--world", "tiny.ron", "--policy", "no/such.safetensors"],
            "no/such.safetensors",
        ),
        (
            vec!["--world", "tiny.ron", "--q-map-every", "0"],
            "--q-map-every",
        ),
        (vec!["--world", "no/such/world.ron"], "no/such/world.ron"),
        (
            vec!["--world", "tiny.ron", "--algo", "iddqn,iddqn"],
            "twice",
        ),
        (
            vec!["--world", "tiny.ron", "--pretrained", "--episodes", "3"],
            "--episodes",
        ),
        (
            vec!["--world", "tiny.ron", "--save", save, "--no-log"],
            "--no-log",
        ),
    ] {
        let mut all = args.clone();
        if !all.contains(&"--save") {
            all.extend(["--save", save]);
        }
        let out = rover_sim(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(expect), "{args:?}: {}", stderr(&out));
        assert!(!rrd.exists(), "{args:?} wrote a log");
    }
}

#[test]
fn a_pretrained_run_drives_the_shipped_policy_without_training() {
    // Everything but the contents of the .rrd is checked without Rerun's CLI too.
    let rerun = rerun_cli();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("tiny.rrd");
    let out = rover_sim(&[
        "--world",
        "tiny.ron",
        "--pretrained",
        "--save",
        rrd.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&out);
    assert_eq!(report["planner"]["reached_goal"], true, "{report}");
    assert_eq!(report["execution"]["reached"], true, "{report}");
    let algo = report["planner"]["algo"].as_str().unwrap();
    if let Some(bin) = &rerun {
        let log = Contents::read(bin, &rrd);
        assert_eq!(
            log.count("/rover/body", "LineStrips2D:strips"),
            samples(&report)
        );
        // What the policy learned, once; no training curves.
        assert_eq!(
            log.count(&format!("/train/{algo}/q_map"), "Image:buffer"),
            1
        );
        assert_eq!(
            log.count(&format!("/train/{algo}/steps"), "Scalars:scalars"),
            0
        );
    }
}

#[test]
fn a_dynamic_drive_logs_the_movers_the_scans_and_each_repair() {
    let rerun = rerun_cli();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("corridor.rrd");
    let out = rover_sim(&[
        "drive",
        "--world",
        "corridor.ron",
        "--replan",
        "--seed",
        "3",
        "--save",
        rrd.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&out);
    let e = &report["execution"];
    assert_eq!(e["reached"], true, "{report}");
    let replans = e["replans"].as_u64().unwrap() as usize;
    assert!(
        replans > 0,
        "the cart in the corridor makes the rover repair: {report}"
    );
    assert_eq!(report["rrd"], rrd.to_str().unwrap());
    if let Some(bin) = &rerun {
        let log = Contents::read(bin, &rrd);
        // One footprint row per third sample, plus the static style row.
        let samples = samples(&report);
        assert_eq!(
            log.count("/movers/footprints", "LineStrips2D:strips"),
            samples.div_ceil(3)
        );
        assert!(log.count("/movers/trails", "LineStrips2D:strips") > 10);
        // Ten scans a second, from time 0.
        let seconds = e["sim_seconds"].as_f64().unwrap();
        let scans = log.count("/rover/lidar/points", "Points2D:positions");
        assert!(
            (scans as f64 - 10.0 * seconds).abs() <= 2.0,
            "{scans} scans in {seconds} s"
        );
        assert_eq!(
            log.count("/rover/lidar/beams", "LineStrips2D:strips"),
            scans.div_ceil(5)
        );
        assert_eq!(log.count("/rover/observed", "Boxes2D:centers"), scans);
        // The first plan and one row per repair.
        assert_eq!(
            log.count("/plan/current", "LineStrips2D:strips"),
            replans + 1
        );
        // Start, end, one line per repair, one per contact.
        let contacts = e["collisions"].as_u64().unwrap() + e["mover_collisions"].as_u64().unwrap();
        assert_eq!(
            log.count("/rover/events", "TextLog:text"),
            replans + contacts as usize + 2
        );
        assert!(log.has("/rover/guard"));
    }
}

#[test]
fn every_bundled_world_ships_a_policy_that_reaches_its_goal() {
    let listed = rover_sim(&["worlds"]);
    assert!(listed.status.success());
    let names: Vec<String> = stdout(&listed)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(|f| f.trim_end_matches(".ron").to_string())
        .collect();
    assert!(names.len() >= 5, "{names:?}");
    for name in names {
        let policy = repo(&format!("assets/policies/{name}.safetensors"));
        assert!(
            policy.is_file(),
            "{} is missing: run scripts/make-pretrained.sh",
            policy.display()
        );
        let out = rover_sim(&[
            "plan",
            "--world",
            &format!("{name}.ron"),
            "--policy",
            policy.to_str().unwrap(),
            "--json",
        ]);
        let report = json(&out);
        assert_eq!(
            report["planner"]["reached_goal"], true,
            "{name}: the shipped policy no longer reaches the goal; run scripts/make-pretrained.sh"
        );
    }
}

#[test]
fn eval_writes_each_runs_recording_and_one_of_all_curves() {
    let Some(bin) = rerun_cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let run = eval_test_sweep(&out, "25", &["--jobs", "2", "--rrd"]);
    assert!(stdout(&run).contains("run.rrd"), "{}", stdout(&run));

    let curves = Contents::read(&bin, &out.join("curves.rrd"));
    for algo in ["ddqn", "iddqn"] {
        for metric in ["steps", "return"] {
            for series in ["seed1", "seed2", "mean"] {
                let entity = format!("/curves/tiny/{metric}/{algo}/{series}");
                assert_eq!(
                    curves.count(&entity, "Scalars:scalars"),
                    25,
                    "{entity}: one value per episode"
                );
            }
        }
    }

    let run_log = Contents::read(&bin, &out.join("tiny__iddqn__2/run.rrd"));
    for entity in [
        "/world/obstacles",
        "/grid",
        "/plan/astar",
        "/train/iddqn/q_map",
    ] {
        assert!(run_log.has(entity), "{entity} is not in run.rrd");
    }
    for series in ["steps", "return", "return_paper", "epsilon"] {
        assert_eq!(
            run_log.count(&format!("/train/iddqn/{series}"), "Scalars:scalars"),
            25,
            "{series}: one value per episode"
        );
    }
    // The recording's curve is the run's episodes.csv.
    let csv = std::fs::read_to_string(out.join("tiny__iddqn__2/episodes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 26);
    let leftovers: Vec<_> = std::fs::read_dir(out.join("tiny__iddqn__2"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}
