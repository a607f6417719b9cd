//! `sacpid paths` (list the shipped paths and the suite) and `sacpid show` (draw one to PNG).

use crate::track::{SHIPPED, Track};
use anyhow::{Context, Result};
use std::path::Path;

pub fn list() -> Result<()> {
    println!(
        "{:<20} {:<13} {:>8} {:>12} {:>7} {:>8} {:>9}  description",
        "name", "group", "length_m", "min_radius_m", "tape_mm", "branches", "junctions"
    );
    for (name, group, _) in SHIPPED {
        let t = Track::load(name)?;
        println!(
            "{:<20} {:<13} {:>8.2} {:>12.2} {:>7.0} {:>8} {:>9}  {}",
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

pub fn show(path: &str, output: &Path) -> Result<()> {
    let track = Track::load(path)?;
    crate::report::plot::track_png(&track, &[], output)
        .with_context(|| format!("drawing {}", output.display()))?;
    eprintln!("wrote {}", output.display());
    Ok(())
}
