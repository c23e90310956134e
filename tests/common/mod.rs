//! Helpers shared by the test crates: running the real binary from the repository root,
//! its output as text, the check of a refusal (exit 2, one line, no panic), the command line
//! of a small evaluation, and an open world to build a test's own world on.
// Each test crate uses some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

use rover_sim::world::{GridSize, World};

/// Runs the binary with arguments from the repository root.
pub fn rover_sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rover-sim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the rover-sim binary runs")
}

/// Starts the binary from the repository root with stdout and stderr captured.
pub fn spawn_rover_sim(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_rover-sim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rover-sim binary starts")
}

/// Sends Ctrl-C (SIGINT) to a running child and waits for its output.
pub fn ctrl_c(child: Child) -> Output {
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success(), "kill -INT failed");
    child.wait_with_output().expect("the child exits")
}

/// A path inside the repository.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Stdout as text.
pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Stderr as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs the binary and checks that it refused: exit 2, nothing on stdout, no panic, one line
/// on stderr containing `expect`.
pub fn assert_refused(args: &[&str], expect: &str) {
    let out = rover_sim(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(stdout(&out).is_empty(), "{args:?}: nothing on stdout");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line: {err}"
    );
    assert!(err.contains(expect), "{args:?}: {err}");
}

/// The arguments of `eval` of `world` with DQN alone, seeds 1 to `seeds` of `episodes`
/// episodes each, into the folder `out`; a caller appends what else it needs (`--resume`,
/// `--shard`).
pub fn dqn_eval_args<'a>(
    world: &'a str,
    seeds: &'a str,
    episodes: &'a str,
    out: &'a str,
) -> Vec<&'a str> {
    vec![
        "eval",
        "--world",
        world,
        "--algo",
        "dqn",
        "--seeds",
        seeds,
        "--episodes",
        episodes,
        "--out",
        out,
    ]
}

/// A world named `name` of `size` metres on a `cols x rows` grid, the default rover facing
/// east from `start` toward `goal`, with no obstacle, mover or terrain: the base a test fills
/// in with struct update syntax (`World { obstacles, ..open_world(...) }`).
pub fn open_world(
    name: &str,
    size: (f32, f32),
    (cols, rows): (usize, usize),
    start: (f32, f32),
    goal: (f32, f32),
) -> World {
    World {
        name: name.into(),
        size,
        grid: GridSize { cols, rows },
        start,
        goal,
        start_heading: 0.0,
        rover: Default::default(),
        obstacles: vec![],
        movers: vec![],
        ground: None,
        terrain: vec![],
    }
}
