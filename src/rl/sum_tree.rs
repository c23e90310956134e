//! The sum tree of Module A (prioritized replay): a complete binary tree over `capacity`
//! leaves, each inner node the sum of its children.
//!
//! Written here because it is short and must share the replay's index space and its
//! ring-buffer wrap-around exactly; the crates that offer one wrap a whole replay buffer of
//! their own. Sums are f64 so that millions of small updates do not drift.
//!
//! Nodes are stored two levels to a cache line: every node at an even depth owns a block
//! holding its two children and four grandchildren, so a descent of a 50k-leaf tree (16
//! levels) waits for 8 dependent loads instead of 16; the descents of a minibatch were 12% of
//! an IDDQN run's profile on `complex`. The layout only moves where each node lives: every
//! node receives the same additions as in a flat array, so sums and samples are the same bits.

/// Priorities with O(log n) update and O(log n) prefix-sum search.
#[derive(Clone, Debug)]
pub struct SumTree {
    capacity: usize,
    /// Depth of the leaves (the root is at depth 0): `2^depth >= capacity` leaf places.
    depth: usize,
    /// The root: the sum of all priorities (the only leaf when `depth` is 0).
    root: f64,
    /// Per node at an even depth above the leaves: its children, then its grandchildren.
    blocks: Vec<NodeBlock>,
    /// The first block of each even depth `e`, at `e / 2`.
    first_block: Vec<usize>,
}

/// A node's two children (slots 0-1) and four grandchildren (2-5), on one cache line.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
struct NodeBlock([f64; 8]);

impl SumTree {
    /// A tree of `capacity` zero priorities.
    pub fn new(capacity: usize) -> SumTree {
        assert!(capacity > 0);
        let depth = capacity.next_power_of_two().trailing_zeros() as usize;
        let mut first_block = Vec::new();
        let mut blocks = 0;
        for e in (0..depth).step_by(2) {
            first_block.push(blocks);
            blocks += 1 << e;
        }
        SumTree {
            capacity,
            depth,
            root: 0.0,
            blocks: vec![NodeBlock::default(); blocks],
            first_block,
        }
    }

    /// Number of leaves.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Sum of all priorities.
    pub fn total(&self) -> f64 {
        self.root
    }

    /// Where node `k` of depth `d >= 1` lives: (block, slot).
    #[inline(always)]
    fn place(&self, d: usize, k: usize) -> (usize, usize) {
        let owner_depth = if d % 2 == 1 { d - 1 } else { d - 2 };
        let owner = k >> (d - owner_depth);
        let slot = if d == owner_depth + 1 {
            k & 1
        } else {
            2 + (k & 3)
        };
        (self.first_block[owner_depth / 2] + owner, slot)
    }

    /// Priority of leaf `i`.
    pub fn get(&self, i: usize) -> f64 {
        if self.depth == 0 {
            return self.root;
        }
        let (block, slot) = self.place(self.depth, i);
        self.blocks[block].0[slot]
    }

    /// Sets leaf `i` to `priority` (>= 0) and updates its ancestors.
    pub fn set(&mut self, i: usize, priority: f64) {
        assert!(i < self.capacity && priority >= 0.0 && priority.is_finite());
        if self.depth == 0 {
            self.root = priority;
            return;
        }
        let (block, slot) = self.place(self.depth, i);
        let leaf = &mut self.blocks[block].0[slot];
        let delta = priority - *leaf;
        *leaf = priority;
        let mut k = i;
        for d in (1..self.depth).rev() {
            k >>= 1;
            let (block, slot) = self.place(d, k);
            self.blocks[block].0[slot] += delta;
        }
        self.root += delta;
    }

    /// The leaf whose prefix-sum interval contains `mass` in `[0, total)`.
    pub fn find(&self, mass: f64) -> usize {
        let mut leaf = [0];
        self.find_each(&[mass], &mut leaf);
        leaf[0]
    }

    /// The leaf `leaf`, or, since float slack can step past the last used leaf, the nearest
    /// leaf before it with mass.
    fn leaf_with_mass(&self, leaf: usize) -> usize {
        let mut leaf = leaf.min(self.capacity - 1);
        while leaf > 0 && self.get(leaf) <= 0.0 {
            leaf -= 1;
        }
        leaf
    }

    /// [`SumTree::find`] for each of `masses`, into `leaves`. The descents run side by side,
    /// eight at a time, so that the CPU overlaps their memory loads: one descent alone is a
    /// chain of dependent loads from a tree of about a megabyte at the default buffer.
    pub fn find_each(&self, masses: &[f64], leaves: &mut [usize]) {
        assert_eq!(masses.len(), leaves.len());
        const WIDTH: usize = 8;
        // One level down from node `k` whose children are `pair`: take the right child when
        // the mass is past the left one's and the right one has mass. Without branches: which
        // child to take is a coin flip the CPU cannot predict.
        #[inline(always)]
        fn step(mass: &mut f64, k: usize, pair: (f64, f64)) -> usize {
            let (left_mass, right_mass) = pair;
            let right = *mass >= left_mass && right_mass > 0.0;
            *mass -= if right { left_mass } else { 0.0 };
            2 * k + right as usize
        }
        for (masses, leaves) in masses.chunks(WIDTH).zip(leaves.chunks_mut(WIDTH)) {
            let mut mass = [0.0f64; WIDTH];
            mass[..masses.len()].copy_from_slice(masses);
            // Node index within its depth; the owner of the next block at depth `e`.
            let mut node = [0usize; WIDTH];
            for e in (0..self.depth).step_by(2) {
                let first = self.first_block[e / 2];
                let both = e + 2 <= self.depth;
                for (k, mass) in node.iter_mut().zip(mass.iter_mut()) {
                    let b = &self.blocks[first + *k].0;
                    let child = step(mass, *k, (b[0], b[1]));
                    *k = if both {
                        let g = 2 + 2 * (child & 1);
                        step(mass, child, (b[g], b[g + 1]))
                    } else {
                        child
                    };
                }
            }
            for (leaf, &node) in leaves.iter_mut().zip(&node) {
                *leaf = self.leaf_with_mass(node);
            }
        }
    }

    /// Sum of the leaves computed directly (for tests of the invariant).
    pub fn leaf_sum(&self) -> f64 {
        (0..self.capacity).map(|i| self.get(i)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    proptest! {
        #[test]
        fn root_is_the_sum_of_the_leaves(capacity in 1usize..200, ops in prop::collection::vec((0usize..400, 0.0f64..10.0), 0..300)) {
            let mut tree = SumTree::new(capacity);
            for (i, p) in ops {
                tree.set(i % capacity, p);
            }
            prop_assert!((tree.total() - tree.leaf_sum()).abs() < 1e-9 * (1.0 + tree.leaf_sum()));
        }

        #[test]
        fn find_lands_on_a_leaf_with_priority(capacity in 1usize..100, ps in prop::collection::vec(0.0f64..5.0, 100), u in 0.0f64..1.0) {
            let mut tree = SumTree::new(capacity);
            for (i, p) in ps.iter().take(capacity).enumerate() {
                tree.set(i, *p);
            }
            prop_assume!(tree.total() > 0.0);
            let leaf = tree.find(u * tree.total());
            prop_assert!(leaf < capacity);
            prop_assert!(tree.get(leaf) > 0.0);
        }

        #[test]
        fn the_blocked_layout_holds_and_finds_the_bits_of_a_flat_tree(capacity in 1usize..300, ops in prop::collection::vec((0usize..300, 0.0f64..5.0), 0..400), us in prop::collection::vec(0.0f64..1.0, 1..40)) {
            let mut tree = SumTree::new(capacity);
            let mut flat = FlatTree::new(capacity);
            for (i, p) in ops {
                tree.set(i % capacity, p);
                flat.set(i % capacity, p);
            }
            prop_assert_eq!(tree.total().to_bits(), flat.nodes[0].to_bits());
            for i in 0..capacity {
                prop_assert_eq!(tree.get(i).to_bits(), flat.nodes[flat.leaf0 + i].to_bits());
            }
            if tree.total() > 0.0 {
                let masses: Vec<f64> = us.iter().map(|u| u * tree.total()).collect();
                let mut leaves = vec![usize::MAX; masses.len()];
                tree.find_each(&masses, &mut leaves);
                let flat_leaves: Vec<usize> = masses.iter().map(|m| flat.find(*m)).collect();
                prop_assert_eq!(leaves, flat_leaves);
            }
        }

        #[test]
        fn side_by_side_descents_find_what_one_descent_finds(capacity in 1usize..300, ps in prop::collection::vec(0.0f64..5.0, 300), us in prop::collection::vec(0.0f64..1.0, 0..40)) {
            let mut tree = SumTree::new(capacity);
            for (i, p) in ps.iter().take(capacity).enumerate() {
                tree.set(i, *p);
            }
            let masses: Vec<f64> = us.iter().map(|u| u * tree.total()).collect();
            let mut leaves = vec![usize::MAX; masses.len()];
            tree.find_each(&masses, &mut leaves);
            let one_by_one: Vec<usize> = masses.iter().map(|m| tree.find(*m)).collect();
            prop_assert_eq!(leaves, one_by_one);
        }
    }

    /// The tree as one flat array (node `i` has children `2i+1` and `2i+2`), as it was
    /// stored before the blocked layout: the reference for the same bits.
    struct FlatTree {
        nodes: Vec<f64>,
        leaf0: usize,
        capacity: usize,
    }

    impl FlatTree {
        fn new(capacity: usize) -> FlatTree {
            let leaf0 = capacity.next_power_of_two() - 1;
            FlatTree {
                nodes: vec![0.0; leaf0 + capacity.next_power_of_two()],
                leaf0,
                capacity,
            }
        }

        fn set(&mut self, i: usize, priority: f64) {
            let mut node = self.leaf0 + i;
            let delta = priority - self.nodes[node];
            self.nodes[node] = priority;
            while node > 0 {
                node = (node - 1) / 2;
                self.nodes[node] += delta;
            }
        }

        fn find(&self, mut mass: f64) -> usize {
            let mut node = 0;
            while node < self.leaf0 {
                let left = 2 * node + 1;
                let (left_mass, right_mass) = (self.nodes[left], self.nodes[left + 1]);
                let right = mass >= left_mass && right_mass > 0.0;
                mass -= if right { left_mass } else { 0.0 };
                node = left + right as usize;
            }
            let mut leaf = (node - self.leaf0).min(self.capacity - 1);
            while leaf > 0 && self.nodes[self.leaf0 + leaf] <= 0.0 {
                leaf -= 1;
            }
            leaf
        }
    }

    #[test]
    fn sampling_frequencies_match_priorities() {
        let priorities = [1.0, 2.0, 0.0, 4.0, 8.0, 0.5, 3.0];
        let mut tree = SumTree::new(priorities.len());
        for (i, p) in priorities.iter().enumerate() {
            tree.set(i, *p);
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let draws = 100_000;
        let mut counts = [0usize; 7];
        for _ in 0..draws {
            counts[tree.find(rng.random::<f64>() * tree.total())] += 1;
        }
        assert_eq!(counts[2], 0, "a zero priority is never drawn");
        let total: f64 = priorities.iter().sum();
        let chi2: f64 = priorities
            .iter()
            .zip(counts)
            .filter(|(p, _)| **p > 0.0)
            .map(|(p, c)| {
                let expected = draws as f64 * p / total;
                (c as f64 - expected).powi(2) / expected
            })
            .sum();
        // 5 degrees of freedom: the 99.9% quantile is 20.5.
        assert!(chi2 < 20.5, "chi-square {chi2}, counts {counts:?}");
    }

    #[test]
    fn non_power_of_two_capacity_uses_every_leaf() {
        let mut tree = SumTree::new(5);
        for i in 0..5 {
            tree.set(i, 1.0);
        }
        let hits: std::collections::BTreeSet<usize> =
            (0..50).map(|k| tree.find(k as f64 / 10.0)).collect();
        assert_eq!(hits.into_iter().collect::<Vec<_>>(), vec![0, 1, 2, 3, 4]);
    }
}
