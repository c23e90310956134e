//! Fuzz targets on the stable toolchain: proptest-generated inputs for every loader of
//! untrusted input (world files as raw bytes and as structure-aware mutations of valid
//! worlds, policy files, `--set` values on one world and on world sets, `--nav` values, world
//! set names, run folders and eval outputs). Each target asserts
//! that the loader never panics, and that whatever it accepts the rest of the pipeline can use.
//!
//! The default test run tries `FUZZ_CASES` inputs per target (64 unless set);
//! `scripts/fuzz.sh MINUTES` runs them over and over with many more cases and fresh seeds.

use std::ops::ControlFlow;
use std::path::Path;
use std::sync::OnceLock;

use proptest::prelude::*;
use proptest::test_runner::Config;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rover_sim::cli::LearnerArgs;
use rover_sim::eval::{Curves, Results};
use rover_sim::generate::{expand_world_set, resolve_set, set_label};
use rover_sim::grid::Task;
use rover_sim::plan::{DriveSettings, drive_with};
use rover_sim::report::{PlannerReport, Report};
use rover_sim::rl::{Algo, Learner, Policy, QMap, SetDraw, train, train_on_set};
use rover_sim::rundir::RunDir;
use rover_sim::sim::{ExecuteOptions, NavigatorConfig, WaypointController, Waypoints, execute};
use rover_sim::world::{BUNDLED, World};

fn config() -> Config {
    let cases = std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(64);
    Config {
        cases,
        // Shrinking a crash of a loader rarely helps more than the input itself.
        max_shrink_iters: 256,
        failure_persistence: None,
        ..Config::default()
    }
}

/// Applies `edits` to `bytes`: each edit overwrites, inserts, deletes or duplicates at a spot.
fn mutate(mut bytes: Vec<u8>, edits: &[(u8, usize, u8)]) -> Vec<u8> {
    for &(kind, at, value) in edits {
        let at = if bytes.is_empty() {
            0
        } else {
            at % bytes.len()
        };
        match kind % 5 {
            0 if !bytes.is_empty() => bytes[at] = value,
            1 => bytes.insert(at, value),
            2 if !bytes.is_empty() => {
                let end = (at + 1 + value as usize % 16).min(bytes.len());
                bytes.drain(at..end);
            }
            3 if !bytes.is_empty() => {
                let end = (at + 1 + value as usize % 32).min(bytes.len());
                let copy: Vec<u8> = bytes[at..end].to_vec();
                bytes.splice(at..at, copy);
            }
            // A digit becomes another, so numbers change but stay numbers.
            _ if !bytes.is_empty() && bytes[at].is_ascii_digit() => {
                bytes[at] = b'0' + value % 10;
            }
            _ => {}
        }
    }
    bytes
}

fn edits() -> impl Strategy<Value = Vec<(u8, usize, u8)>> {
    prop::collection::vec((any::<u8>(), any::<usize>(), any::<u8>()), 1..12)
}

/// A loaded world must round-trip through RON and give a task or a clean error, and an
/// accepted task must be drivable.
fn check_world_bytes(bytes: &[u8]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("world.ron");
    std::fs::write(&file, bytes).unwrap();
    let Ok(world) = World::load(&file) else {
        return;
    };
    // What was accepted is written back and read again as the same world.
    let text = ron::ser::to_string(&world).expect("a loaded world serialises");
    let again = World::from_ron(&text, &file).expect("a written world loads");
    assert_eq!(again, world, "the world round-trips through RON");
    check_world(&world);
}

fn check_world(world: &World) {
    // Keep each case cheap: the rasteriser is linear in the cells.
    if world.grid.cols * world.grid.rows > 128 * 128 {
        return;
    }
    let Ok(task) = Task::new(world) else { return };
    assert!(!task.grid.is_blocked(task.start) && !task.grid.is_blocked(task.goal));
    for pair in task.shortest.windows(2) {
        assert_eq!(pair[0].manhattan(pair[1]), 1, "A* moves one cell at a time");
        assert!(!task.grid.is_blocked(pair[1]));
    }
    let waypoints = Waypoints::for_world(world, &task.grid, &task.shortest);
    let options = ExecuteOptions {
        max_sim_seconds: 0.5,
        ..ExecuteOptions::default()
    };
    execute(world, &waypoints, &WaypointController::default(), &options);
}

/// A number as a world file might hold it, the hostile ones included.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (0.0f32..60.0).prop_map(|v| format!("{v:?}")),
        (-5.0f32..5.0).prop_map(|v| format!("{v:?}")),
        Just("0.0".to_string()),
        Just("-0.0".to_string()),
        Just("1e30".to_string()),
        Just("1e-30".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
    ]
}

fn point() -> impl Strategy<Value = String> {
    (number(), number()).prop_map(|(x, y)| format!("({x}, {y})"))
}

fn obstacle() -> impl Strategy<Value = String> {
    prop_oneof![
        (point(), number(), number(), number()).prop_map(|(c, w, h, a)| format!(
            "Box(center: {c}, half_extents: ({w}, {h}), angle: {a})"
        )),
        (point(), number()).prop_map(|(c, r)| format!("Circle(center: {c}, radius: {r})")),
        prop::collection::vec(point(), 0..12)
            .prop_map(|p| format!("Polygon(points: [{}])", p.join(", "))),
        // Regular polygons of up to a few hundred vertices.
        (3usize..400, 0.5f32..4.0, 5.0f32..25.0, 5.0f32..25.0).prop_map(|(n, r, x, y)| {
            let points: Vec<String> = (0..n)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / n as f32;
                    format!("({:?}, {:?})", x + r * a.cos(), y + r * a.sin())
                })
                .collect();
            format!("Polygon(points: [{}])", points.join(", "))
        }),
    ]
}

fn world_text() -> impl Strategy<Value = String> {
    let name = prop_oneof![
        "[a-z]{1,8}",
        Just("..".to_string()),
        Just("a/b".to_string()),
        Just(String::new()),
        Just("tab\tname".to_string()),
    ];
    let cells = prop_oneof![0usize..70, Just(1025usize), Just(usize::MAX)];
    (
        name,
        (number(), number()),
        (cells.clone(), cells),
        (point(), point()),
        (number(), number()),
        prop::collection::vec(obstacle(), 0..8),
    )
        .prop_map(|(name, size, grid, ends, rover, obstacles)| {
            format!(
                "World(name: {name:?}, size: ({}, {}), grid: (cols: {}, rows: {}), start: {}, goal: {}, \
                 rover: (radius: {}, margin: {}), obstacles: [{}])",
                size.0,
                size.1,
                grid.0,
                grid.1,
                ends.0,
                ends.1,
                rover.0,
                rover.1,
                obstacles.join(", ")
            )
        })
}

/// A policy file of a (untrained) DDQN on tiny, and tiny's task.
fn tiny_policy() -> &'static (Vec<u8>, Task) {
    static POLICY: OnceLock<(Vec<u8>, Task)> = OnceLock::new();
    POLICY.get_or_init(|| {
        let (_, task) = rover_sim::generate::resolve("tiny.ron").unwrap();
        let config = Algo::Ddqn.config();
        let env = rover_sim::env::GridEnv::for_task(&task, config.reward);
        let policy = Learner::new(config, &env, 1).policy_view();
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p.safetensors");
        policy.save(&file, task.grid_size(), "tiny").unwrap();
        (std::fs::read(file).unwrap(), task)
    })
}

/// The files of a finished 5-episode run folder on tiny, and an eval results.json.
fn tiny_run_files() -> &'static Vec<(String, Vec<u8>)> {
    static FILES: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    FILES.get_or_init(|| {
        let (world, task) = rover_sim::generate::resolve("tiny.ron").unwrap();
        let config = rover_sim::rl::LearnerConfig {
            episodes: 5,
            ..Algo::Dqn.config()
        };
        let trained = train(&task, &config, 1, |_, _| ControlFlow::Continue(()));
        let mut report = Report::new(&world.name, &task);
        report.planner = Some(PlannerReport::trained(&trained, 1).unwrap());
        let dir = tempfile::tempdir().unwrap();
        let run = RunDir::under(dir.path(), "tiny", "dqn", 1).unwrap();
        run.write(&trained.outcome, &report, task.grid_size())
            .unwrap();
        rover_sim::rundir::RUN_FILES
            .iter()
            .map(|f| (f.to_string(), std::fs::read(run.path().join(f)).unwrap()))
            .chain([(
                "results.json".to_string(),
                std::fs::read(
                    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results/paper-10-seeds.json"),
                )
                .unwrap(),
            )])
            .collect()
    })
}

fn known_keys() -> Vec<String> {
    let value = serde_json::to_value(Algo::Iddqn.config()).unwrap();
    value.as_object().unwrap().keys().cloned().collect()
}

fn json_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        Just("1e400".to_string()),
        Just("-0".to_string()),
        Just("18446744073709551615".to_string()),
        Just("[]".to_string()),
        Just("[0]".to_string()),
        prop::collection::vec(0usize..100_000, 0..20)
            .prop_map(|v| serde_json::to_string(&v).unwrap()),
        Just(r#"{"kind":"local-patch","k":4}"#.to_string()),
        Just(r#"{"kind":"second-order-td","alpha":2.0,"sign":-1.0}"#.to_string()),
        Just(r#"{"kind":"prioritized","alpha":0.6,"beta0":0.4,"mu":0.0}"#.to_string()),
        Just(
            r#"{"kind":"prioritized","alpha":0.6,"beta0":0.4,"mu":0.01,"priority":"x"}"#
                .to_string()
        ),
        "[a-z-]{0,12}",
        "\\PC{0,12}",
    ]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn world_loader_survives_mutated_bundled_worlds(which in 0..BUNDLED.len(), edits in edits()) {
        check_world_bytes(&mutate(BUNDLED[which].1.as_bytes().to_vec(), &edits));
    }

    #[test]
    fn world_loader_survives_raw_bytes(bytes in prop::collection::vec(any::<u8>(), 0..256)) {
        check_world_bytes(&bytes);
    }

    #[test]
    fn world_loader_survives_generated_worlds(text in world_text()) {
        check_world_bytes(text.as_bytes());
    }

    #[test]
    fn policy_loader_survives_mutated_policies(edits in edits()) {
        let (bytes, task) = tiny_policy();
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p.safetensors");
        std::fs::write(&file, mutate(bytes.clone(), &edits)).unwrap();
        if let Ok((policy, grid)) = Policy::load(&file)
            && policy.check_fits(task, grid).is_ok()
        {
            let path = policy.greedy_on(task);
            prop_assert!(path.cells.len() <= 2 * 64 + 1);
            QMap::of(&policy, task);
        }
    }

    #[test]
    fn set_values_are_checked_or_refused(
        picks in prop::collection::vec((any::<prop::sample::Index>(), json_value()), 1..4),
        episodes in prop::option::of(prop_oneof![0usize..10, Just(usize::MAX)]),
    ) {
        let keys = known_keys();
        let overrides = picks
            .iter()
            .map(|(i, v)| format!("{}={v}", keys[i.index(keys.len())]))
            .collect();
        let args = LearnerArgs { episodes, reward: None, overrides };
        if let Ok(config) = args.config(Algo::Iddqn) {
            prop_assert!(config.validate().is_ok());
            // Train briefly when the config is small enough for a test case.
            let small = config.buffer_size <= 100_000
                && config.batch_size <= 1024
                && config.n_step <= 64
                && config.hidden.iter().sum::<usize>() <= 1024;
            if small {
                let (_, task) = rover_sim::generate::resolve("tiny.ron").unwrap();
                let config = rover_sim::rl::LearnerConfig { episodes: config.episodes.min(3), ..config };
                train(&task, &config, 1, |_, _| ControlFlow::Continue(()));
            }
        }
    }

    #[test]
    fn run_folder_readers_survive_damaged_files(which in 0usize..5, edits in edits()) {
        let files = tiny_run_files();
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("tiny__dqn__1");
        std::fs::create_dir_all(&run).unwrap();
        for (i, (name, bytes)) in files.iter().enumerate() {
            let bytes = if i == which { mutate(bytes.clone(), &edits) } else { bytes.clone() };
            let target = if name == "results.json" { dir.path().join(name) } else { run.join(name) };
            std::fs::write(target, bytes).unwrap();
        }
        // A report read back as finished names its policy's digest (the callers match it).
        if let Some(report) = RunDir::under(dir.path(), "tiny", "dqn", 1).unwrap().finished_report() {
            prop_assert!(report.planner.is_some_and(|p| p.policy_digest.is_some()));
        }
        if let Ok(curves) = Curves::load(&run) {
            prop_assert_eq!(curves.steps.len(), curves.return_paper.len());
        }
        if let Ok(results) = Results::load(dir.path()) {
            for name in results.run_dir_names() {
                prop_assert!(!name.contains('/') && name != ".." && !name.is_empty());
            }
        }
    }

    #[test]
    fn nav_values_are_checked_or_refused_and_drive(
        picks in prop::collection::vec((any::<prop::sample::Index>(), json_value()), 1..4),
    ) {
        let keys = nav_keys();
        let items: Vec<String> = picks
            .iter()
            .map(|(i, v)| format!("{}={v}", keys[i.index(keys.len())]))
            .collect();
        if let Ok(navigator) = rover_sim::cli::navigator_config(&items) {
            prop_assert!(navigator.validate().is_ok());
            // Any accepted setting gives a drive among movers that ends.
            let (world, task) = corridor();
            let settings = DriveSettings { replan: true, navigator, ..DriveSettings::default() };
            let drive = drive_with(world, task, &task.shortest, &settings, None);
            prop_assert!(drive.trajectory.sim_seconds() <= 600.0 + 1.0);
        }
    }

    #[test]
    fn set_values_on_world_sets_are_checked_or_refused(
        picks in prop::collection::vec((any::<prop::sample::Index>(), json_value()), 1..4),
    ) {
        let keys = known_keys();
        let overrides = picks
            .iter()
            .map(|(i, v)| format!("{}={v}", keys[i.index(keys.len())]))
            .collect();
        let args = LearnerArgs { episodes: Some(3), reward: None, overrides };
        if let Ok(config) = args.set_config(Algo::Iddqn) {
            prop_assert!(config.validate().is_ok());
            prop_assert!(config.encoding.size_independent());
            let small = config.buffer_size <= 100_000
                && config.batch_size <= 1024
                && config.n_step <= 64
                && config.hidden.iter().sum::<usize>() <= 1024;
            if small {
                let stop = Arc::new(AtomicBool::new(false));
                let outcome = train_on_set(rocks_set(), &config, SetDraw::default(), 1, stop, |_| {
                    ControlFlow::Continue(())
                });
                prop_assert_eq!(outcome.episodes.len(), 3);
            }
        }
    }

    #[test]
    fn world_set_names_are_expanded_or_refused(parts in prop::collection::vec(set_part(), 0..4)) {
        if let Ok(names) = expand_world_set(&parts) {
            prop_assert!(!names.is_empty());
            prop_assert!(names.len() <= 4 * 1_000_000);
            // A few worlds are built (or refused with an error); never a panic.
            if names.len() <= 3 {
                let _ = resolve_set(&names);
            }
            prop_assert!(set_label(&parts).chars().count() <= 80);
        }
    }
}

/// The keys `--nav` accepts.
fn nav_keys() -> Vec<String> {
    let value = serde_json::to_value(NavigatorConfig::default()).unwrap();
    value.as_object().unwrap().keys().cloned().collect()
}

/// `corridor`, built once: a world with movers for the drives.
fn corridor() -> (&'static World, &'static Task) {
    static CORRIDOR: OnceLock<(World, Task)> = OnceLock::new();
    let (world, task) =
        CORRIDOR.get_or_init(|| rover_sim::generate::resolve("corridor.ron").unwrap());
    (world, task)
}

/// Three generated rocks worlds, built once.
fn rocks_set() -> &'static [Task] {
    static SET: OnceLock<Vec<Task>> = OnceLock::new();
    SET.get_or_init(|| {
        (0..3)
            .map(|s| {
                rover_sim::generate::resolve(&format!("gen:rocks:{s}"))
                    .unwrap()
                    .1
            })
            .collect()
    })
}

/// One part of a `--world` set: generated names and ranges (good and bad), files, junk.
fn set_part() -> impl Strategy<Value = String> {
    prop_oneof![
        "gen:(rocks|orchard|maze|rooms|mixed|bogus):[0-9]{0,3}",
        "gen:(rocks|maze):[0-9]{0,2}\\.\\.[0-9]{0,3}",
        Just("gen:rocks:0..18446744073709551615".to_string()),
        Just("gen:rocks:5..2".to_string()),
        Just("gen:".to_string()),
        Just("tiny".to_string()),
        Just("no-such-world.ron".to_string()),
        Just(String::new()),
        "\\PC{0,12}",
    ]
}
