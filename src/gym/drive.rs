//! [`DriveGym`]: the rover in rapier2d under continuous control, as robot-navigation RL trains
//! it: lidar ranges, the goal in the rover's frame and its own speeds in; a twist (or two
//! wheel speeds) out, held for one control period of several physics steps.
//!
//! Observation (all scaled to [-1, 1] or [0, 1]): the `beams` lidar ranges over the lidar's
//! range; the goal's distance over the arena's diagonal and its bearing from the heading
//! over pi; the forward speed over the top wheel speed and the yaw rate over the top yaw
//! rate (both clamped); optionally a k x k patch of the occupancy grid centred on the rover's
//! cell (1 blocked or off the grid, 0 free; rows from -y to +y, columns from -x to +x).
//!
//! Reward per control step: `progress` x (metres closer to the goal) + `time` x (seconds
//! elapsed) + `collision` at each contact with a wall or static obstacle that began + `mover`
//! at each contact with a mover that began + `goal` on arrival. An episode terminates at
//! the goal (the rover's centre within `goal_radius`) and, when `terminate_on_collision`,
//! at its first contact; it is truncated at `time_limit`.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{GymEnv, GymWorld, Transition};
use crate::env::{GridEnv, RewardPreset, random_endpoints};
use crate::error::GymError;
use crate::grid::Cell;
use crate::sim::{Lidar, Physics, PhysicsConfig, RoverState, Scan, WheelCommand};
use crate::world::World;

/// How the two action components command the wheels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// Forward speed and yaw rate, as shares of the rover's top speeds.
    Twist,
    /// Left and right wheel speeds, as shares of the top wheel speed.
    Wheels,
}

/// The weights of the reward's terms (see the module's docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveReward {
    /// Per metre closer to the goal (negative when moving away).
    pub progress: f32,
    /// Per simulated second.
    pub time: f32,
    /// Per contact with a wall or static obstacle.
    pub collision: f32,
    /// Per contact with a mover.
    pub mover: f32,
    /// On reaching the goal.
    pub goal: f32,
}

impl Default for DriveReward {
    fn default() -> Self {
        Self {
            progress: 1.0,
            time: -0.05,
            collision: -10.0,
            mover: -10.0,
            goal: 10.0,
        }
    }
}

/// The options of a [`DriveGym`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveGymConfig {
    /// What the action means.
    pub action: ActionMode,
    /// Control steps per simulated second (each holds the action for `60 / control_hz`
    /// physics steps of 1/60 s, rounded).
    pub control_hz: f32,
    /// Lidar beams (`None`: the world's lidar, 90 unless it says otherwise).
    pub beams: Option<u32>,
    /// Side of the occupancy patch in the observation, in cells (odd; `None`: no patch).
    pub patch: Option<usize>,
    /// The reward's weights.
    pub reward: DriveReward,
    /// End the episode at the first contact with a wall, an obstacle or a mover.
    pub terminate_on_collision: bool,
    /// Simulated seconds before truncation (`None`: 3 x the A* path's length at top speed
    /// plus 10 s).
    pub time_limit: Option<f32>,
    /// Distance from the goal that counts as arrival, m (`None`: half the smaller cell side).
    pub goal_radius: Option<f32>,
    /// Share of episodes that start and end at random free cells joined by a path (with a
    /// random heading) instead of the world's own start and goal.
    pub random_endpoints: f32,
}

impl Default for DriveGymConfig {
    fn default() -> Self {
        Self {
            action: ActionMode::Twist,
            control_hz: 10.0,
            beams: None,
            patch: None,
            reward: DriveReward::default(),
            terminate_on_collision: true,
            time_limit: None,
            goal_radius: None,
            random_endpoints: 0.0,
        }
    }
}

/// What a drive step or reset reports beside the observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveInfo {
    /// The rover's pose and speeds.
    pub state: RoverState,
    /// Distance from the rover's centre to the goal, m.
    pub distance: f32,
    /// Simulated time of the episode, s.
    pub time: f32,
    /// The goal was reached.
    pub is_success: bool,
    /// Contacts with walls or static obstacles this step.
    pub collisions: u32,
    /// Contacts with movers this step.
    pub mover_collisions: u32,
    /// Index of this episode's world in the set.
    pub world: usize,
    /// The goal, m.
    pub goal: (f32, f32),
}

/// The state of one control step in progress.
#[derive(Clone, Copy, Debug, Default)]
struct StepInProgress {
    command: WheelCommand,
    rounds_left: usize,
    collisions: u32,
    mover_collisions: u32,
    reached: bool,
}

/// The rover of one of a set of worlds, driven by continuous commands.
pub struct DriveGym {
    worlds: Arc<Vec<GymWorld>>,
    config: DriveGymConfig,
    physics_config: PhysicsConfig,
    substeps: usize,
    current: usize,
    world: World,
    physics: Physics,
    lidar: Lidar,
    rng: ChaCha8Rng,
    goal: (f32, f32),
    goal_radius: f32,
    time_limit: f32,
    distance: f32,
    step: StepInProgress,
    /// The scan of the last observation.
    scan: Option<Scan>,
    /// A grid environment of the current world, to draw random endpoints on.
    endpoints: Option<GridEnv>,
    dim: usize,
}

impl DriveGym {
    /// An environment over `worlds` (at least one); the error names the option out of range.
    pub fn new(worlds: Arc<Vec<GymWorld>>, config: DriveGymConfig) -> Result<DriveGym, GymError> {
        check_config(&worlds, &config)?;
        let physics_config = PhysicsConfig::default();
        let world = worlds[0].world.clone();
        let beams = config.beams.unwrap_or(world.rover.lidar.beams) as usize;
        let patch = config.patch.unwrap_or(0);
        let substeps = ((1.0 / (physics_config.dt * config.control_hz)).round() as usize).max(1);
        let mut gym = DriveGym {
            dim: beams + 4 + patch * patch,
            physics: Physics::new(&world, &physics_config, 0),
            lidar: Lidar::new(world.rover.lidar, 0),
            rng: ChaCha8Rng::seed_from_u64(0),
            goal: world.goal,
            goal_radius: 0.0,
            time_limit: 0.0,
            distance: 0.0,
            step: StepInProgress::default(),
            scan: None,
            endpoints: None,
            current: 0,
            world,
            substeps,
            physics_config,
            worlds,
            config,
        };
        gym.start_episode(0, None);
        Ok(gym)
    }

    /// The options.
    pub fn config(&self) -> &DriveGymConfig {
        &self.config
    }

    /// The world of the current episode, with this episode's start and goal.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The entry of the current episode's world in the set (its name and grid task).
    pub fn entry(&self) -> &GymWorld {
        &self.worlds[self.current]
    }

    /// The physics world.
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The lidar scan of the last observation.
    pub fn last_scan(&self) -> Option<&Scan> {
        self.scan.as_ref()
    }

    /// Lidar beams per scan: the observation's first entries.
    pub fn beams(&self) -> usize {
        self.world.rover.lidar.beams as usize
    }

    /// The goal of the current episode, m.
    pub fn goal(&self) -> (f32, f32) {
        self.goal
    }

    /// Simulated seconds per control step.
    pub fn control_period(&self) -> f32 {
        self.substeps as f32 * self.physics_config.dt
    }

    /// Simulated seconds before truncation this episode.
    pub fn time_limit(&self) -> f32 {
        self.time_limit
    }

    /// Builds the physics of world `index` with the episode's endpoints and seeds.
    fn start_episode(&mut self, index: usize, seed: Option<u64>) {
        let entry = &self.worlds[index];
        self.current = index;
        let mut world = entry.world.clone();
        let p = self.config.random_endpoints;
        if p > 0.0 && self.rng.random::<f32>() < p {
            let env = self
                .endpoints
                .take()
                .filter(|env| env.grid() == &entry.task.grid)
                .unwrap_or_else(|| GridEnv::for_task(&entry.task, RewardPreset::Steps));
            let mut env = env;
            if let Some((start, goal)) = random_endpoints(&mut env, &mut self.rng) {
                let grid = &entry.task.grid;
                world.start = grid.cell_center(start);
                world.goal = grid.cell_center(goal);
                world.start_heading = self
                    .rng
                    .random_range(-std::f32::consts::PI..std::f32::consts::PI);
            }
            self.endpoints = Some(env);
        }
        let physics_seed = seed.unwrap_or_else(|| self.rng.random());
        let lidar_seed = seed.unwrap_or_else(|| self.rng.random());
        if let Some(beams) = self.config.beams {
            world.rover.lidar.beams = beams;
        }
        self.physics = Physics::new(&world, &self.physics_config, physics_seed);
        self.lidar = Lidar::new(world.rover.lidar, lidar_seed);
        self.goal = world.goal;
        let (cw, ch) = entry.task.grid.cell_size();
        self.goal_radius = self.config.goal_radius.unwrap_or(0.5 * cw.min(ch));
        let path_metres = path_length(&entry.task.grid, &shortest_between(&world, entry));
        self.time_limit = self
            .config
            .time_limit
            .unwrap_or(3.0 * path_metres / world.rover.max_wheel_speed + 10.0);
        self.world = world;
        self.distance = self.distance_now();
        self.step = StepInProgress::default();
    }

    fn distance_now(&self) -> f32 {
        let s = self.physics.rover_state();
        (s.x - self.goal.0).hypot(s.y - self.goal.1)
    }

    fn observe(&mut self, obs: &mut [f32]) {
        let scan = self.lidar.scan(&self.physics);
        let range = self.lidar.spec().range;
        let beams = scan.beams.len();
        for (o, beam) in obs.iter_mut().zip(&scan.beams) {
            *o = (beam.range / range).clamp(0.0, 1.0);
        }
        self.scan = Some(scan);
        let s = self.physics.rover_state();
        let spec = self.world.rover;
        let (w, h) = self.world.size;
        let bearing = (self.goal.1 - s.y).atan2(self.goal.0 - s.x) - s.heading;
        let bearing = (bearing + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
            - std::f32::consts::PI;
        let top_yaw = 2.0 * spec.max_wheel_speed / spec.wheel_base;
        obs[beams] = (self.distance / w.hypot(h)).clamp(0.0, 1.0);
        obs[beams + 1] = bearing / std::f32::consts::PI;
        obs[beams + 2] = (s.forward_speed / spec.max_wheel_speed).clamp(-1.0, 1.0);
        obs[beams + 3] = (s.yaw_rate / top_yaw).clamp(-1.0, 1.0);
        if let Some(k) = self.config.patch {
            let grid = &self.worlds[self.current].task.grid;
            let here = grid.cell_at(s.x, s.y);
            let half = (k / 2) as i32;
            let out = &mut obs[beams + 4..beams + 4 + k * k];
            for (i, o) in out.iter_mut().enumerate() {
                let (dc, dr) = ((i % k) as i32 - half, (i / k) as i32 - half);
                let (c, r) = (here.col as i32 + dc, here.row as i32 + dr);
                let blocked =
                    !grid.contains(c, r) || grid.is_blocked(Cell::new(c as u16, r as u16));
                *o = blocked as u8 as f32;
            }
        }
    }

    fn info(&self) -> DriveInfo {
        DriveInfo {
            state: self.physics.rover_state(),
            distance: self.distance,
            time: self.physics.time() as f32,
            is_success: self.step.reached,
            collisions: self.step.collisions,
            mover_collisions: self.step.mover_collisions,
            world: self.current,
            goal: self.goal,
        }
    }

    fn wheel_command(&self, action: &[f32]) -> WheelCommand {
        let spec = self.world.rover;
        let clean = |a: f32| {
            if a.is_finite() {
                a.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        };
        let (a, b) = (clean(action[0]), clean(action[1]));
        match self.config.action {
            ActionMode::Wheels => WheelCommand {
                left: a * spec.max_wheel_speed,
                right: b * spec.max_wheel_speed,
            },
            ActionMode::Twist => {
                let top_yaw = 2.0 * spec.max_wheel_speed / spec.wheel_base;
                let command = WheelCommand::from_twist(
                    a * spec.max_wheel_speed,
                    b * top_yaw,
                    spec.wheel_base,
                );
                // A full turn while driving at full speed asks a wheel for more than its top
                // speed: scale both down together so the turn's radius is kept.
                let over = command.left.abs().max(command.right.abs()) / spec.max_wheel_speed;
                if over > 1.0 {
                    WheelCommand {
                        left: command.left / over,
                        right: command.right / over,
                    }
                } else {
                    command
                }
            }
        }
    }

    fn collided(&self) -> bool {
        self.step.collisions + self.step.mover_collisions > 0
    }
}

/// The A* cell path of the episode's endpoints (the world's own, or random ones).
fn shortest_between(world: &World, entry: &GymWorld) -> Vec<Cell> {
    let grid = &entry.task.grid;
    let (start, goal) = (
        grid.cell_at(world.start.0, world.start.1),
        grid.cell_at(world.goal.0, world.goal.1),
    );
    if (start, goal) == (entry.task.start, entry.task.goal) {
        return entry.task.shortest.clone();
    }
    crate::grid::shortest_path(grid, start, goal).unwrap_or_default()
}

/// Metres along a cell path, centre to centre.
fn path_length(grid: &crate::grid::OccupancyGrid, path: &[Cell]) -> f32 {
    path.windows(2)
        .map(|p| {
            let (a, b) = (grid.cell_center(p[0]), grid.cell_center(p[1]));
            (a.0 - b.0).hypot(a.1 - b.1)
        })
        .sum()
}

fn check_config(worlds: &[GymWorld], config: &DriveGymConfig) -> Result<(), GymError> {
    let bad = |option, why: String| Err(GymError::Option { option, why });
    if worlds.is_empty() {
        return bad("world", "no world given".into());
    }
    if !(config.control_hz.is_finite() && (0.01..=60.0).contains(&config.control_hz)) {
        return bad(
            "control_hz",
            format!("must be between 0.01 and 60, got {}", config.control_hz),
        );
    }
    if let Some(beams) = config.beams
        && !(1..=4096).contains(&beams)
    {
        return bad("beams", format!("must be between 1 and 4096, got {beams}"));
    }
    if let Some(k) = config.patch
        && (k % 2 == 0 || k > 63)
    {
        return bad("patch", format!("must be odd and at most 63, got {k}"));
    }
    if let Some(t) = config.time_limit
        && !(t.is_finite() && t > 0.0 && t <= 1e6)
    {
        return bad(
            "time_limit",
            format!("must be positive and at most 1e6 s, got {t}"),
        );
    }
    if let Some(r) = config.goal_radius
        && !(r.is_finite() && r > 0.0)
    {
        return bad("goal_radius", format!("must be positive, got {r}"));
    }
    if !(0.0..=1.0).contains(&config.random_endpoints) {
        return bad(
            "random_endpoints",
            format!("must be in [0, 1], got {}", config.random_endpoints),
        );
    }
    let r = config.reward;
    for (name, w) in [
        ("progress", r.progress),
        ("time", r.time),
        ("collision", r.collision),
        ("mover", r.mover),
        ("goal", r.goal),
    ] {
        if !w.is_finite() {
            return bad("reward", format!("{name} must be a finite number, got {w}"));
        }
    }
    Ok(())
}

impl GymEnv for DriveGym {
    type Info = DriveInfo;

    fn obs_dim(&self) -> usize {
        self.dim
    }

    fn action_dim(&self) -> usize {
        2
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> DriveInfo {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        let index = match self.worlds.len() {
            1 => 0,
            n => self.rng.random_range(0..n),
        };
        self.start_episode(index, seed);
        self.observe(obs);
        self.info()
    }

    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Transition<DriveInfo> {
        self.begin(action);
        while self.substep() {}
        self.finish(action, obs)
    }

    fn substeps(&self) -> usize {
        self.substeps
    }

    fn begin(&mut self, action: &[f32]) {
        self.step = StepInProgress {
            command: self.wheel_command(action),
            rounds_left: self.substeps,
            ..StepInProgress::default()
        };
    }

    fn substep(&mut self) -> bool {
        if self.step.rounds_left == 0 {
            return false;
        }
        self.step.rounds_left -= 1;
        for contact in self.physics.step(self.step.command) {
            match contact.mover {
                Some(_) => self.step.mover_collisions += 1,
                None => self.step.collisions += 1,
            }
        }
        self.step.reached = self.distance_now() <= self.goal_radius;
        let over = self.step.reached
            || (self.config.terminate_on_collision && self.collided())
            || self.physics.time() as f32 >= self.time_limit;
        if over {
            self.step.rounds_left = 0;
        }
        self.step.rounds_left > 0
    }

    fn finish(&mut self, _action: &[f32], obs: &mut [f32]) -> Transition<DriveInfo> {
        // Rounds a batch did not run (it stops calling once `substep` says the step is over).
        while self.substep() {}
        let before = self.distance;
        self.distance = self.distance_now();
        let r = self.config.reward;
        let seconds = self.control_period();
        let reward = r.progress * (before - self.distance)
            + r.time * seconds
            + r.collision * self.step.collisions as f32
            + r.mover * self.step.mover_collisions as f32
            + if self.step.reached { r.goal } else { 0.0 };
        let terminated =
            self.step.reached || (self.config.terminate_on_collision && self.collided());
        let truncated = !terminated && self.physics.time() as f32 >= self.time_limit;
        self.observe(obs);
        Transition {
            reward,
            terminated,
            truncated,
            info: self.info(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gym::resolve_worlds;

    fn gym(name: &str, config: DriveGymConfig) -> DriveGym {
        DriveGym::new(resolve_worlds(name).unwrap(), config).unwrap()
    }

    /// A 10 x 10 m field with nothing in it.
    fn open_field() -> DriveGym {
        let path = std::env::temp_dir().join(format!("rover-sim-open-{}.ron", std::process::id()));
        let text = r#"World(name: "open", size: (10.0, 10.0), grid: (cols: 10, rows: 10),
            start: (1.5, 1.5), goal: (8.5, 8.5), obstacles: [])"#;
        std::fs::write(&path, text).unwrap();
        let worlds = resolve_worlds(path.to_str().unwrap()).unwrap();
        std::fs::remove_file(&path).unwrap();
        DriveGym::new(worlds, DriveGymConfig::default()).unwrap()
    }

    #[test]
    fn driving_straight_at_the_goal_of_an_open_world_reaches_it() {
        let mut g = open_field();
        let mut obs = vec![0.0; g.obs_dim()];
        let info = g.reset(Some(1), &mut obs);
        assert!(obs.iter().all(|o| (-1.0..=1.0).contains(o)));
        let mut total = 0.0;
        let mut last = info;
        for _ in 0..2000 {
            let bearing = obs[g.obs_dim() - 3];
            let t = g.step(&[0.5, (3.0 * bearing).clamp(-1.0, 1.0)], &mut obs);
            total += t.reward;
            last = t.info;
            if t.terminated || t.truncated {
                break;
            }
        }
        assert!(last.is_success, "{last:?}");
        assert!(total > 0.0);
    }

    #[test]
    fn a_seed_repeats_the_episode() {
        let run = |seed| {
            let config = DriveGymConfig {
                random_endpoints: 1.0,
                ..DriveGymConfig::default()
            };
            let mut g = gym("crossing.ron", config);
            let mut obs = vec![0.0; g.obs_dim()];
            g.reset(Some(seed), &mut obs);
            let mut trace = Vec::new();
            for i in 0..20 {
                let t = g.step(&[0.8, if i % 2 == 0 { 0.3 } else { -0.3 }], &mut obs);
                trace.push((t.reward, t.info.state.x, obs.clone()));
            }
            trace
        };
        assert_eq!(run(4), run(4));
        assert_ne!(run(4), run(5));
    }

    #[test]
    fn bad_options_name_themselves() {
        let worlds = resolve_worlds("tiny.ron").unwrap();
        let config = DriveGymConfig {
            control_hz: 0.0,
            ..DriveGymConfig::default()
        };
        let err = DriveGym::new(worlds, config).err().unwrap();
        assert!(err.to_string().starts_with("control_hz: "), "{err}");
    }
}
