//! A frozen network (the target networks between two syncs) whose outputs for unit inputs
//! are remembered.
//!
//! Between syncs a target network does not change, so its Q-values of a state are the same
//! every time the replay samples that state. With the one-hot encoding every input is a
//! single 1 (a unit input), a map has at most a few thousand of them, and each is computed
//! once per sync instead of once per sampled transition: for IDDQN two of the four forward
//! passes of a gradient step become table look-ups. Other encodings go through the batch
//! forward pass unchanged. A remembered output is computed by the same per-sample arithmetic
//! as the batch forward pass, so the results are bit for bit those of computing it each time
//! (a test checks this).

use rapier2d::na::DMatrix;

use super::net::{Activations, Mlp, SparseBatch};

/// A network that changes only through [`FrozenNet::load`], with its remembered outputs.
#[derive(Clone, Debug)]
pub struct FrozenNet {
    net: Mlp,
    /// Outputs per unit input, `outputs` values each, valid where `known` is set.
    remembered: Vec<f32>,
    known: Vec<bool>,
    one: SparseBatch,
    act_one: Activations,
    act_batch: Activations,
    out: DMatrix<f32>,
}

impl FrozenNet {
    /// A frozen copy of `net` for batches of `batch` samples.
    pub fn new(net: &Mlp, batch: usize) -> FrozenNet {
        let sizes = net.sizes();
        let (inputs, outputs) = (sizes[0], sizes[sizes.len() - 1]);
        FrozenNet {
            net: net.clone(),
            remembered: vec![0.0; inputs * outputs],
            known: vec![false; inputs],
            one: SparseBatch::new(1, 1),
            act_one: Activations::new(sizes, 1),
            act_batch: Activations::new(sizes, batch),
            out: DMatrix::zeros(outputs, batch),
        }
    }

    /// The network.
    #[cfg(test)]
    pub fn net(&self) -> &Mlp {
        &self.net
    }

    /// Copies `net`'s parameters in (a target sync) and forgets every remembered output.
    pub fn load(&mut self, net: &Mlp) {
        self.net.copy_from(net);
        self.known.fill(false);
    }

    /// The outputs (`outputs x batch`) for a batch.
    pub fn outputs(&mut self, x: &SparseBatch) -> &DMatrix<f32> {
        let all_unit = (0..x.rows()).all(|s| x.len[s] == 1 && x.val[s * x.nnz] == 1.0);
        if !all_unit {
            return self.net.forward_outputs(x, &mut self.act_batch);
        }
        let outputs = self.out.nrows();
        for s in 0..x.rows() {
            let j = x.idx[s * x.nnz] as usize;
            let slot = j * outputs..(j + 1) * outputs;
            if !self.known[j] {
                self.one.idx[0] = j as u32;
                self.one.val[0] = 1.0;
                self.one.len[0] = 1;
                let q = self.net.forward_outputs(&self.one, &mut self.act_one);
                self.remembered[slot.clone()].copy_from_slice(q.as_slice());
                self.known[j] = true;
            }
            self.out
                .column_mut(s)
                .as_mut_slice()
                .copy_from_slice(&self.remembered[slot]);
        }
        &self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn remembered_outputs_equal_the_batch_forward_pass_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let net = Mlp::new(&[50, 16, 4], 0.5, &mut rng);
        let mut frozen = FrozenNet::new(&net, 8);
        let mut batch = SparseBatch::new(8, 1);
        let mut act = Activations::new(net.sizes(), 8);
        for round in 0..5 {
            for s in 0..8 {
                let mut dense = vec![0.0; 50];
                dense[rng.random_range(0..10)] = 1.0;
                batch.set_dense(s, &dense);
            }
            let direct = net.forward(&batch, &mut act).clone();
            assert_eq!(frozen.outputs(&batch), &direct, "round {round}");
        }
        assert!(frozen.known.iter().filter(|k| **k).count() <= 10);
    }

    #[test]
    fn a_load_forgets_the_old_outputs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let (a, b) = (
            Mlp::new(&[6, 5, 4], 1.0, &mut rng),
            Mlp::new(&[6, 5, 4], 1.0, &mut rng),
        );
        let mut frozen = FrozenNet::new(&a, 1);
        let mut x = SparseBatch::new(1, 1);
        x.set_dense(0, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        let before = frozen.outputs(&x).clone();
        frozen.load(&b);
        let after = frozen.outputs(&x).clone();
        let mut act = Activations::new(b.sizes(), 1);
        assert_eq!(&after, b.forward(&x, &mut act));
        assert_ne!(before, after);
    }

    #[test]
    fn inputs_that_are_not_unit_go_through_the_network() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let net = Mlp::new(&[3, 5, 4], 1.0, &mut rng);
        let mut frozen = FrozenNet::new(&net, 2);
        let mut x = SparseBatch::new(2, 3);
        x.set_dense(0, &[0.5, 0.0, 1.0]);
        x.set_dense(1, &[0.0, 1.0, 0.0]);
        let mut act = Activations::new(net.sizes(), 2);
        assert_eq!(frozen.outputs(&x), net.forward(&x, &mut act));
        assert!(frozen.known.iter().all(|k| !k));
    }
}
