//! What an episode draws: which training path (and direction) it drives, for
//! `train.path_sampling = "failures"` (the weights and the weighted draw, as plain functions
//! of the per-lane counts), and which robot, for `train.randomize`.

use crate::config::{DynamicsRandomize, RobotConfig, RobotModel};
use rand::Rng;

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

/// One robot from `rz` around `base`: the command delay (control periods), the lag
/// multiplier, the ICR factor, the model, then the cruise speed b_x (m/s, `None` when
/// `rz.b_x` is unset), drawn in that order from `rng`.
pub fn draw_robot(
    rz: &DynamicsRandomize,
    base: &RobotConfig,
    rng: &mut impl Rng,
) -> (RobotConfig, Option<f64>) {
    let mut robot = base.clone();
    robot.command_delay = rng.random_range(0..=rz.command_delay_max);
    let k = rng.random_range(rz.lag_scale[0]..=rz.lag_scale[1]);
    robot.lag_linear *= k;
    robot.lag_angular *= k;
    robot.icr_factor = rng.random_range(rz.icr_factor[0]..=rz.icr_factor[1]);
    if rng.random_bool(rz.mecanum_prob) {
        robot.model = RobotModel::Mecanum;
    }
    let b_x = rz.b_x.map(|[lo, hi]| rng.random_range(lo..=hi));
    (robot, b_x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::rng_for;

    #[test]
    fn a_drawn_robot_stays_in_its_ranges_and_repeats_with_its_seed() {
        let rz = DynamicsRandomize {
            enabled: true,
            command_delay_max: 3,
            lag_scale: [0.5, 3.0],
            icr_factor: [1.2, 1.8],
            mecanum_prob: 0.3,
            b_x: Some([0.3, 0.7]),
        };
        let base = RobotConfig::default();
        let mut delays = [0usize; 4];
        for i in 0..200 {
            let (r, b) = draw_robot(&rz, &base, &mut rng_for(1, 7, i));
            assert_eq!(
                (r.clone(), b),
                draw_robot(&rz, &base, &mut rng_for(1, 7, i))
            );
            delays[r.command_delay as usize] += 1;
            let k = r.lag_linear / base.lag_linear;
            assert!(
                (0.5..=3.0).contains(&k) && (r.lag_angular / base.lag_angular - k).abs() < 1e-9
            );
            assert!((1.2..=1.8).contains(&r.icr_factor));
            assert!(b.is_some_and(|b| (0.3..=0.7).contains(&b)));
        }
        assert!(
            delays.iter().all(|&n| n > 20),
            "every delay 0-3 is drawn: {delays:?}"
        );
    }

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
