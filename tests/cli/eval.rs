//! `rover-sim eval` on tiny.ron (2 planners x 2 seeds, 30 episodes): its files agree with each
//! other, the tables' numbers are those of results.json, merged shards and any `--jobs` give
//! the same results, and bad input is one line with exit code 2.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

use serde_json::Value;

use super::{ctrl_c, rover_sim, spawn_rover_sim, stderr, stdout};

const ALGOS: [&str; 2] = ["ddqn", "iddqn"];
const SEEDS: u64 = 2;

/// Runs `eval` on the test sweep (30 episodes) into `out` with extra flags; asserts success.
fn eval_into(out: &Path, extra: &[&str]) {
    eval_test_sweep(out, "30", extra);
}

/// Runs `eval` on the test sweep's world, planners and seeds (tiny.ron; ddqn, iddqn; 2) with
/// `episodes` and extra flags into `out`; asserts success.
pub fn eval_test_sweep(out: &Path, episodes: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "eval",
        "--world",
        "tiny.ron",
        "--algo",
        "ddqn,iddqn",
        "--seeds",
        "2",
        "--episodes",
        episodes,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let run = rover_sim(&args);
    assert_eq!(
        run.status.code(),
        Some(0),
        "eval {extra:?}: {}",
        stderr(&run)
    );
    run
}

/// The sweep run once with `--jobs 2`, shared by the tests that only read it.
fn sweep() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        eval_into(dir.path(), &["--jobs", "2"]);
        dir
    })
    .path()
}

fn read(path: impl AsRef<Path>) -> String {
    std::fs::read_to_string(path.as_ref())
        .unwrap_or_else(|e| panic!("{}: {e}", path.as_ref().display()))
}

fn results(dir: &Path) -> Value {
    serde_json::from_str(&read(dir.join("results.json"))).unwrap()
}

/// results.json without its wall-time fields.
fn results_without_wall_time(dir: &Path) -> Value {
    let mut value = results(dir);
    for run in value["runs"].as_array_mut().unwrap() {
        run["planner"]
            .as_object_mut()
            .unwrap()
            .remove("train_seconds")
            .expect("every run has train_seconds");
    }
    value
}

fn runs(value: &Value) -> &Vec<Value> {
    value["runs"].as_array().unwrap()
}

/// Mean and sample std of the non-null values, as the tables define them.
fn spread(values: &[f64]) -> Option<(usize, f64, f64)> {
    let n = values.len();
    (n > 0).then(|| {
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        (n, mean, var.sqrt())
    })
}

/// The cells of the row for `algo` in the first table after the heading starting with `heading`.
fn table_row(md: &str, heading: &str, algo: &str) -> Vec<String> {
    let section = md
        .split("\n### ")
        .find(|s| s.starts_with(heading))
        .unwrap_or_else(|| panic!("no section {heading:?} in tables.md"));
    let line = section
        .lines()
        .find(|l| l.starts_with(&format!("| {algo} |")))
        .unwrap_or_else(|| panic!("no row {algo} under {heading:?}"));
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

#[test]
fn eval_writes_results_csv_run_folders_and_figures_that_agree() {
    let dir = sweep();
    let json = results(dir);
    assert_eq!(runs(&json).len(), ALGOS.len() * SEEDS as usize);
    assert_eq!(
        json["sweep"]["shard"],
        serde_json::json!({"index": 1, "count": 1})
    );
    // The sweep's order: world, then planner, then seed.
    let order: Vec<(String, u64)> = runs(&json)
        .iter()
        .map(|r| {
            let p = &r["planner"];
            (
                p["algo"].as_str().unwrap().to_string(),
                p["seed"].as_u64().unwrap(),
            )
        })
        .collect();
    let expected: Vec<(String, u64)> = ALGOS
        .iter()
        .flat_map(|a| (1..=SEEDS).map(move |s| (a.to_string(), s)))
        .collect();
    assert_eq!(order, expected);

    // Rerun recordings: the curves of the sweep always, each run's only with --rrd.
    assert!(dir.join("curves.rrd").metadata().unwrap().len() > 0);
    assert!(!dir.join("tiny__ddqn__1/run.rrd").exists());

    let csv = read(dir.join("runs.csv"));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), runs(&json).len());
    for (row, run) in rows.iter().zip(runs(&json)) {
        assert_eq!(row.len(), header.len());
        for (name, field) in header.iter().zip(row) {
            let value = match *name {
                "world" | "shortest_path" => &run[*name],
                other => &run["planner"][other],
            };
            match value {
                Value::Null => assert_eq!(*field, "", "{name}: null is an empty field"),
                Value::String(s) => assert_eq!(field, s, "{name}"),
                Value::Bool(b) => assert_eq!(*field, b.to_string(), "{name}"),
                Value::Number(n) => {
                    let parsed: f64 = field.parse().unwrap();
                    assert_eq!(
                        parsed,
                        n.as_f64().unwrap(),
                        "{name}: CSV and JSON agree exactly"
                    );
                }
                other => panic!("{name}: unexpected {other}"),
            }
        }
        let folder = dir.join(format!("tiny__{}__{}", row[1], row[2]));
        for file in [
            "config.json",
            "episodes.csv",
            "policy.safetensors",
            "report.json",
        ] {
            assert!(folder.join(file).is_file(), "{}/{file}", folder.display());
        }
        let report: Value = serde_json::from_str(&read(folder.join("report.json"))).unwrap();
        assert_eq!(
            &report, run,
            "the run's report.json is its entry in results.json"
        );
        let episodes = read(folder.join("episodes.csv")).lines().count() - 1;
        assert_eq!(
            episodes as u64,
            run["planner"]["episodes"].as_u64().unwrap()
        );
    }

    let tables = read(dir.join("tables.md"));
    let mut figures = 0;
    for entry in std::fs::read_dir(dir.join("figures")).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        // Each PNG has an SVG twin of the same name; the legend lists the PNG.
        if path.extension().is_some_and(|e| e == "svg") {
            assert!(bytes.starts_with(b"<svg"), "{} is an SVG", path.display());
            assert!(path.with_extension("png").is_file(), "{}", path.display());
            continue;
        }
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{} is a PNG",
            path.display()
        );
        let name = path.file_name().unwrap().to_str().unwrap();
        assert!(
            tables.contains(&format!("`figures/{name}`")),
            "{name} is in the legend"
        );
        figures += 1;
    }
    // Per planner: steps, return and paths; per world: the two overlays.
    assert_eq!(figures, 3 * ALGOS.len() + 2);
    for algo in ALGOS {
        for figure in [
            "steps-vs-episode",
            "paper-return-vs-episode",
            "greedy-paths-on-map",
        ] {
            assert!(
                dir.join(format!("figures/tiny__{algo}__{figure}.png"))
                    .is_file()
            );
        }
    }
}

#[test]
fn the_tables_numbers_are_recomputed_from_results_json() {
    let dir = sweep();
    let json = results(dir);
    let tables = read(dir.join("tables.md"));
    // Every number column of the three tables, from the runs in results.json.
    let cell = |values: &[f64], decimals: usize| match spread(values) {
        Some((n, mean, std)) if n > 1 => format!("{mean:.decimals$} ± {std:.decimals$}"),
        Some((_, mean, _)) => format!("{mean:.decimals$}"),
        None => "—".to_string(),
    };
    let mean = |values: &[f64]| spread(values).map(|(_, m, _)| m);
    let pct = |x: Option<f64>, base: Option<f64>, fewer: bool| match (x, base) {
        (Some(x), Some(b)) if b != 0.0 => {
            let p = if fewer {
                (b - x) / b
            } else {
                (x - b) / b.abs()
            };
            format!("{:+.2}%", 100.0 * p)
        }
        _ => "—".to_string(),
    };
    let planners_of = |algo: &str| -> Vec<Value> {
        runs(&json)
            .iter()
            .map(|r| r["planner"].clone())
            .filter(|p| p["algo"] == algo)
            .collect()
    };
    let values = |planners: &[Value], key: &str| -> Vec<f64> {
        planners.iter().filter_map(|p| p[key].as_f64()).collect()
    };
    let base = planners_of("ddqn");
    for algo in ALGOS {
        let planners = planners_of(algo);
        let of_n = |k: usize| format!("{k} of {}", planners.len());

        let row = table_row(&tables, "Step convergence", algo);
        let step = values(&planners, "step_convergence_episode");
        let base_step = values(&base, "step_convergence_episode");
        assert_eq!(row[1], cell(&step, 1), "{algo} step mean");
        assert_eq!(row[2], of_n(step.len()));
        assert_eq!(
            row[3],
            pct(mean(&step), mean(&base_step), true),
            "{algo} vs ddqn"
        );

        let row = table_row(&tables, "Reward convergence", algo);
        let reward = values(&planners, "reward_convergence_episode");
        let base_reward = values(&base, "reward_convergence_episode");
        let after = values(&planners, "avg_reward_after_convergence");
        let base_after = values(&base, "avg_reward_after_convergence");
        assert_eq!(row[1], cell(&reward, 1), "{algo} reward mean");
        assert_eq!(row[2], of_n(reward.len()));
        assert_eq!(row[3], pct(mean(&reward), mean(&base_reward), true));
        assert_eq!(row[6], cell(&after, 2), "{algo} average reward after");
        assert_eq!(row[7], pct(mean(&after), mean(&base_after), false));

        let row = table_row(&tables, "Optimal path", algo);
        let optimal = planners.iter().filter(|p| p["optimal"] == true).count();
        assert_eq!(row[1], of_n(optimal));
        let reached: Vec<f64> = planners
            .iter()
            .filter(|p| p["reached_goal"] == true)
            .map(|p| p["path_length"].as_f64().unwrap())
            .collect();
        assert_eq!(row[2], of_n(reached.len()));
        assert_eq!(row[3], cell(&reached, 1));
        assert_eq!(
            row[5],
            cell(&values(&planners, "train_seconds"), 1),
            "{algo} train s"
        );
    }
}

#[test]
fn merged_shards_equal_the_unsharded_sweep() {
    let work = tempfile::tempdir().unwrap();
    let shard_dirs: Vec<PathBuf> = (1..=2)
        .map(|k| work.path().join(format!("shard-{k}")))
        .collect();
    for (k, dir) in shard_dirs.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        eval_into(dir, &["--shard", &shard, "--jobs", "1"]);
        assert_eq!(
            runs(&results(dir)).len(),
            2,
            "shard {shard} holds half the runs"
        );
    }
    let merged = work.path().join("merged");
    let out = rover_sim(&[
        "eval",
        "merge",
        shard_dirs[1].to_str().unwrap(),
        shard_dirs[0].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains("4 runs"), "{}", stdout(&out));

    let whole = sweep();
    assert_eq!(
        results_without_wall_time(&merged),
        results_without_wall_time(whole)
    );
    let without_wall_time = |dir: &Path| -> Vec<String> {
        read(dir.join("runs.csv"))
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect()
    };
    assert_eq!(without_wall_time(&merged), without_wall_time(whole));
    for algo in ALGOS {
        for seed in 1..=SEEDS {
            let run = format!("tiny__{algo}__{seed}");
            assert_eq!(
                read(merged.join(&run).join("episodes.csv")),
                read(whole.join(&run).join("episodes.csv")),
                "{run}"
            );
        }
        // Figures are drawn from the run folders, so they are the same pictures.
        let figure = format!("figures/tiny__{algo}__steps-vs-episode.png");
        assert!(
            std::fs::read(merged.join(&figure)).unwrap()
                == std::fs::read(whole.join(&figure)).unwrap(),
            "{figure} differs"
        );
    }
    assert!(merged.join("tables.md").is_file());
    assert!(merged.join("curves.rrd").is_file());
}

#[test]
fn the_number_of_jobs_does_not_change_the_results() {
    let dir = tempfile::tempdir().unwrap();
    eval_into(dir.path(), &["--jobs", "1"]);
    assert_eq!(
        results_without_wall_time(dir.path()),
        results_without_wall_time(sweep())
    );
}

/// Copies the files of a sweep folder and its run folders (one level deep).
fn copy_sweep(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            std::fs::create_dir_all(&target).unwrap();
            for file in std::fs::read_dir(entry.path()).unwrap() {
                let file = file.unwrap();
                if file.file_type().unwrap().is_file() {
                    std::fs::copy(file.path(), target.join(file.file_name())).unwrap();
                }
            }
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

#[test]
fn resume_keeps_finished_runs_and_trains_the_rest() {
    let work = tempfile::tempdir().unwrap();
    let dir = work.path().join("interrupted");
    copy_sweep(sweep(), &dir);
    // A run interrupted before its report.json, and a sweep that never wrote its summary.
    std::fs::remove_file(dir.join("tiny__iddqn__2/report.json")).unwrap();
    std::fs::remove_file(dir.join("results.json")).unwrap();

    let log = stderr(&eval_test_sweep(&dir, "30", &["--resume"]));
    let kept: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("kept by --resume"))
        .collect();
    assert_eq!(kept.len(), 3, "three finished runs kept:\n{log}");
    assert!(
        log.lines()
            .any(|l| l.contains("iddqn seed 2") && !l.contains("kept")),
        "the unfinished run is trained again:\n{log}"
    );
    assert_eq!(
        results_without_wall_time(&dir),
        results_without_wall_time(sweep())
    );
    // The kept runs are read back, not retrained: their wall times are the stored ones.
    let seconds = |d: &Path| -> Vec<f64> {
        runs(&results(d))
            .iter()
            .map(|r| r["planner"]["train_seconds"].as_f64().unwrap())
            .collect()
    };
    assert_eq!(seconds(&dir)[..3], seconds(sweep())[..3]);

    // Other settings (here the episode budget) match no stored run: everything is trained.
    let log = stderr(&eval_test_sweep(&dir, "31", &["--resume"]));
    assert!(!log.contains("kept by --resume"), "{log}");
}

fn assert_refused(args: &[&str], expect: &str) {
    let out = rover_sim(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line for {args:?}: {err}"
    );
    assert!(
        err.contains(expect),
        "{args:?} names the problem ({expect:?}): {err}"
    );
}

#[test]
fn bad_eval_input_is_one_line_and_exit_code_2() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("out");
    let out = out.to_str().unwrap();
    let base = |extra: &[&'static str]| -> Vec<&str> {
        let mut args = vec!["eval", "--out", out, "--episodes", "5"];
        args.extend_from_slice(extra);
        args
    };
    assert_refused(
        &base(&["--world", "tiny.ron", "--algo", "ddqn,sarsa"]),
        "unknown planner `sarsa`",
    );
    assert_refused(&base(&["--algo", "ddqn"]), "no worlds");
    assert_refused(
        &base(&["--world", "no-such-world.ron"]),
        "no-such-world.ron",
    );
    assert_refused(&base(&["--world", "tiny.ron", "--seeds", "0"]), "--seeds 0");
    for shard in ["0/2", "3/2", "two"] {
        assert_refused(&base(&["--world", "tiny.ron", "--shard", shard]), "--shard");
    }
    assert_refused(&base(&["--world", "tiny.ron", "--jobs", "0"]), "--jobs 0");
    assert!(!Path::new(out).exists(), "nothing is written for bad input");

    // A merge needs every shard of one sweep.
    let shard = work.path().join("shard-1");
    let run = rover_sim(&[
        "eval",
        "--world",
        "tiny.ron",
        "--algo",
        "ddqn",
        "--seeds",
        "2",
        "--episodes",
        "5",
        "--shard",
        "1/2",
        "--out",
        shard.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let shard = shard.to_str().unwrap();
    assert_refused(&["eval", "merge", shard, "--out", out], "missing shard 2/2");
    assert_refused(
        &["eval", "merge", shard, shard, "--out", out],
        "given twice",
    );
    assert_refused(
        &["eval", "merge", work.path().to_str().unwrap(), "--out", out],
        "results.json",
    );
    assert_refused(&["eval", "merge", "--out", out], "no folders");
    let edited = work.path().join("edited");
    std::fs::create_dir_all(&edited).unwrap();
    let mut json = results(Path::new(shard));
    json["sweep"]["shard"]["count"] = 0.into();
    std::fs::write(edited.join("results.json"), json.to_string()).unwrap();
    assert_refused(
        &["eval", "merge", edited.to_str().unwrap(), "--out", out],
        "1 <= k <= n",
    );
}

#[test]
fn ctrl_c_keeps_the_finished_runs_and_says_how_to_resume() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("sweep");
    let out_arg = out.to_str().unwrap();
    // One thread, world by world: tiny's two short runs finish, then complex trains for long.
    let child = spawn_rover_sim(&[
        "eval",
        "--world",
        "tiny.ron",
        "complex.ron",
        "--algo",
        "ddqn",
        "--seeds",
        "2",
        "--episodes",
        "2000",
        "--jobs",
        "1",
        "--out",
        out_arg,
    ]);
    let tiny_done = out.join("tiny__ddqn__2/report.json");
    let waited = std::time::Instant::now();
    while !tiny_done.is_file() {
        assert!(
            waited.elapsed().as_secs() < 120,
            "tiny's runs never finished"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let run = ctrl_c(child);
    let err = stderr(&run);
    // 130: interrupted after keeping what finished (README, exit codes).
    assert_eq!(run.status.code(), Some(130), "{err}");
    let last = err.trim_end().lines().last().unwrap_or_default();
    assert!(
        last.contains("interrupted (Ctrl-C): 2 of 4 runs finished") && last.contains("--resume"),
        "{err}"
    );
    assert!(
        !out.join("results.json").exists(),
        "no summary of a partial sweep"
    );
    assert!(out.join("tiny__ddqn__1/report.json").is_file());
    // The run in training when Ctrl-C came wrote nothing.
    assert!(!out.join("complex__ddqn__1").exists());
}

/// The convergence rule of docs/metrics.md written out the slow way, apart from the code it
/// checks: the first episode e (>= the window) such that the trailing `window`-episode mean
/// ending at every episode from e on lies within max(floor, 0.1 |L_f|) of L_f, the mean of the
/// last 10% of episodes.
fn converged_at(series: &[f64], window: usize, floor: f64) -> Option<usize> {
    let n = series.len();
    if n < window {
        return None;
    }
    let tail = (n / 10).max(1);
    let final_level = series[n - tail..].iter().sum::<f64>() / tail as f64;
    let band = floor.max(0.1 * final_level.abs());
    let in_band = |end: usize| {
        let mean = series[end - window..end].iter().sum::<f64>() / window as f64;
        (mean - final_level).abs() <= band
    };
    (window..=n).find(|&e| (e..=n).all(in_band))
}

#[test]
fn convergence_in_results_recomputes_from_each_runs_episodes_csv() {
    let dir = tempfile::tempdir().unwrap();
    eval_test_sweep(dir.path(), "150", &[]);
    let results: Value = serde_json::from_str(&read(dir.path().join("results.json"))).unwrap();
    let mut converged = 0;
    for run in results["runs"].as_array().unwrap() {
        let p = &run["planner"];
        let name = format!("tiny__{}__{}", p["algo"].as_str().unwrap(), p["seed"]);
        let csv = read(dir.path().join(&name).join("episodes.csv"));
        let rows: Vec<Vec<&str>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        let steps: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
        let returns: Vec<f64> = rows.iter().map(|r| r[3].parse().unwrap()).collect();
        assert_eq!(
            steps.len() as u64,
            p["episodes"].as_u64().unwrap(),
            "{name}"
        );
        let as_json = |e: Option<usize>| e.map_or(Value::Null, |e| Value::from(e as u64));
        let step = converged_at(&steps, 20, 2.0);
        let reward = converged_at(&returns, 20, 0.5);
        assert_eq!(p["step_convergence_episode"], as_json(step), "{name} steps");
        assert_eq!(
            p["reward_convergence_episode"],
            as_json(reward),
            "{name} returns"
        );
        match reward {
            Some(e) => {
                let after = &returns[e - 1..];
                let mean = after.iter().sum::<f64>() / after.len() as f64;
                let stored = p["avg_reward_after_convergence"].as_f64().unwrap();
                // episodes.csv keeps 4 decimals of each return.
                assert!((stored - mean).abs() < 1e-4, "{name}: {stored} vs {mean}");
                converged += 1;
            }
            None => assert!(p["avg_reward_after_convergence"].is_null(), "{name}"),
        }
    }
    assert!(converged > 0, "the check must see converged runs too");
}
