//! The width of a traced region on the floor, for the line-presence check
//! ([`super::presence`]): tape keeps its width (19-60 mm) as it goes; a frame side cuts it.

use super::span::Span;
use crate::camera::Calibration;
use crate::config::PresenceConfig;

/// The median of `v` (sorted in place; NaN when empty).
pub(super) fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The widths of the seen spans across the line's heading on the floor, m, bottom row first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorWidth {
    /// Median over the rows measured (NaN without a calibration ray).
    pub median: f64,
    /// Median of the nearest and of the farthest third of the rows measured.
    pub near: f64,
    pub far: f64,
    /// Fraction of the rows measured that span the camera's whole view (side to side).
    pub across_view: f64,
}

/// The floor widths of `spans` (bottom first) across the line's heading: at most 16 rows,
/// evenly spread. A span from one side of the camera's image `content` to the other is at
/// least the view's width, more than anything measured: infinite (a shadow or a dark floor
/// across the whole view, or a crossing tape's rows).
pub(super) fn floor_width(
    spans: &[&Span],
    calib: &Calibration,
    content: (usize, usize),
) -> FloorWidth {
    let step = spans.len().div_ceil(16).max(1);
    // (left edge, right edge, centre) on the floor, and whether the span crosses the view.
    let pts: Vec<([f64; 2], [f64; 2], [f64; 2], bool)> = spans
        .iter()
        .step_by(step)
        .filter_map(|s| {
            let v = s.row as f64 + 0.5;
            Some((
                calib.unproject(s.left, v)?,
                calib.unproject(s.right + 1.0, v)?,
                calib.unproject(s.centre() + 0.5, v)?,
                s.spans_view(content),
            ))
        })
        .collect();
    if pts.is_empty() {
        return FloorWidth {
            median: f64::NAN,
            near: f64::NAN,
            far: f64::NAN,
            across_view: 0.0,
        };
    }
    // The line's heading on the floor: a straight fit of the centres (lateral against ahead).
    let pts_xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.2[0], p.2[1])).collect();
    let slope = line_at(&pts_xy, 0.0).0;
    let cos = 1.0 / (1.0 + slope * slope).sqrt();
    let mut w: Vec<f64> = pts
        .iter()
        .map(|&(a, b, _, across)| {
            if across {
                f64::INFINITY
            } else {
                (a[0] - b[0]).hypot(a[1] - b[1]) * cos
            }
        })
        .collect();
    let across_view = w.iter().filter(|x| x.is_infinite()).count() as f64 / w.len() as f64;
    // The thirds first (each sorted in place, apart but for one row), then the whole.
    let (n, third) = (w.len(), w.len().div_ceil(3));
    let near = median(&mut w[..third]);
    let far = median(&mut w[n - third..]);
    FloorWidth {
        median: median(&mut w),
        near,
        far,
        across_view,
    }
}

/// The least-squares line through `pts` (row, x): its slope and its value at row `r`.
pub(super) fn line_at(pts: &[(f64, f64)], r: f64) -> (f64, f64) {
    let n = pts.len() as f64;
    let (mr, mx) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for p in pts {
        sxy += (p.0 - mr) * (p.1 - mx);
        sxx += (p.0 - mr) * (p.0 - mr);
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (slope, mx + slope * (r - mr))
}

/// Whether a region's floor widths `fw` can be tape's (NaN, without a calibration ray, can).
/// More than `cfg.max_across_view` of its rows across the whole view cannot be (a crossing
/// tape spans it for a few rows; a shadow or a flattened dark floor for many).
/// Away from the frame's sides the median must lie in `cfg.width`. A frame side cuts tape,
/// so along one only the upper bound holds, and `min_at_border` (on a frame smoothed
/// against its noise `presence.min_width_at_border_smoothed`, else 0); and a soft-edged
/// region there (`sharpness` under `cfg.crisp_sharpness`) must not widen with distance to beyond
/// `max_far_width_at_border`: the dark band of a vignette or edge darkening keeps its width
/// in pixels and so widens on the floor, while tape cut by the side does not. A crisp edge
/// is exempt: the floor widths hold only for a calibrated camera, and tape cut by the side
/// of a close-up camera read with the default calibration widens too.
/// Away from the sides, a region may measure up to `max_away` (the band's upper bound, or
/// more for crisp edges or a region as dark as tape:
/// [`super::presence::Verdict::max_width_away`]); along a side, where
/// half a frame's dark corner or a sharp shadow's edge lies, the band's upper bound holds.
pub(super) fn width_plausible(
    fw: &FloorWidth,
    border: bool,
    sharpness: f64,
    max_away: f64,
    min_at_border: f64,
    cfg: &PresenceConfig,
) -> bool {
    if fw.across_view > cfg.max_across_view {
        return false;
    }
    if fw.median.is_nan() {
        return true;
    }
    if !border {
        return (cfg.width[0]..=max_away).contains(&fw.median);
    }
    let widening = fw.far > cfg.max_far_width_at_border && fw.far > fw.near;
    (min_at_border..=cfg.width[1]).contains(&fw.median)
        && !(widening && sharpness < cfg.crisp_sharpness)
}
