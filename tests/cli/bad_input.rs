//! Every bad world file and flag gets exit code 2, one line on stderr naming the problem,
//! nothing on stdout, and no panic.

use super::{assert_refused, rover_sim, stderr, stdout};

const GOOD: &str = r#"World(
    name: "t",
    size: (6.0, 4.0),
    grid: (cols: 6, rows: 4),
    start: (0.5, 0.5),
    goal: (5.5, 3.5),
    obstacles: [
        Box(center: (3.0, 1.5), half_extents: (0.4, 1.4), angle: 0.0),
    ],
)"#;

/// Writes `text` to a temporary world file and runs `grid --world` on it.
fn grid_on(text: &[u8]) -> std::process::Output {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("world.ron");
    std::fs::write(&path, text).unwrap();
    rover_sim(&["grid", "--world", path.to_str().unwrap()])
}

fn assert_rejected(text: &[u8], expect: &str) {
    let out = grid_on(text);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "exit code for {expect}: {err}");
    assert!(stdout(&out).is_empty(), "nothing on stdout for {expect}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(
        err.contains(expect),
        "message for {expect:?} names the problem: {err}"
    );
}

#[test]
fn the_good_file_is_accepted() {
    let out = grid_on(GOOD.as_bytes());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn syntax_errors_carry_line_and_column() {
    assert_rejected(
        GOOD.replace("size: (6.0, 4.0),", "size: (6.0 4.0),")
            .as_bytes(),
        "line 3, column",
    );
}

#[test]
fn truncated_file() {
    assert_rejected(&GOOD.as_bytes()[..GOOD.len() / 2], "line");
}

#[test]
fn binary_garbage() {
    assert_rejected(
        &[0x52, 0x4f, 0xff, 0xfe, 0x00, 0x9f, 0x92, 0x96],
        "not a text file",
    );
}

#[test]
fn unknown_field() {
    assert_rejected(
        GOOD.replace("name: \"t\",", "name: \"t\", colour: 3,")
            .as_bytes(),
        "colour",
    );
}

#[test]
fn nan_and_infinite_numbers() {
    assert_rejected(
        GOOD.replace("(0.5, 0.5)", "(NaN, 0.5)").as_bytes(),
        "start.0 must be a finite number",
    );
    assert_rejected(
        GOOD.replace("angle: 0.0", "angle: inf").as_bytes(),
        "obstacles[0].angle must be a finite number",
    );
}

#[test]
fn non_positive_size_and_radius() {
    assert_rejected(
        GOOD.replace("size: (6.0, 4.0)", "size: (0.0, 4.0)")
            .as_bytes(),
        "size.0 must be positive",
    );
    let circle = GOOD.replace(
        "Box(center: (3.0, 1.5), half_extents: (0.4, 1.4), angle: 0.0)",
        "Circle(center: (3.0, 1.5), radius: -1.0)",
    );
    assert_rejected(circle.as_bytes(), "obstacles[0].radius must be positive");
    assert_rejected(
        GOOD.replace(
            "goal: (5.5, 3.5),",
            "goal: (5.5, 3.5), rover: (radius: 0.0),",
        )
        .as_bytes(),
        "rover.radius",
    );
}

#[test]
fn cell_counts() {
    assert_rejected(
        GOOD.replace("cols: 6", "cols: 0").as_bytes(),
        "grid.cols must be between 2 and 1024",
    );
    assert_rejected(
        GOOD.replace("rows: 4", "rows: 1025").as_bytes(),
        "grid.rows must be between 2 and 1024",
    );
}

#[test]
fn start_or_goal_outside_the_arena() {
    assert_rejected(
        GOOD.replace("start: (0.5, 0.5)", "start: (-0.5, 0.5)")
            .as_bytes(),
        "start (-0.5, 0.5) lies outside",
    );
    assert_rejected(
        GOOD.replace("goal: (5.5, 3.5)", "goal: (5.5, 4.0)")
            .as_bytes(),
        "goal (5.5, 4) lies outside",
    );
}

#[test]
fn start_or_goal_in_a_blocked_cell() {
    assert_rejected(
        GOOD.replace("start: (0.5, 0.5)", "start: (3.0, 1.5)")
            .as_bytes(),
        "start (3, 1.5) falls in blocked cell [3, 1]",
    );
    assert_rejected(
        GOOD.replace("goal: (5.5, 3.5)", "goal: (2.9, 0.5)")
            .as_bytes(),
        "goal (2.9, 0.5) falls in blocked cell [2, 0]",
    );
}

#[test]
fn concave_or_degenerate_polygons() {
    let box_ = "Box(center: (3.0, 1.5), half_extents: (0.4, 1.4), angle: 0.0)";
    let concave = GOOD.replace(
        box_,
        "Polygon(points: [(2.0, 1.0), (4.0, 1.0), (3.0, 1.5), (4.0, 2.0), (2.0, 2.0)])",
    );
    assert_rejected(concave.as_bytes(), "obstacle 0 (Polygon): is not convex");
    let line = GOOD.replace(
        box_,
        "Polygon(points: [(2.0, 1.0), (3.0, 2.0), (4.0, 3.0)])",
    );
    assert_rejected(line.as_bytes(), "degenerate");
    let two = GOOD.replace(box_, "Polygon(points: [(2.0, 1.0), (3.0, 2.0)])");
    assert_rejected(two.as_bytes(), "needs at least 3 points");
}

#[test]
fn unreachable_goal() {
    let wall = GOOD
        .replace("half_extents: (0.4, 1.4)", "half_extents: (0.4, 2.0)")
        .replace("(3.0, 1.5)", "(3.0, 2.0)");
    assert_rejected(wall.as_bytes(), "goal unreachable");
}

/// A refused command line: exit code 2, one line on stderr, nothing on stdout, no panic.
#[test]
fn missing_file_and_bad_flags() {
    assert_refused(&["grid", "--world", "no/such/world.ron"], "no such file");
    // A path with a folder part is never replaced by the bundled world of its file name.
    assert_refused(&["grid", "--world", "no/such/complex.ron"], "no such file");
    assert_refused(&["grid", "--wrold", "simple.ron"], "--wrold");
    assert_refused(&["train", "--world", "tiny.ron", "--algo", "nope"], "nope");
    assert_refused(&["train", "--world", "tiny.ron", "--seed", "-3"], "-3");
    assert_refused(
        &["train", "--world", "tiny.ron", "--set", "gama=0.9"],
        "unknown hyperparameter `gama`",
    );
    assert_refused(
        &[
            "train",
            "--world",
            "tiny.ron",
            "--episodes",
            "18446744073709551615",
        ],
        "episodes must be at most 10000000",
    );
    for (set, key) in [
        ("learning_rate_end=-0.001", "learning_rate_end"),
        ("epsilon_start=1.5", "epsilon_start"),
        ("max_grad_norm=-1", "max_grad_norm"),
        ("buffer_size=100000000000", "buffer_size"),
        ("hidden=[100000000]", "hidden"),
        ("exploring_starts=1.5", "exploring_starts"),
    ] {
        assert_refused(&["train", "--world", "tiny.ron", "--set", set], key);
    }
    assert_refused(
        &[
            "eval", "--world", "tiny.ron", "--jobs", "100000", "--seeds", "1",
        ],
        "--jobs 100000",
    );
}

#[test]
fn corrupt_truncated_and_mismatched_policy_files() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().to_str().unwrap();
    let out = rover_sim(&[
        "train",
        "--world",
        "tiny.ron",
        "--algo",
        "ddqn",
        "--episodes",
        "5",
        "--out",
        out_dir,
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let policy = dir.path().join("tiny__ddqn__1/policy.safetensors");
    let good = std::fs::read(&policy).unwrap();
    let cases: [(&str, Vec<u8>, &str); 3] = [
        (
            "garbage",
            b"\x00\x01not a tensor file at all".to_vec(),
            "corrupt policy file",
        ),
        (
            "truncated",
            good[..good.len() - 40].to_vec(),
            "corrupt policy file",
        ),
        ("empty", Vec::new(), "corrupt policy file"),
    ];
    for (name, bytes, expect) in cases {
        let path = dir.path().join(format!("{name}.safetensors"));
        std::fs::write(&path, bytes).unwrap();
        let out = rover_sim(&[
            "plan",
            "--world",
            "tiny.ron",
            "--policy",
            path.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        assert!(stderr(&out).contains(expect), "{name}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"));
    }
    let out = rover_sim(&[
        "plan",
        "--world",
        "simple.ron",
        "--policy",
        policy.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("policy was trained on a 8x8 grid"),
        "{}",
        stderr(&out)
    );
    let out = rover_sim(&[
        "plan",
        "--world",
        "tiny.ron",
        "--policy",
        policy.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "the good file still loads: {}",
        stderr(&out)
    );
}

#[test]
fn sizes_beyond_the_limits_are_refused_before_anything_is_read_whole() {
    let many = (0..10_001)
        .map(|i| format!("Circle(center: ({}.5, 3.5), radius: 0.01)", i % 5))
        .collect::<Vec<_>>()
        .join(", ");
    assert_rejected(
        GOOD.replace(
            "Box(center: (3.0, 1.5), half_extents: (0.4, 1.4), angle: 0.0),",
            &many,
        )
        .as_bytes(),
        "10001 obstacles, more than the limit of 10000",
    );
    let mut huge = GOOD.as_bytes().to_vec();
    huge.extend(std::iter::repeat_n(b' ', 17 << 20));
    assert_rejected(&huge, "larger than the 16777216-byte limit");
}

#[test]
fn a_polygon_of_hundreds_of_points_keeps_its_shape_in_the_grid() {
    // parry used to drop every vertex of such a polygon and a tiny ball replaced it.
    let points: Vec<String> = (0..300)
        .map(|i| {
            let a = std::f32::consts::TAU * i as f32 / 300.0;
            format!("({:?}, {:?})", 3.0 + 0.9 * a.cos(), 2.0 + 0.9 * a.sin())
        })
        .collect();
    let world = GOOD.replace(
        "Box(center: (3.0, 1.5), half_extents: (0.4, 1.4), angle: 0.0),",
        &format!("Polygon(points: [{}]),", points.join(", ")),
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("world.ron");
    std::fs::write(&path, world).unwrap();
    let out = rover_sim(&["grid", "--world", path.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // A disc of radius 0.9 at (3, 2) overlaps the four cells around its centre.
    assert_eq!(report["blocked"], 4, "{report}");
}

#[test]
fn a_byte_order_mark_and_a_rover_on_a_rock_are_handled() {
    let mut with_bom = b"\xef\xbb\xbf".to_vec();
    with_bom.extend_from_slice(GOOD.as_bytes());
    let out = grid_on(&with_bom);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // A pebble in the next row: the start cell stays free, the rover's disc touches it.
    assert_rejected(
        GOOD.replace("start: (0.5, 0.5)", "start: (0.5, 0.8)")
            .replace(
                "obstacles: [",
                "obstacles: [Circle(center: (0.5, 1.1), radius: 0.09),",
            )
            .as_bytes(),
        "overlaps obstacle 0",
    );
    assert_rejected(
        GOOD.replace("start: (0.5, 0.5)", "start: (0.1, 0.5)")
            .as_bytes(),
        "overlaps an arena wall",
    );
    assert_rejected(
        GOOD.replace("name: \"t\"", "name: \"../escape\"")
            .as_bytes(),
        "must be one plain file name",
    );
}

/// `GOOD` with `movers` set to `movers`.
fn with_movers(movers: &str) -> String {
    GOOD.replace("    ],\n)", &format!("    ],\n    movers: [{movers}],\n)"))
}

#[test]
fn a_good_mover_is_accepted_and_listed() {
    let text = with_movers(
        "Mover(shape: Circle(radius: 0.3), behaviour: Patrol(points: [(5.0, 0.5), (5.0, 3.5)], speed: 0.5))",
    );
    let out = grid_on(text.as_bytes());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("movers          1"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn bad_movers_are_one_line_errors() {
    let patrol = |points: &str, speed: &str| {
        with_movers(&format!(
            "Mover(shape: Circle(radius: 0.3), behaviour: Patrol(points: [{points}], speed: {speed}))"
        ))
    };
    assert_rejected(
        patrol("(5.0, 0.5), (5.0, 3.5)", "-0.5").as_bytes(),
        "movers[0]: behaviour.speed must be positive, got -0.5",
    );
    assert_rejected(
        patrol("(5.0, 0.5)", "0.5").as_bytes(),
        "movers[0]: a Patrol needs at least 2 points, got 1",
    );
    // The wall at x 2.6..3.4 stands across a patrol from x = 2 to x = 4.
    assert_rejected(
        patrol("(2.0, 2.0), (4.0, 2.0)", "0.5").as_bytes(),
        "movers[0]: its patrol from (2, 2) to (4, 2) runs into obstacle 0",
    );
    assert_rejected(
        with_movers(
            "Mover(shape: Circle(radius: 0.3), start: (3.0, 1.5), behaviour: Wander(speed: 0.5, turn_every: 2.0))",
        )
        .as_bytes(),
        "movers[0]: it starts at (3, 1.5) inside obstacle 0",
    );
    assert_rejected(
        with_movers("Mover(shape: Circle(radius: 0.3), behaviour: Bounce(velocity: (0.5, 0.0)))")
            .as_bytes(),
        "movers[0]: a Bounce or Wander mover needs `start: (x, y)`",
    );
    assert_rejected(
        with_movers(
            "Mover(shape: Circle(radius: 0.3), start: (5.0, 2.0), behaviour: Teleport(every: 1.0))",
        )
        .as_bytes(),
        "line 10",
    );
    assert_rejected(
        with_movers(
            "Mover(shape: Circle(radius: 0.3), start: (0.6, 0.6), behaviour: Bounce(velocity: (0.5, 0.0)))",
        )
        .as_bytes(),
        "on top of the rover's start",
    );
    assert_rejected(
        GOOD.replace(
            "    obstacles:",
            "    rover: (lidar: (beams: 0)),\n    obstacles:",
        )
        .as_bytes(),
        "rover.lidar.beams must be between 1 and 4096, got 0",
    );
}

#[test]
fn a_fast_mover_is_allowed_with_a_warning() {
    let text = with_movers(
        "Mover(shape: Circle(radius: 0.3), behaviour: Patrol(points: [(5.0, 0.5), (5.0, 3.5)], speed: 3.0))",
    );
    let out = grid_on(text.as_bytes());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("warning")
            && stderr(&out).contains("faster than the rover's top speed"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn bad_closed_loop_settings_are_one_line_errors() {
    for (kv, expect) in [
        ("horizon=8", "--nav horizon=8: unknown setting `horizon`"),
        (
            "move_time_factor=0",
            "--nav: move_time_factor must be between 0.1 and 10, got 0",
        ),
        ("horizon_steps=-1", "--nav horizon_steps=-1: invalid value"),
        ("slow_factor", "--nav slow_factor: expected KEY=JSON"),
        (
            "traffic_cost=65",
            "--nav: traffic_cost must be at most 64, got 65",
        ),
        (
            "patience_s=-1",
            "--nav: patience_s must be between 0 and 3600, got -1",
        ),
        // Values that once made a drive run for minutes.
        (
            "turn_rate=1e-30",
            "--nav: turn_rate must be between 0.1 and 50, got 0.000",
        ),
        (
            "time_slack_steps=1e5",
            "--nav: time_slack_steps must be between 0 and 8, got 100000",
        ),
    ] {
        assert_refused(
            &["drive", "--world", "corridor.ron", "--replan", "--nav", kv],
            expect,
        );
    }
}

/// `GOOD` with a default ground and one terrain zone.
fn with_terrain(ground: &str, zone: &str) -> String {
    GOOD.replace(
        "\n)",
        &format!("\n    ground: {ground},\n    terrain: [{zone}],\n)"),
    )
}

#[test]
fn bad_terrain_is_refused_with_one_line() {
    let mud = "(shape: Circle(center: (3.0, 2.0), radius: 0.5), ground: Mud)";
    assert!(
        grid_on(with_terrain("Grass", mud).as_bytes())
            .status
            .success()
    );
    let cases = [
        (
            with_terrain("Custom(-0.2, 0.1, 1.0, 0.1)", mud),
            "ground.traction (Custom) must be positive, got -0.2",
        ),
        (
            with_terrain("Custom(NaN, 0.1, 1.0, 0.1)", mud),
            "ground.traction (Custom) must be a finite number",
        ),
        (
            with_terrain(
                "Grass",
                "(shape: Circle(center: (3.0, 2.0), radius: 0.5), ground: Custom(0.5, -0.1, 1.0, 0.1))",
            ),
            "terrain[0].ground.rolling_resistance (Custom) must be zero or more",
        ),
        (
            with_terrain("Lava", mud),
            "Unexpected variant named `Lava` in enum `Ground`",
        ),
        (
            with_terrain(
                "Grass",
                "(shape: Box(center: (5.5, 2.0), half_extents: (1.0, 1.0)), ground: Mud)",
            ),
            "terrain[0] reaches outside the 6 x 4 m arena",
        ),
        (
            with_terrain(
                "Grass",
                "(shape: Polygon(points: [(1.0, 1.0), (3.0, 1.0), (2.0, 1.5), (3.0, 3.0), (1.0, 3.0)]), ground: Sand)",
            ),
            "terrain[0] (its shape): is not convex",
        ),
        (
            with_terrain(
                "Grass",
                "(shape: Circle(center: (3.0, 2.0), radius: -1.0), ground: Mud)",
            ),
            "terrain[0].shape.radius must be positive",
        ),
    ];
    for (text, expect) in cases {
        assert_rejected(text.as_bytes(), expect);
    }
}

#[test]
fn water_over_the_goal_blocks_it() {
    let pond = "(shape: Circle(center: (5.5, 3.5), radius: 0.4), ground: Water)";
    assert_rejected(
        with_terrain("Grass", pond).as_bytes(),
        "goal (5.5, 3.5) falls in blocked cell [5, 3]",
    );
}
