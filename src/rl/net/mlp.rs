//! `Mlp`: the ReLU network's parameters, forward and backward passes (each built for AVX2
//! and portable SSE2, chosen at run time), their per-batch buffers (`Activations`) and the
//! parameter gradients (`Gradients`, the first layer's stored compactly).

use rand::Rng;
use rapier2d::na::{DMatrix, DVector};

use super::kernels::{
    dense_backward, dense_forward, dot, row_sums, small_forward_sample, small_transposed,
    transpose_into,
};
use super::sparse::SparseBatch;

/// Layer sizes `[inputs, hidden..., outputs]` with weights `w[l]` (out x in) and biases `b[l]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    /// Weight matrices, `sizes[l+1] x sizes[l]`.
    pub(super) w: Vec<DMatrix<f32>>,
    /// Bias vectors, `sizes[l+1]`.
    pub(super) b: Vec<DVector<f32>>,
    /// Per layer, a small layer's weights transposed (`in x out`, each output's row
    /// contiguous, as the small-layer kernels read them), kept equal to `w` by every method
    /// that writes it: transposing at each forward pass cost 9% of the forward's samples (three
    /// forwards per environment step, 512 scattered stores each). Empty for other layers.
    small_t: Vec<DMatrix<f32>>,
}

impl Mlp {
    /// He-uniform initialisation for the ReLU layers; the output layer is scaled down so the
    /// initial Q-values are near zero (every untried action then looks as good as any other).
    pub fn new(sizes: &[usize], output_scale: f32, rng: &mut impl Rng) -> Mlp {
        assert!(sizes.len() >= 2, "an MLP needs inputs and outputs");
        let layers = sizes.len() - 1;
        let mut w = Vec::with_capacity(layers);
        let mut b = Vec::with_capacity(layers);
        for l in 0..layers {
            let (fan_in, fan_out) = (sizes[l], sizes[l + 1]);
            let mut bound = (6.0 / fan_in as f32).sqrt();
            if l == layers - 1 {
                bound *= output_scale;
            }
            // A zero scale (`output_init_scale = 0`) starts the layer at zero.
            w.push(DMatrix::from_fn(fan_out, fan_in, |_, _| {
                if bound > 0.0 {
                    rng.random_range(-bound..bound)
                } else {
                    0.0
                }
            }));
            b.push(DVector::zeros(fan_out));
        }
        Mlp::from_parts(sizes, w, b)
    }

    /// A network from given parameters (as loaded from a file); shapes must match `sizes`.
    pub fn from_parts(sizes: &[usize], w: Vec<DMatrix<f32>>, b: Vec<DVector<f32>>) -> Mlp {
        let mut net = Mlp {
            sizes: sizes.to_vec(),
            small_t: (0..w.len()).map(|l| small_transposed(sizes, l)).collect(),
            w,
            b,
        };
        net.weights_changed();
        net
    }

    /// Weight matrices, `sizes[l+1] x sizes[l]`.
    pub fn weights(&self) -> &[DMatrix<f32>] {
        &self.w
    }

    /// Bias vectors, `sizes[l+1]`.
    pub fn biases(&self) -> &[DVector<f32>] {
        &self.b
    }

    /// Brings `small_t` up to date after `w` was written.
    pub(super) fn weights_changed(&mut self) {
        for (w, t) in self.w.iter().zip(self.small_t.iter_mut()) {
            if !t.is_empty() {
                transpose_into(w, t);
            }
        }
    }

    /// Zero matrices and vectors shaped like the weights and biases (gradients, moments).
    pub(super) fn zeros_like_parameters(&self) -> (Vec<DMatrix<f32>>, Vec<DVector<f32>>) {
        let w = self.w.iter().map(|w| DMatrix::zeros(w.nrows(), w.ncols()));
        let b = self.b.iter().map(|b| DVector::zeros(b.len()));
        (w.collect(), b.collect())
    }

    /// Layer sizes.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Number of weight layers.
    pub fn layers(&self) -> usize {
        self.w.len()
    }

    /// Copies all parameters from a network of the same shape (target-network sync).
    pub fn copy_from(&mut self, other: &Mlp) {
        for (dst, src) in self.w.iter_mut().zip(&other.w) {
            dst.as_mut_slice().copy_from_slice(src.as_slice());
        }
        for (dst, src) in self.b.iter_mut().zip(&other.b) {
            dst.as_mut_slice().copy_from_slice(src.as_slice());
        }
        for (dst, src) in self.small_t.iter_mut().zip(&other.small_t) {
            dst.as_mut_slice().copy_from_slice(src.as_slice());
        }
    }

    /// Forward pass of a batch; returns the outputs (`outputs x batch`).
    pub fn forward<'a>(&self, x: &SparseBatch, act: &'a mut Activations) -> &'a DMatrix<f32> {
        self.forward_keeping(x, act, true)
    }

    /// [`Mlp::forward`] for a batch whose outputs alone are wanted (no backward pass follows):
    /// a network with one hidden layer then reuses one hidden column for every sample, which
    /// stays in L1, instead of writing the batch's hidden values. The same outputs, bit for bit.
    pub fn forward_outputs<'a>(
        &self,
        x: &SparseBatch,
        act: &'a mut Activations,
    ) -> &'a DMatrix<f32> {
        self.forward_keeping(x, act, false)
    }

    fn forward_keeping<'a>(
        &self,
        x: &SparseBatch,
        act: &'a mut Activations,
        keep: bool,
    ) -> &'a DMatrix<f32> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU was just found to have AVX2.
            unsafe { self.forward_avx2(x, act, keep) };
            return &act.z[self.layers() - 1];
        }
        self.forward_portable(x, act, keep);
        &act.z[self.layers() - 1]
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn forward_avx2(&self, x: &SparseBatch, act: &mut Activations, keep: bool) {
        self.forward_portable(x, act, keep)
    }

    #[inline(always)]
    fn forward_portable(&self, x: &SparseBatch, act: &mut Activations, keep: bool) {
        debug_assert_eq!(act.z[0].ncols(), x.rows());
        // One hidden layer and a small output layer (every one-hot network of the paper's
        // planners): each sample's hidden column goes straight on to the output layer while
        // it is in L1, instead of the batch's 32 KB of hidden values being written, read back
        // for the ReLU and read again for the output layer. The same operations in the same
        // order as the layer-by-layer loop below, so the same bits.
        if self.layers() == 2 {
            match self.sizes[2] {
                1 => return self.one_hidden_forward::<1>(x, act, keep),
                2 => return self.one_hidden_forward::<2>(x, act, keep),
                3 => return self.one_hidden_forward::<3>(x, act, keep),
                4 => return self.one_hidden_forward::<4>(x, act, keep),
                5 => return self.one_hidden_forward::<5>(x, act, keep),
                6 => return self.one_hidden_forward::<6>(x, act, keep),
                7 => return self.one_hidden_forward::<7>(x, act, keep),
                8 => return self.one_hidden_forward::<8>(x, act, keep),
                _ => {}
            }
        }
        self.layer_by_layer_forward(x, act)
    }

    /// The forward pass of any network, one layer of the whole batch at a time.
    #[inline(always)]
    fn layer_by_layer_forward(&self, x: &SparseBatch, act: &mut Activations) {
        for s in 0..x.rows() {
            self.first_layer_sample(x, s, act.z[0].as_mut_slice());
        }
        for l in 1..self.layers() {
            let (before, after) = act.z.split_at_mut(l);
            let a_prev = &mut act.a[l - 1];
            for (a, z) in a_prev
                .as_mut_slice()
                .iter_mut()
                .zip(before[l - 1].as_slice())
            {
                *a = z.max(0.0);
            }
            dense_forward(
                &self.w[l],
                &self.small_t[l],
                &self.b[l],
                a_prev,
                &mut after[0],
            );
        }
    }

    /// The forward pass of a network with one hidden layer and `OUT` outputs, sample by
    /// sample (see `forward_portable`).
    #[inline(always)]
    fn one_hidden_forward<const OUT: usize>(
        &self,
        x: &SparseBatch,
        act: &mut Activations,
        keep: bool,
    ) {
        let h0 = self.sizes[1];
        let (z, a, wt) = (&mut act.z, &mut act.a[0], &self.small_t[1]);
        let (z0, z1) = z.split_at_mut(1);
        let (z0, z1, a0) = (z0[0].as_mut_slice(), z1[0].as_mut_slice(), a.as_mut_slice());
        for s in 0..x.rows() {
            // Without `keep` every sample's hidden values go to the first column.
            let c = if keep { s } else { 0 };
            self.first_layer_sample_into(x, s, &mut z0[c * h0..(c + 1) * h0]);
            let (z_s, a_s) = (&z0[c * h0..(c + 1) * h0], &mut a0[c * h0..(c + 1) * h0]);
            for (a, z) in a_s.iter_mut().zip(z_s) {
                *a = z.max(0.0);
            }
            small_forward_sample::<OUT>(wt, &self.b[1], a_s, &mut z1[s * OUT..(s + 1) * OUT]);
        }
    }

    /// Sample `s`'s first-layer pre-activations `b + W x` into its column of `z0`.
    #[inline(always)]
    fn first_layer_sample(&self, x: &SparseBatch, s: usize, z0: &mut [f32]) {
        let h0 = self.sizes[1];
        self.first_layer_sample_into(x, s, &mut z0[s * h0..(s + 1) * h0]);
    }

    /// Sample `s`'s first-layer pre-activations `b + W x` into `col`.
    #[inline(always)]
    fn first_layer_sample_into(&self, x: &SparseBatch, s: usize, col: &mut [f32]) {
        let h0 = self.sizes[1];
        let w0 = self.w[0].as_slice();
        let b0 = self.b[0].as_slice();
        let base = s * x.nnz;
        let len = x.len[s] as usize;
        // The bias and the first non-zero in one pass (the whole of a one-hot input).
        if len == 0 {
            col.copy_from_slice(b0);
        } else {
            let (j, v) = (x.idx[base] as usize, x.val[base]);
            for ((c, b), w) in col.iter_mut().zip(b0).zip(&w0[j * h0..(j + 1) * h0]) {
                *c = b + v * w;
            }
        }
        for k in 1..len {
            let (j, v) = (x.idx[base + k] as usize, x.val[base + k]);
            for (c, w) in col.iter_mut().zip(&w0[j * h0..(j + 1) * h0]) {
                *c += v * w;
            }
        }
    }

    /// Backward pass after `forward` on the same batch: `d_out` is dLoss/dOutput
    /// (`outputs x batch`); gradients land in `grads` (overwritten).
    pub fn backward(
        &self,
        x: &SparseBatch,
        act: &mut Activations,
        d_out: &DMatrix<f32>,
        grads: &mut Gradients,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU was just found to have AVX2.
            return unsafe { self.backward_avx2(x, act, d_out, grads) };
        }
        self.backward_portable(x, act, d_out, grads)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn backward_avx2(
        &self,
        x: &SparseBatch,
        act: &mut Activations,
        d_out: &DMatrix<f32>,
        grads: &mut Gradients,
    ) {
        self.backward_portable(x, act, d_out, grads)
    }

    #[inline(always)]
    fn backward_portable(
        &self,
        x: &SparseBatch,
        act: &mut Activations,
        d_out: &DMatrix<f32>,
        grads: &mut Gradients,
    ) {
        let layers = self.layers();
        act.dz[layers - 1]
            .as_mut_slice()
            .copy_from_slice(d_out.as_slice());
        for l in (1..layers).rev() {
            let (before, after) = act.dz.split_at_mut(l);
            dense_backward(
                &self.w[l],
                &self.small_t[l],
                &mut act.g_wt[l],
                &act.a[l - 1],
                &act.z[l - 1],
                &after[0],
                &mut grads.w[l],
                &mut before[l - 1],
            );
            row_sums(&act.dz[l], &mut grads.b[l]);
        }
        // First layer: only the columns of inputs that were non-zero get gradient, each stored
        // in the next free column of the compact `grads.w[0]` the first time the batch touches
        // it (cleared then), so the work and the memory stay proportional to the batch's
        // non-zeros, not to the input width.
        let h0 = self.sizes[1];
        grads.touched.clear();
        grads.stamp_now = grads.stamp_now.wrapping_add(1);
        let dz0 = act.dz[0].as_slice();
        for s in 0..x.rows() {
            let d = &dz0[s * h0..(s + 1) * h0];
            let base = s * x.nnz;
            for k in 0..x.len[s] as usize {
                let (j, v) = (x.idx[base + k] as usize, x.val[base + k]);
                let slot = if grads.stamp[j] == grads.stamp_now {
                    grads.slot[j] as usize
                } else {
                    let slot = grads.touched.len();
                    grads.stamp[j] = grads.stamp_now;
                    grads.slot[j] = slot as u32;
                    grads.touched.push(j as u32);
                    grads.reserve_first_columns(slot + 1);
                    grads.w[0].as_mut_slice()[slot * h0..(slot + 1) * h0].fill(0.0);
                    slot
                };
                let g0 = &mut grads.w[0].as_mut_slice()[slot * h0..(slot + 1) * h0];
                for (g, dv) in g0.iter_mut().zip(d) {
                    *g += v * dv;
                }
            }
        }
        row_sums(&act.dz[0], &mut grads.b[0]);
    }
}

/// Per-batch-size buffers of a forward and backward pass.
#[derive(Clone, Debug)]
pub struct Activations {
    z: Vec<DMatrix<f32>>,
    a: Vec<DMatrix<f32>>,
    dz: Vec<DMatrix<f32>>,
    /// Per layer, the transposed weight gradient of a small layer (`in x out`).
    g_wt: Vec<DMatrix<f32>>,
}

impl Activations {
    /// Buffers for a network of `sizes` and a batch of `batch` samples.
    pub fn new(sizes: &[usize], batch: usize) -> Activations {
        let layers = sizes.len() - 1;
        Activations {
            z: (0..layers)
                .map(|l| DMatrix::zeros(sizes[l + 1], batch))
                .collect(),
            a: (0..layers.saturating_sub(1))
                .map(|l| DMatrix::zeros(sizes[l + 1], batch))
                .collect(),
            dz: (0..layers)
                .map(|l| DMatrix::zeros(sizes[l + 1], batch))
                .collect(),
            g_wt: (0..layers).map(|l| small_transposed(sizes, l)).collect(),
        }
    }
}

/// Gradients of every parameter. Every layer but the first is shaped like the network; of the
/// first only the columns of the inputs in `touched` (non-zero in the last batch) can be
/// non-zero, and they are stored compactly: column `k` of `w[0]` is input `touched[k]`'s.
/// With a one-hot input of 900 cells the first layer's gradient is then the batch's 64 columns
/// side by side (32 KB) rather than scattered over a 460 KB matrix, which the backward pass,
/// the norm and Adam each walked.
#[derive(Clone, Debug)]
pub struct Gradients {
    /// dLoss/dW per layer (the first compact, as above).
    pub w: Vec<DMatrix<f32>>,
    /// dLoss/db per layer.
    pub b: Vec<DVector<f32>>,
    /// First-layer input columns with gradient in the last backward pass, in the order of
    /// their columns in `w[0]`.
    pub touched: Vec<u32>,
    /// Per input: its column in `w[0]`, valid where `stamp` is `stamp_now`.
    slot: Vec<u32>,
    stamp: Vec<u32>,
    stamp_now: u32,
}

impl Gradients {
    /// Zero gradients for a network (no first-layer column touched yet).
    pub fn zeros_like(net: &Mlp) -> Gradients {
        let inputs = net.sizes[0];
        let (mut w, b) = net.zeros_like_parameters();
        w[0] = DMatrix::zeros(net.sizes[1], 0);
        Gradients {
            w,
            b,
            touched: Vec::new(),
            slot: vec![0; inputs],
            stamp: vec![0; inputs],
            stamp_now: 0,
        }
    }

    /// The first layer's gradient column of `input` (`None`: zero, untouched by the batch).
    pub fn first_layer_column(&self, input: usize) -> Option<&[f32]> {
        let h0 = self.w[0].nrows();
        let k = self.touched.iter().position(|&j| j as usize == input)?;
        Some(&self.w[0].as_slice()[k * h0..(k + 1) * h0])
    }

    /// Room for at least `columns` first-layer columns (doubling, at most the input width):
    /// allocates only while a run's batches still touch more inputs than ever before.
    fn reserve_first_columns(&mut self, columns: usize) {
        let have = self.w[0].ncols();
        if columns > have {
            let grown = columns.max(2 * have).min(self.slot.len());
            let old = std::mem::replace(&mut self.w[0], DMatrix::zeros(0, 0));
            self.w[0] = old.resize_horizontally(grown, 0.0);
        }
    }

    /// The touched first-layer columns, side by side.
    pub(super) fn first_touched(&self) -> &[f32] {
        &self.w[0].as_slice()[..self.first_touched_len()]
    }

    /// Floats of the touched first-layer columns.
    fn first_touched_len(&self) -> usize {
        self.touched.len() * self.w[0].nrows()
    }

    /// Global L2 norm over all parameters (sums of squares in eight lanes, as [`dot`]).
    pub fn norm(&self) -> f32 {
        let h0 = self.w[0].nrows();
        let squares = |x: &[f32]| dot(x, x);
        let first: f32 = self
            .first_touched()
            .chunks_exact(h0.max(1))
            .map(squares)
            .sum();
        let w: f32 = self.w[1..].iter().map(|m| squares(m.as_slice())).sum();
        let b: f32 = self.b.iter().map(|v| squares(v.as_slice())).sum();
        (first + w + b).sqrt()
    }

    /// Scales every gradient in place.
    pub fn scale(&mut self, k: f32) {
        let n = self.first_touched_len();
        self.w[0].as_mut_slice()[..n]
            .iter_mut()
            .for_each(|v| *v *= k);
        self.w[1..].iter_mut().for_each(|m| *m *= k);
        self.b.iter_mut().for_each(|v| *v *= k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Loss = 0.5 * sum over the batch of (output . c)^2 for a fixed c, whose gradient the
    /// backward pass must reproduce.
    fn loss(net: &Mlp, x: &SparseBatch, c: &DMatrix<f32>) -> f64 {
        let mut act = Activations::new(net.sizes(), x.rows());
        let out = net.forward(x, &mut act);
        out.iter()
            .zip(c.iter())
            .map(|(o, c)| 0.5 * (*o as f64 * *c as f64).powi(2))
            .sum()
    }

    #[test]
    fn a_zero_output_scale_starts_the_output_layer_at_zero() {
        // Found by tests/fuzz.rs: `--set output_init_scale=0` panicked on an empty range.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let net = Mlp::new(&[5, 3, 4], 0.0, &mut rng);
        assert!(net.w[1].iter().all(|&v| v == 0.0));
        assert!(net.w[0].iter().any(|&v| v != 0.0));
    }

    #[test]
    fn gradients_match_finite_differences() {
        // Small layers only (the hand-written kernels), and a 12 -> 10 layer wider than
        // SMALL_LAYER_OUTPUTS (sgemm) between small ones.
        gradients_match_finite_differences_of(&[6, 5, 4, 3]);
        gradients_match_finite_differences_of(&[6, 12, 10, 3]);
        // One hidden layer: the sample-by-sample forward pass.
        gradients_match_finite_differences_of(&[6, 5, 3]);
    }

    fn gradients_match_finite_differences_of(sizes: &[usize]) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let net = Mlp::new(sizes, 1.0, &mut rng);
        let mut x = SparseBatch::new(4, 6);
        for s in 0..4 {
            let dense: Vec<f32> = (0..6)
                .map(|j| {
                    if (j + s) % 3 == 0 {
                        0.0
                    } else {
                        rng.random_range(-1.0..1.0)
                    }
                })
                .collect();
            x.set_dense(s, &dense);
        }
        let c = DMatrix::from_fn(3, 4, |_, _| rng.random_range(-1.0f32..1.0));
        let mut act = Activations::new(net.sizes(), 4);
        let out = net.forward(&x, &mut act).clone();
        let d_out = out.component_mul(&c).component_mul(&c);
        let mut grads = Gradients::zeros_like(&net);
        net.backward(&x, &mut act, &d_out, &mut grads);
        let h = 1e-3f32;
        let mut checked = 0;
        for l in 0..net.layers() {
            for i in 0..net.w[l].len() {
                let mut plus = net.clone();
                plus.w[l].as_mut_slice()[i] += h;
                plus.weights_changed();
                let mut minus = net.clone();
                minus.w[l].as_mut_slice()[i] -= h;
                minus.weights_changed();
                let numeric = (loss(&plus, &x, &c) - loss(&minus, &x, &c)) / (2.0 * h as f64);
                let analytic = if l == 0 {
                    // Column i / h of the first layer, stored compactly.
                    let h = net.w[0].nrows();
                    grads
                        .first_layer_column(i / h)
                        .map_or(0.0, |col| col[i % h]) as f64
                } else {
                    grads.w[l].as_slice()[i] as f64
                };
                assert!(
                    (numeric - analytic).abs() < 2e-3 + 2e-2 * numeric.abs(),
                    "w[{l}][{i}]: {numeric} vs {analytic}"
                );
                checked += 1;
            }
            for i in 0..net.b[l].len() {
                let mut plus = net.clone();
                plus.b[l][i] += h;
                let mut minus = net.clone();
                minus.b[l][i] -= h;
                let numeric = (loss(&plus, &x, &c) - loss(&minus, &x, &c)) / (2.0 * h as f64);
                let analytic = grads.b[l][i] as f64;
                assert!(
                    (numeric - analytic).abs() < 2e-3 + 2e-2 * numeric.abs(),
                    "b[{l}][{i}]: {numeric} vs {analytic}"
                );
            }
        }
        let weights: usize = sizes.windows(2).map(|w| w[0] * w[1]).sum();
        assert_eq!(checked, weights);
        assert!(grads.norm() > 0.0);
    }

    #[test]
    fn the_avx2_and_portable_builds_compute_the_same_bits() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        for sizes in [[40, 32, 4], [40, 12, 10]] {
            let net = Mlp::new(&sizes, 0.5, &mut rng);
            let mut x = SparseBatch::new(8, 3);
            for s in 0..8 {
                let mut dense = vec![0.0; 40];
                for _ in 0..3 {
                    dense[rng.random_range(0..40)] = rng.random_range(-1.0..1.0);
                }
                x.set_dense(s, &dense);
            }
            let d_out = DMatrix::from_fn(sizes[2], 8, |_, _| rng.random_range(-1.0f32..1.0));
            let (mut act_a, mut act_b) = (Activations::new(&sizes, 8), Activations::new(&sizes, 8));
            let (mut grads_a, mut grads_b) =
                (Gradients::zeros_like(&net), Gradients::zeros_like(&net));
            let out_a = net.forward(&x, &mut act_a).clone();
            net.forward_portable(&x, &mut act_b, true);
            assert_eq!(out_a, act_b.z[1], "forward, {sizes:?}");
            net.backward(&x, &mut act_a, &d_out, &mut grads_a);
            net.backward_portable(&x, &mut act_b, &d_out, &mut grads_b);
            assert_eq!(grads_a.w, grads_b.w, "backward, {sizes:?}");
        }
    }

    #[test]
    fn the_sample_by_sample_forward_computes_the_layer_by_layer_bits() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        let sizes = [40, 36, 4];
        let net = Mlp::new(&sizes, 0.5, &mut rng);
        let mut x = SparseBatch::new(8, 3);
        for s in 0..8 {
            let mut dense = vec![0.0; 40];
            for _ in 0..1 + s % 3 {
                dense[rng.random_range(0..40)] = rng.random_range(-1.0..1.0);
            }
            x.set_dense(s, &dense);
        }
        let (mut fused, mut layered) = (Activations::new(&sizes, 8), Activations::new(&sizes, 8));
        net.one_hidden_forward::<4>(&x, &mut fused, true);
        net.layer_by_layer_forward(&x, &mut layered);
        assert_eq!(fused.z, layered.z);
        assert_eq!(fused.a, layered.a);
        assert!(fused.z[1].iter().any(|&q| q != 0.0));
        // Outputs only (one hidden column reused): the same outputs.
        let mut outputs_only = Activations::new(&sizes, 8);
        assert_eq!(net.forward_outputs(&x, &mut outputs_only), &layered.z[1]);
    }
}
