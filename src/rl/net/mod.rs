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
//!
//! The files: `sparse` (the input batches), `mlp` (the network, its buffers and gradients),
//! `kernels` (the dense products and loops), `adam` (the optimiser).

mod adam;
mod kernels;
mod mlp;
mod sparse;

pub use adam::Adam;
pub(crate) use kernels::prefetch;
pub use mlp::{Activations, Gradients, Mlp};
pub use sparse::SparseBatch;
