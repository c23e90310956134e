//! `Curves`: each run's per-episode series, read back from its `episodes.csv`, and
//! [`MeanCurve`], the one rule by which the figures and `curves.rrd` average them over runs.

use crate::input_file::{MAX_RUN_FILE_BYTES, read_regular_text};
use std::path::Path;

use anyhow::{Context, Result, anyhow};

use super::spread::Spread;

/// A run's per-episode series, read back from its `episodes.csv`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curves {
    /// Steps per episode.
    pub steps: Vec<f64>,
    /// Return per episode under the paper's reward table.
    pub return_paper: Vec<f64>,
}

impl Curves {
    /// Parses the `episodes.csv` written by `write_run_dir`, finding columns by header name.
    pub fn from_episodes_csv(text: &str) -> Result<Curves> {
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
        let column = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or_else(|| anyhow!("episodes.csv has no `{name}` column"))
        };
        let (steps_at, return_at) = (column("steps")?, column("return_paper")?);
        let mut curves = Curves::default();
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            let fields: Vec<&str> = line.split(',').collect();
            let number = |at: usize| -> Result<f64> {
                fields
                    .get(at)
                    .and_then(|f| f.parse().ok())
                    .ok_or_else(|| anyhow!("episodes.csv line {}: bad number", i + 2))
            };
            curves.steps.push(number(steps_at)?);
            curves.return_paper.push(number(return_at)?);
        }
        Ok(curves)
    }

    /// Reads `run_dir/episodes.csv`.
    pub fn load(run_dir: &Path) -> Result<Curves> {
        let path = run_dir.join("episodes.csv");
        let text = read_regular_text(&path, MAX_RUN_FILE_BYTES)
            .with_context(|| format!("cannot read {}", path.display()))?;
        Curves::from_episodes_csv(&text).with_context(|| path.display().to_string())
    }
}

/// The per-episode mean and sample standard deviation of several runs' series. It runs to
/// the longest run; each episode is averaged over the runs that reached it, and `runs` says
/// how many did, so a band over fewer runs is seen to be one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeanCurve {
    /// Mean per episode (index 0 is episode 1).
    pub mean: Vec<f64>,
    /// Sample standard deviation (n - 1) per episode; 0 where a single run contributes.
    pub std: Vec<f64>,
    /// How many runs contribute to each episode.
    pub runs: Vec<usize>,
}

impl MeanCurve {
    /// The mean curve of `series`, one slice per run.
    ///
    /// ```
    /// use rover_sim::eval::MeanCurve;
    /// let m = MeanCurve::over_runs([&[2.0, 4.0][..], &[4.0][..]]);
    /// assert_eq!((m.mean, m.runs), (vec![3.0, 4.0], vec![2, 1]));
    /// ```
    pub fn over_runs<'a>(series: impl IntoIterator<Item = &'a [f64]>) -> MeanCurve {
        let series: Vec<&[f64]> = series.into_iter().collect();
        let len = series.iter().map(|s| s.len()).max().unwrap_or(0);
        let mut curve = MeanCurve {
            mean: Vec::with_capacity(len),
            std: Vec::with_capacity(len),
            runs: Vec::with_capacity(len),
        };
        for episode in 0..len {
            // At least the longest run reaches every episode below `len`.
            let spread = Spread::of(series.iter().filter_map(|s| s.get(episode).copied()))
                .expect("some run reaches every episode before the longest run's end");
            curve.mean.push(spread.mean);
            curve.std.push(spread.std);
            curve.runs.push(spread.n);
        }
        curve
    }

    /// Number of episodes (the longest run's).
    pub fn len(&self) -> usize {
        self.mean.len()
    }

    /// Whether there are no episodes at all.
    pub fn is_empty(&self) -> bool {
        self.mean.is_empty()
    }

    /// The most runs that contribute to any episode (the number of runs averaged).
    pub fn max_runs(&self) -> usize {
        self.runs.iter().copied().max().unwrap_or(0)
    }

    /// The first episode (1-based) that fewer than [`Self::max_runs`] runs reached, if any.
    pub fn thinning_from(&self) -> Option<usize> {
        let all = self.max_runs();
        self.runs.iter().position(|&n| n < all).map(|i| i + 1)
    }

    /// Mean minus std per episode.
    pub fn low(&self) -> impl Iterator<Item = f64> + '_ {
        self.mean.iter().zip(&self.std).map(|(m, s)| m - s)
    }

    /// Mean plus std per episode.
    pub fn high(&self) -> impl Iterator<Item = f64> + '_ {
        self.mean.iter().zip(&self.std).map(|(m, s)| m + s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_are_read_by_column_name() {
        let csv = "episode,steps,return_train,return_paper,reached_goal\n1,12,-1.0,2.5,true\n2,8,0.5,1.5,false\n";
        let c = Curves::from_episodes_csv(csv).unwrap();
        assert_eq!(c.steps, [12.0, 8.0]);
        assert_eq!(c.return_paper, [2.5, 1.5]);
        assert!(Curves::from_episodes_csv("episode,steps\n1,2\n").is_err());
        assert!(Curves::from_episodes_csv("steps,return_paper\nx,1\n").is_err());
    }

    #[test]
    fn the_mean_runs_to_the_longest_run_over_the_runs_that_reach_each_episode() {
        // Three runs of 4, 2 and 3 episodes.
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [3.0, 6.0];
        let c = [5.0, 7.0, 9.0];
        let m = MeanCurve::over_runs([&a[..], &b[..], &c[..]]);
        // Episode 1: 1, 3, 5; episode 2: 2, 6, 7; episode 3: 3, 9; episode 4: 4 alone.
        assert_eq!(m.mean, [3.0, 5.0, 6.0, 4.0]);
        assert_eq!(m.runs, [3, 3, 2, 1]);
        // Sample std: sqrt(((-2)^2 + 0^2 + 2^2) / 2) = 2; sqrt((9 + 1 + 4) / 2) = sqrt(7);
        // sqrt((9 + 9) / 1) = sqrt(18); a single run has none.
        let expected = [2.0, 7f64.sqrt(), 18f64.sqrt(), 0.0];
        for (got, want) in m.std.iter().zip(expected) {
            assert!((got - want).abs() < 1e-12, "{got} != {want}");
        }
        assert_eq!((m.len(), m.max_runs(), m.thinning_from()), (4, 3, Some(3)));
        assert_eq!(m.low().next(), Some(1.0));
        assert_eq!(m.high().last(), Some(4.0));
    }

    #[test]
    fn runs_of_one_length_never_thin_and_no_runs_give_no_curve() {
        let m = MeanCurve::over_runs([&[1.0, 2.0][..], &[3.0, 4.0][..]]);
        assert_eq!((&m.mean[..], m.thinning_from()), (&[2.0, 3.0][..], None));
        let none = MeanCurve::over_runs(std::iter::empty::<&[f64]>());
        assert!(none.is_empty());
        assert_eq!((none.max_runs(), none.thinning_from()), (0, None));
    }
}
