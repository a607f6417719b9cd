//! Line presence: is the region the image trace grew tape? Region growing follows whatever
//! dark region touches the lowest rows; on a bare floor that is a texture blob, the dark
//! corner of a vignette, a shadow or the ring around a glare. Tape is a band darker than the
//! floor on either side of it (contrast), of a plausible width on the floor (width), over
//! enough rows from the bottom (rows), with edges that follow a smooth curve (edges). A
//! region failing any of these is "line lost": the robot stops rather than follows it.
//!
//! Measured on the lighting-flattened grey image (floor about 230) the mask was cut from.

use super::binarize::Mask;
use super::noise::Noise;
use super::span::{Span, Trace};
use super::tape_edges::{along_border, continuity, smoothness, steep_edges};
pub use super::tape_width::FloorWidth;
use super::tape_width::{floor_width, median};
pub use super::verdict::{Rejection, Verdict};
use crate::camera::Calibration;
use crate::config::PresenceConfig;

/// The flattened grey image the mask was cut from.
pub struct Grey<'a> {
    pub data: &'a [u8],
    pub width: usize,
    pub height: usize,
    /// First and last column of the camera's image (the rest is padding).
    pub content: (usize, usize),
    /// The frame's sensor noise, and whether it was smoothed: a blob of the noise's grain
    /// is then a few rows tall, and a region of fewer than `presence.short_rows` is too
    /// short.
    pub noise: Noise,
    /// A region of this frame has been split by its grey levels ([`split_dark`]): the
    /// regions judged after it may be pieces of its darker class, and their floor is looked
    /// for close beside them ([`SPLIT_REACH`]).
    pub split: bool,
}

/// The floor beside a run on one side: the brightest mean of `k` pixels starting 2 to
/// `reach` pixels out from the run's edge `edge` (a glare spot or a hole inside wide tape is
/// skipped over to the floor beyond it); None where the image has no such pixels.
fn beside(
    row: &[u8],
    content: (usize, usize),
    edge: isize,
    dir: isize,
    k: isize,
    reach: isize,
) -> Option<f64> {
    let (lo, hi) = (content.0 as isize, content.1 as isize);
    let mut best: Option<f64> = None;
    let mut d = 2;
    while d <= reach {
        let (a, b) = if dir < 0 {
            (edge - d - k + 1, edge - d)
        } else {
            (edge + d, edge + d + k - 1)
        };
        let (a, b) = (a.max(lo), b.min(hi));
        if b >= a {
            let px = &row[a as usize..=b as usize];
            let m = px.iter().map(|&v| v as f64).sum::<f64>() / px.len() as f64;
            best = Some(best.map_or(m, |x: f64| x.max(m)));
        }
        d += k;
    }
    best
}

/// Contrast, edge sharpness and (for a run against the frame edge) interior evenness of one
/// run against the floor beside it (windows of about the run's width, 2-6 px):
/// - contrast: 1 - dark / beside on the side with less of it (a band darker than the floor on
///   one side only is a shadow's edge, not tape), where the image has both sides; dark is
///   the mean of the darker half of the run;
/// - sharpness: per inner edge, (beside - edge) / (beside - dark) with `edge` the grey one
///   pixel inside the boundary: about 1 for tape, low for the slow ramp of a vignette;
///   on a run against the frame edge, reduced by how much darker its darker half is than its
///   brighter half relative to the contrast (tape is evenly dark, a vignette deepens toward
///   the edge).
///
/// None for a run across the whole row.
fn span_measures(g: &Grey, s: &Span, steep: [bool; 2]) -> Option<(f64, Option<f64>, f64)> {
    let (lo, hi) = (g.content.0 as isize, g.content.1 as isize);
    let (l, r) = (
        s.left.max(0.0) as isize,
        (s.right as isize).min(g.width as isize - 1),
    );
    if r < l || (l <= lo && r >= hi) {
        return None;
    }
    let width = r - l + 1;
    let k = (width / 2).clamp(2, 3);
    let reach = if g.split {
        width / 2 + SPLIT_REACH
    } else {
        2 * width + 6
    };
    let row = &g.data[s.row * g.width..(s.row + 1) * g.width];
    let mut px: Vec<u8> = row[l as usize..=r as usize].to_vec();
    px.sort_unstable();
    let mean = |v: &[u8]| v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64;
    let half = px.len().div_ceil(2);
    let dark = mean(&px[..half]);
    let bright = mean(&px[px.len() - half..]);
    // Per side: (direction, the run's edge column, the column one pixel inside it).
    let sides = [(-1isize, l, l + 1, steep[0]), (1, r, r - 1, steep[1])];
    let open = |dir: isize, edge: isize| if dir < 0 { edge > lo } else { edge < hi };
    let one_sided = sides.iter().filter(|(d, e, _, _)| open(*d, *e)).count() == 1;
    let mut contrast = f64::INFINITY;
    let mut weak_depth = 0.0;
    let mut sharp = Vec::new();
    for (dir, edge, inner, steep) in sides {
        if !open(dir, edge) {
            continue;
        }
        let Some(b) = beside(row, g.content, edge, dir, k, reach) else {
            continue;
        };
        let c = if b > 0.0 { 1.0 - dark / b } else { 0.0 };
        if c < contrast {
            (contrast, weak_depth) = (c, b - dark);
        }
        // The boundary itself on a run of 1-2 px.
        let inner = if width >= 3 { inner } else { edge };
        let depth = b - dark;
        // Along a row an edge is a step only where it crosses the row steeply; a shallow one
        // (a band seen nearly along the row) ramps over several pixels whatever it is.
        if depth <= 1.0 || !steep {
            continue;
        }
        let mut sh = ((b - row[inner as usize] as f64) / depth).clamp(0.0, 1.0);
        // The floor beside tape is flat; beside a vignette's or a soft shadow's edge it keeps
        // brightening away from the region.
        let near_far = (
            beside(row, g.content, edge, dir, k, 2),
            beside(row, g.content, edge, dir, k, 2 + k),
        );
        if let (Some(near), Some(far)) = near_far {
            sh -= ((far - near) / depth).clamp(0.0, 1.0);
        }
        if one_sided && width >= 4 {
            sh -= ((bright - dark) / depth).clamp(0.0, 1.0);
        }
        sharp.push(sh.max(0.0));
    }
    if contrast.is_infinite() {
        return None;
    }
    let sharpness = (!sharp.is_empty()).then(|| sharp.iter().sum::<f64>() / sharp.len() as f64);
    Some((contrast.max(0.0), sharpness, weak_depth.max(0.0)))
}

/// The mask's run of tape through the centre of `s` (the whole band, where a bridge or a
/// narrow start left the traced span inside it); None where the centre is floor.
fn run_through(mask: &Mask, s: &Span) -> Option<Span> {
    let row = &mask.data[s.row * mask.width..(s.row + 1) * mask.width];
    let c = (s.centre().round().max(0.0) as usize).min(mask.width - 1);
    if row[c] == 0 {
        return None;
    }
    let (mut l, mut r) = (c, c);
    while l > 0 && row[l - 1] == 1 {
        l -= 1;
    }
    while r + 1 < row.len() && row[r + 1] == 1 {
        r += 1;
    }
    Some(Span::seen(s.row, (l, r)))
}

/// Take the region of `trace` out of `mask`: the mask's run through every traced span (a
/// region judged not to be tape, so that growing again finds something else). Those pixels
/// become floor (255) in `floor`, the grey frame the top view is warped from.
pub fn erase(mask: &mut Mask, trace: &Trace, floor: &mut [u8]) {
    for s in &trace.spans {
        if let Some(r) = run_through(mask, s) {
            let px = r.row * mask.width + r.left as usize..=r.row * mask.width + r.right as usize;
            mask.data[px.clone()].fill(0);
            floor[px].fill(255);
        }
    }
}

/// How far beyond half its width the floor beside a region split out of a rejected one is
/// looked for, px (elsewhere twice the width + 6). Such a region lies inside the dark one it
/// came from: its floor is the lighter part of that region. Looked for further out, it was
/// the lit floor beyond a whole shadow, and the darker part of a shadow under a vignette was
/// read as tape of high contrast (docs/vision.md, "A region split out of a shadow").
const SPLIT_REACH: isize = 6;

/// A rejected region whose own pixels split this clearly in two (the darker class's mean at
/// most this fraction of the lighter's) holds something darker inside it: tape inside a
/// shadow, the shadow having joined the floor under it to the tape's region.
const SPLIT_DARK_RATIO: f64 = 0.6;

/// Split the region of `trace` in `mask` by its own grey levels (`g`, Otsu's threshold over
/// its pixels): where they form a clearly darker class ([`SPLIT_DARK_RATIO`]), only that
/// class stays in the mask. A shadow over the floor binarises with the tape as one dark
/// region, wider than tape and of low contrast; erased whole, it took the tape with it.
/// The lighter class becomes floor (255) in `floor`, as in [`erase`]. Returns false (the
/// mask untouched) where the region does not split.
pub fn split_dark(g: &Grey, mask: &mut Mask, trace: &Trace, floor: &mut [u8]) -> bool {
    let runs: Vec<Span> = trace
        .spans
        .iter()
        .filter_map(|s| run_through(mask, s))
        .collect();
    let mut hist = [0u32; 256];
    for r in &runs {
        let row = r.row * mask.width;
        for &v in &g.data[row + r.left as usize..=row + r.right as usize] {
            hist[v as usize] += 1;
        }
    }
    let Some((t, dark, light)) = super::binarize::otsu(&hist) else {
        return false;
    };
    if dark > SPLIT_DARK_RATIO * light {
        return false;
    }
    for r in &runs {
        let row = r.row * mask.width;
        for x in r.left as usize..=r.right as usize {
            let dark = g.data[row + x] < t;
            mask.data[row + x] = dark as u8;
            if !dark {
                floor[row + x] = 255;
            }
        }
    }
    true
}

/// The share of the camera's image `content` (columns) that is dark in `mask` outside the
/// region's `runs` (the padding beside the content is never dark in the mask).
fn clutter(mask: &Mask, runs: &[Span], content: (usize, usize)) -> f64 {
    let inside: usize = runs.iter().map(|r| (r.right - r.left) as usize + 1).sum();
    // u32 lanes: the sum vectorises (a 128 x 72 mask holds at most 9216).
    let dark = mask.data.iter().map(|&v| u32::from(v)).sum::<u32>() as usize;
    let area = (content.1 + 1 - content.0) * mask.height;
    dark.saturating_sub(inside) as f64 / area.max(1) as f64
}

/// Judge the region of `trace` in `mask` (see the module docs).
pub fn judge(
    g: &Grey,
    mask: &Mask,
    trace: &Trace,
    calib: &Calibration,
    cfg: &PresenceConfig,
) -> Verdict {
    // Measured on the mask's runs through the traced centres: across a fork or along wide
    // tape with glare inside it the traced span can be a narrow bridge inside the band.
    let runs: Vec<Span> = trace
        .spans
        .iter()
        .filter_map(|s| run_through(mask, s))
        .collect();
    let seen: Vec<&Span> = runs.iter().collect();
    // Contrast and sharpness on at most 24 rows, evenly spread (their medians are the test).
    let step = seen.len().div_ceil(24).max(1);
    let measures: Vec<(f64, Option<f64>, f64)> = (0..seen.len())
        .step_by(step)
        .filter_map(|i| span_measures(g, seen[i], steep_edges(&seen, i)))
        .collect();
    let mut contrasts: Vec<f64> = measures.iter().map(|m| m.0).collect();
    let contrast = if contrasts.is_empty() {
        0.0
    } else {
        median(&mut contrasts)
    };
    let mut sharps: Vec<f64> = measures.iter().filter_map(|m| m.1).collect();
    let sharpness = if sharps.is_empty() {
        1.0
    } else {
        median(&mut sharps)
    };
    // The contrast in grey levels against the frame's sensor noise.
    let mut depths: Vec<f64> = measures.iter().map(|m| m.2).collect();
    let snr = if depths.is_empty() {
        0.0
    } else {
        median(&mut depths) / g.noise.level.max(1.0)
    };
    // Width and edges of the traced spans themselves (seen, not bridged): the mask's runs
    // widen where a branch or a crossbar joins.
    let traced: Vec<&Span> = trace.spans.iter().filter(|s| !s.fitted).collect();
    let fw = floor_width(&traced, calib, g.content);
    let scale = g.width as f64 / 128.0;
    let smooth = smoothness(&traced, g.width, cfg.edge_tolerance * scale).min(continuity(&seen));
    let mut v = Verdict {
        rows: trace.spans.len(),
        seen_rows: traced.len(),
        contrast,
        sharpness,
        smooth,
        border: along_border(&seen, g.content),
        width: fw,
        snr,
        clutter: clutter(mask, &runs, g.content),
        rejected: None,
    };
    v.rejected = if seen.is_empty() {
        Some(Rejection::TooShort)
    } else {
        v.rejection(g.height, g.noise.smoothed, mask.faint, cfg)
    };
    v
}
