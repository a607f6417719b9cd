//! How sure a table is: the Wilson score interval of a success rate, McNemar's exact test
//! for two controllers run on the same episodes, and seeded percentile-bootstrap intervals
//! of a mean and of a paired mean difference. Pure functions, no I/O.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// z of a two-sided 95 % normal interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Bootstrap resamples of [`bootstrap_mean`] and [`bootstrap_paired`].
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Wilson score 95 % interval (lower, upper) of `k` successes in `n` trials; (0, 1) for
/// n = 0. Unlike the normal interval it stays inside [0, 1] and is not empty at 0/n or n/n
/// (0 of 10: up to 0.28; 10 of 10: from 0.72).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n, z2) = (k.min(n) as f64, n as f64, Z95 * Z95);
    let p = k / n;
    let d = 1.0 + z2 / n;
    let c = (p + z2 / (2.0 * n)) / d;
    let h = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / d;
    ((c - h).max(0.0), (c + h).min(1.0))
}

/// Whether two Wilson intervals do not overlap (the rates are separable at 95 %, a
/// conservative reading for independent samples).
pub fn separated(a: (f64, f64), b: (f64, f64)) -> bool {
    a.1 < b.0 || b.1 < a.0
}

/// McNemar's exact two-sided p-value for paired outcomes: `b` episodes where only the first
/// controller succeeded, `c` where only the second did (ties carry no information). Under
/// the null each discordant episode is a fair coin: p = min(1, 2 P(X <= min(b, c))), X ~
/// Bin(b + c, 1/2); 1 when there are no discordant episodes.
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let k = b.min(c);
    // P(X <= k) in log space: n may be thousands.
    let ln_half_n = n as f64 * 0.5f64.ln();
    let mut ln_choose = 0.0; // ln C(n, 0)
    let mut tail = 0.0;
    for i in 0..=k {
        if i > 0 {
            ln_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        tail += (ln_choose + ln_half_n).exp();
    }
    (2.0 * tail).min(1.0)
}

/// Percentile-bootstrap 95 % interval of the mean of `xs` (`seed` fixes the resamples);
/// (mean, mean) for fewer than two values.
pub fn bootstrap_mean(xs: &[f64], seed: u64) -> (f64, f64) {
    let n = xs.len();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    if n < 2 {
        let m = mean(xs);
        return (m, m);
    }
    let mut rng = StdRng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..n).map(|_| xs[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (means.len() - 1) as f64).round()) as usize];
    (at(0.025), at(0.975))
}

/// Percentile-bootstrap 95 % interval of the mean paired difference `a[i] - b[i]` (the same
/// episodes, resampled together).
pub fn bootstrap_paired(a: &[f64], b: &[f64], seed: u64) -> (f64, f64) {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    bootstrap_mean(&d, seed)
}

/// A success rate as printed: `96.0% [86.5, 98.9]`.
pub fn rate_with_interval(k: usize, n: usize) -> String {
    let (lo, hi) = wilson(k, n);
    let p = if n == 0 { 0.0 } else { k as f64 / n as f64 };
    format!("{:.1}% [{:.1}, {:.1}]", 100.0 * p, 100.0 * lo, 100.0 * hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: (f64, f64), b: (f64, f64)) -> bool {
        (a.0 - b.0).abs() < 1e-4 && (a.1 - b.1).abs() < 1e-4
    }

    #[test]
    fn wilson_matches_known_values() {
        // Closed form at the ends: 0/n has upper z^2 / (n + z^2).
        assert!(close(wilson(0, 10), (0.0, 0.27753)));
        assert!(close(wilson(10, 10), (0.72247, 1.0)));
        assert!(close(wilson(5, 10), (0.23659, 0.76341)));
        // Wilson (1927) / Newcombe (1998)'s worked example, 81 of 263: 0.2553-0.3662.
        assert!(close(wilson(81, 263), (0.25529, 0.36621)));
        assert!(close(wilson(48, 50), (0.86540, 0.98896)));
        assert_eq!(wilson(0, 0), (0.0, 1.0));
        assert!(!separated(wilson(244, 250), wilson(246, 250)));
        assert!(separated(wilson(10, 50), wilson(45, 50)));
    }

    #[test]
    fn mcnemar_exact_matches_the_binomial() {
        // b = 1, c = 9: 2 (C(10,0) + C(10,1)) / 2^10 = 22 / 1024.
        assert!((mcnemar_exact(1, 9) - 22.0 / 1024.0).abs() < 1e-12);
        assert!((mcnemar_exact(9, 1) - 22.0 / 1024.0).abs() < 1e-12);
        // 0 vs 5: 2 / 32.
        assert!((mcnemar_exact(0, 5) - 0.0625).abs() < 1e-12);
        assert_eq!(mcnemar_exact(4, 4), 1.0);
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        // 3 vs 12: 2 (1 + 15 + 105 + 455) / 2^15.
        assert!((mcnemar_exact(3, 12) - 1152.0 / 32768.0).abs() < 1e-12);
        // Large n stays finite and in [0, 1].
        let p = mcnemar_exact(0, 2000);
        assert!((0.0..1e-300).contains(&p));
        assert!((mcnemar_exact(990, 1010) - 0.67).abs() < 0.02);
    }

    #[test]
    fn bootstrap_is_seeded_and_brackets_the_mean() {
        let xs: Vec<f64> = (0..40).map(|i| (i % 7) as f64 * 0.01).collect();
        let m = xs.iter().sum::<f64>() / 40.0;
        let (lo, hi) = bootstrap_mean(&xs, 1);
        assert!(lo < m && m < hi, "{lo} {m} {hi}");
        assert_eq!(bootstrap_mean(&xs, 1), (lo, hi));
        assert_eq!(bootstrap_mean(&[0.5], 1), (0.5, 0.5));
        // A constant difference has a zero-width interval at that difference.
        let b: Vec<f64> = xs.iter().map(|x| x - 0.02).collect();
        let (dl, dh) = bootstrap_paired(&xs, &b, 3);
        assert!((dl - 0.02).abs() < 1e-12 && (dh - 0.02).abs() < 1e-12);
        assert_eq!(rate_with_interval(48, 50), "96.0% [86.5, 98.9]");
    }
}
