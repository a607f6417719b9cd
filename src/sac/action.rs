//! The action map: the policy's six squashed actions in [-1, 1] to the six PID gains
//! K_t = [k_mp, k_mi, k_md, k_cp, k_ci, k_cd] inside the gain box `sac.gain_ranges`, anchored
//! (a = 0 is `sac.gain_anchor`) or linear (`sac.action_map`, paper section 3.2).

use crate::config::{ActionMap, SacConfig};
use crate::control::Gains;

/// Action entries: one per gain of the dual PID.
pub const ACT: usize = 6;

/// Map squashed actions in [-1, 1] into the gain box of `sac` (see `SacConfig::action_map`).
pub fn gains_from_action(a: &[f32; ACT], sac: &SacConfig) -> Gains {
    let mut g = [0.0; ACT];
    for i in 0..ACT {
        let (lo, hi) = (sac.gain_ranges[i][0], sac.gain_ranges[i][1]);
        let a = (a[i] as f64).clamp(-1.0, 1.0);
        g[i] = match sac.action_map {
            ActionMap::Linear => lo + (a + 1.0) * 0.5 * (hi - lo),
            ActionMap::Anchored => {
                let c = sac.gain_anchor[i];
                if a >= 0.0 {
                    c + a * (hi - c)
                } else {
                    c + a * (c - lo)
                }
            }
        };
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchored_map_puts_zero_at_the_anchor_and_reaches_both_bounds() {
        let sac = SacConfig::default();
        assert_eq!(gains_from_action(&[0.0; ACT], &sac), sac.gain_anchor);
        let lo = gains_from_action(&[-1.0; ACT], &sac);
        let hi = gains_from_action(&[1.0; ACT], &sac);
        for i in 0..ACT {
            assert_eq!(lo[i], sac.gain_ranges[i][0]);
            assert_eq!(hi[i], sac.gain_ranges[i][1]);
        }
        // Monotone on both sides of the anchor.
        let half = gains_from_action(&[0.5; ACT], &sac);
        assert!((0..ACT).all(|i| sac.gain_anchor[i] < half[i] && half[i] < hi[i]));
    }

    #[test]
    fn an_anchor_on_a_bound_is_accepted_and_makes_that_side_flat() {
        let mut cfg = crate::config::Config::default();
        cfg.sac.gain_anchor[4] = cfg.sac.gain_ranges[4][0]; // k_ci = 0, as tuned fixed gains have
        assert!(cfg.validate().is_ok());
        let g = |a: f32| gains_from_action(&[a; ACT], &cfg.sac)[4];
        assert_eq!((g(-1.0), g(-0.3), g(0.0)), (0.0, 0.0, 0.0));
        assert_eq!(g(1.0), cfg.sac.gain_ranges[4][1]);
        cfg.sac.gain_anchor[4] = -0.01;
        let err = cfg.validate().unwrap_err();
        assert!(err.contains("sac.gain_anchor[4]"), "{err}");
    }

    #[test]
    fn linear_map_puts_zero_at_the_box_centre() {
        let sac = SacConfig {
            action_map: ActionMap::Linear,
            ..SacConfig::default()
        };
        let g = gains_from_action(&[0.0; ACT], &sac);
        for (gi, r) in g.iter().zip(&sac.gain_ranges) {
            assert!((gi - 0.5 * (r[0] + r[1])).abs() < 1e-12);
        }
    }
}
