//! Generated worlds, world sets and policies that plan on worlds they never saw, through the
//! real binary: `gen`, `gen:` names, `train` on a set, `plan` and `eval --test`.

use super::{assert_refused, repo, rover_sim, stderr, stdout};

#[test]
fn gen_prints_the_same_world_every_time_and_it_loads() {
    let first = rover_sim(&["gen", "maze", "--seed", "7"]);
    assert!(first.status.success(), "{}", stderr(&first));
    assert_eq!(
        stdout(&first),
        stdout(&rover_sim(&["gen", "maze", "--seed", "7"]))
    );
    assert_ne!(
        stdout(&first),
        stdout(&rover_sim(&["gen", "maze", "--seed", "8"]))
    );
    assert!(
        stdout(&first).contains("Box(center:"),
        "real boxes, not cells"
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("maze7.ron");
    let file = file.to_str().unwrap();
    let written = rover_sim(&["gen", "maze", "--seed", "7", "--out", file]);
    assert!(written.status.success(), "{}", stderr(&written));
    assert_eq!(std::fs::read_to_string(file).unwrap(), stdout(&first));
    // The file and the gen: name are the same world.
    let json = |world: &str| {
        let out = rover_sim(&["grid", "--world", world, "--json"]);
        assert!(out.status.success(), "{world}: {}", stderr(&out));
        let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
        (v["blocked"].clone(), v["shortest_path"].clone())
    };
    let (blocked, shortest) = json(file);
    assert_eq!((blocked.clone(), shortest.clone()), json("gen:maze:7"));
    assert!(
        shortest.as_u64().unwrap() >= 30,
        "start and goal at least the grid's width apart"
    );
}

#[test]
fn bad_gen_names_and_flags_are_one_line_errors() {
    assert_refused(&["grid", "--world", "gen:lava:1"], "no generator `lava`");
    assert_refused(&["grid", "--world", "gen:maze:x"], "not a seed");
    assert_refused(&["grid", "--world", "gen:maze:4..2"], "is empty");
    assert_refused(
        &["grid", "--world", "gen:maze:0..5"],
        "names a set of 5 generated worlds",
    );
    assert_refused(&["gen", "maze", "--density", "2"], "--density");
    assert_refused(&["gen", "rocks", "--cells", "3x3"], "--cells");
    assert_refused(&["gen", "rocks", "--size", "30"], "--size");
    assert_refused(&["gen", "lava"], "lava");
    assert_refused(
        &["gen", "rings", "--name", "../rings"],
        "cannot name a run folder",
    );
}

#[test]
fn a_named_course_is_the_same_world_under_its_name_and_says_how_to_make_it_again() {
    let plain = stdout(&rover_sim(&["gen", "u-traps", "--seed", "3"]));
    let named = rover_sim(&["gen", "u-traps", "--seed", "3", "--name", "traps-a"]);
    assert!(named.status.success(), "{}", stderr(&named));
    let named = stdout(&named);
    assert!(named.contains("name: \"traps-a\""), "{named}");
    assert!(named.contains("--seed 3 --size 30x30 --cells 30x30 --name traps-a`"));
    // Only the name and its header differ.
    let body = |text: &str| text.lines().skip(4).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&plain), body(&named));
}

#[test]
fn a_one_hot_policy_is_refused_on_a_world_of_another_size() {
    let policy = repo("assets/policies/simple.safetensors");
    assert_refused(
        &[
            "plan",
            "--world",
            "gen:rocks:3",
            "--policy",
            policy.to_str().unwrap(),
        ],
        "25x25",
    );
}

#[test]
fn a_policy_trained_on_a_world_set_plans_on_worlds_of_other_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let trained = rover_sim(&[
        "train",
        "--world",
        "gen:rocks:0..4,gen:rocks:1000000",
        "--episodes",
        "30",
        "--set",
        "hidden=[16]",
        "--out",
        out,
    ]);
    assert!(trained.status.success(), "{}", stderr(&trained));
    assert!(
        stderr(&trained).contains("held-out test range"),
        "{}",
        stderr(&trained)
    );
    let run = dir.path().join("rocks-0-4+rocks-1000000__iddqn__1");
    for file in [
        "config.json",
        "episodes.csv",
        "policy.safetensors",
        "set.json",
    ] {
        assert!(run.join(file).is_file(), "{file}");
    }
    let set: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("set.json")).unwrap()).unwrap();
    assert_eq!(set["world_count"], 5);
    assert_eq!(set["episodes"], 30);
    // A 25 x 25 and a 30 x 30 world: the egocentric input fits both.
    let policy = run.join("policy.safetensors");
    for world in ["simple.ron", "gen:orchard:1000003"] {
        let plan = rover_sim(&[
            "plan",
            "--world",
            world,
            "--policy",
            policy.to_str().unwrap(),
        ]);
        assert!(plan.status.success(), "{world}: {}", stderr(&plan));
        assert!(
            stdout(&plan).contains("path ("),
            "{world}: {}",
            stdout(&plan)
        );
    }
}

#[test]
fn the_held_out_benchmark_writes_its_tables() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let run = rover_sim(&[
        "eval",
        "--world",
        "gen:orchard:0..3",
        "--test",
        "gen:orchard:1000000..1000003",
        "--test",
        "simple",
        "--algo",
        "ddqn",
        "--seeds",
        "1",
        "--episodes",
        "20",
        "--set",
        "hidden=[16]",
        "--drive-sample",
        "1",
        "--out",
        out,
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let md = std::fs::read_to_string(dir.path().join("held-out.md")).unwrap();
    assert!(
        md.contains("| orchard-1000000-1000003 | 3 | ddqn | 1 |"),
        "{md}"
    );
    assert!(md.contains("| simple | 1 | ddqn | 1 |"), "{md}");
    let csv = std::fs::read_to_string(dir.path().join("scores.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 + 1, "{csv}");
    assert!(csv.contains("gen:orchard:1000002"), "{csv}");
    // A test world in the training set is refused.
    assert_refused(
        &[
            "eval",
            "--world",
            "gen:orchard:0..3",
            "--test",
            "gen:orchard:2",
            "--out",
            out,
        ],
        "in the training set",
    );
}

#[test]
fn the_main_job_plans_an_unseen_world_with_the_shipped_generalist() {
    let policy = repo("assets/policies/generalist.safetensors");
    let out = rover_sim(&[
        "--world",
        "gen:orchard:1000003",
        "--policy",
        policy.to_str().unwrap(),
        "--no-log",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(report["world"], "gen-orchard-1000003");
    assert_eq!(report["planner"]["reached_goal"], true, "{report}");
    assert_eq!(report["execution"]["reached"], true, "{report}");
    assert_eq!(report["execution"]["collisions"], 0, "{report}");
}

#[test]
fn the_generalist_drives_closed_loop_deciding_at_every_cell() {
    let policy = repo("assets/policies/generalist.safetensors");
    let policy = policy.to_str().unwrap();
    let out = rover_sim(&[
        "drive",
        "--world",
        "gen:rooms:1000002",
        "--policy",
        policy,
        "--closed-loop",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let execution = &report["execution"];
    assert_eq!(execution["outcome"], "reached", "{report}");
    assert_eq!(execution["collisions"], 0, "{report}");
    // One decision per cell reached between the start and the goal.
    let moves = report["planner"]["path_length"].as_u64().unwrap();
    let decisions = execution["config"]["policy_pilot_decisions"]
        .as_u64()
        .unwrap();
    assert!(
        decisions + 5 >= moves && decisions <= 2 * moves,
        "{decisions} decisions, {moves} moves"
    );
    assert_refused(&["drive", "--world", "simple", "--closed-loop"], "--policy");
    assert_refused(
        &[
            "drive",
            "--world",
            "simple",
            "--policy",
            policy,
            "--closed-loop",
            "--replan",
        ],
        "--replan",
    );
}
