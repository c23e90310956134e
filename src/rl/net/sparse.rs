//! `SparseBatch`: the network's input batches as (index, value) pairs per sample.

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
