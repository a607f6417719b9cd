//! Sweeps: a plan of training runs (a grid of config overrides x seeds, plus fixed-gain
//! baselines), run locally N at a time or as a Slurm array, and one report over the
//! results with intervals. [`plan`] reads and expands a plan, [`run`] runs its tasks
//! (skipping finished ones, resuming interrupted ones), [`slurm`] writes the sbatch scripts,
//! [`report`] pools the results.

pub mod plan;
pub mod report;
pub mod run;
pub mod slurm;

pub use plan::{Plan, PlanError, Point};

use anyhow::Result;
use std::path::Path;

/// The report's PNG: success pooled over the evaluation paths per configuration, with its
/// Wilson 95 % interval.
pub fn report_png(rows: &[report::ReportRow], output: &Path) -> Result<()> {
    let mut labels: Vec<String> = Vec::new();
    for r in rows {
        if !labels.contains(&r.configuration) {
            labels.push(r.configuration.clone());
        }
    }
    let items: Vec<(String, f64, f64, f64)> = labels
        .into_iter()
        .map(|l| {
            let (k, n) = rows
                .iter()
                .filter(|r| r.configuration == l)
                .fold((0, 0), |(k, n), r| (k + r.successes, n + r.episodes));
            let (lo, hi) = crate::stats::wilson(k, n);
            (l, k as f64 / n.max(1) as f64, lo, hi)
        })
        .collect();
    crate::report::intervals::intervals_png(
        "success over the evaluation paths, 95 % Wilson interval",
        &items,
        output,
    )
}
