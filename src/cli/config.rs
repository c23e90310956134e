//! From what the user typed to validated configs, checked before anything is written: the
//! learner settings (`--set`, `--episodes`, `--reward`), the world and its task, a saved
//! policy that must fit the world, the main job's config and where its log goes, and the
//! `drive` command's config.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};

use super::args::{DriveArgs, DrivePlanner, LearnerArgs, RunArgs};
use crate::env::Encoding;
use crate::eval::LearnerFlags;
use crate::grid::Task;
use crate::plan::DriveSettings;
use crate::rl::{Algo, LearnerConfig, Policy};
use crate::sim::NavigatorConfig;
use crate::viz::LogTarget;
use crate::world::World;

impl LearnerArgs {
    /// The validated config of a planner with these flags applied.
    pub fn config(&self, algo: Algo) -> Result<LearnerConfig> {
        self.config_from(algo.config())
    }

    /// [`LearnerArgs::config`] fitted to `task` ([`LearnerConfig::for_task`], and on terrain
    /// [`LearnerConfig::for_terrain`] for what these flags leave open).
    pub fn config_for(&self, algo: Algo, task: &Task) -> Result<LearnerConfig> {
        let config = self.config(algo)?;
        if config.encoding == Encoding::WholeMap {
            bail!(
                "the whole-map encoding trains on a set of worlds (`rover-sim train --world gen:KIND:FIRST..LAST` or a list of worlds); on one world use its policy with --policy FILE or --pretrained"
            );
        }
        Ok(config
            .for_task(task)
            .for_terrain(task, self.flags().terrain_given()))
    }

    /// The validated config of a planner trained on a set of worlds
    /// ([`LearnerConfig::for_world_set`]), with these flags applied.
    pub fn set_config(&self, algo: Algo) -> Result<LearnerConfig> {
        // Settings of one world's episodes that a world set's draw replaces: accepted, they
        // would be recorded in set.json and the policy without having been used.
        for key in ["max_episode_steps", "exploring_starts", "grid_movers"] {
            if self.given(key) {
                bail!(
                    "--set {key}: world-set training does not use it (each episode draws its world and endpoints and is cut at {} x its A* moves; see --random-endpoints)",
                    crate::rl::SUCCESS_FACTOR
                );
            }
        }
        let config = self.config_from(algo.config().for_world_set())?;
        if !config.encoding.size_independent() {
            bail!(
                "a world set needs a size-independent encoding (egocentric, egocentric-guided or whole-map), not {:?}",
                config.encoding
            );
        }
        if config.episodes == 0 {
            bail!("--episodes 0 sizes the budget from one world; a world set needs a number");
        }
        if config.gamma == 0.0 {
            bail!("gamma 0 takes the discount from one world's path; a world set needs a number");
        }
        Ok(config)
    }

    /// Whether `--set` gives `key`.
    fn given(&self, key: &str) -> bool {
        self.flags().given(key)
    }

    fn config_from(&self, base: LearnerConfig) -> Result<LearnerConfig> {
        let mut settings = serde_json::to_value(&base)?;
        // Written only when on (so reports without movers keep their keys), settable always.
        if let Some(object) = settings.as_object_mut() {
            object.insert("grid_movers".into(), base.grid_movers.into());
        }
        let mut config: LearnerConfig =
            apply_overrides(settings, &self.overrides, "--set", "hyperparameter")?;
        // The reward and starts follow the input, unless given.
        let given = |key: &str| self.given(key);
        if config.encoding == Encoding::WholeMap {
            config = config.for_whole_map(given);
        }
        let fitted = config.for_encoding();
        if !given("reward") {
            config.reward = fitted.reward;
        }
        if !given("exploring_starts") {
            config.exploring_starts = fitted.exploring_starts;
        }
        if let Some(episodes) = self.episodes {
            config.episodes = episodes;
        }
        if let Some(reward) = self.reward {
            config.reward = reward;
        }
        config.validate()?;
        Ok(config)
    }

    /// The flags as `results.json` records them.
    pub fn flags(&self) -> LearnerFlags {
        LearnerFlags {
            episodes: self.episodes,
            reward: self.reward.map(|r| r.name().to_string()),
            set: self.overrides.clone(),
        }
    }
}

/// `value` (a settings object) with every `KEY=JSON` of `items` put in, for the flag `flag`
/// whose keys are called `what` in errors: each key must exist; a value that is not JSON is
/// taken as a string, and as `{"kind": NAME}` where the setting is a tagged choice.
pub fn with_overrides(
    mut value: serde_json::Value,
    items: &[String],
    flag: &str,
    what: &str,
) -> Result<serde_json::Value> {
    for item in items {
        let (key, raw) = item
            .split_once('=')
            .with_context(|| format!("{flag} {item}: expected KEY=JSON"))?;
        let object = value.as_object_mut().context("settings are an object")?;
        if !object.contains_key(key) {
            let keys: Vec<&String> = object.keys().collect();
            bail!("{flag} {item}: unknown {what} `{key}` (known: {keys:?})");
        }
        let parsed = serde_json::from_str(raw)
            .unwrap_or_else(|_| serde_json::Value::String(raw.to_string()));
        // A bare name for a setting that is a tagged choice (`encoding`, `replay`, `loss`)
        // stands for that choice with its defaults: `encoding=whole-map`.
        let parsed = match (parsed, object.get(key)) {
            (serde_json::Value::String(name), Some(serde_json::Value::Object(old)))
                if old.contains_key("kind") =>
            {
                serde_json::json!({ "kind": name })
            }
            (parsed, _) => parsed,
        };
        // Settings are 32-bit floats: a number beyond their range would arrive as inf or 0.
        if let Some(x) = parsed.as_f64()
            && x != 0.0
            && !(f64::from(f32::MIN_POSITIVE)..=f64::from(f32::MAX)).contains(&x.abs())
        {
            bail!("{flag} {item}: {raw} is outside the range of a 32-bit number");
        }
        object.insert(key.to_string(), parsed);
    }
    Ok(value)
}

/// The settings `defaults` with every `KEY=JSON` of `items` applied (see [`with_overrides`]),
/// as a `T`; a value of the wrong type is an error that names its key.
pub fn apply_overrides<T: serde::de::DeserializeOwned>(
    defaults: serde_json::Value,
    items: &[String],
    flag: &str,
    what: &str,
) -> Result<T> {
    let value = with_overrides(defaults.clone(), items, flag, what)?;
    serde_json::from_value(value).map_err(|e| {
        // The key whose value alone does not fit.
        let bad = items.iter().find(|item| {
            with_overrides(defaults.clone(), std::slice::from_ref(item), flag, what)
                .is_ok_and(|v| serde_json::from_value::<T>(v).is_err())
        });
        match bad {
            Some(item) => anyhow!("{flag} {item}: invalid value: {e}"),
            None => anyhow!("{flag}: invalid value: {e}"),
        }
    })
}

/// The closed loop's settings with every `--nav KEY=JSON` applied.
pub fn navigator_config(overrides: &[String]) -> Result<NavigatorConfig> {
    let defaults = serde_json::to_value(NavigatorConfig::default())?;
    let config: NavigatorConfig = apply_overrides(defaults, overrides, "--nav", "setting")?;
    config.validate().map_err(|why| anyhow!("--nav: {why}"))?;
    Ok(config)
}

/// The world named `name` and its task, with the world's warnings (fast movers) on stderr.
pub fn resolve_world(name: &str) -> Result<(World, Task)> {
    let (world, task) = crate::generate::resolve(name)?;
    for warning in world.warnings() {
        eprintln!("rover-sim: warning: {name}: {warning}");
    }
    Ok((world, task))
}

/// A saved policy that fits `task`'s grid.
pub fn load_policy(path: &Path, task: &Task) -> Result<Policy> {
    let (policy, trained_grid) = Policy::load(path)?;
    policy
        .check_fits(task, trained_grid)
        .with_context(|| format!("--policy {}", path.display()))?;
    Ok(policy)
}

/// Where the driven path comes from.
#[derive(Clone, Debug)]
pub enum PlannerSource {
    /// Train these planners one after another; the first one's path is driven.
    Train(Vec<LearnerConfig>),
    /// A saved policy.
    Policy(Box<Policy>),
}

/// The validated `drive` command: the world, the policy whose path is driven (A*'s when
/// `None`), the drive's settings and where its log goes.
#[derive(Clone, Debug)]
pub struct DriveJob {
    /// The world.
    pub world: World,
    /// Its grid task.
    pub task: Task,
    /// The policy to drive, if not A*.
    pub policy: Option<Policy>,
    /// Drive the fewest-moves A* path (`--planner astar-moves`), not the fastest.
    pub fewest_moves: bool,
    /// Smoothing, closed loop, seed and the navigator's settings.
    pub settings: DriveSettings,
    /// The .rrd file to save, if any.
    pub save: Option<PathBuf>,
}

impl DriveJob {
    /// Checks `drive`'s flags together: `--save` is a file, `--planner` and `--policy` agree,
    /// `--nav` has movers to repair around and its settings are valid.
    pub fn from_args(args: &DriveArgs) -> Result<DriveJob> {
        let (world, task) = resolve_world(&args.world)?;
        if let Some(path) = &args.save
            && path.is_dir()
        {
            bail!("--save {}: is a folder, expected FILE.rrd", path.display());
        }
        let policy = match (args.planner, &args.policy) {
            (None | Some(DrivePlanner::Policy), Some(path)) => Some(load_policy(path, &task)?),
            (Some(DrivePlanner::Policy), None) => bail!("--planner policy needs --policy FILE"),
            (Some(DrivePlanner::Astar | DrivePlanner::AstarMoves), Some(_)) => {
                bail!("--policy FILE drives a policy's path; it cannot go with an A* --planner")
            }
            (None | Some(DrivePlanner::Astar | DrivePlanner::AstarMoves), None) => None,
        };
        if !args.nav.is_empty() && world.movers.is_empty() {
            bail!(
                "--nav: {} has no movers, so the drive has nothing to repair around",
                world.name
            );
        }
        let settings = DriveSettings {
            smooth: args.smooth,
            replan: args.replan,
            seed: args.seed,
            navigator: navigator_config(&args.nav)?,
            policy_pilot: args.closed_loop,
        };
        Ok(DriveJob {
            world,
            task,
            policy,
            fewest_moves: args.planner == Some(DrivePlanner::AstarMoves),
            settings,
            save: args.save.clone(),
        })
    }
}

/// The validated main job: everything `run` needs, checked before anything is written.
#[derive(Clone, Debug)]
pub struct MainJob {
    /// The world.
    pub world: World,
    /// Its grid task.
    pub task: Task,
    /// Seed of every random source.
    pub seed: u64,
    /// Planners to train, or the policy to use.
    pub planners: PlannerSource,
    /// Episodes between Q-map snapshots.
    pub q_map_every: usize,
    /// Smooth the waypoints any-angle before driving.
    pub smooth: bool,
    /// Drive closed-loop.
    pub replan: bool,
    /// Let the policy decide at every cell the rover reaches.
    pub closed_loop: bool,
    /// Where the Rerun log goes.
    pub log: LogTarget,
    /// Where to write each trained planner's run folder, if anywhere.
    pub out: Option<PathBuf>,
}

impl MainJob {
    /// Turns the typed flags into a checked config: the world loads, the policy loads and fits
    /// the world's grid, the learner settings are valid and the log target is decided.
    pub fn from_args(args: &RunArgs) -> Result<MainJob> {
        let (world, task) = resolve_world(&args.world)?;
        let policy_file = match (&args.policy, args.pretrained) {
            (Some(path), _) => Some(path.clone()),
            (None, true) => Some(pretrained_policy(&world, &task)?),
            (None, false) => None,
        };
        let planners = match policy_file {
            Some(path) => {
                let policy = load_policy(&path, &task)?;
                PlannerSource::Policy(Box::new(policy))
            }
            None => {
                let mut configs = Vec::new();
                for algo in &args.algo {
                    if configs
                        .iter()
                        .any(|c: &LearnerConfig| c.algo == algo.name())
                    {
                        bail!("--algo lists {} twice", algo.name());
                    }
                    configs.push(args.learner.config_for(*algo, &task)?);
                }
                PlannerSource::Train(configs)
            }
        };
        let episodes = match &planners {
            PlannerSource::Train(configs) => configs.iter().map(|c| c.episodes).max().unwrap_or(1),
            PlannerSource::Policy(_) => 1,
        };
        let q_map_every = match args.q_map_every {
            Some(0) => bail!("--q-map-every must be at least 1"),
            Some(k) => k,
            None => (episodes / 20).max(1),
        };
        let log = if args.spawn {
            LogTarget::Spawn
        } else if let Some(url) = &args.connect {
            LogTarget::Connect(url.clone())
        } else if let Some(path) = &args.save {
            LogTarget::Save(path.clone())
        } else if args.no_log {
            LogTarget::Off
        } else if viewer_on_path() {
            LogTarget::Spawn
        } else {
            let path = PathBuf::from("runs").join(format!("{}.rrd", world.name));
            eprintln!(
                "rover-sim: no `rerun` viewer on PATH; saving the log to {} (open it with `rerun {}`)",
                path.display(),
                path.display()
            );
            LogTarget::Save(path)
        };
        if let LogTarget::Save(path) = &log
            && path.is_dir()
        {
            bail!("--save {}: is a folder, expected FILE.rrd", path.display());
        }
        Ok(MainJob {
            replan: args.replan
                || (!world.movers.is_empty() && !args.no_replan && !args.closed_loop),
            closed_loop: args.closed_loop,
            world,
            task,
            seed: args.seed,
            planners,
            q_map_every,
            smooth: args.smooth,
            log,
            out: args.out.clone(),
        })
    }
}

/// Whether an executable named `rerun` is on PATH (what `--spawn` would start).
fn viewer_on_path() -> bool {
    let Some(path) = std::env::var_os("PATH") else {
        return false;
    };
    std::env::split_paths(&path).any(|dir| {
        let candidate = dir.join("rerun");
        std::fs::metadata(&candidate).is_ok_and(|m| {
            use std::os::unix::fs::PermissionsExt;
            m.is_file() && m.permissions().mode() & 0o111 != 0
        })
    })
}

/// The file name of the shipped generalist policy (scripts/train-generalist.sh).
pub const GENERALIST: &str = "generalist.safetensors";
/// The file name of the shipped whole-map planner (scripts/train-whole-map.sh).
pub const WHOLE_MAP: &str = "whole-map.safetensors";

/// The shipped policy of a bundled world: `assets/policies/<world>.safetensors`, looked up
/// from the current folder, then from the source tree the binary was built from; for any
/// other world, the shipped whole-map planner (`whole-map.safetensors`) where its grid fits
/// it (at most 64 x 64 cells; it beats the egocentric generalist on every held-out set,
/// docs/whole-map.md), else the shipped generalist (`generalist.safetensors`), each trained
/// on generated worlds and said on stderr. A world is the bundled one only when its task (grid, blocked
/// cells, start, goal) has the bundled world's digest: another map saved under a bundled
/// name gets the generalist, not a policy trained for a different map.
pub fn pretrained_policy(world: &World, task: &Task) -> Result<PathBuf> {
    let shipped = |file: &str| {
        [
            PathBuf::from("."),
            PathBuf::from(env!("CARGO_MANIFEST_DIR")),
        ]
        .iter()
        .map(|root| root.join("assets/policies").join(file))
        .find(|path| path.is_file())
    };
    let file = format!("{}.ron", world.name);
    let is_bundled = crate::world::bundled(&world.name)
        .and_then(|text| World::from_ron(text, Path::new(&file)).ok())
        .and_then(|bundled| Task::new(&bundled).ok())
        .is_some_and(|bundled| bundled.digest() == task.digest());
    if let Some(path) = shipped(&format!("{}.safetensors", world.name)).filter(|_| is_bundled) {
        return Ok(path);
    }
    if crate::world::bundled(&world.name).is_some() && !is_bundled {
        eprintln!(
            "rover-sim: warning: this `{}` is not the bundled world of that name (another map), so its shipped policy does not fit it",
            world.name
        );
    }
    let fits = crate::rl::vprop::check_size(&task.grid).is_ok();
    if let Some(path) = shipped(WHOLE_MAP).filter(|_| fits) {
        eprintln!(
            "rover-sim: no shipped policy of its own for world `{}`: planning with the whole-map planner ({}, trained on generated worlds)",
            world.name,
            path.display()
        );
        return Ok(path);
    }
    if let Some(path) = shipped(GENERALIST) {
        eprintln!(
            "rover-sim: no shipped policy of its own for world `{}`: planning with the generalist ({}, trained on generated worlds)",
            world.name,
            path.display()
        );
        return Ok(path);
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/policies");
    let mut have: Vec<String> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter_map(|n| n.strip_suffix(".safetensors").map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    have.sort();
    bail!(
        "--pretrained: no shipped policy for world `{}` (have: {}); train one with `rover-sim train`",
        world.name,
        if have.is_empty() {
            "none".to_string()
        } else {
            have.join(", ")
        }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::RewardPreset;

    fn args(reward: Option<RewardPreset>, overrides: &[&str]) -> LearnerArgs {
        LearnerArgs {
            episodes: None,
            reward,
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn the_reward_and_starts_follow_the_input_unless_given() {
        let fit = |a: LearnerArgs| {
            let c = a.config(Algo::Iddqn).unwrap();
            (c.reward, c.exploring_starts)
        };
        let ego = r#"encoding={"kind":"egocentric","k":9,"movers":true}"#;
        assert_eq!(fit(args(None, &[])), (RewardPreset::Steps, 1.0));
        assert_eq!(fit(args(None, &[ego])), (RewardPreset::Shortest, 0.0));
        assert_eq!(
            fit(args(
                Some(RewardPreset::Steps),
                &[ego, "exploring_starts=0.5"]
            )),
            (RewardPreset::Steps, 0.5)
        );
        assert_eq!(
            fit(args(None, &[ego, "reward=\"paper\""])),
            (RewardPreset::Paper, 0.0)
        );
        let patch = r#"encoding={"kind":"local-patch","k":5}"#;
        assert_eq!(fit(args(None, &[patch])).0, RewardPreset::Shortest);
    }
}
