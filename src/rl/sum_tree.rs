//! The sum tree of Module A (prioritized replay): a complete binary tree over `capacity`
//! leaves in one array, each inner node the sum of its children.
//!
//! Written here because it is thirty lines and must share the replay's index space and its
//! ring-buffer wrap-around exactly; the crates that offer one wrap a whole replay buffer of
//! their own. Sums are f64 so that millions of small updates do not drift.

/// Priorities with O(log n) update and O(log n) prefix-sum search.
#[derive(Clone, Debug)]
pub struct SumTree {
    capacity: usize,
    /// Leaves start at `leaf0`; node `i` has children `2i+1`, `2i+2`.
    nodes: Vec<f64>,
    leaf0: usize,
}

impl SumTree {
    /// A tree of `capacity` zero priorities.
    pub fn new(capacity: usize) -> SumTree {
        assert!(capacity > 0);
        let leaf0 = capacity.next_power_of_two() - 1;
        SumTree {
            capacity,
            nodes: vec![0.0; leaf0 + capacity.next_power_of_two()],
            leaf0,
        }
    }

    /// Number of leaves.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Sum of all priorities.
    pub fn total(&self) -> f64 {
        self.nodes[0]
    }

    /// Priority of leaf `i`.
    pub fn get(&self, i: usize) -> f64 {
        self.nodes[self.leaf0 + i]
    }

    /// Sets leaf `i` to `priority` (>= 0) and updates its ancestors.
    pub fn set(&mut self, i: usize, priority: f64) {
        assert!(i < self.capacity && priority >= 0.0 && priority.is_finite());
        let mut node = self.leaf0 + i;
        let delta = priority - self.nodes[node];
        self.nodes[node] = priority;
        while node > 0 {
            node = (node - 1) / 2;
            self.nodes[node] += delta;
        }
    }

    /// The leaf whose prefix-sum interval contains `mass` in `[0, total)`.
    pub fn find(&self, mut mass: f64) -> usize {
        let mut node = 0;
        // Without branches: which child to take is a coin flip the CPU cannot predict, and
        // with a branch the 16 levels of a 50k-leaf tree cost one mispredict each.
        while node < self.leaf0 {
            let left = 2 * node + 1;
            let (left_mass, right_mass) = (self.nodes[left], self.nodes[left + 1]);
            let right = mass >= left_mass && right_mass > 0.0;
            mass -= if right { left_mass } else { 0.0 };
            node = left + right as usize;
        }
        self.leaf_with_mass(node)
    }

    /// The leaf at tree node `node`, or, since float slack can step past the last used leaf,
    /// the nearest leaf before it with mass.
    fn leaf_with_mass(&self, node: usize) -> usize {
        let mut leaf = (node - self.leaf0).min(self.capacity - 1);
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
        for (masses, leaves) in masses.chunks(WIDTH).zip(leaves.chunks_mut(WIDTH)) {
            let mut mass = [0.0f64; WIDTH];
            mass[..masses.len()].copy_from_slice(masses);
            let mut node = [0usize; WIDTH];
            while node[0] < self.leaf0 {
                for (node, mass) in node.iter_mut().zip(mass.iter_mut()) {
                    let left = 2 * *node + 1;
                    let (left_mass, right_mass) = (self.nodes[left], self.nodes[left + 1]);
                    let right = *mass >= left_mass && right_mass > 0.0;
                    *mass -= if right { left_mass } else { 0.0 };
                    *node = left + right as usize;
                }
            }
            for (leaf, &node) in leaves.iter_mut().zip(&node) {
                *leaf = self.leaf_with_mass(node);
            }
        }
    }

    /// Sum of the leaves computed directly (for tests of the invariant).
    pub fn leaf_sum(&self) -> f64 {
        self.nodes[self.leaf0..self.leaf0 + self.capacity]
            .iter()
            .sum()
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
