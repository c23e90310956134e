//! Planners on small worlds with fixed seeds and small budgets: every algorithm learns the
//! optimal path on `tiny.ron`, and `train` writes its run folder and JSON report.

use rover_sim::report::PlannerReport;
use rover_sim::rl::{Algo, train};

use super::{rover_sim, stderr, stdout};

#[test]
fn every_algorithm_learns_the_optimal_path_on_tiny() {
    let (_, task) = rover_sim::generate::resolve("worlds/tiny.ron").unwrap();
    let optimum = task.shortest_moves();
    for algo in Algo::ALL {
        let config = rover_sim::rl::LearnerConfig {
            episodes: 300,
            ..algo.config()
        };
        let trained = train(
            &task,
            &config,
            1,
            |_, _| std::ops::ControlFlow::Continue(()),
        );
        let report = PlannerReport::trained(&trained, 1).unwrap();
        assert!(
            report.optimal,
            "{}: path {} moves, optimum {optimum}",
            algo.name(),
            report.path_length
        );
        assert_eq!(report.path_length, optimum);
    }
}

#[test]
fn train_writes_its_run_folder_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = rover_sim(&[
        "train",
        "--world",
        "tiny.ron",
        "--algo",
        "ms-ddqn",
        "--seed",
        "3",
        "--episodes",
        "40",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(report["planner"]["algo"], "ms-ddqn");
    assert_eq!(report["planner"]["seed"], 3);
    assert_eq!(report["planner"]["episodes"], 40);
    assert_eq!(report["planner"]["config"]["n_step"], 3);
    let run = dir.path().join("tiny__ms-ddqn__3");
    for file in [
        "config.json",
        "episodes.csv",
        "policy.safetensors",
        "report.json",
    ] {
        assert!(run.join(file).is_file(), "{file}");
    }
    let csv = std::fs::read_to_string(run.join("episodes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 41, "header + 40 episodes");
    let path = report["planner"]["path"].as_array().unwrap();
    assert_eq!(
        path[0],
        serde_json::json!([0, 0]),
        "cells are [col, row] from the start"
    );
}

#[test]
fn the_same_seed_writes_the_same_files_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let train = |out: &str| {
        let out = rover_sim(&[
            "train",
            "--world",
            "tiny.ron",
            "--algo",
            "iddqn",
            "--seed",
            "5",
            "--episodes",
            "30",
            "--out",
            out,
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    train(a.to_str().unwrap());
    train(b.to_str().unwrap());
    for file in ["config.json", "episodes.csv", "policy.safetensors"] {
        let read =
            |d: &std::path::Path| std::fs::read(d.join("tiny__iddqn__5").join(file)).unwrap();
        assert_eq!(
            read(&a),
            read(&b),
            "{file} differs between two runs of seed 5"
        );
    }
}

#[test]
fn trained_among_the_movers_a_policy_is_judged_against_blind_astar_on_the_same_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let trained = rover_sim(&[
        "train",
        "--world",
        "crossing.ron",
        "--seed",
        "2",
        "--episodes",
        "100",
        "--out",
        out,
        "--set",
        "grid_movers=true",
        "--json",
    ]);
    assert!(trained.status.success(), "{}", stderr(&trained));
    assert!(
        stdout(&trained).contains("\"grid_movers\":true"),
        "the report says so"
    );
    let policy = dir.path().join("crossing__iddqn__2/policy.safetensors");
    let policy = policy.to_str().unwrap();
    let judge = |extra: &[&str]| {
        let mut args = vec!["plan", "--world", "crossing.ron", "--policy", policy];
        args.extend_from_slice(extra);
        let out = rover_sim(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        stdout(&out)
    };
    let text = judge(&["--among-movers", "6", "--json"]);
    assert_eq!(
        text,
        judge(&["--among-movers", "6", "--json"]),
        "deterministic"
    );
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(report["seeds"], 6);
    assert_eq!(report["grid_movers_in_training"], true);
    let planners = report["planners"].as_array().unwrap();
    assert_eq!(planners[1]["planner"], "astar-blind");
    assert_eq!(planners[2]["planner"], "astar-replan");
    for planner in planners {
        let runs = planner["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 6);
        let seeds: Vec<u64> = runs.iter().map(|r| r["seed"].as_u64().unwrap()).collect();
        assert_eq!(seeds, [1, 2, 3, 4, 5, 6]);
        for run in runs {
            // Reaching the goal and meeting a mover exclude each other.
            assert!(
                !(run["reached"] == true && run["mover_hit"] == true),
                "{run}"
            );
        }
        let reached = runs.iter().filter(|r| r["reached"] == true).count();
        assert_eq!(planner["reached"], reached);
    }
    // Blind A* walks the same 54 moves whenever it reaches the goal.
    for run in planners[1]["runs"].as_array().unwrap() {
        if run["reached"] == true {
            assert_eq!(run["moves"], 54);
        }
    }
    let text = judge(&["--among-movers", "3"]);
    assert!(
        text.lines()
            .any(|l| l.trim_start().starts_with("astar-replan ") && l.contains(" reached ")),
        "{text}"
    );
}

#[test]
fn among_movers_needs_a_world_with_movers_and_a_seed() {
    let policy = "assets/policies/complex.safetensors";
    super::assert_refused(
        &[
            "plan",
            "--world",
            "complex.ron",
            "--policy",
            policy,
            "--among-movers",
            "5",
        ],
        "has no movers",
    );
    super::assert_refused(
        &[
            "plan",
            "--world",
            "complex-dynamic.ron",
            "--policy",
            "assets/policies/complex-dynamic.safetensors",
            "--among-movers",
            "0",
        ],
        "must be between 1 and 100000",
    );
}
