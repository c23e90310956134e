//! Experience replay: the transition store and the three ways of drawing from it: uniform,
//! sum-tree prioritized (Module A) and ECMS-DDQN's two pools. Observations are stored sparse
//! (the network's input format), so a one-hot grid of 900 cells costs one pair per state.

use rand::Rng;

use super::config::ReplayKind;
use super::net::SparseBatch;
use super::sum_tree::SumTree;

/// A ring buffer of transitions. `discount` is the bootstrap factor already folded with the
/// terminal flag: gamma^k for a k-step transition, 0 past a terminal step.
///
/// Each slot is one record of `stride` 32-byte blocks: reward, discount, action and the two
/// states' lengths, then the state's and the next state's indices and values (`nnz` each).
/// A one-hot transition is one block, so a minibatch of 64 scattered slots loads 64 cache
/// lines instead of one per array (nine before: the copies were 9% of an IDDQN run's profile
/// on `complex`, and the lines they pulled in pushed the first layer's columns out of L2).
#[derive(Clone, Debug)]
pub struct ReplayStore {
    blocks: Vec<Block>,
    /// Blocks per slot.
    stride: usize,
    /// Non-zeros per state.
    nnz: usize,
    capacity: usize,
    len: usize,
    head: usize,
}

/// Eight words, aligned so that a one-block record never straddles two cache lines.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
struct Block([u32; 8]);

/// Words of a record before the two states: reward, discount, action, the lengths.
const HEADER_WORDS: usize = 4;

impl ReplayStore {
    /// An empty store of `capacity` transitions with up to `nnz` input non-zeros per state.
    pub fn new(capacity: usize, nnz: usize) -> ReplayStore {
        let stride = (HEADER_WORDS + 4 * nnz).div_ceil(8);
        ReplayStore {
            // Reserved, not filled: the records are written as the ring first fills, so a
            // large store (200,000 egocentric slots of 4 KB) costs memory only as it is used.
            blocks: Vec::with_capacity(capacity * stride),
            stride,
            nnz,
            capacity,
            len: 0,
            head: 0,
        }
    }

    /// Transitions held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Capacity in transitions.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    fn record(&self, slot: usize) -> &[u32] {
        let blocks = &self.blocks[slot * self.stride..(slot + 1) * self.stride];
        // SAFETY: `Block` is `repr(C)` around `[u32; 8]` with no padding (32 bytes, aligned to
        // 32), so `stride` blocks are `8 * stride` consecutive, initialised `u32`s.
        unsafe { std::slice::from_raw_parts(blocks.as_ptr().cast::<u32>(), 8 * self.stride) }
    }

    fn record_mut(&mut self, slot: usize) -> &mut [u32] {
        let stride = self.stride;
        let blocks = &mut self.blocks[slot * stride..(slot + 1) * stride];
        // SAFETY: as in `record`, and the borrow is unique.
        unsafe { std::slice::from_raw_parts_mut(blocks.as_mut_ptr().cast::<u32>(), 8 * stride) }
    }

    /// Stores a transition (overwriting the oldest when full); returns its slot.
    pub fn push(&mut self, t: &TransitionIn) -> usize {
        let slot = self.head;
        let nnz = self.nnz;
        let (obs_len, next_len) = (t.obs.len[t.obs_row], t.next.len[t.next_row]);
        if self.blocks.len() < (slot + 1) * self.stride {
            self.blocks
                .resize((slot + 1) * self.stride, Block::default());
        }
        let r = self.record_mut(slot);
        r[0] = t.reward.to_bits();
        r[1] = t.discount.to_bits();
        r[2] = t.action as u32;
        r[3] = obs_len as u32 | (next_len as u32) << 16;
        let states = &mut r[HEADER_WORDS..HEADER_WORDS + 4 * nnz];
        let (obs, next) = states.split_at_mut(2 * nnz);
        store_state(obs, t.obs, t.obs_row);
        store_state(next, t.next, t.next_row);
        self.head = (self.head + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
        slot
    }

    /// (action, reward, discount) of a slot.
    pub fn transition(&self, slot: usize) -> (u8, f32, f32) {
        let r = self.record(slot);
        (r[2] as u8, f32::from_bits(r[0]), f32::from_bits(r[1]))
    }

    /// Starts loading a slot's first line into the cache, so that copying a minibatch of
    /// slots scattered over the store waits for memory once rather than once per slot.
    fn prefetch(&self, slot: usize) {
        crate::rl::net::prefetch(&self.blocks[slot * self.stride]);
    }

    fn copy_into(&self, slot: usize, batch: &mut Batch, b: usize) {
        let nnz = self.nnz;
        let r = self.record(slot);
        batch.reward[b] = f32::from_bits(r[0]);
        batch.discount[b] = f32::from_bits(r[1]);
        batch.action[b] = r[2] as u8;
        let (obs_len, next_len) = ((r[3] & 0xffff) as usize, (r[3] >> 16) as usize);
        let states = &r[HEADER_WORDS..HEADER_WORDS + 4 * nnz];
        let (obs, next) = states.split_at(2 * nnz);
        load_state(obs, obs_len, &mut batch.obs, b);
        load_state(next, next_len, &mut batch.next, b);
    }
}

/// Writes row `row` of `from` as a record's state: `nnz` indices, then `nnz` value bits.
#[inline(always)]
fn store_state(words: &mut [u32], from: &SparseBatch, row: usize) {
    let (n, base) = (from.len[row] as usize, row * from.nnz);
    let (idx, val) = words.split_at_mut(words.len() / 2);
    idx[..n].copy_from_slice(&from.idx[base..base + n]);
    for (v, f) in val[..n].iter_mut().zip(&from.val[base..base + n]) {
        *v = f.to_bits();
    }
}

/// Reads a record's state of `n` non-zeros into sample `b` of `to`.
#[inline(always)]
fn load_state(words: &[u32], n: usize, to: &mut SparseBatch, b: usize) {
    let (idx, val) = words.split_at(words.len() / 2);
    let base = b * to.nnz;
    if n == 1 {
        // A one-hot state: two stores, not two calls of memcpy for one element each.
        to.idx[base] = idx[0];
        to.val[base] = f32::from_bits(val[0]);
    } else {
        to.idx[base..base + n].copy_from_slice(&idx[..n]);
        for (t, v) in to.val[base..base + n].iter_mut().zip(&val[..n]) {
            *t = f32::from_bits(*v);
        }
    }
    to.len[b] = n as u16;
}

/// A transition to store; the states are rows of sparse batches.
pub struct TransitionIn<'a> {
    /// Batch holding the state.
    pub obs: &'a SparseBatch,
    /// Row of the state in `obs`.
    pub obs_row: usize,
    /// Action index.
    pub action: u8,
    /// (n-step) discounted reward.
    pub reward: f32,
    /// Bootstrap factor: gamma^k, or 0 past a terminal step.
    pub discount: f32,
    /// Batch holding the state bootstrapped from.
    pub next: &'a SparseBatch,
    /// Row of that state.
    pub next_row: usize,
    /// Whether the start cell has an obstacle among its 8 neighbours (two-pool replay).
    pub near_obstacle: bool,
}

/// A sampled minibatch, with importance weights and where each row came from.
#[derive(Clone, Debug)]
pub struct Batch {
    /// States.
    pub obs: SparseBatch,
    /// States bootstrapped from.
    pub next: SparseBatch,
    /// Actions.
    pub action: Vec<u8>,
    /// Rewards (n-step).
    pub reward: Vec<f32>,
    /// Bootstrap factors.
    pub discount: Vec<f32>,
    /// Importance-sampling weights (1 for uniform replay).
    pub weight: Vec<f32>,
    /// (pool, slot) of each row: pool 0 is the main store, 1 the near-obstacle pool.
    pub source: Vec<(u8, usize)>,
    /// Prioritized sampling's masses and the leaves they land on (within the filled slots).
    masses: Vec<f64>,
    leaves: Vec<usize>,
}

impl Batch {
    /// Buffers for `size` rows of `nnz` non-zeros.
    pub fn new(size: usize, nnz: usize) -> Batch {
        Batch {
            obs: SparseBatch::new(size, nnz),
            next: SparseBatch::new(size, nnz),
            action: vec![0; size],
            reward: vec![0.0; size],
            discount: vec![0.0; size],
            weight: vec![1.0; size],
            source: vec![(0, 0); size],
            masses: vec![0.0; size],
            leaves: vec![0; size],
        }
    }

    /// Rows in the batch.
    pub fn size(&self) -> usize {
        self.action.len()
    }
}

/// The largest priority stored (10 million transitions at the cap still sum exactly in f64).
pub const PRIORITY_CAP: f64 = 1e12;

/// The replay kinds as one type, so the learner has a single code path.
#[derive(Clone, Debug)]
pub enum Replay {
    /// Uniform sampling (DQN, DDQN, ...).
    Uniform(ReplayStore),
    /// Module A: p = |d| + mu, P = p^alpha / sum, IS weights (N P)^-beta / max.
    Prioritized {
        /// The transitions.
        store: ReplayStore,
        /// Priorities p^alpha per slot.
        tree: SumTree,
        /// Priority exponent.
        alpha: f32,
        /// Priority floor added to |d|.
        mu: f32,
        /// Current IS exponent (annealed to 1 by the learner).
        beta: f32,
        /// Largest priority seen (new transitions enter with it).
        max_priority: f64,
    },
    /// ECMS-DDQN: every transition in `all`; those starting near an obstacle also in `near`.
    TwoPool {
        /// All transitions.
        all: ReplayStore,
        /// Transitions whose start cell has an obstacle in its 8-neighbourhood.
        near: ReplayStore,
        /// Share of each batch drawn from `near`.
        near_share: f32,
        /// Running mean |TD error| of samples from `near`.
        err_near: f32,
        /// Running mean |TD error| of samples from `all`.
        err_all: f32,
    },
}

impl Replay {
    /// An empty replay of `kind` holding `capacity` transitions of states with at most `nnz`
    /// non-zeros (the two-pool replay's near pool holds half as many).
    pub fn new(kind: ReplayKind, capacity: usize, nnz: usize) -> Replay {
        let store = || ReplayStore::new(capacity, nnz);
        match kind {
            ReplayKind::Uniform => Replay::Uniform(store()),
            ReplayKind::Prioritized {
                alpha, beta0, mu, ..
            } => Replay::Prioritized {
                store: store(),
                tree: SumTree::new(capacity),
                alpha,
                mu,
                beta: beta0,
                max_priority: 1.0,
            },
            ReplayKind::TwoPool => Replay::TwoPool {
                all: store(),
                near: ReplayStore::new(capacity / 2, nnz),
                near_share: 0.0,
                err_near: 0.0,
                err_all: 0.0,
            },
        }
    }

    /// Transitions available to sample.
    pub fn len(&self) -> usize {
        match self {
            Replay::Uniform(s)
            | Replay::Prioritized { store: s, .. }
            | Replay::TwoPool { all: s, .. } => s.len(),
        }
    }

    /// Whether the replay is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Stores a transition.
    pub fn push(&mut self, t: &TransitionIn) {
        match self {
            Replay::Uniform(store) => {
                store.push(t);
            }
            Replay::Prioritized {
                store,
                tree,
                max_priority,
                ..
            } => {
                let slot = store.push(t);
                tree.set(slot, *max_priority);
            }
            Replay::TwoPool { all, near, .. } => {
                all.push(t);
                if t.near_obstacle {
                    near.push(t);
                }
            }
        }
    }

    /// Fills `batch` with a sample.
    pub fn sample(&self, batch: &mut Batch, rng: &mut impl Rng) {
        let size = batch.size();
        match self {
            // Every sampler draws its slots first, prefetching them, and copies them after.
            Replay::Uniform(store) => {
                for b in 0..size {
                    let slot = rng.random_range(0..store.len());
                    store.prefetch(slot);
                    batch.source[b] = (0, slot);
                }
                for b in 0..size {
                    store.copy_into(batch.source[b].1, batch, b);
                    batch.weight[b] = 1.0;
                }
            }
            Replay::Prioritized {
                store, tree, beta, ..
            } => {
                // Stratified: one draw from each of `size` equal slices of the total mass.
                let total = tree.total();
                let n = store.len() as f64;
                let mut max_w = 0.0f64;
                for (b, mass) in batch.masses.iter_mut().enumerate() {
                    let lo = total * b as f64 / size as f64;
                    let hi = total * (b + 1) as f64 / size as f64;
                    *mass = rng.random_range(lo..hi);
                }
                tree.find_each(&batch.masses, &mut batch.leaves);
                for leaf in &mut batch.leaves {
                    *leaf = (*leaf).min(store.len() - 1);
                    store.prefetch(*leaf);
                }
                for b in 0..size {
                    let slot = batch.leaves[b];
                    store.copy_into(slot, batch, b);
                    let p = tree.get(slot) / total;
                    let w = (n * p).powf(-(*beta as f64));
                    max_w = max_w.max(w);
                    batch.weight[b] = w as f32;
                    batch.source[b] = (0, slot);
                }
                for w in &mut batch.weight {
                    *w = (*w as f64 / max_w) as f32;
                }
            }
            Replay::TwoPool {
                all,
                near,
                near_share,
                ..
            } => {
                let from_near = if near.is_empty() {
                    0
                } else {
                    (near_share * size as f32).round() as usize
                };
                let pool_of = |b: usize| if b < from_near { (1, near) } else { (0, all) };
                for b in 0..size {
                    let (pool, store) = pool_of(b);
                    let slot = rng.random_range(0..store.len());
                    store.prefetch(slot);
                    batch.source[b] = (pool, slot);
                }
                for b in 0..size {
                    pool_of(b).1.copy_into(batch.source[b].1, batch, b);
                    batch.weight[b] = 1.0;
                }
            }
        }
    }

    /// Feeds back the |error| of each row of the last sample.
    pub fn update(&mut self, batch: &Batch, abs_errors: &[f32]) {
        match self {
            Replay::Uniform(_) => {}
            Replay::Prioritized {
                tree,
                alpha,
                mu,
                max_priority,
                ..
            } => {
                for (&(_, slot), &e) in batch.source.iter().zip(abs_errors) {
                    // A diverged network gives infinite or NaN errors: they are stored at the
                    // cap, so sampling favours them without breaking the tree's sums.
                    let p = ((e + *mu) as f64).powf(*alpha as f64);
                    let p = if p.is_finite() {
                        p.min(PRIORITY_CAP)
                    } else {
                        PRIORITY_CAP
                    };
                    *max_priority = max_priority.max(p);
                    tree.set(slot, p);
                }
            }
            Replay::TwoPool {
                err_near, err_all, ..
            } => {
                const RATE: f32 = 0.05;
                for (&(pool, _), &e) in batch.source.iter().zip(abs_errors) {
                    let target = if pool == 1 {
                        &mut *err_near
                    } else {
                        &mut *err_all
                    };
                    *target += RATE * (e - *target);
                }
            }
        }
    }

    /// Anneals the IS exponent of prioritized replay (no effect otherwise).
    pub fn set_beta(&mut self, value: f32) {
        if let Replay::Prioritized { beta, .. } = self {
            *beta = value;
        }
    }

    /// Sets the two-pool share from the exploration rate and training progress:
    /// rho = clip(0.3 eps + 0.6 L_near / (L_near + L_all), 0, 0.6), 0 after 40% of episodes.
    pub fn adapt_near_share(&mut self, epsilon: f32, progress: f32) {
        if let Replay::TwoPool {
            near_share,
            err_near,
            err_all,
            ..
        } = self
        {
            let ratio = if *err_near + *err_all > 0.0 {
                *err_near / (*err_near + *err_all)
            } else {
                0.5
            };
            *near_share = if progress >= 0.4 {
                0.0
            } else {
                (0.3 * epsilon + 0.6 * ratio).clamp(0.0, 0.6)
            };
        }
    }

    /// The share of a batch drawn from the near-obstacle pool (two-pool replay only).
    pub fn near_share(&self) -> Option<f32> {
        match self {
            Replay::TwoPool { near_share, .. } => Some(*near_share),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn state(value: u32) -> SparseBatch {
        let mut s = SparseBatch::new(1, 1);
        let mut dense = vec![0.0; 16];
        dense[value as usize] = 1.0;
        s.set_dense(0, &dense);
        s
    }

    fn push(replay: &mut Replay, cell: u32, near: bool) {
        let (obs, next) = (state(cell), state(cell + 1));
        replay.push(&TransitionIn {
            obs: &obs,
            obs_row: 0,
            action: 1,
            reward: cell as f32,
            discount: 0.9,
            next: &next,
            next_row: 0,
            near_obstacle: near,
        });
    }

    #[test]
    fn two_pool_split_puts_near_obstacle_transitions_in_both_pools() {
        let mut replay = Replay::TwoPool {
            all: ReplayStore::new(10, 1),
            near: ReplayStore::new(10, 1),
            near_share: 0.5,
            err_near: 0.0,
            err_all: 0.0,
        };
        for cell in 0..6 {
            push(&mut replay, cell, cell % 3 == 0);
        }
        let Replay::TwoPool { all, near, .. } = &replay else {
            unreachable!()
        };
        assert_eq!((all.len(), near.len()), (6, 2));
        assert_eq!([near.transition(0).1, near.transition(1).1], [0.0, 3.0]);
        let mut batch = Batch::new(8, 1);
        replay.sample(&mut batch, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
        assert_eq!(
            batch.source.iter().filter(|(p, _)| *p == 1).count(),
            4,
            "half the batch from the near pool"
        );
        for b in 0..4 {
            assert!(batch.reward[b] == 0.0 || batch.reward[b] == 3.0);
        }
    }

    #[test]
    fn near_share_follows_the_rule_and_stops_at_forty_percent() {
        let mut replay = Replay::TwoPool {
            all: ReplayStore::new(4, 1),
            near: ReplayStore::new(4, 1),
            near_share: 0.0,
            err_near: 3.0,
            err_all: 1.0,
        };
        replay.adapt_near_share(0.5, 0.1);
        assert!(
            (replay.near_share().unwrap() - 0.6).abs() < 1e-6,
            "0.15 + 0.45 = 0.6, clipped at 0.6"
        );
        replay.adapt_near_share(0.0, 0.1);
        assert!((replay.near_share().unwrap() - 0.45).abs() < 1e-6);
        replay.adapt_near_share(1.0, 0.4);
        assert_eq!(replay.near_share(), Some(0.0));
    }

    /// A prioritized replay of four transitions, and a batch that names each of them once.
    fn four_prioritized(alpha: f32, mu: f32) -> (Replay, Batch) {
        let mut replay = Replay::Prioritized {
            store: ReplayStore::new(4, 1),
            tree: SumTree::new(4),
            alpha,
            mu,
            beta: 1.0,
            max_priority: 1.0,
        };
        for cell in 0..4 {
            push(&mut replay, cell, false);
        }
        let mut batch = Batch::new(4, 1);
        batch.source = vec![(0, 0), (0, 1), (0, 2), (0, 3)];
        (replay, batch)
    }

    #[test]
    fn infinite_and_nan_errors_are_stored_at_the_cap() {
        let (mut replay, mut batch) = four_prioritized(0.6, 0.01);
        replay.update(&batch, &[f32::INFINITY, f32::NAN, 1e30, 0.5]);
        let Replay::Prioritized { tree, .. } = &replay else {
            unreachable!()
        };
        assert_eq!(tree.get(0), PRIORITY_CAP);
        assert_eq!(tree.get(1), PRIORITY_CAP);
        assert_eq!(tree.get(2), PRIORITY_CAP);
        assert!(tree.get(3) > 0.0 && tree.get(3) < 1.0);
        assert!(tree.total().is_finite());
        replay.sample(&mut batch, &mut rand_chacha::ChaCha8Rng::seed_from_u64(2));
    }

    #[test]
    fn prioritized_replay_enters_new_transitions_at_max_priority_and_weights_by_priority() {
        let (mut replay, mut batch) = four_prioritized(1.0, 0.0);
        replay.update(&batch, &[4.0, 1.0, 1.0, 2.0]);
        push(&mut replay, 9, false); // wraps onto slot 0 at the max priority seen, 4
        let Replay::Prioritized { tree, .. } = &replay else {
            unreachable!()
        };
        assert_eq!((tree.get(0), tree.total()), (4.0, 8.0));
        replay.sample(&mut batch, &mut rand_chacha::ChaCha8Rng::seed_from_u64(2));
        // Stratified over mass 8 in 4 slices of 2: slot 0 covers [0,4) -> the first two rows.
        assert_eq!(batch.source[0].1, 0);
        assert_eq!(batch.source[1].1, 0);
        assert_eq!(
            batch.reward[0], 9.0,
            "slot 0 now holds the wrapped transition"
        );
        // P(slot 0) = 0.5: w = (4 * 0.5)^-1 = 0.5; the smallest P = 0.125 gets w = 2 = max -> 1.
        let max = batch.weight.iter().cloned().fold(0.0, f32::max);
        assert_eq!(max, 1.0);
        assert!((batch.weight[0] - 0.25).abs() < 1e-6, "{:?}", batch.weight);
    }
}
