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
//! Layers of at most eight outputs (the Q-value layer) run hand-written loops; wider layers
//! call `matrixmultiply::sgemm` (the kernel ndarray uses) directly, with strides standing in
//! for transposes. The forward, backward and Adam loops are compiled twice, for AVX2 and
//! portable SSE2, and chosen at run time; Rust never contracts a multiply and an add into an
//! FMA, so both compute the same bits. Adam flushes moments that would turn subnormal. The
//! measurements behind each choice are beside it and in the README's "Performance".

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
        if n == 1 {
            // A one-hot sample: two stores, not two calls of memcpy for one element each
            // (the calls were 7% of a `dqn` run's profile on `complex`).
            self.idx[dst] = other.idx[src];
            self.val[dst] = other.val[src];
        } else {
            self.idx[dst..dst + n].copy_from_slice(&other.idx[src..src + n]);
            self.val[dst..dst + n].copy_from_slice(&other.val[src..src + n]);
        }
        self.len[b] = n as u16;
    }
}

/// Layer sizes `[inputs, hidden..., outputs]` with weights `w[l]` (out x in) and biases `b[l]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    /// Weight matrices, `sizes[l+1] x sizes[l]`.
    w: Vec<DMatrix<f32>>,
    /// Bias vectors, `sizes[l+1]`.
    b: Vec<DVector<f32>>,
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
    fn weights_changed(&mut self) {
        for (w, t) in self.w.iter().zip(self.small_t.iter_mut()) {
            if !t.is_empty() {
                transpose_into(w, t);
            }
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

/// Layers with at most this many outputs (the 4 Q-values) use the kernels below; wider ones
/// go through `matrixmultiply::sgemm`. On the batch-64 gradient step of the default network
/// (`cargo bench --bench learner`, one run): 63.9 us with sgemm for the output layer, 104 us
/// with column-by-column kernels (a mispredicted branch per ReLU zero, and 4-long columns
/// that do not fill a vector register), and the figure in `docs/benchmarks/` with these.
const SMALL_LAYER_OUTPUTS: usize = 8;

/// `z = w a + b` for one dense layer over a batch (`a` is `in x batch`, `z` is `out x batch`).
/// A small layer is computed as dot products of `a`'s columns with the rows of `w`, kept
/// transposed in the contiguous columns of `wt` (`in x out`): sgemm packs both operands on every
/// call, which costs more than the 32k multiply-adds of a 128 x 4 layer at batch 64.
#[inline(always)]
fn dense_forward(
    w: &DMatrix<f32>,
    wt: &DMatrix<f32>,
    b: &DVector<f32>,
    a: &DMatrix<f32>,
    z: &mut DMatrix<f32>,
) {
    let out = w.nrows();
    if out > SMALL_LAYER_OUTPUTS {
        gemm(w, false, a, false, 0.0, z);
        for col in z.as_mut_slice().chunks_exact_mut(out) {
            for (c, b) in col.iter_mut().zip(b.as_slice()) {
                *c += b;
            }
        }
        return;
    }
    match out {
        1 => small_forward::<1>(wt, b, a, z),
        2 => small_forward::<2>(wt, b, a, z),
        3 => small_forward::<3>(wt, b, a, z),
        4 => small_forward::<4>(wt, b, a, z),
        5 => small_forward::<5>(wt, b, a, z),
        6 => small_forward::<6>(wt, b, a, z),
        7 => small_forward::<7>(wt, b, a, z),
        _ => small_forward::<8>(wt, b, a, z),
    }
}

/// [`dense_forward`] of a layer with exactly `OUT` outputs, from the transposed weights `wt`.
/// All outputs' dot products run at once, each in its own eight lanes: one dot alone is a chain
/// of dependent additions, and with `OUT` known the compiler keeps the `OUT` independent
/// chains in registers. Each output adds in the same order as [`dot`], so every `z` is
/// `b + dot(row, a)` bit for bit.
#[inline(always)]
fn small_forward<const OUT: usize>(
    wt: &DMatrix<f32>,
    b: &DVector<f32>,
    a: &DMatrix<f32>,
    z: &mut DMatrix<f32>,
) {
    for (z_s, a_s) in z
        .as_mut_slice()
        .chunks_exact_mut(OUT)
        .zip(a.as_slice().chunks_exact(wt.nrows()))
    {
        small_forward_sample::<OUT>(wt, b, a_s, z_s);
    }
}

/// [`small_forward`] of one sample: `z_s = b + wt^T a_s`.
#[inline(always)]
fn small_forward_sample<const OUT: usize>(
    wt: &DMatrix<f32>,
    b: &DVector<f32>,
    a_s: &[f32],
    z_s: &mut [f32],
) {
    const { assert!(OUT <= SMALL_LAYER_OUTPUTS) };
    let inputs = wt.nrows();
    let rows = wt.as_slice();
    let whole = inputs - inputs % LANES;
    let mut lanes = [[0.0f32; LANES]; OUT];
    let mut row_chunks: [_; OUT] =
        std::array::from_fn(|o| rows[o * inputs..o * inputs + whole].chunks_exact(LANES));
    for a8 in a_s[..whole].chunks_exact(LANES) {
        let a8: &[f32; LANES] = a8.try_into().expect("a chunk of LANES");
        for (acc, chunks) in lanes.iter_mut().zip(row_chunks.iter_mut()) {
            let w8: &[f32; LANES] = chunks
                .next()
                .and_then(|c| c.try_into().ok())
                .expect("rows as long as the input");
            for k in 0..LANES {
                acc[k] += w8[k] * a8[k];
            }
        }
    }
    for (o, (z, b)) in z_s.iter_mut().zip(b.iter()).enumerate() {
        let row = &rows[o * inputs..(o + 1) * inputs];
        let tail: f32 = row[whole..]
            .iter()
            .zip(&a_s[whole..])
            .map(|(w, a)| w * a)
            .sum();
        *z = b + (lanes[o].iter().sum::<f32>() + tail);
    }
}

/// The backward pass of one dense layer after [`dense_forward`] (whose `wt` it reuses): from
/// `dz` (`out x batch`) the weight gradient `g_w = dz a^T` (overwritten) and
/// `dz_prev = (w^T dz) * relu'(z_prev)`. In a small layer each non-zero of `dz` adds two
/// contiguous columns; the output layer's `dz` has one non-zero per sample (the action taken).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn dense_backward(
    w: &DMatrix<f32>,
    wt: &DMatrix<f32>,
    g_wt: &mut DMatrix<f32>,
    a_prev: &DMatrix<f32>,
    z_prev: &DMatrix<f32>,
    dz: &DMatrix<f32>,
    g_w: &mut DMatrix<f32>,
    dz_prev: &mut DMatrix<f32>,
) {
    let (out, inputs) = w.shape();
    if out > SMALL_LAYER_OUTPUTS {
        gemm(dz, false, a_prev, true, 0.0, g_w);
        gemm(w, true, dz, false, 0.0, dz_prev);
    } else {
        g_wt.as_mut_slice().fill(0.0);
        let (grad, rows) = (g_wt.as_mut_slice(), wt.as_slice());
        for ((dz_s, a_s), dp_s) in dz
            .as_slice()
            .chunks_exact(out)
            .zip(a_prev.as_slice().chunks_exact(inputs))
            .zip(dz_prev.as_mut_slice().chunks_exact_mut(inputs))
        {
            // dp_s = 0 + the first term written at once (0 + x, as adding to a cleared column
            // would give), then the rest added: no memset call per sample.
            let mut first = true;
            for (o, &d) in dz_s.iter().enumerate() {
                if d != 0.0 {
                    axpy(d, a_s, &mut grad[o * inputs..(o + 1) * inputs]);
                    let row = &rows[o * inputs..(o + 1) * inputs];
                    if first {
                        for (p, w) in dp_s.iter_mut().zip(row) {
                            *p = 0.0 + d * w;
                        }
                        first = false;
                    } else {
                        axpy(d, row, dp_s);
                    }
                }
            }
            if first {
                dp_s.fill(0.0);
            }
        }
        transpose_into(g_wt, g_w);
    }
    // relu' as a factor of 0 or 1, multiplied in: written as `if z <= 0 { d = 0 }` (or as a
    // select) this compiled to masked stores (`vmaskmovps`), which AMD's cores run as slow
    // microcode; on an AMD EPYC they were 38% of the backward pass's profile samples in a
    // `dqn` run on `complex`. For finite d the product differs only in the sign of a zero,
    // which every later sum (each starts from +0) absorbs, so the results are the same bits.
    for (d, z) in dz_prev.as_mut_slice().iter_mut().zip(z_prev.as_slice()) {
        *d *= if *z <= 0.0 { 0.0 } else { 1.0 };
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

/// `dst = src^T` over the column-major slices (nalgebra's `transpose_to` walks element by
/// element through its generic indexing).
#[inline(always)]
fn transpose_into(src: &DMatrix<f32>, dst: &mut DMatrix<f32>) {
    let (rows, cols) = src.shape();
    debug_assert_eq!(dst.shape(), (cols, rows));
    let d = dst.as_mut_slice();
    for (c, column) in src.as_slice().chunks_exact(rows).enumerate() {
        for (r, &v) in column.iter().enumerate() {
            d[c + r * cols] = v;
        }
    }
}

/// `y += k x`.
#[inline(always)]
fn axpy(k: f32, x: &[f32], y: &mut [f32]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += k * x;
    }
}

/// Asks the CPU to start loading the cache line holding `value`: a hint, with no effect on
/// results. For loops that read scattered memory whose addresses are known in advance.
#[inline(always)]
pub(crate) fn prefetch<T>(value: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults and reads nothing the program sees; the pointer is that
    // of a live reference.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
            (value as *const T).cast::<i8>(),
        )
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = value;
}

/// Lanes of the dot products: one AVX register of f32.
const LANES: usize = 8;

/// `x . y`, summed in eight lanes so that the compiler can keep them in one vector register.
#[inline(always)]
fn dot(x: &[f32], y: &[f32]) -> f32 {
    let mut lanes = [0.0f32; LANES];
    let (xc, yc) = (x.chunks_exact(LANES), y.chunks_exact(LANES));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (xs, ys) in xc.zip(yc) {
        for k in 0..LANES {
            lanes[k] += xs[k] * ys[k];
        }
    }
    let tail: f32 = xr.iter().zip(yr).map(|(a, b)| a * b).sum();
    lanes.iter().sum::<f32>() + tail
}

#[inline(always)]
fn row_sums(m: &DMatrix<f32>, out: &mut DVector<f32>) {
    let rows = m.nrows();
    out.as_mut_slice().fill(0.0);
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

/// Room for layer `l`'s transposed weights when the small-layer kernels use it (else empty).
fn small_transposed(sizes: &[usize], l: usize) -> DMatrix<f32> {
    if l > 0 && sizes[l + 1] <= SMALL_LAYER_OUTPUTS {
        DMatrix::zeros(sizes[l], sizes[l + 1])
    } else {
        DMatrix::zeros(0, 0)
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
        let Moments { mut w, b } = Moments::zeros_like(net);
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
    fn first_touched(&self) -> &[f32] {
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

/// Adam's moment estimates, shaped like the network.
#[derive(Clone, Debug)]
struct Moments {
    w: Vec<DMatrix<f32>>,
    b: Vec<DVector<f32>>,
}

impl Moments {
    fn zeros_like(net: &Mlp) -> Moments {
        Moments {
            w: net
                .w
                .iter()
                .map(|w| DMatrix::zeros(w.nrows(), w.ncols()))
                .collect(),
            b: net.b.iter().map(|b| DVector::zeros(b.len())).collect(),
        }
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
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            m: Moments::zeros_like(net),
            v: Moments::zeros_like(net),
            t: 0,
        }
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
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let step = self.lr * (1.0 - b2.powi(self.t)).sqrt() / (1.0 - b1.powi(self.t));
        let eps = self.eps;
        let update = |p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32]| {
            for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                let g = flush_tiny(g, TINY_GRADIENT);
                *m = flush_tiny(b1 * *m + (1.0 - b1) * g, TINY_MOMENT);
                *v = flush_tiny(b2 * *v + (1.0 - b2) * g * g, TINY_MOMENT);
                *p -= step * *m / (v.sqrt() + eps);
            }
        };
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
            let (mut net_a, mut net_b) = (net.clone(), net.clone());
            let (mut adam_a, mut adam_b) = (Adam::new(&net, 1e-2), Adam::new(&net, 1e-2));
            adam_a.step(&mut net_a, &grads_a);
            adam_b.step_portable(&mut net_b, &grads_b);
            net_b.weights_changed();
            assert_eq!(net_a, net_b, "Adam, {sizes:?}");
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
