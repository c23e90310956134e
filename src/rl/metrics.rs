//! The convergence metrics (docs/metrics.md), computed from the per-episode records.

/// First episode (1-based) after which the trailing `window`-episode mean stays within
/// `max(floor, 0.1 |L_f|)` of `L_f`, the mean of the last 10% of episodes; `None` when the
/// run never settles (the mean is out of band at the end, or the run is shorter than the window).
pub fn convergence_episode(series: &[f64], window: usize, floor: f64) -> Option<usize> {
    let n = series.len();
    if n < window || window == 0 {
        return None;
    }
    let tail = (n / 10).max(1);
    let final_level = series[n - tail..].iter().sum::<f64>() / tail as f64;
    let band = floor.max(0.1 * final_level.abs());
    let mut sum: f64 = series[..window].iter().sum();
    let mut moving = Vec::with_capacity(n - window + 1);
    moving.push(sum / window as f64);
    for i in window..n {
        sum += series[i] - series[i - window];
        moving.push(sum / window as f64);
    }
    // moving[k] is the mean of episodes k+1 ..= k+window (1-based); it ends at episode k+window.
    let last_out = moving.iter().rposition(|m| (m - final_level).abs() > band);
    match last_out {
        None => Some(window),
        Some(k) if k + 1 < moving.len() => Some(k + 1 + window),
        Some(_) => None,
    }
}

/// Step convergence: window 20, band max(2, 0.1 L_f).
pub fn step_convergence(steps: &[f64]) -> Option<usize> {
    convergence_episode(steps, 20, 2.0)
}

/// Reward convergence: window 20, band max(0.5, 0.1 |R_f|).
pub fn reward_convergence(returns: &[f64]) -> Option<usize> {
    convergence_episode(returns, 20, 0.5)
}

/// Mean return from the (1-based) convergence episode on.
pub fn average_after(returns: &[f64], episode: Option<usize>) -> Option<f64> {
    let from = episode?.checked_sub(1)?;
    let rest = returns.get(from..)?;
    (!rest.is_empty()).then(|| rest.iter().sum::<f64>() / rest.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_series_converges_where_its_moving_mean_enters_the_band() {
        // 100 episodes of 200 steps, then 200 of 40: L_f = 40, band = 4.
        let mut s = vec![200.0; 100];
        s.extend(vec![40.0; 200]);
        // The 20-mean ending at episode e is in band once at most 0 of its episodes are 200s
        // (one 200 adds 8 to the mean): first in band at episode 120.
        assert_eq!(step_convergence(&s), Some(120));
    }

    #[test]
    fn a_series_that_leaves_the_band_at_the_end_never_converged() {
        let mut s = vec![40.0; 100];
        s.extend(vec![400.0; 5]);
        s.extend(vec![40.0; 5]);
        // L_f over the last 11 = (5*400 + 6*40)/11 ~ 203.6; the final means are out of band.
        assert_eq!(step_convergence(&s), None);
        assert_eq!(step_convergence(&[1.0; 5]), None, "shorter than the window");
    }

    #[test]
    fn flat_series_converges_at_the_first_full_window_and_average_counts_from_there() {
        let r = vec![8.9; 50];
        assert_eq!(reward_convergence(&r), Some(20));
        let avg = average_after(&r, Some(20)).unwrap();
        assert!((avg - 8.9).abs() < 1e-9);
        assert_eq!(average_after(&r, None), None);
    }
}
