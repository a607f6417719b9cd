//! Training curves like the paper's Figs 6-9 (smoothed success rate with the periodic
//! deterministic evaluation, episode return, mean |x4|), drawn from `metrics.csv` rows as
//! `sacpid train` writes them. Not the metrics themselves: those are the training loop's.

use super::plot::{self, Series};
use anyhow::Result;
use std::path::Path;

/// Header of `metrics.csv` (one row per training episode), which `sacpid train` writes and
/// the plots below read by column name.
pub const METRICS_HEADER: &str = "episode,env_steps,updates,success,status,steps,return,distance_m,velocity_mps,x4_abs_mean,\
loss_value,loss_critic,loss_actor,alpha,log_prob,kmp,kmi,kmd,kcp,kci,kcd,eval_success,path,wall_s";

/// Index of a `metrics.csv` column.
fn column(name: &str) -> usize {
    METRICS_HEADER
        .split(',')
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("metrics.csv has no column {name}"))
}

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
    let success = series(column("success"));
    let eval: Vec<(f64, f64)> = series(column("eval_success"));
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
    let ret = series(column("return"));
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
    let err = smooth(&series(column("x4_abs_mean")), 20);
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

    #[test]
    fn metrics_columns_are_found_by_name() {
        assert_eq!(column("episode"), 0);
        assert_eq!(column("success"), 3);
        assert_eq!(column("eval_success"), 21);
        assert_eq!(column("wall_s"), METRICS_HEADER.split(',').count() - 1);
    }
}
