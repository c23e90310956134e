//! Environments for learners outside this crate (the Python package binds them): the grid
//! task with its options ([`GridGym`]), the rover in rapier2d under continuous control
//! ([`DriveGym`]), and [`Batch`], which steps many of either at once with rayon and
//! resets them itself. Each environment writes its observation into a caller's slice, so a
//! batch fills one contiguous array with no allocation per environment.
//!
//! Seeding follows Gymnasium: `reset(Some(seed))` restarts the environment's random stream
//! (the world drawn from a set, random endpoints, the movers, the lidar noise) and
//! `reset(None)` continues it.

pub use batch::{Autoreset, Batch, BatchStep};
pub use drive::{ActionMode, DriveGym, DriveGymConfig, DriveInfo, DriveReward};
pub use grid::{GridGym, GridGymConfig, GridInfo};
pub use worlds::{GymWorld, resolve_worlds};

mod batch;
mod drive;
mod grid;
mod worlds;

/// One environment of a [`Batch`].
pub trait GymEnv: Send {
    /// What the environment reports beside the observation.
    type Info: Clone + Send;

    /// Length of the observation vector.
    fn obs_dim(&self) -> usize;

    /// Length of the action vector (1 for a discrete action).
    fn action_dim(&self) -> usize;

    /// Starts an episode, writing its first observation into `obs`.
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Self::Info;

    /// Applies `action`, writing the next observation into `obs`.
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Transition<Self::Info>;

    /// How many sub-steps one `step` takes (physics steps per control step; 1 for the grid).
    /// A batch may run them one round at a time through [`GymEnv::substep`], so that a long
    /// step can be interrupted between rounds.
    fn substeps(&self) -> usize {
        1
    }

    /// Starts a step of `action` made of [`GymEnv::substeps`] rounds of
    /// [`GymEnv::substep`], ended by [`GymEnv::finish`]. The default runs the whole step in
    /// `finish`.
    fn begin(&mut self, _action: &[f32]) {}

    /// One round of the step begun by [`GymEnv::begin`]; returns false once the step is
    /// over (the rest of the rounds do nothing).
    fn substep(&mut self) -> bool {
        false
    }

    /// Ends the step begun by [`GymEnv::begin`].
    fn finish(&mut self, action: &[f32], obs: &mut [f32]) -> Transition<Self::Info> {
        self.step(action, obs)
    }
}

/// What one step returned.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition<I> {
    /// The reward of the step.
    pub reward: f32,
    /// The episode reached a terminal state (the goal, or a collision where that ends it).
    pub terminated: bool,
    /// The episode was cut off (a step or time limit) in a non-terminal state.
    pub truncated: bool,
    /// What happened.
    pub info: I,
}
