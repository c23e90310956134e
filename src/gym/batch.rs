//! [`Batch`]: many environments of one kind stepped together. One call steps them all in
//! parallel (rayon) and writes their observations, rewards and episode ends into the caller's
//! contiguous arrays; an environment whose episode ended is reset by the batch itself, in
//! Gymnasium's next-step mode (the step after the end resets it and ignores its action) or
//! same-step mode (it is reset at once; the final observation goes to a separate array).

use rayon::prelude::*;

use super::{GymEnv, Transition};
use crate::error::Interrupted;

/// When an environment whose episode ended is reset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Autoreset {
    /// On the next step, which returns the first observation, reward 0 and no episode end.
    NextStep,
    /// In the step that ended it, which returns the first observation of the next episode
    /// and writes the last one of the ended episode to the final-observation array.
    SameStep,
}

/// The arrays one [`Batch::step`] writes: `obs` holds `n x obs_dim` values, the others `n`.
pub struct BatchStep<'a> {
    /// The observations.
    pub obs: &'a mut [f32],
    /// The rewards.
    pub rewards: &'a mut [f32],
    /// Which episodes reached a terminal state.
    pub terminated: &'a mut [bool],
    /// Which episodes were cut off.
    pub truncated: &'a mut [bool],
    /// Same-step mode: the last observation of each episode that ended (others untouched).
    pub final_obs: Option<&'a mut [f32]>,
}

/// What one environment did in a batch step.
#[derive(Clone, Debug)]
pub struct EnvStep<I> {
    /// The info of the step, or of the reset when the batch reset the environment.
    pub info: I,
    /// Next-step mode: this step was the reset of an ended episode (its action was ignored).
    pub was_reset: bool,
    /// Same-step mode: the info of the step that ended the episode (before the reset).
    pub final_info: Option<I>,
}

/// Environments of one kind, stepped together.
pub struct Batch<E: GymEnv> {
    envs: Vec<E>,
    ended: Vec<bool>,
    mode: Autoreset,
}

impl<E: GymEnv> Batch<E> {
    /// A batch of `envs` (at least one, all with the same observation and action sizes).
    pub fn new(envs: Vec<E>, mode: Autoreset) -> Batch<E> {
        let ended = vec![false; envs.len()];
        Batch { envs, ended, mode }
    }

    /// When an ended episode is reset.
    pub fn mode(&self) -> Autoreset {
        self.mode
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The environments.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// Length of each observation.
    pub fn obs_dim(&self) -> usize {
        self.envs.first().map_or(0, GymEnv::obs_dim)
    }

    /// Length of each action.
    pub fn action_dim(&self) -> usize {
        self.envs.first().map_or(0, GymEnv::action_dim)
    }

    /// Pieces of work small enough to spread, large enough that rayon's overhead stays small.
    fn min_len(&self) -> usize {
        (self.envs.len() / (4 * rayon::current_num_threads())).max(1)
    }

    /// Resets every environment (environment i with `seed + i` when a seed is given),
    /// writing the first observations into `obs`.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Vec<E::Info> {
        let dim = self.obs_dim();
        let min_len = self.min_len();
        self.ended.fill(false);
        self.envs
            .par_iter_mut()
            .zip(obs.par_chunks_mut(dim))
            .enumerate()
            .with_min_len(min_len)
            .map(|(i, (env, o))| env.reset(seed.map(|s| s.wrapping_add(i as u64)), o))
            .collect()
    }

    /// Steps every environment with its action (`actions` holds `n x action_dim` values).
    /// Between the rounds of a long step (physics steps of one control step) `interrupted`
    /// is asked whether to stop; if it says so, the step is abandoned and the batch must be
    /// reset before it is stepped again.
    pub fn step(
        &mut self,
        actions: &[f32],
        out: BatchStep<'_>,
        interrupted: &mut dyn FnMut() -> bool,
    ) -> Result<Vec<EnvStep<E::Info>>, Interrupted> {
        let (dim, adim, min_len) = (self.obs_dim(), self.action_dim(), self.min_len());
        let mode = self.mode;
        let resetting: Vec<bool> = self
            .ended
            .iter()
            .map(|e| *e && mode == Autoreset::NextStep)
            .collect();
        let rounds = self.envs.iter().map(GymEnv::substeps).max().unwrap_or(1);
        if rounds > 1 {
            self.envs
                .par_iter_mut()
                .zip(actions.par_chunks(adim))
                .zip(&resetting)
                .with_min_len(min_len)
                .for_each(|((env, a), skip)| {
                    if !skip {
                        env.begin(a)
                    }
                });
            for _ in 0..rounds {
                let busy = self
                    .envs
                    .par_iter_mut()
                    .zip(&resetting)
                    .with_min_len(min_len)
                    .map(|(env, skip)| !skip && env.substep())
                    .filter(|b| *b)
                    .count();
                if interrupted() {
                    self.ended.fill(true);
                    return Err(Interrupted("interrupted during a batch step".into()));
                }
                if busy == 0 {
                    break;
                }
            }
        }
        let mut final_obs = out.final_obs;
        let rows = self
            .envs
            .par_iter_mut()
            .zip(actions.par_chunks(adim))
            .zip(out.obs.par_chunks_mut(dim))
            .zip(resetting.par_iter())
            .with_min_len(min_len);
        let results: Vec<(Transition<E::Info>, bool)> = rows
            .map(|(((env, a), o), reset)| {
                if *reset {
                    let info = env.reset(None, o);
                    let t = Transition {
                        reward: 0.0,
                        terminated: false,
                        truncated: false,
                        info,
                    };
                    (t, true)
                } else if rounds > 1 {
                    (env.finish(a, o), false)
                } else {
                    (env.step(a, o), false)
                }
            })
            .collect();
        let mut steps = Vec::with_capacity(results.len());
        for (i, (t, was_reset)) in results.into_iter().enumerate() {
            out.rewards[i] = t.reward;
            out.terminated[i] = t.terminated;
            out.truncated[i] = t.truncated;
            let ended = t.terminated || t.truncated;
            self.ended[i] = ended;
            let mut step = EnvStep {
                info: t.info,
                was_reset,
                final_info: None,
            };
            if ended && mode == Autoreset::SameStep {
                let o = &mut out.obs[i * dim..(i + 1) * dim];
                if let Some(f) = final_obs.as_deref_mut() {
                    f[i * dim..(i + 1) * dim].copy_from_slice(o);
                }
                step.final_info = Some(std::mem::replace(
                    &mut step.info,
                    self.envs[i].reset(None, o),
                ));
                self.ended[i] = false;
            }
            steps.push(step);
        }
        Ok(steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gym::{GridGym, GridGymConfig, resolve_worlds};

    fn grids(n: usize, mode: Autoreset) -> (Batch<GridGym>, Vec<GridGym>) {
        let worlds = resolve_worlds("tiny.ron").unwrap();
        let config = GridGymConfig {
            random_endpoints: 1.0,
            max_steps: Some(6),
            ..GridGymConfig::default()
        };
        let one = || GridGym::new(worlds.clone(), config).unwrap();
        (
            (Batch::new((0..n).map(|_| one()).collect(), mode)),
            (0..n).map(|_| one()).collect(),
        )
    }

    #[test]
    fn a_batch_equals_its_environments_stepped_alone_autoreset_included() {
        let n = 5;
        let (mut batch, mut singles) = grids(n, Autoreset::NextStep);
        let dim = batch.obs_dim();
        let mut obs = vec![0.0; n * dim];
        batch.reset(Some(10), &mut obs);
        let mut single_obs = vec![vec![0.0; dim]; n];
        let mut pending = vec![false; n];
        for (i, env) in singles.iter_mut().enumerate() {
            env.reset(Some(10 + i as u64), &mut single_obs[i]);
        }
        let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
        for t in 0..40 {
            let actions: Vec<f32> = (0..n).map(|i| ((t * 7 + i * 3) % 4) as f32).collect();
            let out = BatchStep {
                obs: &mut obs,
                rewards: &mut rewards,
                terminated: &mut term,
                truncated: &mut trunc,
                final_obs: None,
            };
            let steps = batch.step(&actions, out, &mut || false).unwrap();
            for i in 0..n {
                let (reward, ended, info) = if pending[i] {
                    let info = singles[i].reset(None, &mut single_obs[i]);
                    (0.0, false, info)
                } else {
                    let s = singles[i].step(&actions[i..i + 1], &mut single_obs[i]);
                    (s.reward, s.terminated || s.truncated, s.info)
                };
                pending[i] = ended;
                assert_eq!(rewards[i], reward);
                assert_eq!(term[i] || trunc[i], ended);
                assert_eq!(steps[i].info, info);
                assert_eq!(&obs[i * dim..(i + 1) * dim], &single_obs[i][..]);
            }
        }
    }

    #[test]
    fn same_step_mode_keeps_the_final_observation() {
        let n = 3;
        let (mut batch, _) = grids(n, Autoreset::SameStep);
        let dim = batch.obs_dim();
        let mut obs = vec![0.0; n * dim];
        let mut fin = vec![-1.0; n * dim];
        batch.reset(Some(1), &mut obs);
        let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
        let mut ended = 0;
        for _ in 0..12 {
            let out = BatchStep {
                obs: &mut obs,
                rewards: &mut rewards,
                terminated: &mut term,
                truncated: &mut trunc,
                final_obs: Some(&mut fin),
            };
            let steps = batch.step(&[0.0, 1.0, 2.0], out, &mut || false).unwrap();
            for (i, s) in steps.iter().enumerate() {
                if term[i] || trunc[i] {
                    ended += 1;
                    let final_info = s.final_info.unwrap();
                    assert_eq!(s.info.steps, 0);
                    assert!(final_info.steps > 0);
                    assert_eq!(fin[i * dim..(i + 1) * dim].iter().sum::<f32>(), 1.0);
                } else {
                    assert!(s.final_info.is_none());
                }
            }
        }
        assert!(
            ended >= n,
            "every episode of at most 6 steps ended at least once"
        );
    }

    /// Steps `batch` with every output row set to NaN first, and asserts that each reset and
    /// step wrote its whole row: the Python extension hands these rows to NumPy unzeroed.
    fn assert_rows_written<E: GymEnv + Send>(mut batch: Batch<E>, steps: usize) {
        let (n, dim, adim) = (batch.len(), batch.obs_dim(), batch.action_dim());
        let mut obs = vec![f32::NAN; n * dim];
        batch.reset(Some(4), &mut obs);
        assert!(
            obs.iter().all(|x| x.is_finite()),
            "a reset left a value unwritten"
        );
        let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
        for t in 0..steps {
            obs.fill(f32::NAN);
            let actions: Vec<f32> = (0..n * adim)
                .map(|i| if adim == 1 { ((t + i) % 4) as f32 } else { 0.7 })
                .collect();
            let out = BatchStep {
                obs: &mut obs,
                rewards: &mut rewards,
                terminated: &mut term,
                truncated: &mut trunc,
                final_obs: None,
            };
            batch.step(&actions, out, &mut || false).unwrap();
            assert!(
                obs.iter().all(|x| x.is_finite()),
                "step {t} left a value unwritten"
            );
        }
    }

    #[test]
    fn every_reset_and_step_writes_the_whole_observation() {
        use crate::env::Encoding;
        use crate::gym::{DriveGym, DriveGymConfig};
        let ego = |coarse, movers, counts| Encoding::Egocentric {
            terrain: false,
            k: 5,
            coarse,
            movers,
            counts,
        };
        let encodings = [
            Encoding::Coordinates,
            Encoding::OneHot,
            Encoding::OneHotNeighbours,
            Encoding::LocalPatch { k: 5 },
            Encoding::WholeGrid,
            ego(0, false, 0),
            ego(3, true, 4),
            Encoding::EgocentricGuided { k: 5 },
        ];
        let worlds = resolve_worlds("crossing.ron").unwrap();
        for encoding in encodings {
            let config = GridGymConfig {
                encoding,
                random_endpoints: 1.0,
                max_steps: Some(9),
                movers: true,
                ..GridGymConfig::default()
            };
            let envs = (0..3).map(|_| GridGym::new(worlds.clone(), config).unwrap());
            assert_rows_written(Batch::new(envs.collect(), Autoreset::NextStep), 30);
        }
        let config = DriveGymConfig {
            patch: Some(5),
            time_limit: Some(1.0),
            ..DriveGymConfig::default()
        };
        let envs = (0..2).map(|_| DriveGym::new(worlds.clone(), config).unwrap());
        assert_rows_written(Batch::new(envs.collect(), Autoreset::NextStep), 15);
    }
}
