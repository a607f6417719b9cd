//! Results of eval, compare and Table 1: `episodes.csv` and `table.csv` (through the `csv`
//! crate), `results.json`, and the printed table.

use crate::episode::EpisodeMetrics;
use anyhow::Result;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One row of Table 1.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub path: String,
    pub controller: String,
    pub model: Option<String>,
    pub episodes: usize,
    pub successes: usize,
    pub success_rate: f64,
    /// Wilson 95 % interval of the success rate ([`crate::stats::wilson`]).
    pub success_ci_low: f64,
    pub success_ci_high: f64,
    pub velocity_mean: f64,
    pub velocity_std: f64,
    pub x4_abs_mean: f64,
    pub iteration_us: f64,
    /// Of all the episodes' fork frames, the share where x4 read the branch (0 with none).
    pub fork_capture_rate: f64,
}

/// One `episodes.csv` row.
#[derive(Serialize)]
struct EpisodeRow<'a> {
    path: &'a str,
    controller: &'a str,
    seed: u64,
    status: crate::sim::Status,
    success: u8,
    steps: usize,
    time_s: f64,
    distance_m: f64,
    velocity_mps: f64,
    x4_abs_mean: f64,
    x4_abs_max: f64,
    #[serde(rename = "return")]
    ret: f64,
    iteration_us: f64,
    fork_frames: usize,
    fork_captured: usize,
}

/// Per-episode CSV (the csv crate quotes names with commas or quotes).
pub fn episodes_csv(rows: &[(String, String, EpisodeMetrics)]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for (p, c, m) in rows {
        w.serialize(EpisodeRow {
            path: p,
            controller: c,
            seed: m.seed,
            status: m.status,
            success: m.success as u8,
            steps: m.steps,
            time_s: m.time,
            distance_m: m.distance,
            velocity_mps: m.velocity,
            x4_abs_mean: m.x4_abs_mean,
            x4_abs_max: m.x4_abs_max,
            ret: m.ret,
            iteration_us: m.iteration_us,
            fork_frames: m.fork_frames,
            fork_captured: m.fork_captured,
        })?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// A table (Table 1 or 2) as CSV, one row per line.
pub fn rows_csv(rows: &[Row]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// Write `episodes.csv` and `results.json` (the rows, the config changes, the run folder)
/// into the run folder; returns the JSON object.
pub fn write_results(
    dir: &Path,
    rows: &[Row],
    episodes: &[(String, String, EpisodeMetrics)],
    changes: serde_json::Value,
) -> Result<serde_json::Value> {
    crate::atomic::write(
        &dir.join("episodes.csv"),
        episodes_csv(episodes)?.as_bytes(),
    )?;
    crate::atomic::write(&dir.join("table.csv"), rows_csv(rows)?.as_bytes())?;
    let json = serde_json::json!({ "rows": rows, "config_changes": changes, "run_dir": dir });
    crate::atomic::write(
        &dir.join("results.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    Ok(json)
}

/// Print Table 1 (stdout, or stderr when JSON goes to stdout).
pub fn print_table(rows: &[Row], to_stderr: bool) {
    let pw = rows.iter().map(|r| r.path.len()).max().unwrap_or(0).max(7);
    let mw = rows
        .iter()
        .map(|r| r.model.as_deref().map_or(1, str::len))
        .max()
        .unwrap_or(0)
        .max(10);
    let mut t = format!(
        "{:<pw$} {:<10} {:<mw$} {:>5} {:>9} {:>9} {:>13} {:>17} {:>8} {:>9} {:>7}\n",
        "path",
        "controller",
        "model",
        "tests",
        "successes",
        "success%",
        "95% interval",
        "velocity m/s",
        "|x4|",
        "iter_us",
        "fork%"
    );
    for r in rows {
        let _ = writeln!(
            t,
            "{:<pw$} {:<10} {:<mw$} {:>5} {:>9} {:>8.0}% {:>13} {:>9.3} +- {:.3} {:>8.4} {:>9.1} {:>6.1}%",
            r.path,
            r.controller,
            r.model.as_deref().unwrap_or("-"),
            r.episodes,
            r.successes,
            100.0 * r.success_rate,
            format!(
                "[{:.0}, {:.0}]",
                100.0 * r.success_ci_low,
                100.0 * r.success_ci_high
            ),
            r.velocity_mean,
            r.velocity_std,
            r.x4_abs_mean,
            r.iteration_us,
            100.0 * r.fork_capture_rate
        );
    }
    if to_stderr {
        eprint!("{t}");
    } else {
        print!("{t}");
    }
}
