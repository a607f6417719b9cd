//! Fuzzy gain scheduling (paper Appendix B): two Mamdani controllers with the same rules, one
//! on (x4, dx4) giving K_m = (k_mp, k_mi, k_md), one on (e_c, de_c) giving K_c.
//!
//! Inputs in [-1, 1] are scaled to the universe [-3, 3] (and clamped). Every variable has 7
//! triangular sets NB, NM, NS, ZO, PS, PM, PB centred at -3..3 with half-width 1. The rule
//! tables are the classic 7 x 7 kp/ki/kd tables of fuzzy self-tuning PID (Liu Jinkun,
//! "Advanced PID control", the variant with Kp PB at (NB, NB)), written as data below: row = error
//! set, column = error-change set. Inference: min for AND, min (clipping) for implication,
//! max aggregation, centroid defuzzification on a 0.1 grid over [-3, 3]. The crisp output
//! u in [-3, 3] maps linearly onto the gain's range of Table B (lo at -3, hi at +3).

/// Set indices 0..7 = NB..PB.
const NB: u8 = 0;
const NM: u8 = 1;
const NS: u8 = 2;
const ZO: u8 = 3;
const PS: u8 = 4;
const PM: u8 = 5;
const PB: u8 = 6;

/// Consequent set of kp for (error set, error-change set).
pub const KP_RULES: [[u8; 7]; 7] = [
    [PB, PB, PM, PM, PS, ZO, ZO],
    [PB, PB, PM, PS, PS, ZO, NS],
    [PM, PM, PM, PS, ZO, NS, NS],
    [PM, PM, PS, ZO, NS, NM, NM],
    [PS, PS, ZO, NS, NS, NM, NM],
    [PS, ZO, NS, NM, NM, NM, NB],
    [ZO, ZO, NM, NM, NM, NB, NB],
];
/// Consequent set of ki.
pub const KI_RULES: [[u8; 7]; 7] = [
    [NB, NB, NM, NM, NS, ZO, ZO],
    [NB, NB, NM, NS, NS, ZO, ZO],
    [NB, NM, NS, NS, ZO, PS, PS],
    [NM, NM, NS, ZO, PS, PM, PM],
    [NM, NS, ZO, PS, PS, PM, PB],
    [ZO, ZO, PS, PS, PM, PB, PB],
    [ZO, ZO, PS, PM, PM, PB, PB],
];
/// Consequent set of kd.
pub const KD_RULES: [[u8; 7]; 7] = [
    [PS, NS, NB, NB, NB, NM, PS],
    [PS, NS, NB, NM, NM, NS, ZO],
    [ZO, NS, NM, NM, NS, NS, ZO],
    [ZO, NS, NS, NS, NS, NS, ZO],
    [ZO, ZO, ZO, ZO, ZO, ZO, ZO],
    [PB, NS, PS, PS, PS, PS, PB],
    [PB, PM, PM, PM, PS, PS, PB],
];

/// Membership of universe value `x` in set `k` (triangle centred at k - 3, half-width 1).
#[inline]
pub fn membership(x: f64, k: u8) -> f64 {
    (1.0 - (x - (k as f64 - 3.0)).abs()).max(0.0)
}

/// The (at most two) sets an input fires, with their memberships.
#[inline]
pub fn fuzzify(x: f64) -> [(u8, f64); 2] {
    let x = x.clamp(-3.0, 3.0);
    let lo = ((x + 3.0).floor() as i64).clamp(0, 5) as u8;
    [(lo, membership(x, lo)), (lo + 1, membership(x, lo + 1))]
}

/// Centroid over the 61-point grid of the union of consequent sets clipped at their strengths.
pub fn centroid(fired: &[(u8, f64)]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..=60 {
        let x = -3.0 + i as f64 * 0.1;
        let mut mu = 0.0f64;
        for &(set, strength) in fired {
            mu = mu.max(strength.min(membership(x, set)));
        }
        num += mu * x;
        den += mu;
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// One Mamdani controller: two inputs in [-1, 1] to three crisp outputs in [-3, 3].
pub fn infer(e: f64, de: f64) -> [f64; 3] {
    let fe = fuzzify(e * 3.0);
    let fd = fuzzify(de * 3.0);
    let tables = [&KP_RULES, &KI_RULES, &KD_RULES];
    let mut out = [0.0; 3];
    for (o, table) in out.iter_mut().zip(tables) {
        let mut fired = [(0u8, 0.0f64); 4];
        let mut n = 0;
        for &(i, mi) in &fe {
            for &(j, mj) in &fd {
                let w = mi.min(mj);
                if w > 0.0 {
                    fired[n] = (table[i as usize][j as usize], w);
                    n += 1;
                }
            }
        }
        *o = centroid(&fired[..n]);
    }
    out
}

/// Map a crisp output in [-3, 3] onto [lo, hi].
#[inline]
pub fn to_range(u: f64, r: [f64; 2]) -> f64 {
    r[0] + (u + 3.0) / 6.0 * (r[1] - r[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memberships_of_a_point_between_two_sets_sum_to_one() {
        let f = fuzzify(0.3);
        assert_eq!(f[0].0, ZO);
        assert_eq!(f[1].0, PS);
        assert!((f[0].1 - 0.7).abs() < 1e-12 && (f[1].1 - 0.3).abs() < 1e-12);
        // Clamped beyond the universe: fully PB.
        let f = fuzzify(5.0);
        assert_eq!((f[1].0, f[1].1), (PB, 1.0));
    }

    #[test]
    fn centroid_of_symmetric_clipped_sets_is_their_centre() {
        assert!(centroid(&[(ZO, 1.0)]).abs() < 1e-12);
        assert!((centroid(&[(PS, 0.5)]) - 1.0).abs() < 1e-9);
        // Two equally clipped neighbours: symmetric about 0.5.
        assert!((centroid(&[(ZO, 0.5), (PS, 0.5)]) - 0.5).abs() < 1e-9);
    }

    #[test]
    fn zero_error_fires_the_centre_rule_only() {
        // (ZO, ZO): kp ZO -> 0, ki ZO -> 0, kd NS -> -1 (a single full-strength rule).
        let u = infer(0.0, 0.0);
        assert!(
            u[0].abs() < 1e-9 && u[1].abs() < 1e-9 && (u[2] + 1.0).abs() < 1e-9,
            "{u:?}"
        );
        assert!(to_range(u[0], [-20.0, 20.0]).abs() < 1e-9);
        assert!((to_range(u[1], [0.0, 0.5]) - 0.25).abs() < 1e-9);
    }

    #[test]
    fn hand_worked_two_rule_case() {
        // e = 0 (ZO), de = 1/6 -> universe 0.5: ZO 0.5 and PS 0.5.
        // kp rules (ZO,ZO) = ZO, (ZO,PS) = NS, both at 0.5: union of ZO and NS clipped at
        // 0.5, symmetric about -0.5.
        let u = infer(0.0, 1.0 / 6.0);
        assert!((u[0] + 0.5).abs() < 1e-9, "{u:?}");
        // ki rules: ZO and PS at 0.5 -> 0.5; kd rules: NS and NS -> -1.
        assert!((u[1] - 0.5).abs() < 1e-9, "{u:?}");
        assert!((u[2] + 1.0).abs() < 1e-9, "{u:?}");
    }
}
