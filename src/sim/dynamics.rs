//! Dynamics randomisation: one simulated robot drawn around the configured one from
//! `train.randomize` (command delay, actuator lags, skid-steer ICR factor, the mecanum model,
//! cruise speed). Training draws one per episode; `train.eval_robot = "randomized"` and
//! `sacpid tune --robots randomized` draw the same robots for every policy or candidate they
//! compare.

use crate::config::{DynamicsRandomize, RobotConfig, RobotModel};
use crate::seed::rng_for;
use rand::Rng;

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

/// The `draw`-th robot of a comparison seeded `seed` (seed stream 7): every policy or
/// candidate compared drives the same robots (`train.eval_robot = "randomized"`,
/// `sacpid tune --robots randomized`).
pub fn compared_robot(
    rz: &DynamicsRandomize,
    base: &RobotConfig,
    seed: u64,
    draw: u64,
) -> (RobotConfig, Option<f64>) {
    draw_robot(rz, base, &mut rng_for(seed, 7, draw))
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
