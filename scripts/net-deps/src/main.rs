//! The whole-map planner's network (3 x 3 convolutions of 2 input channels to a log reward
//! `ρ = ln σ(·)` and a log propagation `π = ln σ(·)`, then K rounds of
//! `l = max(ρ, π + max over the 4 neighbours of l)`, then the Q-values `exp(l)` of 8 cells
//! and their gradient) written with candle and with burn, timed at the grid sides and rounds
//! of the main crate's `whole_map` bench. Both convolutions see both channels here (the
//! hand-written network's reward sees only its cell, its propagation only the blocked channel)
//! and padding is by zeros (the hand-written network drops the neighbours beyond its padding
//! ring): the same operations or more, not the same numbers. Prints one line per library,
//! side and pass.
//!
//!   net-deps SIDE:K [SIDE:K ...]
use std::time::Instant;

fn median_ms(mut f: impl FnMut()) -> f64 {
    f();
    let mut times: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

mod with_candle {
    use candle_core::{Device, Result, Tensor, Var};

    pub struct Net {
        x: Tensor,
        wr: Var,
        br: Var,
        wp: Var,
        bp: Var,
        idx: Tensor,
        weights: Tensor,
        n: usize,
    }

    impl Net {
        pub fn new(side: usize) -> Result<Net> {
            let dev = Device::Cpu;
            let n = side + 2;
            let idx: Vec<u32> = (0..8).map(|i| ((i + 1) * n + i + 1) as u32).collect();
            Ok(Net {
                x: Tensor::rand(0f32, 1f32, (1, 2, n, n), &dev)?,
                wr: Var::randn(0f32, 0.1, (1, 2, 3, 3), &dev)?,
                br: Var::zeros(1, candle_core::DType::F32, &dev)?,
                wp: Var::randn(0f32, 0.1, (1, 2, 3, 3), &dev)?,
                bp: Var::zeros(1, candle_core::DType::F32, &dev)?,
                idx: Tensor::new(idx.as_slice(), &dev)?,
                weights: Tensor::rand(-1f32, 1f32, 8, &dev)?,
                n,
            })
        }

        /// The loss sum_j w_j Q_j after `k` rounds.
        pub fn loss(&self, k: usize) -> Result<Tensor> {
            let n = self.n;
            let bias = |b: &Var| b.as_tensor().reshape((1, 1, 1, 1));
            let zr = self.x.conv2d(&self.wr, 1, 1, 1, 1)?.broadcast_add(&bias(&self.br)?)?;
            let zp = self.x.conv2d(&self.wp, 1, 1, 1, 1)?.broadcast_add(&bias(&self.bp)?)?;
            let r = candle_nn::ops::sigmoid(&zr)?.log()?;
            let p = candle_nn::ops::sigmoid(&zp)?.log()?;
            let mut v = r.clone();
            for _ in 0..k {
                let padded = v.pad_with_zeros(2, 1, 1)?.pad_with_zeros(3, 1, 1)?;
                let up = padded.narrow(2, 2, n)?.narrow(3, 1, n)?;
                let down = padded.narrow(2, 0, n)?.narrow(3, 1, n)?;
                let left = padded.narrow(2, 1, n)?.narrow(3, 0, n)?;
                let right = padded.narrow(2, 1, n)?.narrow(3, 2, n)?;
                let m = up.maximum(&down)?.maximum(&left.maximum(&right)?)?;
                v = r.maximum(&(&p + m)?)?;
            }
            let q = v.flatten_all()?.index_select(&self.idx, 0)?.exp()?;
            (q * &self.weights)?.sum_all()
        }

        pub fn forward(&self, k: usize) -> Result<f32> {
            self.loss(k)?.to_scalar::<f32>()
        }

        pub fn forward_backward(&self, k: usize) -> Result<f32> {
            let grads = self.loss(k)?.backward()?;
            let g = grads.get(self.wr.as_tensor()).expect("a gradient");
            g.sum_all()?.to_scalar::<f32>()
        }
    }
}

mod with_burn {
    use burn::tensor::module::conv2d;
    use burn::tensor::ops::ConvOptions;
    use burn::tensor::{Device, Distribution, Int, Tensor, activation::sigmoid};

    pub struct Net {
        x: Tensor<4>,
        wr: Tensor<4>,
        wp: Tensor<4>,
        idx: Tensor<1, Int>,
        weights: Tensor<1>,
        dev: Device,
        n: usize,
    }

    impl Net {
        /// On burn's pure-Rust CPU backend (flex), with autodiff.
        pub fn new(side: usize) -> Net {
            let dev = Device::flex().autodiff();
            let n = side + 2;
            let idx: Vec<i64> = (0..8).map(|i| ((i + 1) * n + i + 1) as i64).collect();
            Net {
                x: Tensor::random([1, 2, n, n], Distribution::Uniform(0.0, 1.0), &dev),
                wr: Tensor::random([1, 2, 3, 3], Distribution::Normal(0.0, 0.1), &dev)
                    .require_grad(),
                wp: Tensor::random([1, 2, 3, 3], Distribution::Normal(0.0, 0.1), &dev)
                    .require_grad(),
                idx: Tensor::from_ints(idx.as_slice(), &dev),
                weights: Tensor::random([8], Distribution::Uniform(-1.0, 1.0), &dev),
                dev,
                n,
            }
        }

        fn loss(&self, k: usize) -> Tensor<1> {
            let n = self.n;
            let options = || ConvOptions::new([1, 1], [1, 1], [1, 1], 1);
            let r = sigmoid(conv2d(self.x.clone(), self.wr.clone(), None, options())).log();
            let p = sigmoid(conv2d(self.x.clone(), self.wp.clone(), None, options())).log();
            let row = || Tensor::<4>::zeros([1, 1, 1, n], &self.dev);
            let col = || Tensor::<4>::zeros([1, 1, n, 1], &self.dev);
            let mut v = r.clone();
            for _ in 0..k {
                let up = Tensor::cat(vec![v.clone().slice([0..1, 0..1, 1..n, 0..n]), row()], 2);
                let down =
                    Tensor::cat(vec![row(), v.clone().slice([0..1, 0..1, 0..n - 1, 0..n])], 2);
                let left =
                    Tensor::cat(vec![col(), v.clone().slice([0..1, 0..1, 0..n, 0..n - 1])], 3);
                let right = Tensor::cat(vec![v.clone().slice([0..1, 0..1, 0..n, 1..n]), col()], 3);
                let m = up.max_pair(down).max_pair(left.max_pair(right));
                v = r.clone().max_pair(p.clone() + m);
            }
            let q = v.flatten::<1>(0, 3).select(0, self.idx.clone()).exp();
            (q * self.weights.clone()).sum()
        }

        pub fn forward(&self, k: usize) -> f32 {
            self.loss(k).into_scalar::<f32>()
        }

        pub fn forward_backward(&self, k: usize) -> f32 {
            let grads = self.loss(k).backward();
            self.wr.grad(&grads).expect("a gradient").sum().into_scalar::<f32>()
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sizes: Vec<(usize, usize)> = std::env::args()
        .skip(1)
        .map(|a| {
            let (s, k) = a.split_once(':').expect("SIDE:K");
            (s.parse().expect("a side"), k.parse().expect("iterations"))
        })
        .collect();
    for (side, k) in sizes {
        let net = with_candle::Net::new(side)?;
        let f = median_ms(|| {
            std::hint::black_box(net.forward(k).unwrap());
        });
        let fb = median_ms(|| {
            std::hint::black_box(net.forward_backward(k).unwrap());
        });
        println!("candle {side}x{side} K={k}: q-map {f:.3} ms, forward+backward {fb:.3} ms");
        let net = with_burn::Net::new(side);
        let f = median_ms(|| {
            std::hint::black_box(net.forward(k));
        });
        let fb = median_ms(|| {
            std::hint::black_box(net.forward_backward(k));
        });
        println!("burn {side}x{side} K={k}: q-map {f:.3} ms, forward+backward {fb:.3} ms");
    }
    Ok(())
}
