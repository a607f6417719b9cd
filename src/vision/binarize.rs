//! Grey conversion and binarisation of a camera frame.
//!
//! Grey = (R + G + B) / 3 in 0..255. With the Otsu method the grey image is first flattened:
//! divided by a background estimate (the 90th percentile of each 16 x 12 px block, bilinearly
//! interpolated between block centres; the floor is the majority of every block because the
//! tape is narrower than a block; a block inside a wider band and a block under a glare spot
//! take the floor level around them) and rescaled so floor reads about 230. This removes lighting
//! gradients and brightness changes; Otsu's threshold on the flattened image, capped at
//! `threshold_cap`, then splits tape from floor. A frame whose Otsu classes differ by less
//! than `min_contrast` levels holds no tape: all floor. A frame smoothed against its noise
//! is cut below the floor's spread instead ([`below_the_floor`], or Otsu's threshold where
//! tape covers much of the frame: [`wide_dark_class`]). The fixed method thresholds the raw
//! grey at `threshold`. Output mask: 1 = tape (darker than the threshold), 0 = floor.

use crate::config::{ThresholdMethod, VisionConfig};
use multiversion::multiversion;

/// A binary mask, row-major, 1 = tape.
#[derive(Debug, Clone, Default)]
pub struct Mask {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
    /// Threshold used, grey level (pixels below are tape); None when the frame had no contrast.
    pub threshold: Option<u8>,
}

impl Mask {
    #[inline(always)]
    pub fn at(&self, x: usize, y: usize) -> u8 {
        self.data[y * self.width + x]
    }
}

/// Grey image from interleaved RGB bytes.
#[multiversion(targets("x86_64+avx2", "x86_64+sse4.2"))]
pub fn grey_from_rgb(rgb: &[u8], out: &mut Vec<u8>) {
    // A plain loop over a sized output: an iterator adapter would be compiled outside the
    // SIMD versions and not vectorised with them.
    out.clear();
    out.resize(rgb.len() / 3, 0);
    for (g, p) in out.iter_mut().zip(rgb.chunks_exact(3)) {
        *g = ((p[0] as u16 + p[1] as u16 + p[2] as u16) / 3) as u8;
    }
}

/// Otsu's threshold of a histogram and the two class means; None for a flat histogram.
pub fn otsu(hist: &[u32; 256]) -> Option<(u8, f64, f64)> {
    let total: u64 = hist.iter().map(|&h| h as u64).sum();
    if total == 0 {
        return None;
    }
    let sum_all: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &h)| i as f64 * h as f64)
        .sum();
    let (mut w0, mut sum0) = (0.0f64, 0.0f64);
    let mut best: Option<(u8, f64, f64, f64)> = None;
    for t in 0..255usize {
        w0 += hist[t] as f64;
        sum0 += t as f64 * hist[t] as f64;
        let w1 = total as f64 - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let (m0, m1) = (sum0 / w0, (sum_all - sum0) / w1);
        let between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if best.is_none_or(|b| between > b.1) {
            best = Some((t as u8 + 1, between, m0, m1));
        }
    }
    best.map(|(t, _, m0, m1)| (t, m0, m1))
}

/// Grey-level histogram (four interleaved counters, summed: see [`flatten`]).
pub fn histogram(grey: &[u8]) -> [u32; 256] {
    let mut h4 = [[0u32; 256]; 4];
    count4(grey, &mut h4);
    std::array::from_fn(|i| h4[0][i] + h4[1][i] + h4[2][i] + h4[3][i])
}

/// Add `px` to four interleaved histograms (pixel k to histogram k mod 4).
#[inline]
fn count4<T: Copy + std::ops::AddAssign + From<u8>>(px: &[u8], h: &mut [[T; 256]; 4]) {
    let mut quads = px.chunks_exact(4);
    for q in &mut quads {
        for k in 0..4 {
            h[k][q[k] as usize] += T::from(1);
        }
    }
    for &g in quads.remainder() {
        h[0][g as usize] += T::from(1);
    }
}

/// A block's background below this fraction of its neighbourhood's floor level is tape (see
/// [`fill_bands`]).
const BAND_RATIO: f32 = 0.5;

/// [`BAND_RATIO`] on a frame smoothed against its noise ([`super::noise`]): there the noise
/// left after smoothing and the floor's texture lift a block's top-10 % level, and a block
/// inside wide tape on a dark textured floor reads 0.5-0.7 of the floor around it.
const BAND_RATIO_SMOOTHED: f32 = 0.7;

/// On a smoothed frame, a dark class of Otsu's split holding at least this share of the
/// pixels, with its mean at most [`WIDE_DARK_MEAN`] of the lighter class's, is tape covering
/// much of the frame (see [`wide_dark_class`]).
const WIDE_DARK_SHARE: f64 = 0.1;
const WIDE_DARK_MEAN: f64 = 0.6;

/// A block's background above this multiple of the median of its neighbours' is a glare
/// spot's (see [`cap_glare`]).
const GLARE_RATIO: f32 = 1.3;

/// The rank in its 3 x 3 neighbourhood (itself included) of the level a band block takes:
/// the third brightest, so that a glare spot over one or two blocks is not the floor's level
/// (see [`fill_bands`]).
const FLOOR_RANK: usize = 3;

/// Block size of the background estimate, px.
const BLOCK: (usize, usize) = (16, 12);

/// Flatten the lighting of `grey` in place (see the module docs); `smoothed`: the frame was
/// smoothed against its noise ([`BAND_RATIO_SMOOTHED`]).
pub fn flatten(grey: &mut [u8], width: usize, height: usize, smoothed: bool) {
    let blocks = (width.div_ceil(BLOCK.0), height.div_ceil(BLOCK.1));
    let mut bg = block_backgrounds(grey, width, height, blocks);
    cap_glare(&mut bg, blocks);
    let band_ratio = if smoothed {
        BAND_RATIO_SMOOTHED
    } else {
        BAND_RATIO
    };
    fill_bands(&mut bg, blocks, band_ratio);
    for b in bg.iter_mut() {
        *b = 230.0 / *b;
    }
    apply_interpolated_gains(grey, width, height, &bg, blocks);
}

/// The background of each `BLOCK` of `grey`: its top-10 % grey level (at least 8), row-major
/// over the `(bw, bh)` blocks.
#[multiversion(targets("x86_64+avx2", "x86_64+sse4.2"))]
fn block_backgrounds(
    grey: &[u8],
    width: usize,
    height: usize,
    (bw, bh): (usize, usize),
) -> Vec<f32> {
    let mut bg = vec![0f32; bw * bh];
    // Four interleaved histograms: consecutive pixels of one grey level (most of a flat
    // floor) would otherwise serialise on one counter's load-increment-store.
    let mut hist = [[0u16; 256]; 4];
    for by in 0..bh {
        for bx in 0..bw {
            let (x0, y0) = (bx * BLOCK.0, by * BLOCK.1);
            let (x1, y1) = ((x0 + BLOCK.0).min(width), (y0 + BLOCK.1).min(height));
            // The block's darkest and brightest levels: the walk starts at the brightest
            // and only the levels between them are cleared for the next block.
            let (mut darkest, mut brightest) = (255u8, 0u8);
            for y in y0..y1 {
                let row = &grey[y * width + x0..y * width + x1];
                count4(row, &mut hist);
                darkest = row.iter().fold(darkest, |m, &g| m.min(g));
                brightest = row.iter().fold(brightest, |m, &g| m.max(g));
            }
            let n = ((x1 - x0) * (y1 - y0)) as u32;
            let mut need = n / 10; // top 10 %
            let mut level = brightest as usize;
            while level > 0 {
                let h = hist.iter().map(|h| h[level] as u32).sum::<u32>();
                if h > need {
                    break;
                }
                need -= h;
                level -= 1;
            }
            for h in hist.iter_mut() {
                h[darkest as usize..=brightest as usize].fill(0);
            }
            bg[by * bw + bx] = (level as f32).max(8.0);
        }
    }
    bg
}

/// The backgrounds of the blocks around `(bx, by)` (itself included when `centre`), in the
/// 3 x 3 neighbourhood the grid has there.
fn neighbourhood(
    bg: &[f32],
    (bw, bh): (usize, usize),
    (bx, by): (usize, usize),
    centre: bool,
) -> ([f32; 9], usize) {
    let (mut out, mut n) = ([0f32; 9], 0);
    for ny in by.saturating_sub(1)..(by + 2).min(bh) {
        for nx in bx.saturating_sub(1)..(bx + 2).min(bw) {
            if centre || (nx, ny) != (bx, by) {
                out[n] = bg[ny * bw + nx];
                n += 1;
            }
        }
    }
    (out, n)
}

/// A glare spot (a lamp's reflection) is far brighter than the floor around it, and the
/// top-10 % level of a block it covers is the glare's: divided by it, the floor in that
/// block would read dark, and [`fill_bands`] would spread the glare's level to the blocks
/// around it, so that the whole floor near the spot read as dark as tape. Lighting varies
/// slowly from block to block: a block brighter than `GLARE_RATIO` times the median of its
/// neighbours takes that median (the glare then reads above 255, which is floor).
fn cap_glare(bg: &mut [f32], blocks: (usize, usize)) {
    let prev = bg.to_vec();
    for by in 0..blocks.1 {
        for bx in 0..blocks.0 {
            let (i, (mut levels, n)) = (
                by * blocks.0 + bx,
                neighbourhood(&prev, blocks, (bx, by), false),
            );
            let around = &mut levels[..n];
            // No brighter than GLARE_RATIO times the darkest neighbour (infinite where there
            // is none): not above the median's.
            let darkest = around.iter().fold(f32::INFINITY, |m, &v| m.min(v));
            if prev[i] <= GLARE_RATIO * darkest {
                continue;
            }
            around.sort_by(f32::total_cmp);
            let median = around[around.len() / 2];
            if prev[i] > GLARE_RATIO * median {
                bg[i] = median;
            }
        }
    }
}

/// A block inside a band of tape wider than the block has tape as its top-10 % level, and
/// dividing by it would turn the inside of the band into floor. Lighting varies slowly from
/// block to block, tape against floor by 3x or more: a block darker than `ratio`
/// ([`BAND_RATIO`]) of the `FLOOR_RANK`-th brightest level of its neighbourhood takes that
/// level (the brightest alone would be a glare spot's, where [`cap_glare`] left one). Three
/// passes fill bands up to six blocks (96 px) across from their edges.
fn fill_bands(bg: &mut [f32], blocks: (usize, usize), ratio: f32) {
    for _ in 0..3 {
        let prev = bg.to_vec();
        for by in 0..blocks.1 {
            for bx in 0..blocks.0 {
                let (i, (mut levels, n)) = (
                    by * blocks.0 + bx,
                    neighbourhood(&prev, blocks, (bx, by), true),
                );
                let around = &mut levels[..n];
                // Not darker than `ratio` of the brightest: not of any lower rank either.
                let brightest = around.iter().fold(0f32, |m, &v| m.max(v));
                if prev[i] >= ratio * brightest {
                    continue;
                }
                around.sort_by(|a, b| b.total_cmp(a));
                let floor = around[FLOOR_RANK.min(around.len()) - 1];
                if prev[i] < ratio * floor {
                    bg[i] = floor;
                }
            }
        }
    }
}

/// Multiply `grey` by the block gains `gain` (230 / background), bilinearly interpolated
/// between block centres; the column weights are shared by all rows, the row weights by all
/// columns. Integer walk: gains in 16.16 fixed point, column weights in 0..=256. The
/// columns between two block centres (and those beyond the outer centres) share their two
/// blocks: one run each, so the inner loops are over plain slices and vectorise.
#[multiversion(targets("x86_64+avx2", "x86_64+sse4.2"))]
fn apply_interpolated_gains(
    grey: &mut [u8],
    width: usize,
    height: usize,
    gain: &[f32],
    (bw, bh): (usize, usize),
) {
    // Each column's weight, and (first column, end, left block, right block) of each run.
    let mut weights = Vec::with_capacity(width);
    let mut runs: Vec<(usize, usize, usize, usize)> = Vec::with_capacity(bw + 1);
    for x in 0..width {
        let fx = ((x as f32 + 0.5) / BLOCK.0 as f32 - 0.5).clamp(0.0, (bw - 1) as f32);
        let (x0, x1) = (fx as usize, (fx as usize + 1).min(bw - 1));
        weights.push(((fx - x0 as f32) * 256.0) as i32);
        match runs.last_mut() {
            Some(r) if (r.2, r.3) == (x0, x1) => r.1 = x + 1,
            _ => runs.push((x, x + 1, x0, x1)),
        }
    }
    let (mut row_gain, mut gains) = (vec![0i32; bw], vec![0i32; width]);
    for y in 0..height {
        let fy = ((y as f32 + 0.5) / BLOCK.1 as f32 - 0.5).clamp(0.0, (bh - 1) as f32);
        let y0 = fy as usize;
        let (y1, ty) = ((y0 + 1).min(bh - 1), fy - y0 as f32);
        for (bx, g) in row_gain.iter_mut().enumerate() {
            *g = ((gain[y0 * bw + bx] * (1.0 - ty) + gain[y1 * bw + bx] * ty) * 65536.0) as i32;
        }
        for &(from, to, x0, x1) in &runs {
            let (a, b) = (row_gain[x0], row_gain[x1]);
            for (k, &tx) in gains[from..to].iter_mut().zip(&weights[from..to]) {
                *k = interpolate(a, b, tx);
            }
        }
        apply_gains(&mut grey[y * width..(y + 1) * width], &gains);
    }
}

/// The gain `tx` / 256 of the way from `a` to `b` (16.16 fixed point). Exact in i32: a gain
/// is at most 230 / 8 (a block's background is at least 8), 1.9e6 in 16.16, so the product
/// with a weight of at most 256 stays under 2^29.
#[inline(always)]
fn interpolate(a: i32, b: i32, tx: i32) -> i32 {
    a + (((b - a) * tx) >> 8)
}

/// Multiply each grey level by its 16.16 gain, (g k) >> 16 saturated at 255, in 16-bit lanes:
/// with k = 65536 hi + lo, (g k) >> 16 = g hi + (g lo) >> 16 exactly, and g hi <= 255 x 28
/// fits 16 bits; the second term is the high half of a 16 x 16-bit product, one
/// instruction for eight pixels even on baseline x86-64 (SSE2) and on NEON.
#[inline(always)]
fn apply_gains(row: &mut [u8], gains: &[i32]) {
    for (g, &k) in row.iter_mut().zip(gains) {
        let (hi, lo) = ((k >> 16) as u16, (k & 0xffff) as u32);
        let v = *g as u16 * hi + ((*g as u32 * lo) >> 16) as u16;
        *g = v.min(255) as u8;
    }
}

/// The threshold of a smoothed noisy frame: `sigmas` robust standard deviations of the grey
/// level below its median, the spread taken from the median to the lower quartile (the
/// tape, a few per cent of the pixels, hardly moves either). On such a frame the floor's
/// spread is wide and Otsu splits it rather than tape from floor.
pub fn below_the_floor(hist: &[u32; 256], sigmas: f64) -> u8 {
    let (q1, median) = (quantile(hist, 0.25), quantile(hist, 0.5));
    (median - sigmas * (median - q1) / 0.674).clamp(0.0, 255.0) as u8
}

/// The threshold of a smoothed frame where tape covers much of it (a low camera over wide
/// tape): Otsu's, where its darker class holds [`WIDE_DARK_SHARE`] of the pixels or more and
/// is clearly darker ([`WIDE_DARK_MEAN`]). There the lower quartile is tape, and
/// [`below_the_floor`] falls under the tape's own level. On a bare textured floor Otsu splits
/// the floor's blotches, whose classes are closer than that.
pub fn wide_dark_class(hist: &[u32; 256]) -> Option<u8> {
    let (t, dark_mean, light_mean) = otsu(hist)?;
    let total: u64 = hist.iter().map(|&h| h as u64).sum();
    let dark: u64 = hist[..t as usize].iter().map(|&h| h as u64).sum();
    let wide = dark as f64 >= WIDE_DARK_SHARE * total as f64;
    (wide && dark_mean <= WIDE_DARK_MEAN * light_mean).then_some(t)
}

/// The grey level at a fraction `f` of a histogram's pixels: the lowest level with more than
/// that fraction of them at or below it.
pub fn quantile(hist: &[u32; 256], f: f64) -> f64 {
    let total: u64 = hist.iter().map(|&c| c as u64).sum();
    let n = (total as f64 * f) as u64;
    let mut seen = 0u64;
    for (g, &c) in hist.iter().enumerate() {
        seen += c as u64;
        if seen > n {
            return g as f64;
        }
    }
    255.0
}

/// Binarise a grey image into `mask` (reusing its buffer). With the Otsu method `grey` is
/// flattened in place first, so callers that warp it afterwards see the flattened image; a
/// frame `smoothed` against noise ([`super::noise`]) is cut at [`below_the_floor`] instead
/// of Otsu's threshold, or at Otsu's where [`wide_dark_class`] finds tape covering much of
/// the frame (the higher of the two, capped at `threshold_cap` as well).
pub fn binarize(
    grey: &mut [u8],
    (width, height): (usize, usize),
    cfg: &VisionConfig,
    smoothed: bool,
    mask: &mut Mask,
) {
    if cfg.threshold_method == ThresholdMethod::Otsu {
        flatten(grey, width, height, smoothed);
    }
    mask.width = width;
    mask.height = height;
    mask.data.clear();
    let threshold = match cfg.threshold_method {
        ThresholdMethod::Fixed => Some(cfg.threshold),
        ThresholdMethod::Otsu if smoothed => {
            let hist = histogram(grey);
            let t =
                below_the_floor(&hist, cfg.denoise.sigmas).max(wide_dark_class(&hist).unwrap_or(0));
            Some(t.min(cfg.threshold_cap))
        }
        ThresholdMethod::Otsu => otsu(&histogram(grey)).and_then(|(t, m0, m1)| {
            (m1 - m0 >= cfg.min_contrast).then_some(t.min(cfg.threshold_cap))
        }),
    };
    mask.threshold = threshold;
    match threshold {
        Some(t) => below(grey, t, &mut mask.data),
        None => mask.data.resize(width * height, 0),
    }
}

/// `out` becomes 1 for each pixel of `grey` darker than `t`, else 0 (a mask's data).
#[multiversion(targets("x86_64+avx2", "x86_64+sse4.2"))]
pub fn below(grey: &[u8], t: u8, out: &mut Vec<u8>) {
    out.clear();
    out.resize(grey.len(), 0);
    for (m, &g) in out.iter_mut().zip(grey) {
        *m = (g < t) as u8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn otsu_splits_a_bimodal_histogram_between_the_modes() {
        let mut h = [0u32; 256];
        h[20] = 100;
        h[200] = 900;
        let (t, m0, m1) = otsu(&h).unwrap();
        assert!(t > 20 && t <= 200, "{t}");
        assert_eq!((m0, m1), (20.0, 200.0));
    }

    #[test]
    fn lighting_gradient_does_not_turn_dark_floor_into_tape() {
        // Floor from 90 (left) to 240 (right) with a 3 px tape at x = 60..62 of value 30.
        let (w, h) = (128, 72);
        let mut grey: Vec<u8> = (0..w * h)
            .map(|i| {
                let x = i % w;
                if (60..63).contains(&x) {
                    30
                } else {
                    (90 + x * 150 / w) as u8
                }
            })
            .collect();
        let mut m = Mask::default();
        binarize(&mut grey, (w, h), &VisionConfig::default(), false, &mut m);
        for (i, &v) in m.data.iter().enumerate() {
            assert_eq!(v == 1, (60..63).contains(&(i % w)), "px {}", i % w);
        }
    }

    #[test]
    fn a_glare_spot_on_a_dark_floor_neither_dims_the_floor_nor_hides_the_tape() {
        // A dark floor (60) with a lamp's reflection (up to 250, about 2 x 2 blocks) right
        // of a 6 px tape (20). Divided by the glare's level, the floor around the spot read
        // as dark as tape, and its level spread over the blocks around it.
        let (w, h) = (128, 72);
        let mut grey: Vec<u8> = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f64, (i / w) as f64);
                let r2 = ((x - 92.0).powi(2) + (y - 36.0).powi(2)) / (2.0 * 9.0f64.powi(2));
                if (30.0..36.0).contains(&x) {
                    20
                } else {
                    (60.0 + 190.0 * (-r2).exp()) as u8
                }
            })
            .collect();
        let mut m = Mask::default();
        binarize(&mut grey, (w, h), &VisionConfig::default(), false, &mut m);
        for (i, &v) in m.data.iter().enumerate() {
            assert_eq!(
                v == 1,
                (30..36).contains(&(i % w)),
                "px ({}, {})",
                i % w,
                i / w
            );
        }
    }

    #[test]
    fn a_noisy_floor_is_cut_well_below_its_median() {
        // A floor spread evenly over 180..220: median 200, lower quartile 190 (a robust std
        // of 14.8), so 2.5 std below the median is 162.
        let mut h = [0u32; 256];
        h[180..220].fill(25);
        assert_eq!(below_the_floor(&h, 2.5), 162);
        // Tape of 3 % of the pixels at 60 moves neither the median nor the quartile much.
        h[60] = 30;
        assert!((155..=162).contains(&below_the_floor(&h, 2.5)));
    }

    /// A dark floor (about 60) with blotches of +-20 % over 6 x 6 px cells and a little
    /// noise, as a smoothed noisy frame is, with tape at 0.45 of the floor over the columns
    /// `tape` (empty: a bare floor).
    fn dark_textured_frame(tape: std::ops::Range<usize>) -> Vec<u8> {
        let (w, h) = (128usize, 72usize);
        let hash = |a: usize, b: usize| ((a * 7919 + b * 104729) % 1000) as f64 / 1000.0;
        (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let blotch = 1.0 + 0.4 * (hash(x / 6, y / 6) - 0.5);
                let level = if tape.contains(&x) { 0.45 } else { 1.0 };
                (60.0 * blotch * level + 6.0 * (hash(x, y) - 0.5)) as u8
            })
            .collect()
    }

    #[test]
    fn wide_tape_on_a_smoothed_dark_textured_floor_is_cut_whole() {
        // 40 px of tape, a third of the frame, as a camera 8 cm above 60 mm tape sees it.
        let mut grey = dark_textured_frame(40..80);
        let mut m = Mask::default();
        binarize(&mut grey, (128, 72), &VisionConfig::default(), true, &mut m);
        let share = |cols: std::ops::Range<usize>| {
            let n = m
                .data
                .iter()
                .enumerate()
                .filter(|(i, _)| cols.contains(&(i % 128)));
            let (mut tape, mut all) = (0, 0);
            for (_, &v) in n {
                (tape, all) = (tape + v as usize, all + 1);
            }
            tape as f64 / all as f64
        };
        // Inside the band (its edge columns aside) and on the floor well away from it.
        assert!(share(42..78) > 0.95, "tape cut {:.3}", share(42..78));
        assert!(share(0..30) < 0.02, "floor cut {:.3}", share(0..30));
        assert!(share(90..128) < 0.02, "floor cut {:.3}", share(90..128));
    }

    #[test]
    fn a_bare_dark_textured_floor_has_no_wide_dark_class() {
        let mut grey = dark_textured_frame(0..0);
        flatten(&mut grey, 128, 72, true);
        assert_eq!(wide_dark_class(&histogram(&grey)), None);
        let mut with_tape = dark_textured_frame(40..80);
        flatten(&mut with_tape, 128, 72, true);
        assert!(wide_dark_class(&histogram(&with_tape)).is_some());
    }

    #[test]
    fn the_16_bit_gain_walk_equals_64_bit_arithmetic_at_the_largest_gains() {
        // The largest gain is 230 / 8 in 16.16; the walk must agree with 64-bit arithmetic
        // there and between a largest and a smallest gain.
        let (hi, lo) = ((230.0f32 / 8.0 * 65536.0) as i32, 65536);
        for (a, b) in [(hi, hi), (hi, lo), (lo, hi)] {
            for tx in 0..=256 {
                let k = interpolate(a, b, tx);
                let wide = a as i64 + (((b as i64 - a as i64) * tx as i64) >> 8);
                assert_eq!(k as i64, wide);
                let mut row: Vec<u8> = (0..=255).collect();
                apply_gains(&mut row, &vec![k; 256]);
                for (g, &v) in row.iter().enumerate() {
                    assert_eq!(v as i64, ((g as i64 * wide) >> 16).min(255));
                }
            }
        }
    }

    #[test]
    fn flat_frame_has_no_tape() {
        let mut grey = vec![200u8; 64];
        let mut m = Mask::default();
        binarize(&mut grey, (8, 8), &VisionConfig::default(), false, &mut m);
        assert!(m.threshold.is_none());
        assert!(m.data.iter().all(|&v| v == 0));
    }

    #[test]
    fn dark_pixels_become_tape_under_brightness_change() {
        for scale in [0.6, 1.0, 1.2] {
            let mut grey: Vec<u8> = (0..64)
                .map(|i| (if i % 8 == 3 { 25.0_f64 } else { 210.0 } * scale).min(255.0) as u8)
                .collect();
            let mut m = Mask::default();
            binarize(&mut grey, (8, 8), &VisionConfig::default(), false, &mut m);
            for (i, &v) in m.data.iter().enumerate() {
                assert_eq!(v == 1, i % 8 == 3, "scale {scale} px {i}");
            }
        }
    }
}
