//! Two controllers on the same episodes (same path, same seeds): the paired comparison
//! `compare` prints. Successes by McNemar's exact test on the discordant episodes, |x4| by a
//! bootstrap interval of the per-episode difference.

use crate::episode::EpisodeMetrics;
use crate::stats::{bootstrap_paired, mcnemar_exact};
use serde::Serialize;
use std::fmt::Write as _;

/// `a` against `b` on one path.
#[derive(Debug, Clone, Serialize)]
pub struct Paired {
    pub path: String,
    pub a: String,
    pub b: String,
    /// Episodes (pairs with the same seed).
    pub episodes: usize,
    /// Episodes only `a` completed, and only `b`.
    pub only_a: usize,
    pub only_b: usize,
    /// McNemar's exact two-sided p of the success difference.
    pub p_value: f64,
    /// Mean per-episode |x4| difference a - b, and its bootstrap 95 % interval.
    pub x4_diff_mean: f64,
    pub x4_diff_ci: [f64; 2],
}

/// Pair the episodes of `a` and `b` by seed (episodes without a partner are left out).
pub fn pair(
    path: &str,
    (na, a): (&str, &[EpisodeMetrics]),
    (nb, b): (&str, &[EpisodeMetrics]),
) -> Paired {
    let pairs: Vec<(&EpisodeMetrics, &EpisodeMetrics)> = a
        .iter()
        .filter_map(|x| b.iter().find(|y| y.seed == x.seed).map(|y| (x, y)))
        .collect();
    let only_a = pairs
        .iter()
        .filter(|(x, y)| x.success && !y.success)
        .count();
    let only_b = pairs
        .iter()
        .filter(|(x, y)| !x.success && y.success)
        .count();
    let xa: Vec<f64> = pairs.iter().map(|(x, _)| x.x4_abs_mean).collect();
    let xb: Vec<f64> = pairs.iter().map(|(_, y)| y.x4_abs_mean).collect();
    let n = pairs.len().max(1) as f64;
    let diff = xa.iter().zip(&xb).map(|(x, y)| x - y).sum::<f64>() / n;
    let seed = pairs.first().map_or(0, |(x, _)| x.seed);
    let (lo, hi) = bootstrap_paired(&xa, &xb, seed);
    Paired {
        path: path.to_string(),
        a: na.to_string(),
        b: nb.to_string(),
        episodes: pairs.len(),
        only_a,
        only_b,
        p_value: mcnemar_exact(only_a, only_b),
        x4_diff_mean: diff,
        x4_diff_ci: [lo, hi],
    }
}

/// The paired table as text.
pub fn table(rows: &[Paired]) -> String {
    let pw = rows.iter().map(|r| r.path.len()).max().unwrap_or(0).max(4);
    let mut t = format!(
        "{:<pw$} {:<24} {:>5} {:>7} {:>7} {:>9} {:>10} {:>22}\n",
        "path",
        "pair (a vs b)",
        "pairs",
        "only a",
        "only b",
        "McNemar p",
        "|x4| a-b",
        "95% interval"
    );
    for r in rows {
        let pair = format!("{} vs {}", r.a, r.b);
        let _ = writeln!(
            t,
            "{:<pw$} {:<24} {:>5} {:>7} {:>7} {:>9.3} {:>+10.4} {:>22}",
            r.path,
            pair,
            r.episodes,
            r.only_a,
            r.only_b,
            r.p_value,
            r.x4_diff_mean,
            format!("[{:+.4}, {:+.4}]", r.x4_diff_ci[0], r.x4_diff_ci[1])
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Status;

    fn ep(seed: u64, success: bool, x4: f64) -> EpisodeMetrics {
        EpisodeMetrics {
            seed,
            status: if success {
                Status::Goal
            } else {
                Status::OffLine
            },
            success,
            steps: 1,
            time: 1.0,
            distance: 1.0,
            velocity: 0.3,
            x4_abs_mean: x4,
            x4_abs_max: x4,
            ret: 0.0,
            iteration_us: 1.0,
            fork_frames: 0,
            fork_captured: 0,
        }
    }

    #[test]
    fn pairs_by_seed_and_counts_discordant_episodes() {
        let a: Vec<_> = (1..=10).map(|s| ep(s, true, 0.05)).collect();
        let mut b: Vec<_> = (1..=10).map(|s| ep(s, s > 9, 0.07)).collect();
        b.reverse(); // pairing is by seed, not position
        let p = pair("p", ("a", &a), ("b", &b));
        assert_eq!((p.episodes, p.only_a, p.only_b), (10, 9, 0));
        assert!((p.p_value - 2.0 / 512.0).abs() < 1e-12);
        assert!((p.x4_diff_mean + 0.02).abs() < 1e-12);
        assert!((p.x4_diff_ci[0] + 0.02).abs() < 1e-12 && (p.x4_diff_ci[1] + 0.02).abs() < 1e-12);
        assert!(table(&[p]).contains("a vs b"));
    }
}
