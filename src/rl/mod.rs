//! The deep-RL planners: one learner with composable parts (target rule, replay, n-step,
//! loss, action mask), the eight presets over it, the Q-network, the replay memories,
//! convergence metrics, whole training runs (on one world or a set of them), Q-maps, saved
//! policies, planners judged among a world's movers on the grid, and the whole-map planner's
//! value-propagation network (`vprop`).
pub use among_movers::{
    ASTAR_BLIND, ASTAR_REPLAN, MoverRun, astar_blind_among_movers, astar_replanning_among_movers,
    policy_among_movers, summarise,
};
pub use config::{
    ActionMask, ConfigError, LIMITS, LearnerConfig, Limits, LossKind, ReplayKind, TargetRule,
    TerrainGiven,
};
pub use learner::{EpisodeRecord, Learner, TrainOutcome};
pub use metrics::{average_after, reward_convergence, step_convergence};
pub use policy::{GreedyPath, Policy};
pub use presets::Algo;
pub use qmap::QMap;
pub use rollout::{SUCCESS_FACTOR, rollout_cap};
pub use set_draw::SetDraw;
pub use train::{Convergence, Trained, train, train_until};
pub use world_set::{SetSummary, TaskScore, greedy_rollout, score, train_on_set};

mod among_movers;
mod config;
mod frozen;
mod learner;
mod metrics;
pub mod net;
mod policy;
mod presets;
mod qmap;
pub mod replay;
mod rollout;
mod set_draw;
pub mod sum_tree;
mod train;
pub mod vprop;
mod world_set;
