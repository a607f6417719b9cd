//! A PNG of rates with their intervals, one bar per label (e.g. a sweep's success per
//! configuration with the Wilson 95 % interval).

use super::plot::{draw_png, e};
use anyhow::Result;
use plotters::prelude::*;
use std::path::Path;

/// `(label, rate, low, high)` per item, rates in [0, 1], drawn as a point with its interval.
pub fn intervals_png(title: &str, items: &[(String, f64, f64, f64)], output: &Path) -> Result<()> {
    let n = items.len().max(1);
    let low = items.iter().map(|i| i.2).fold(1.0f64, f64::min);
    let y0 = (low - 0.05).clamp(0.0, 0.95);
    let width = (160 + 140 * n as u32).clamp(500, 1600);
    draw_png(output, (width, 480), |root| {
        root.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(70)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), y0..1.0f64)
            .map_err(e)?;
        let label_of = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < items.len() {
                items[i as usize].0.clone()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_labels(n)
            .x_label_formatter(&label_of)
            .y_desc("success (95 % interval)")
            .draw()
            .map_err(e)?;
        for (i, (_, r, lo, hi)) in items.iter().enumerate() {
            let x = i as f64;
            chart
                .draw_series(std::iter::once(ErrorBar::new_vertical(
                    x,
                    *lo,
                    *r,
                    *hi,
                    BLUE.filled(),
                    12,
                )))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    })
}
