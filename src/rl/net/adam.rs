//! Adam (Kingma & Ba) with bias correction, lazy in the first layer, with its moments
//! flushed to zero before they turn subnormal; for the MLP, or for a flat parameter vector
//! (the whole-map planner's).

use rapier2d::na::{DMatrix, DVector};

use super::mlp::{Gradients, Mlp};

/// Adam's moment estimates, shaped like the network.
#[derive(Clone, Debug)]
struct Moments {
    w: Vec<DMatrix<f32>>,
    b: Vec<DVector<f32>>,
}

impl Moments {
    fn zeros_like(net: &Mlp) -> Moments {
        let (w, b) = net.zeros_like_parameters();
        Moments { w, b }
    }

    /// One block of `count` parameters.
    fn flat(count: usize) -> Moments {
        Moments {
            w: vec![DMatrix::zeros(count, 1)],
            b: Vec::new(),
        }
    }
}

/// One update's constants: the bias-corrected step size, the decays and the floor.
#[derive(Clone, Copy)]
struct Rates {
    step: f32,
    b1: f32,
    b2: f32,
    eps: f32,
}

/// One Adam update of the parameters `p` with gradients `g` and moments `m`, `v`.
#[inline(always)]
fn update(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], rates: Rates) {
    let Rates { step, b1, b2, eps } = rates;
    for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
        let g = flush_tiny(g, TINY_GRADIENT);
        *m = flush_tiny(b1 * *m + (1.0 - b1) * g, TINY_MOMENT);
        *v = flush_tiny(b2 * *v + (1.0 - b2) * g * g, TINY_MOMENT);
        *p -= step * *m / (v.sqrt() + eps);
    }
}

/// Gradients below this magnitude count as zero in Adam, so that `g * g` stays a normal float.
const TINY_GRADIENT: f32 = 1e-15;
/// Adam moments below this are set to zero. A moment that only decays (a dead ReLU unit's
/// weights, a column whose gradient stays zero) otherwise sinks into subnormal floats within
/// about 800 updates at beta1 = 0.9, and each arithmetic operation on a subnormal takes a
/// microcode assist of on the order of a hundred cycles on x86: with them, Adam was 63% of
/// the batch-64 gradient step (232 us, `cargo bench --bench learner`). Flushing in code
/// rather than with the CPU's flush-to-zero mode, which Rust does not allow changing.
const TINY_MOMENT: f32 = 1e-30;

#[inline(always)]
fn flush_tiny(x: f32, below: f32) -> f32 {
    if x.abs() < below { 0.0 } else { x }
}

/// Adam (Kingma & Ba) with bias correction.
#[derive(Clone, Debug)]
pub struct Adam {
    /// Step size.
    pub lr: f32,
    /// First-moment decay.
    pub beta1: f32,
    /// Second-moment decay.
    pub beta2: f32,
    /// Denominator floor.
    pub eps: f32,
    m: Moments,
    v: Moments,
    t: i32,
}

impl Adam {
    /// Adam state for a network.
    pub fn new(net: &Mlp, lr: f32) -> Adam {
        Adam::with_moments(Moments::zeros_like(net), Moments::zeros_like(net), lr)
    }

    /// Adam state for a flat vector of `count` parameters ([`Adam::step_flat`]).
    pub fn for_flat(count: usize, lr: f32) -> Adam {
        Adam::with_moments(Moments::flat(count), Moments::flat(count), lr)
    }

    fn with_moments(m: Moments, v: Moments, lr: f32) -> Adam {
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            m,
            v,
            t: 0,
        }
    }

    /// The next update's constants (its bias-corrected step size).
    fn next_rates(&mut self) -> Rates {
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        Rates {
            step: self.lr * (1.0 - b2.powi(self.t)).sqrt() / (1.0 - b1.powi(self.t)),
            b1,
            b2,
            eps: self.eps,
        }
    }

    /// One update of the flat `params` with `grads` (an Adam made by [`Adam::for_flat`] with
    /// their length).
    pub fn step_flat(&mut self, params: &mut [f32], grads: &[f32]) {
        let rates = self.next_rates();
        let (m, v) = (self.m.w[0].as_mut_slice(), self.v.w[0].as_mut_slice());
        update(params, grads, m, v, rates);
    }

    /// One update of `net` with `grads`.
    pub fn step(&mut self, net: &mut Mlp, grads: &Gradients) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU was just found to have AVX2.
            unsafe { self.step_avx2(net, grads) };
            net.weights_changed();
            return;
        }
        self.step_portable(net, grads);
        net.weights_changed();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(&mut self, net: &mut Mlp, grads: &Gradients) {
        self.step_portable(net, grads)
    }

    #[inline(always)]
    fn step_portable(&mut self, net: &mut Mlp, grads: &Gradients) {
        let rates = self.next_rates();
        let update =
            |p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32]| update(p, g, m, v, rates);
        // First layer lazily (as LazyAdam / SparseAdam): only the columns that received
        // gradient move, so a one-hot input of 900 cells costs one column per sample.
        let h0 = net.w[0].nrows();
        for (&j, g) in grads
            .touched
            .iter()
            .zip(grads.first_touched().chunks_exact(h0))
        {
            let r = j as usize * h0..(j as usize + 1) * h0;
            update(
                &mut net.w[0].as_mut_slice()[r.clone()],
                g,
                &mut self.m.w[0].as_mut_slice()[r.clone()],
                &mut self.v.w[0].as_mut_slice()[r],
            );
        }
        update(
            net.b[0].as_mut_slice(),
            grads.b[0].as_slice(),
            self.m.b[0].as_mut_slice(),
            self.v.b[0].as_mut_slice(),
        );
        for l in 1..net.layers() {
            update(
                net.w[l].as_mut_slice(),
                grads.w[l].as_slice(),
                self.m.w[l].as_mut_slice(),
                self.v.w[l].as_mut_slice(),
            );
            update(
                net.b[l].as_mut_slice(),
                grads.b[l].as_slice(),
                self.m.b[l].as_mut_slice(),
                self.v.b[l].as_mut_slice(),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::net::{Activations, SparseBatch};
    use rand::{Rng, SeedableRng};

    #[test]
    fn adam_fits_a_small_regression() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut net = Mlp::new(&[2, 16, 1], 1.0, &mut rng);
        let mut adam = Adam::new(&net, 1e-2);
        let mut x = SparseBatch::new(8, 2);
        let mut target = DMatrix::zeros(1, 8);
        for s in 0..8 {
            let (a, b) = ((s % 4) as f32 / 3.0, (s / 4) as f32);
            x.set_dense(s, &[a, b]);
            target[(0, s)] = a * a - b + 0.5;
        }
        let mut act = Activations::new(net.sizes(), 8);
        let mut grads = Gradients::zeros_like(&net);
        let mut first = 0.0;
        let mut last = 0.0;
        for it in 0..2000 {
            let out = net.forward(&x, &mut act).clone();
            let err = &out - &target;
            let mse = err.norm_squared() / 8.0;
            if it == 0 {
                first = mse;
            }
            last = mse;
            net.backward(&x, &mut act, &(err / 8.0), &mut grads);
            adam.step(&mut net, &grads);
        }
        assert!(last < first * 0.01, "mse {first} -> {last}");
    }

    #[test]
    fn the_avx2_and_portable_builds_step_to_the_same_bits() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        for sizes in [[40, 32, 4], [40, 12, 10]] {
            let net = Mlp::new(&sizes, 0.5, &mut rng);
            let mut x = SparseBatch::new(8, 3);
            for s in 0..8 {
                let dense: Vec<f32> = (0..40).map(|_| rng.random_range(-1.0..1.0)).collect();
                x.set_dense(s, &dense);
            }
            let d_out = DMatrix::from_fn(sizes[2], 8, |_, _| rng.random_range(-1.0f32..1.0));
            let mut act = Activations::new(&sizes, 8);
            let mut grads = Gradients::zeros_like(&net);
            net.forward(&x, &mut act);
            net.backward(&x, &mut act, &d_out, &mut grads);
            let (mut net_a, mut net_b) = (net.clone(), net.clone());
            let (mut adam_a, mut adam_b) = (Adam::new(&net, 1e-2), Adam::new(&net, 1e-2));
            adam_a.step(&mut net_a, &grads);
            adam_b.step_portable(&mut net_b, &grads);
            net_b.weights_changed();
            assert_eq!(net_a, net_b, "Adam, {sizes:?}");
            assert_ne!(net_a, net, "Adam moved the weights, {sizes:?}");
        }
    }
}
