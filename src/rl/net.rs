//! The Q-network: a small ReLU MLP on nalgebra matrices with forward, backward and Adam.
//!
//! Written here rather than taken from a deep-learning crate because the network is tiny and
//! overhead dominates: candle measured 520-780 us per batch-64 train step of a 4-128-128-4 net
//! on this machine against 280-450 us for plain nalgebra (measured while choosing it). All
//! buffers are allocated once per batch size; a train step allocates nothing. The first layer takes
//! sparse input (index, value pairs), so one-hot encodings of 900 cells cost one column
//! gather instead of a 900-wide matrix product, and Adam updates only the first-layer
//! columns that received gradient (lazy Adam, as TensorFlow's LazyAdam or PyTorch's SparseAdam).
//!
//! The dense products call `matrixmultiply::sgemm` (the kernel ndarray uses) directly, with
//! strides standing in for transposes. nalgebra's own `gemm` hands off to it only when every
//! dimension exceeds 5, and our output layer has 4 rows: on this machine the naive path took
//! 28 us for the 4x128 by 128x64 forward product against 7.7 us through matrixmultiply, and
//! 26 us against 3.8 us for the weight gradient (one run of a throwaway micro-benchmark). With
//! it the whole batch-64 gradient step (`cargo bench --bench learner`) went from 196 us to
//! 78.5 us.

use rand::Rng;
use rapier2d::na::{DMatrix, DVector};

/// A batch of sparse input vectors: sample `b` has `len[b]` pairs at `idx/val[b * nnz..]`.
#[derive(Clone, Debug)]
pub struct SparseBatch {
    /// Maximum non-zeros per sample (the stride).
    pub nnz: usize,
    /// Input indices.
    pub idx: Vec<u32>,
    /// Input values.
    pub val: Vec<f32>,
    /// Non-zeros used by each sample.
    pub len: Vec<u16>,
}

impl SparseBatch {
    /// An empty batch of `rows` samples with room for `nnz` non-zeros each.
    pub fn new(rows: usize, nnz: usize) -> SparseBatch {
        SparseBatch {
            nnz,
            idx: vec![0; rows * nnz],
            val: vec![0.0; rows * nnz],
            len: vec![0; rows],
        }
    }

    /// Number of samples.
    pub fn rows(&self) -> usize {
        self.len.len()
    }

    /// Stores the non-zeros of a dense vector as sample `b` (at most `nnz` of them).
    pub fn set_dense(&mut self, b: usize, dense: &[f32]) {
        let base = b * self.nnz;
        let mut n = 0;
        for (j, &v) in dense.iter().enumerate() {
            if v != 0.0 && n < self.nnz {
                self.idx[base + n] = j as u32;
                self.val[base + n] = v;
                n += 1;
            }
        }
        self.len[b] = n as u16;
    }

    /// Copies sample `from_b` of `other` into sample `b`.
    pub fn copy_sample(&mut self, b: usize, other: &SparseBatch, from_b: usize) {
        let n = other.len[from_b] as usize;
        let (dst, src) = (b * self.nnz, from_b * other.nnz);
        self.idx[dst..dst + n].copy_from_slice(&other.idx[src..src + n]);
        self.val[dst..dst + n].copy_from_slice(&other.val[src..src + n]);
        self.len[b] = n as u16;
    }
}

/// Layer sizes `[inputs, hidden..., outputs]` with weights `w[l]` (out x in) and biases `b[l]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    /// Weight matrices, `sizes[l+1] x sizes[l]`.
    pub w: Vec<DMatrix<f32>>,
    /// Bias vectors, `sizes[l+1]`.
    pub b: Vec<DVector<f32>>,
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
        Mlp {
            sizes: sizes.to_vec(),
            w,
            b,
        }
    }

    /// A network from given parameters (as loaded from a file); shapes must match `sizes`.
    pub fn from_parts(sizes: &[usize], w: Vec<DMatrix<f32>>, b: Vec<DVector<f32>>) -> Mlp {
        Mlp {
            sizes: sizes.to_vec(),
            w,
            b,
        }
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
            dst.copy_from(src);
        }
        for (dst, src) in self.b.iter_mut().zip(&other.b) {
            dst.copy_from(src);
        }
    }

    /// Forward pass of a batch; returns the outputs (`outputs x batch`).
    pub fn forward<'a>(&self, x: &SparseBatch, act: &'a mut Activations) -> &'a DMatrix<f32> {
        let batch = x.rows();
        debug_assert_eq!(act.z[0].ncols(), batch);
        let h0 = self.sizes[1];
        let w0 = self.w[0].as_slice();
        let b0 = self.b[0].as_slice();
        let z0 = act.z[0].as_mut_slice();
        for s in 0..batch {
            let col = &mut z0[s * h0..(s + 1) * h0];
            col.copy_from_slice(b0);
            let base = s * x.nnz;
            for k in 0..x.len[s] as usize {
                let (j, v) = (x.idx[base + k] as usize, x.val[base + k]);
                for (c, w) in col.iter_mut().zip(&w0[j * h0..(j + 1) * h0]) {
                    *c += v * w;
                }
            }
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
            let z = &mut after[0];
            gemm(&self.w[l], false, a_prev, false, 0.0, z);
            let rows = z.nrows();
            let bias = self.b[l].as_slice();
            for col in z.as_mut_slice().chunks_exact_mut(rows) {
                for (c, b) in col.iter_mut().zip(bias) {
                    *c += b;
                }
            }
        }
        &act.z[self.layers() - 1]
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
        let layers = self.layers();
        act.dz[layers - 1].copy_from(d_out);
        for l in (1..layers).rev() {
            gemm(&act.dz[l], false, &act.a[l - 1], true, 0.0, &mut grads.w[l]);
            row_sums(&act.dz[l], &mut grads.b[l]);
            let (before, after) = act.dz.split_at_mut(l);
            let dz_prev = &mut before[l - 1];
            gemm(&self.w[l], true, &after[0], false, 0.0, dz_prev);
            for (d, z) in dz_prev
                .as_mut_slice()
                .iter_mut()
                .zip(act.z[l - 1].as_slice())
            {
                if *z <= 0.0 {
                    *d = 0.0;
                }
            }
        }
        // First layer: only the columns of inputs that were non-zero get gradient. The columns
        // of the previous batch are cleared first, so the matrix is always the exact gradient
        // while the work stays proportional to the batch's non-zeros, not to the input width.
        let h0 = self.sizes[1];
        let g0 = grads.w[0].as_mut_slice();
        for &j in &grads.touched {
            g0[j as usize * h0..(j as usize + 1) * h0].fill(0.0);
        }
        grads.touched.clear();
        grads.stamp_now = grads.stamp_now.wrapping_add(1);
        let dz0 = act.dz[0].as_slice();
        for s in 0..x.rows() {
            let d = &dz0[s * h0..(s + 1) * h0];
            let base = s * x.nnz;
            for k in 0..x.len[s] as usize {
                let (j, v) = (x.idx[base + k] as usize, x.val[base + k]);
                if grads.stamp[j] != grads.stamp_now {
                    grads.stamp[j] = grads.stamp_now;
                    grads.touched.push(j as u32);
                }
                for (g, dv) in g0[j * h0..(j + 1) * h0].iter_mut().zip(d) {
                    *g += v * dv;
                }
            }
        }
        row_sums(&act.dz[0], &mut grads.b[0]);
    }
}

/// `c = op(a) op(b) + beta c` for column-major matrices, `op` the transpose when asked.
fn gemm(a: &DMatrix<f32>, a_t: bool, b: &DMatrix<f32>, b_t: bool, beta: f32, c: &mut DMatrix<f32>) {
    // (rows, cols, row stride, column stride) of op(x) over x's column-major storage.
    let view = |x: &DMatrix<f32>, t: bool| {
        let (r, k) = (x.nrows() as isize, x.ncols() as isize);
        if t { (k, r, r, 1) } else { (r, k, 1, r) }
    };
    let (m, k, rsa, csa) = view(a, a_t);
    let (k2, n, rsb, csb) = view(b, b_t);
    assert!(
        k == k2 && c.nrows() as isize == m && c.ncols() as isize == n,
        "gemm shapes: {m}x{k} by {k2}x{n} into {}x{}",
        c.nrows(),
        c.ncols()
    );
    // SAFETY: the shapes were checked above, so every index the strides produce lies inside
    // the three matrices' storage; `c` is borrowed mutably and cannot alias `a` or `b`.
    unsafe {
        matrixmultiply::sgemm(
            m as usize,
            k as usize,
            n as usize,
            1.0,
            a.as_ptr(),
            rsa,
            csa,
            b.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            1,
            m,
        );
    }
}

fn row_sums(m: &DMatrix<f32>, out: &mut DVector<f32>) {
    let rows = m.nrows();
    out.fill(0.0);
    let o = out.as_mut_slice();
    for col in m.as_slice().chunks_exact(rows) {
        for (s, v) in o.iter_mut().zip(col) {
            *s += v;
        }
    }
}

/// Per-batch-size buffers of a forward and backward pass.
#[derive(Clone, Debug)]
pub struct Activations {
    z: Vec<DMatrix<f32>>,
    a: Vec<DMatrix<f32>>,
    dz: Vec<DMatrix<f32>>,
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
        }
    }
}

/// Gradients of every parameter, shaped like the network. Of the first layer only the
/// columns in `touched` (inputs non-zero in the last batch) can be non-zero.
#[derive(Clone, Debug)]
pub struct Gradients {
    /// dLoss/dW per layer.
    pub w: Vec<DMatrix<f32>>,
    /// dLoss/db per layer.
    pub b: Vec<DVector<f32>>,
    /// First-layer input columns with gradient in the last backward pass.
    pub touched: Vec<u32>,
    stamp: Vec<u32>,
    stamp_now: u32,
}

impl Gradients {
    /// Zero gradients for a network.
    pub fn zeros_like(net: &Mlp) -> Gradients {
        let inputs = net.sizes[0];
        Gradients {
            w: net
                .w
                .iter()
                .map(|w| DMatrix::zeros(w.nrows(), w.ncols()))
                .collect(),
            b: net.b.iter().map(|b| DVector::zeros(b.len())).collect(),
            touched: (0..inputs as u32).collect(),
            stamp: vec![0; inputs],
            stamp_now: 0,
        }
    }

    /// Global L2 norm over all parameters.
    pub fn norm(&self) -> f32 {
        let h0 = self.w[0].nrows();
        let g0 = self.w[0].as_slice();
        let first: f32 = self
            .touched
            .iter()
            .map(|&j| {
                g0[j as usize * h0..(j as usize + 1) * h0]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f32>()
            })
            .sum();
        let w: f32 = self.w[1..].iter().map(|m| m.norm_squared()).sum();
        let b: f32 = self.b.iter().map(|v| v.norm_squared()).sum();
        (first + w + b).sqrt()
    }

    /// Scales every gradient in place.
    pub fn scale(&mut self, k: f32) {
        let h0 = self.w[0].nrows();
        let g0 = self.w[0].as_mut_slice();
        for &j in &self.touched {
            g0[j as usize * h0..(j as usize + 1) * h0]
                .iter_mut()
                .for_each(|v| *v *= k);
        }
        self.w[1..].iter_mut().for_each(|m| *m *= k);
        self.b.iter_mut().for_each(|v| *v *= k);
    }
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
    m: Gradients,
    v: Gradients,
    t: i32,
}

impl Adam {
    /// Adam state for a network.
    pub fn new(net: &Mlp, lr: f32) -> Adam {
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            m: Gradients::zeros_like(net),
            v: Gradients::zeros_like(net),
            t: 0,
        }
    }

    /// One update of `net` with `grads`.
    pub fn step(&mut self, net: &mut Mlp, grads: &Gradients) {
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let step = self.lr * (1.0 - b2.powi(self.t)).sqrt() / (1.0 - b1.powi(self.t));
        let eps = self.eps;
        let update = |p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32]| {
            for i in 0..p.len() {
                m[i] = b1 * m[i] + (1.0 - b1) * g[i];
                v[i] = b2 * v[i] + (1.0 - b2) * g[i] * g[i];
                p[i] -= step * m[i] / (v[i].sqrt() + eps);
            }
        };
        // First layer lazily (as LazyAdam / SparseAdam): only the columns that received
        // gradient move, so a one-hot input of 900 cells costs one column per sample.
        let h0 = net.w[0].nrows();
        for &j in &grads.touched {
            let r = j as usize * h0..(j as usize + 1) * h0;
            update(
                &mut net.w[0].as_mut_slice()[r.clone()],
                &grads.w[0].as_slice()[r.clone()],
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
    use rand::SeedableRng;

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
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let net = Mlp::new(&[6, 5, 4, 3], 1.0, &mut rng);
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
                let mut minus = net.clone();
                minus.w[l].as_mut_slice()[i] -= h;
                let numeric = (loss(&plus, &x, &c) - loss(&minus, &x, &c)) / (2.0 * h as f64);
                let analytic = grads.w[l].as_slice()[i] as f64;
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
        assert_eq!(checked, 6 * 5 + 5 * 4 + 4 * 3);
        assert!(grads.norm() > 0.0);
    }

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
}
