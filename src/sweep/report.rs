//! `sacpid sweep report RUNS_DIR`: every finished task of a sweep folder (its `point.toml` and
//! `eval/results.json`), grouped by configuration: per evaluation path the successes pooled
//! over seeds with their Wilson 95 % interval, the mean |x4| with a bootstrap 95 % interval
//! across seeds (one value per run), the velocity; the best row marked only where its
//! interval separates from the next. The same folder layout locally and on Slurm.

use crate::stats::{bootstrap_mean, separated, wilson};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One configuration on one evaluation path, pooled over its runs.
#[derive(Debug, Clone, Serialize)]
pub struct ReportRow {
    pub path: String,
    pub configuration: String,
    /// Finished runs (seeds) pooled.
    pub runs: usize,
    pub successes: usize,
    pub episodes: usize,
    pub success_rate: f64,
    pub success_ci: [f64; 2],
    /// Mean over runs of each run's mean |x4|, and the bootstrap interval across runs.
    pub x4_abs_mean: f64,
    pub x4_ci: [f64; 2],
    pub velocity_mean: f64,
    /// Best on this path and separated from the next at 95 % (Wilson intervals disjoint).
    pub best: bool,
}

#[derive(Deserialize)]
struct PointFile {
    label: String,
}

#[derive(Deserialize)]
struct EvalRow {
    path: String,
    episodes: usize,
    successes: usize,
    x4_abs_mean: f64,
    velocity_mean: f64,
}

#[derive(Deserialize)]
struct Results {
    rows: Vec<EvalRow>,
}

/// The finished runs under `dir`: (configuration, its evaluation rows), sorted by folder.
fn finished(dir: &Path) -> Result<Vec<(String, Vec<EvalRow>)>> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("reading sweep folder {}", dir.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("point.toml").is_file() && p.join("eval/results.json").is_file())
        .collect();
    entries.sort();
    let mut out = Vec::new();
    for p in entries {
        let pf = p.join("point.toml");
        let point: PointFile = toml::from_str(&std::fs::read_to_string(&pf)?)
            .with_context(|| format!("{}: not a sweep point", pf.display()))?;
        let rf = p.join("eval/results.json");
        let r: Results = serde_json::from_str(&std::fs::read_to_string(&rf)?)
            .with_context(|| format!("{}: not eval results", rf.display()))?;
        out.push((point.label, r.rows));
    }
    Ok(out)
}

/// Pool the finished runs of `dir` into rows, per path in first-seen order, configurations
/// sorted best first (success rate, then mean |x4|).
pub fn collect(dir: &Path) -> Result<Vec<ReportRow>> {
    let runs = finished(dir)?;
    // path -> configuration -> per-run (successes, episodes, x4, velocity)
    let mut paths: Vec<String> = Vec::new();
    let mut by: BTreeMap<(String, String), Vec<(usize, usize, f64, f64)>> = BTreeMap::new();
    for (label, rows) in &runs {
        for r in rows {
            if !paths.contains(&r.path) {
                paths.push(r.path.clone());
            }
            by.entry((r.path.clone(), label.clone()))
                .or_default()
                .push((r.successes, r.episodes, r.x4_abs_mean, r.velocity_mean));
        }
    }
    let mut out = Vec::new();
    for (pi, path) in paths.iter().enumerate() {
        let mut rows: Vec<ReportRow> = by
            .iter()
            .filter(|((p, _), _)| p == path)
            .map(|((p, label), v)| pool(p, label, v, pi as u64))
            .collect();
        rows.sort_by(|a, b| {
            b.success_rate
                .total_cmp(&a.success_rate)
                .then(a.x4_abs_mean.total_cmp(&b.x4_abs_mean))
        });
        if rows.len() >= 2 {
            let (a, b) = (&rows[0], &rows[1]);
            let sep = separated(
                (a.success_ci[0], a.success_ci[1]),
                (b.success_ci[0], b.success_ci[1]),
            );
            rows[0].best = sep;
        }
        out.extend(rows);
    }
    Ok(out)
}

fn pool(path: &str, label: &str, v: &[(usize, usize, f64, f64)], seed: u64) -> ReportRow {
    let k: usize = v.iter().map(|r| r.0).sum();
    let n: usize = v.iter().map(|r| r.1).sum();
    let x4: Vec<f64> = v.iter().map(|r| r.2).collect();
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len().max(1) as f64;
    let (lo, hi) = wilson(k, n);
    let (xl, xh) = bootstrap_mean(&x4, seed);
    ReportRow {
        path: path.to_string(),
        configuration: label.to_string(),
        runs: v.len(),
        successes: k,
        episodes: n,
        success_rate: if n == 0 { 0.0 } else { k as f64 / n as f64 },
        success_ci: [lo, hi],
        x4_abs_mean: mean(&x4),
        x4_ci: [xl, xh],
        velocity_mean: mean(&v.iter().map(|r| r.3).collect::<Vec<_>>()),
        best: false,
    }
}

/// The report as markdown: one table per evaluation path.
pub fn markdown(rows: &[ReportRow]) -> String {
    let mut t = String::new();
    let mut last = "";
    for r in rows {
        if r.path != last {
            let _ = write!(
                t,
                "\n### {}\n\n| configuration | runs | successes | success | 95 % interval | mean abs x4 | 95 % interval (across runs) | velocity m/s |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
                r.path
            );
            last = &r.path;
        }
        let mark = if r.best { "**" } else { "" };
        let x4ci = if r.runs >= 2 {
            format!("[{:.4}, {:.4}]", r.x4_ci[0], r.x4_ci[1])
        } else {
            "- (one run)".into()
        };
        let _ = writeln!(
            t,
            "| {mark}{}{mark} | {} | {} / {} | {mark}{:.1} %{mark} | [{:.1}, {:.1}] | {:.4} | {x4ci} | {:.3} |",
            r.configuration,
            r.runs,
            r.successes,
            r.episodes,
            100.0 * r.success_rate,
            100.0 * r.success_ci[0],
            100.0 * r.success_ci[1],
            r.x4_abs_mean,
            r.velocity_mean
        );
    }
    t.push_str(
        "\nBold: the best on the path, only where its Wilson interval does not overlap the next one's.\n",
    );
    t
}
