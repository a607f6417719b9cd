//! PNG plots with plotters: track top views (with trajectories) and time series.

use crate::track::Track;
use anyhow::{Result, anyhow};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

/// Register the bundled font under "sans-serif" (plotters' ab_glyph backend needs it).
fn ensure_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("DejaVuSans.ttf"),
        );
    });
}

/// Render with plotters into an RGB buffer, then write the PNG atomically.
pub fn draw_png(
    output: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    ensure_font();
    let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(root)?;
    }
    let img =
        image::RgbImage::from_raw(size.0, size.1, buf).ok_or_else(|| anyhow!("bad buffer"))?;
    crate::atomic::write_png(output, &img)
}

pub(super) fn e<E: std::fmt::Display>(err: E) -> anyhow::Error {
    anyhow!("plotting: {err}")
}

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The legend box every chart uses, at `pos`.
fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, pos: SeriesLabelPosition) -> Result<()> {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(e)
}

/// Legend swatch: a short line in the series' style.
fn swatch(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// A named trajectory (x, y in m) to draw over a track.
pub struct Trace<'a> {
    pub label: &'a str,
    pub points: &'a [[f64; 2]],
}

const COLOURS: [RGBColor; 5] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
];

/// A track's tape bounds padded by `pad` m: (x0, x1, y0, y1).
fn extent(track: &Track, pad: f64) -> (f64, f64, f64, f64) {
    let (lo, hi) = track.bounds();
    (lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad)
}

/// The closed main loop as plot points (first point repeated at the end).
fn loop_points(track: &Track) -> Vec<(f64, f64)> {
    let mut main: Vec<(f64, f64)> = track.main.pts.iter().map(|p| (p[0], p[1])).collect();
    main.push(main[0]);
    main
}

/// The start arrow's polyline: 0.6 m along the start heading, with a 0.2 m head.
fn start_arrow(track: &Track) -> Vec<(f64, f64)> {
    let st = track.start;
    let (dx, dy) = (st.theta.cos() * 0.6, st.theta.sin() * 0.6);
    let tip = (st.x + dx, st.y + dy);
    let (lx, ly) = (st.theta + 2.6).sin_cos();
    let (rx, ry) = (st.theta - 2.6).sin_cos();
    vec![
        (st.x, st.y),
        tip,
        (tip.0 + ry * 0.2, tip.1 + rx * 0.2),
        tip,
        (tip.0 + ly * 0.2, tip.1 + lx * 0.2),
    ]
}

/// Top view of a track: main loop, branches, start arrow, and optional trajectories.
pub fn track_png(track: &Track, traces: &[Trace<'_>], output: &Path) -> Result<()> {
    let (x0, x1, y0, y1) = extent(track, 0.6);
    let aspect = (y1 - y0) / (x1 - x0);
    let w = 900u32;
    let h = ((w as f64 - 80.0) * aspect + 110.0).clamp(300.0, 1400.0) as u32;
    draw_png(output, (w, h), |root| {
        root.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{} - {:.1} m loop, {} branches",
                    track.name,
                    track.main.length,
                    track.branches.len()
                ),
                ("sans-serif", 22),
            )
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(LineSeries::new(loop_points(track), BLACK.stroke_width(3)))
            .map_err(e)?
            .label("main loop")
            .legend(swatch(BLACK.stroke_width(3)));
        for (i, b) in track.branches.iter().enumerate() {
            let pts: Vec<(f64, f64)> = b.line.pts.iter().map(|p| (p[0], p[1])).collect();
            let s = chart
                .draw_series(LineSeries::new(
                    pts,
                    RGBColor(110, 110, 110).stroke_width(3),
                ))
                .map_err(e)?;
            if i == 0 {
                s.label("branches / crossings")
                    .legend(swatch(RGBColor(110, 110, 110).stroke_width(3)));
            }
        }
        for (i, t) in traces.iter().enumerate() {
            let c = COLOURS[i % COLOURS.len()];
            let pts: Vec<(f64, f64)> = t.points.iter().map(|p| (p[0], p[1])).collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(e)?
                .label(t.label)
                .legend(swatch(c.stroke_width(2)));
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                start_arrow(track),
                RGBColor(0, 150, 60).stroke_width(4),
            )))
            .map_err(e)?
            .label("start = goal")
            .legend(swatch(RGBColor(0, 150, 60).stroke_width(4)));
        // Inside a closed loop is free floor: the legend hides no tape there.
        draw_legend(&mut chart, SeriesLabelPosition::MiddleMiddle)?;
        root.present().map_err(e)?;
        Ok(())
    })
}

/// A named (x, y) series.
pub struct Series<'a> {
    pub label: &'a str,
    pub points: &'a [(f64, f64)],
}

/// Pair each point list with its label.
pub fn labelled<'a, S: AsRef<str>>(
    points: &'a [Vec<(f64, f64)>],
    labels: &'a [S],
) -> Vec<Series<'a>> {
    points
        .iter()
        .zip(labels)
        .map(|(p, l)| Series {
            label: l.as_ref(),
            points: p,
        })
        .collect()
}

/// Line chart of several series (e.g. x4 over time, smoothed success over episodes).
pub fn series_png(
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series<'_>],
    output: &Path,
) -> Result<()> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for &(x, y) in s.points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if x1 - x0 < 1e-9 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-3);
    // Headroom above the data for the legend box, so it hides no line.
    let legend = series.iter().any(|s| !s.label.is_empty());
    let top = if legend {
        0.08 * series.len() as f64 + 0.05
    } else {
        0.05
    };
    let (y0, y1) = (y0 - pad, y1 + ((y1 - y0) * top).max(1e-3));
    draw_png(output, (900, 450), |root| {
        root.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        for (i, s) in series.iter().enumerate() {
            let c = COLOURS[i % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))
                .map_err(e)?
                .label(s.label)
                .legend(swatch(c.stroke_width(2)));
        }
        if legend {
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        root.present().map_err(e)?;
        Ok(())
    })
}

/// Blue (0) -> red (1) colour scale.
fn heat(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(lerp(40.0, 220.0), lerp(80.0, 40.0), lerp(220.0, 40.0))
}

/// Where along the lap the controller chose which gains: side by side, the track with the
/// trajectory coloured by k_mp (main PID) and by k_cp (auxiliary PID), blue = the lap's lowest
/// value, red = its highest.
pub fn gain_map_png(
    track: &Track,
    xy: &[[f64; 2]],
    gains: &[[f64; 6]],
    title: &str,
    output: &Path,
) -> Result<()> {
    let (x0, x1, y0, y1) = extent(track, 0.4);
    let aspect = (y1 - y0) / (x1 - x0);
    let w = 1400u32;
    let h = ((w as f64 / 2.0 - 70.0) * aspect + 120.0).clamp(300.0, 1200.0) as u32;
    draw_png(output, (w, h), |root| {
        root.fill(&WHITE).map_err(e)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(e)?;
        let panels = root.split_evenly((1, 2));
        for (panel, (k, name)) in panels.iter().zip([(0usize, "k_mp"), (3, "k_cp")]) {
            let (gmin, gmax) = gains
                .iter()
                .map(|g| g[k])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            let span = (gmax - gmin).max(1e-9);
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    format!("{name}: blue {gmin:.3} .. red {gmax:.3}"),
                    ("sans-serif", 18),
                )
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("x [m]")
                .y_desc("y [m]")
                .light_line_style(RGBColor(240, 240, 240))
                .draw()
                .map_err(e)?;
            chart
                .draw_series(LineSeries::new(
                    loop_points(track),
                    RGBColor(170, 170, 170).stroke_width(6),
                ))
                .map_err(e)?;
            for b in &track.branches {
                let pts: Vec<(f64, f64)> = b.line.pts.iter().map(|p| (p[0], p[1])).collect();
                chart
                    .draw_series(LineSeries::new(
                        pts,
                        RGBColor(200, 200, 200).stroke_width(4),
                    ))
                    .map_err(e)?;
            }
            chart
                .draw_series(xy.iter().zip(gains).map(|(p, g)| {
                    Circle::new((p[0], p[1]), 3, heat((g[k] - gmin) / span).filled())
                }))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    })
}
