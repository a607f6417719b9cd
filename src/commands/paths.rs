//! `sacpid paths` (list the shipped paths) and `sacpid show` (draw one to PNG).

use crate::track::{Track, shipped_names};
use anyhow::{Context, Result};
use std::path::Path;

pub fn list() -> Result<()> {
    println!(
        "{:<8} {:>9} {:>15} {:>9} {:>10}  description",
        "name", "length_m", "min_radius_m", "branches", "junctions"
    );
    for name in shipped_names() {
        let t = Track::load(name)?;
        println!(
            "{:<8} {:>9.2} {:>15.2} {:>9} {:>10}  {}",
            t.name,
            t.main.length,
            t.main.min_radius(),
            t.branches.len(),
            t.junctions().len(),
            t.description
        );
    }
    Ok(())
}

pub fn show(path: &str, output: &Path) -> Result<()> {
    let track = Track::load(path)?;
    crate::report::plot::track_png(&track, &[], output)
        .with_context(|| format!("drawing {}", output.display()))?;
    eprintln!("wrote {}", output.display());
    Ok(())
}
