//! The plots of an evaluation run folder: trajectories and x4 over time (`trajectory_*.png`,
//! `x4_*.png`), the gains over the first episode and the gain map along it.

use crate::episode::TraceRow;
use crate::report::plot::{self, Trace};
use crate::track::Track;
use anyhow::Result;
use std::path::Path;

/// Labelled traces over the path and their x4 over time: `trajectory_<stem>.png` and
/// `x4_<stem>.png` in `dir`.
pub fn overlay_plots(
    dir: &Path,
    track: &Track,
    traces: &[&[TraceRow]],
    labels: &[String],
    title: &str,
    stem: &str,
) -> Result<()> {
    let xy: Vec<Vec<[f64; 2]>> = traces
        .iter()
        .map(|t| t.iter().map(|r| [r.x, r.y]).collect())
        .collect();
    let tr: Vec<Trace<'_>> = xy
        .iter()
        .zip(labels)
        .map(|(p, l)| Trace {
            label: l,
            points: p,
        })
        .collect();
    plot::track_png(track, &tr, &dir.join(format!("trajectory_{stem}.png")))?;
    let x4: Vec<Vec<(f64, f64)>> = traces
        .iter()
        .map(|t| t.iter().filter_map(|r| r.x4.map(|x| (r.t, x))).collect())
        .collect();
    plot::series_png(
        title,
        "time [s]",
        "x4 [-1, 1]",
        &plot::labelled(&x4, labels),
        &dir.join(format!("x4_{stem}.png")),
    )
}

/// Write the trajectory, x4, gains and gain-map plots of one path.
pub fn plot_path(dir: &Path, track: &Track, label: &str, traces: &[Vec<TraceRow>]) -> Result<()> {
    let labels: Vec<String> = (0..traces.len())
        .map(|i| format!("{label} episode {}", i + 1))
        .collect();
    let refs: Vec<&[TraceRow]> = traces.iter().map(Vec::as_slice).collect();
    overlay_plots(
        dir,
        track,
        &refs,
        &labels,
        &format!("{} - {label}: error x4 over time", track.name),
        &track.name,
    )?;
    // The gains the controller chose over the first episode (flat for fixed gains), main and
    // auxiliary PID apart: their scales differ by two orders of magnitude.
    let Some(first) = traces.first() else {
        return Ok(());
    };
    let xy0: Vec<[f64; 2]> = first.iter().map(|r| [r.x, r.y]).collect();
    let g0: Vec<[f64; 6]> = first.iter().map(|r| r.gains).collect();
    plot::gain_map_png(
        track,
        &xy0,
        &g0,
        &format!("{} - {label}: gains along episode 1", track.name),
        &dir.join(format!("gain_map_{}.png", track.name)),
    )?;
    for (file, title, names, offset) in [
        ("gains_main", "main PID gains", ["k_mp", "k_mi", "k_md"], 0),
        (
            "gains_aux",
            "auxiliary PID gains",
            ["k_cp", "k_ci", "k_cd"],
            3,
        ),
    ] {
        let pts: Vec<Vec<(f64, f64)>> = (0..3)
            .map(|k| first.iter().map(|r| (r.t, r.gains[offset + k])).collect())
            .collect();
        plot::series_png(
            &format!("{} - {label}: {title}, episode 1", track.name),
            "time [s]",
            "gain",
            &plot::labelled(&pts, &names),
            &dir.join(format!("{file}_{}.png", track.name)),
        )?;
    }
    Ok(())
}
