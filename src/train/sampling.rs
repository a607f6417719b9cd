//! Which training path (and direction) an episode drives, for
//! `train.path_sampling = "failures"`: the weights and the weighted draw, as plain functions
//! of the per-lane counts. Which robot it drives, for `train.randomize`, is
//! [`crate::sim::dynamics::draw_robot`].

/// Sampling weights of `n` lanes for `train.path_sampling = "failures"`: half uniform, half
/// in proportion to each lane's Laplace-smoothed failure rate (failures + 1) / (episodes + 2).
/// Sums to 1.
pub fn failure_weights(stats: &[(u64, u64)], n: usize) -> Vec<f64> {
    let rate = |i: usize| {
        let (e, f) = stats.get(i).copied().unwrap_or((0, 0));
        (f as f64 + 1.0) / (e as f64 + 2.0)
    };
    let total: f64 = (0..n).map(rate).sum();
    (0..n)
        .map(|i| 0.5 / n as f64 + 0.5 * rate(i) / total)
        .collect()
}

/// The index whose cumulative weight first exceeds `u` in [0, 1), for weights that sum to 1
/// (the last one at rounding).
pub fn pick_weighted(w: &[f64], u: f64) -> usize {
    let mut acc = 0.0;
    for (i, wi) in w.iter().enumerate() {
        acc += wi;
        if u < acc {
            return i;
        }
    }
    w.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failing_lanes_are_drawn_more_and_none_below_half_its_share() {
        // Lane 0 never failed in 100 episodes, lane 1 failed 30 of 100, lane 2 is new.
        let w = failure_weights(&[(100, 0), (100, 30), (0, 0)], 3);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(w[1] > w[0] && w[2] > w[1], "{w:?}");
        assert!(w.iter().all(|&x| x >= 0.5 / 3.0), "{w:?}");
    }

    #[test]
    fn without_history_the_draw_is_uniform() {
        let w = failure_weights(&[], 4);
        assert!(w.iter().all(|&x| (x - 0.25).abs() < 1e-12), "{w:?}");
        assert_eq!(pick_weighted(&w, 0.0), 0);
        assert_eq!(pick_weighted(&w, 0.3), 1);
        assert_eq!(pick_weighted(&w, 0.999_999), 3);
        // Rounding never runs past the end.
        assert_eq!(pick_weighted(&[0.5, 0.5], 1.0), 1);
    }
}
