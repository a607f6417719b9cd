//! The shape of a traced region's edges, for the line-presence check
//! ([`super::presence`]): tape's edges follow a smooth curve and its runs continue each other
//! from row to row; a texture blob's and speckle's do not. And whether a region lies along a
//! side of the camera's image, where vignetting and dark rims lie.

use super::span::Span;
use super::tape_width::line_at;

/// Fraction of the inner edge points (not on the image border) within `tol` px of the line
/// fitted to their 7-row neighbourhood, the tolerance widened by half the local slope (px per
/// row: a bend leaving the view sideways moves its edge by several px per row); 1 with
/// fewer than 7 points on both edges.
pub(super) fn smoothness(spans: &[&Span], width: usize, tol: f64) -> f64 {
    let edge = |pick: &dyn Fn(&Span) -> Option<f64>| -> (usize, usize) {
        let pts: Vec<(f64, f64)> = spans
            .iter()
            .filter_map(|s| pick(s).map(|x| (s.row as f64, x)))
            .collect();
        if pts.len() < 7 {
            return (0, 0);
        }
        let mut near = 0;
        for i in 3..pts.len() - 3 {
            let (slope, at) = line_at(&pts[i - 3..=i + 3], pts[i].0);
            near += usize::from((at - pts[i].1).abs() <= tol * (1.0 + slope.abs() / 2.0));
        }
        (near, pts.len() - 6)
    };
    let w = width as f64;
    let (a, n) = edge(&|s| (s.left > 0.0).then_some(s.left));
    let (b, m) = edge(&|s| (s.right < w - 1.0).then_some(s.right));
    if n + m == 0 {
        1.0
    } else {
        (a + b) as f64 / (n + m) as f64
    }
}

/// Fraction of consecutive rows whose runs overlap and differ in width by at most 30 % + 2 px:
/// tape is one band from row to row, speckle on a noisy dark floor a different run each row.
pub(super) fn continuity(runs: &[&Span]) -> f64 {
    if runs.len() < 3 {
        return 1.0;
    }
    let ok = runs
        .windows(2)
        .filter(|p| {
            let (a, b) = (p[0], p[1]);
            let overlap = a.left <= b.right + 1.0 && b.left <= a.right + 1.0;
            overlap && (a.width() - b.width()).abs() <= 0.3 * a.width().max(b.width()) + 2.0
        })
        .count();
    ok as f64 / (runs.len() - 1) as f64
}

/// Whether the left and right edges of run `i` move by at most 2 px per row against the
/// rows next to it (an edge that crosses the rows steeply).
pub(super) fn steep_edges(runs: &[&Span], i: usize) -> [bool; 2] {
    let (a, b) = (runs[i.saturating_sub(1)], runs[(i + 1).min(runs.len() - 1)]);
    let dy = (a.row as f64 - b.row as f64).abs().max(1.0);
    [
        (a.left - b.left).abs() / dy <= 2.0,
        (a.right - b.right).abs() / dy <= 2.0,
    ]
}

/// Whether most runs touch the left or right edge of the camera's image `content`: such a
/// region has floor on one side only and is held to the stricter thresholds, since a
/// vignette or a lens's dark rim lies exactly there. A run across the whole image (a
/// crossbar) counts for neither side.
pub(super) fn along_border(runs: &[&Span], content: (usize, usize)) -> bool {
    let (lo, hi) = (content.0 as f64, content.1 as f64);
    let partial: Vec<&&Span> = runs.iter().filter(|s| !s.spans_view(content)).collect();
    let at_border = partial
        .iter()
        .filter(|s| s.left <= lo || s.right >= hi)
        .count();
    at_border * 2 > partial.len()
}
