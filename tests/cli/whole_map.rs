//! The whole-map planner through the real binary: trained on a world set with the
//! `whole-map` encoding, saved and used with `plan --policy`, shipped and chosen by
//! `--pretrained` on worlds it fits, and the settings it refuses.

use super::{assert_refused, repo, rover_sim, stderr, stdout};

const WHOLE_MAP: &str = r#"encoding={"kind":"whole-map"}"#;

#[test]
fn trained_on_a_world_set_it_is_saved_and_plans_on_another_world() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let trained = rover_sim(&[
        "train",
        "--world",
        "gen:orchard:0..4",
        "--algo",
        "ddqn",
        "--episodes",
        "40",
        "--set",
        WHOLE_MAP,
        "--out",
        out,
    ]);
    assert!(trained.status.success(), "{}", stderr(&trained));
    let run = dir.path().join("orchard-0-4__ddqn__1");
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("config.json")).unwrap()).unwrap();
    // The whole-map planner's own settings, where the flags left them open.
    assert_eq!(config["encoding"]["kind"], "whole-map", "{config}");
    assert_eq!(config["reward"], "steps", "{config}");
    assert_eq!(config["batch_size"], 32, "{config}");
    let policy = run.join("policy.safetensors");
    let plan = rover_sim(&[
        "plan",
        "--world",
        "gen:rocks:1000001",
        "--policy",
        policy.to_str().unwrap(),
        "--json",
    ]);
    assert!(plan.status.success(), "{}", stderr(&plan));
    let report: serde_json::Value = serde_json::from_str(&stdout(&plan)).unwrap();
    assert_eq!(report["planner"]["algo"], "ddqn", "{report}");
}

#[test]
fn the_main_job_plans_an_unseen_maze_with_the_shipped_whole_map_planner_and_drives_it() {
    let out = rover_sim(&[
        "--world",
        "gen:maze:1000007",
        "--pretrained",
        "--no-log",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("whole-map planner"),
        "says which: {}",
        stderr(&out)
    );
    let report: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(report["planner"]["reached_goal"], true, "{report}");
    assert_eq!(report["planner"]["optimal"], true, "{report}");
    assert_eq!(report["execution"]["reached"], true, "{report}");
    assert_eq!(report["execution"]["collisions"], 0, "{report}");
}

#[test]
fn a_grid_larger_than_the_whole_map_planner_takes_gets_the_generalist() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("wide.ron");
    let file = file.to_str().unwrap();
    let made = rover_sim(&[
        "gen", "rocks", "--seed", "1000001", "--size", "35x35", "--cells", "70x70", "--out", file,
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    let out = rover_sim(&["--world", file, "--pretrained", "--no-log", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("generalist"), "{}", stderr(&out));
    // Training the whole-map planner on a set that holds it is refused before training, and
    // so is a test set that holds it: after the line that says the worlds are being built,
    // one error line and exit 2.
    let set = format!("gen:rocks:1,{file}");
    let out = dir.path().join("runs");
    let out = out.to_str().unwrap();
    let refused_after_building = |args: &[&str]| {
        let run = rover_sim(args);
        let err = stderr(&run);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            stdout(&run).is_empty() && !err.contains("panicked"),
            "{err}"
        );
        let last = err.trim_end().lines().last().unwrap_or_default();
        assert!(
            last.starts_with("rover-sim: error: ") && last.ends_with("this one is 70 x 70"),
            "{err}"
        );
        assert!(
            err.lines().all(|l| l.contains("building") || l == last),
            "{err}"
        );
    };
    refused_after_building(&[
        "train",
        "--world",
        &set,
        "--set",
        "encoding=whole-map",
        "--out",
        out,
    ]);
    refused_after_building(&[
        "eval",
        "--algo",
        "ddqn",
        "--world",
        "gen:rocks:1..3",
        "--test",
        file,
        "--set",
        "encoding=whole-map",
        "--out",
        out,
    ]);
    // Given the whole-map policy itself, the size is a one-line error.
    let policy = repo("assets/policies/whole-map.safetensors");
    assert_refused(
        &[
            "plan",
            "--world",
            file,
            "--policy",
            policy.to_str().unwrap(),
        ],
        "the whole-map planner takes grids of at most 64 x 64 cells; this one is 70 x 70",
    );
}

#[test]
fn settings_the_whole_map_planner_cannot_take_are_refused() {
    // A bare name stands for the choice with its defaults.
    assert_refused(
        &[
            "--world",
            "tiny.ron",
            "--algo",
            "ddqn",
            "--set",
            "encoding=whole-map",
            "--no-log",
        ],
        "the whole-map encoding trains on a set of worlds",
    );
    assert_refused(
        &[
            "train",
            "--world",
            "gen:maze:0..3",
            "--algo",
            "ms-ddqn",
            "--set",
            WHOLE_MAP,
        ],
        "n_step",
    );
    assert_refused(
        &[
            "train",
            "--world",
            "gen:maze:0..3",
            "--algo",
            "tls-dqn",
            "--set",
            WHOLE_MAP,
        ],
        "tabu",
    );
}
