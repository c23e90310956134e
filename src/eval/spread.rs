//! `Spread`: the mean and sample standard deviation of a result over seeds or worlds, and
//! how every table writes it (`mean ± std`).

/// Mean and sample standard deviation (n - 1) of some values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// How many values.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their sample standard deviation (0 for a single value).
    pub std: f64,
}

impl Spread {
    /// The spread of `values`; `None` when there are none.
    ///
    /// ```
    /// use rover_sim::eval::Spread;
    /// let s = Spread::of([1.0, 2.0, 3.0]).unwrap();
    /// assert_eq!((s.n, s.mean, s.std), (3, 2.0, 1.0));
    /// assert!(Spread::of([]).is_none());
    /// ```
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Spread> {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let std = if n > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Some(Spread { n, mean, std })
    }

    /// `mean ± std` with `decimals` places; the mean alone for one value.
    pub fn cell(&self, decimals: usize) -> String {
        if self.n > 1 {
            format!("{:.*} ± {:.*}", decimals, self.mean, decimals, self.std)
        } else {
            format!("{:.*}", decimals, self.mean)
        }
    }
}
