//! `sacpid paths` (list the shipped paths and the suite) and `sacpid show` (draw one to PNG).

use crate::track::{SHIPPED, Track};
use anyhow::{Context, Result};
use std::path::Path;

pub fn list() -> Result<()> {
    let nw = SHIPPED.iter().map(|(n, _, _)| n.len()).max().unwrap_or(4);
    println!(
        "{:<nw$} {:<13} {:>8} {:>12} {:>7} {:>8} {:>9}  description",
        "name", "group", "length_m", "min_radius_m", "tape_mm", "branches", "junctions"
    );
    for (name, group, _) in SHIPPED {
        let t = Track::load(name)?;
        println!(
            "{:<nw$} {:<13} {:>8.2} {:>12.2} {:>7.0} {:>8} {:>9}  {}",
            t.name,
            group,
            t.main.length,
            t.main.min_radius(),
            1000.0 * t.line_width,
            t.branches.len(),
            t.junctions().len(),
            t.description
        );
    }
    println!(
        "\n--path takes a name, a group (paper, suite, suite/train, suite/heldout), a TOML file, \
         a folder or a comma-separated list; suite/heldout is never trained or tuned on."
    );
    Ok(())
}

/// Draw one path to `output`; several (a list, folder or group) to `<output stem>_<name>.png`.
pub fn show(path: &str, output: &Path) -> Result<()> {
    let tracks = crate::track::load_many(path)?;
    for track in &tracks {
        let out = if tracks.len() == 1 {
            output.to_path_buf()
        } else {
            let stem = output
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("path");
            output.with_file_name(format!("{stem}_{}.png", track.name))
        };
        crate::report::plot::track_png(track, &[], &out)
            .with_context(|| format!("drawing {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}
