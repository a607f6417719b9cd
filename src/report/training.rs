//! Training curves like the paper's Figs 6-9 (smoothed success rate with the periodic
//! deterministic evaluation, episode return, mean |x4|), drawn from `metrics.csv` rows as
//! `sacpid train` writes them. Not the metrics themselves: those are the training loop's.

use super::plot::{self, Series};
use anyhow::Result;
use std::path::Path;

/// Trailing mean over the last `k` points.
fn smooth(v: &[(f64, f64)], k: usize) -> Vec<(f64, f64)> {
    (0..v.len())
        .map(|i| {
            let lo = i.saturating_sub(k - 1);
            let w = &v[lo..=i];
            (v[i].0, w.iter().map(|p| p.1).sum::<f64>() / w.len() as f64)
        })
        .collect()
}

/// The paper's Figs 6-9 style curves from metrics.csv rows.
pub fn plots(dir: &Path, rows: &[String], name: &str) -> Result<()> {
    let col = |r: &str, i: usize| r.split(',').nth(i).and_then(|x| x.parse::<f64>().ok());
    let series = |i: usize| -> Vec<(f64, f64)> {
        rows.iter()
            .filter_map(|r| Some((col(r, 0)?, col(r, i)?)))
            .collect()
    };
    let success = series(3);
    let eval: Vec<(f64, f64)> = series(21);
    let s_success = smooth(&success, 20);
    let mut sets = vec![Series {
        label: "smoothed success rate (20 episodes)",
        points: &s_success,
    }];
    if !eval.is_empty() {
        sets.push(Series {
            label: "deterministic evaluation",
            points: &eval,
        });
    }
    plot::series_png(
        &format!("{name}: success rate"),
        "episode",
        "success rate",
        &sets,
        &dir.join("success.png"),
    )?;
    let ret = series(6);
    let s_ret = smooth(&ret, 20);
    plot::series_png(
        &format!("{name}: episode return"),
        "episode",
        "return",
        &[
            Series {
                label: "return",
                points: &ret,
            },
            Series {
                label: "smoothed (20)",
                points: &s_ret,
            },
        ],
        &dir.join("return.png"),
    )?;
    let err = smooth(&series(9), 20);
    plot::series_png(
        &format!("{name}: error |x4|"),
        "episode",
        "mean |x4| (smoothed, 20)",
        &[Series {
            label: "smoothed error",
            points: &err,
        }],
        &dir.join("error.png"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_is_the_trailing_mean_over_k_points() {
        let v: Vec<(f64, f64)> = (0..5).map(|i| (i as f64, i as f64)).collect();
        let s = smooth(&v, 3);
        let ys: Vec<f64> = s.iter().map(|p| p.1).collect();
        assert_eq!(ys, vec![0.0, 0.5, 1.0, 2.0, 3.0]);
        assert_eq!(s[4].0, 4.0);
    }
}
