//! The dense loops under the network: the layer products (`matrixmultiply::sgemm` for wide
//! layers, hand-written loops for the small output layer), dot products in eight lanes, and a
//! prefetch hint. Each is `#[inline(always)]` so that it is compiled into both the AVX2 and
//! the portable build of its caller.

use rapier2d::na::{DMatrix, DVector};

/// Layers with at most this many outputs (the 4 Q-values) use the kernels below; wider ones
/// go through `matrixmultiply::sgemm`. On the batch-64 gradient step of the default network
/// (`cargo bench --bench learner`, one run): 63.9 us with sgemm for the output layer, 104 us
/// with column-by-column kernels (a mispredicted branch per ReLU zero, and 4-long columns
/// that do not fill a vector register), and the figure in `docs/benchmarks/` with these.
pub(super) const SMALL_LAYER_OUTPUTS: usize = 8;

/// `z = w a + b` for one dense layer over a batch (`a` is `in x batch`, `z` is `out x batch`).
/// A small layer is computed as dot products of `a`'s columns with the rows of `w`, kept
/// transposed in the contiguous columns of `wt` (`in x out`): sgemm packs both operands on every
/// call, which costs more than the 32k multiply-adds of a 128 x 4 layer at batch 64.
#[inline(always)]
pub(super) fn dense_forward(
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
pub(super) fn small_forward<const OUT: usize>(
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
pub(super) fn small_forward_sample<const OUT: usize>(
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
pub(super) fn dense_backward(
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
pub(super) fn gemm(
    a: &DMatrix<f32>,
    a_t: bool,
    b: &DMatrix<f32>,
    b_t: bool,
    beta: f32,
    c: &mut DMatrix<f32>,
) {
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
pub(super) fn transpose_into(src: &DMatrix<f32>, dst: &mut DMatrix<f32>) {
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
pub(super) fn axpy(k: f32, x: &[f32], y: &mut [f32]) {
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
pub(super) fn dot(x: &[f32], y: &[f32]) -> f32 {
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
pub(super) fn row_sums(m: &DMatrix<f32>, out: &mut DVector<f32>) {
    let rows = m.nrows();
    out.as_mut_slice().fill(0.0);
    let o = out.as_mut_slice();
    for col in m.as_slice().chunks_exact(rows) {
        for (s, v) in o.iter_mut().zip(col) {
            *s += v;
        }
    }
}

/// Room for layer `l`'s transposed weights when the small-layer kernels use it (else empty).
pub(super) fn small_transposed(sizes: &[usize], l: usize) -> DMatrix<f32> {
    if l > 0 && sizes[l + 1] <= SMALL_LAYER_OUTPUTS {
        DMatrix::zeros(sizes[l], sizes[l + 1])
    } else {
        DMatrix::zeros(0, 0)
    }
}
