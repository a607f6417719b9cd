//! Grey conversion and binarisation of a camera frame.
//!
//! Grey = (R + G + B) / 3 in 0..255. With the Otsu method the grey image is first flattened:
//! divided by a background estimate (the 90th percentile of each 16 x 12 px block, bilinearly
//! interpolated between block centres; the floor is the majority of every block because the
//! tape is narrower than a block) and rescaled so floor reads about 230. This removes lighting
//! gradients and brightness changes; Otsu's threshold on the flattened image, capped at
//! `threshold_cap`, then splits tape from floor. A frame whose Otsu classes differ by less
//! than `min_contrast` levels holds no tape: all floor. The fixed method thresholds the raw
//! grey at `threshold`. Output mask: 1 = tape (darker than the threshold), 0 = floor.

use crate::config::{ThresholdMethod, VisionConfig};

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
pub fn grey_from_rgb(rgb: &[u8], out: &mut Vec<u8>) {
    out.clear();
    out.extend(
        rgb.chunks_exact(3)
            .map(|p| ((p[0] as u16 + p[1] as u16 + p[2] as u16) / 3) as u8),
    );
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

/// A block's background below this fraction of its brightest neighbour's is tape (see
/// [`flatten`]).
const BAND_RATIO: f32 = 0.5;

/// Block size of the background estimate, px.
const BLOCK: (usize, usize) = (16, 12);

/// Flatten the lighting of `grey` in place (see the module docs).
pub fn flatten(grey: &mut [u8], width: usize, height: usize) {
    let (bw, bh) = (width.div_ceil(BLOCK.0), height.div_ceil(BLOCK.1));
    let mut bg = vec![0f32; bw * bh];
    // Four interleaved histograms: consecutive pixels of one grey level (most of a flat
    // floor) would otherwise serialise on one counter's load-increment-store.
    let mut hist = [[0u16; 256]; 4];
    for by in 0..bh {
        for bx in 0..bw {
            hist.iter_mut().for_each(|h| h.fill(0));
            let (x0, y0) = (bx * BLOCK.0, by * BLOCK.1);
            let (x1, y1) = ((x0 + BLOCK.0).min(width), (y0 + BLOCK.1).min(height));
            for y in y0..y1 {
                count4(&grey[y * width + x0..y * width + x1], &mut hist);
            }
            let n = ((x1 - x0) * (y1 - y0)) as u32;
            let mut need = n / 10; // top 10 %
            let mut level = 255;
            while level > 0 {
                let h = hist.iter().map(|h| h[level] as u32).sum::<u32>();
                if h > need {
                    break;
                }
                need -= h;
                level -= 1;
            }
            bg[by * bw + bx] = (level as f32).max(8.0);
        }
    }
    // A block inside a band of tape wider than the block has tape as its top-10 % level, and
    // dividing by it would turn the inside of the band into floor. Lighting varies slowly
    // from block to block, tape against floor by 3x or more: a block darker than
    // `BAND_RATIO` of its brightest neighbour takes that neighbour's level. Three passes
    // fill bands up to six blocks (96 px) across from their edges.
    for _ in 0..3 {
        let prev = bg.clone();
        for by in 0..bh {
            for bx in 0..bw {
                let mut brightest = 0f32;
                for ny in by.saturating_sub(1)..(by + 2).min(bh) {
                    for nx in bx.saturating_sub(1)..(bx + 2).min(bw) {
                        brightest = brightest.max(prev[ny * bw + nx]);
                    }
                }
                if prev[by * bw + bx] < BAND_RATIO * brightest {
                    bg[by * bw + bx] = brightest;
                }
            }
        }
    }
    // Bilinear interpolation of the gain 230 / background between block centres; the column
    // weights are shared by all rows, the row weights by all columns.
    for b in bg.iter_mut() {
        *b = 230.0 / *b;
    }
    // Integer walk: gains in 16.16 fixed point, column weights in 0..=256.
    let cols: Vec<(usize, usize, i64)> = (0..width)
        .map(|x| {
            let fx = ((x as f32 + 0.5) / BLOCK.0 as f32 - 0.5).clamp(0.0, (bw - 1) as f32);
            let x0 = fx as usize;
            (x0, (x0 + 1).min(bw - 1), ((fx - x0 as f32) * 256.0) as i64)
        })
        .collect();
    let mut row_gain = vec![0i64; bw];
    for y in 0..height {
        let fy = ((y as f32 + 0.5) / BLOCK.1 as f32 - 0.5).clamp(0.0, (bh - 1) as f32);
        let y0 = fy as usize;
        let (y1, ty) = ((y0 + 1).min(bh - 1), fy - y0 as f32);
        for (bx, g) in row_gain.iter_mut().enumerate() {
            *g = ((bg[y0 * bw + bx] * (1.0 - ty) + bg[y1 * bw + bx] * ty) * 65536.0) as i64;
        }
        for (g, &(x0, x1, tx)) in grey[y * width..(y + 1) * width].iter_mut().zip(&cols) {
            let k = row_gain[x0] + (((row_gain[x1] - row_gain[x0]) * tx) >> 8);
            *g = ((*g as i64 * k) >> 16).min(255) as u8;
        }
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
/// of Otsu's threshold (capped at `threshold_cap` as well).
pub fn binarize(
    grey: &mut [u8],
    (width, height): (usize, usize),
    cfg: &VisionConfig,
    smoothed: bool,
    mask: &mut Mask,
) {
    if cfg.threshold_method == ThresholdMethod::Otsu {
        flatten(grey, width, height);
    }
    mask.width = width;
    mask.height = height;
    mask.data.clear();
    let threshold = match cfg.threshold_method {
        ThresholdMethod::Fixed => Some(cfg.threshold),
        ThresholdMethod::Otsu if smoothed => {
            Some(below_the_floor(&histogram(grey), cfg.denoise.sigmas).min(cfg.threshold_cap))
        }
        ThresholdMethod::Otsu => otsu(&histogram(grey)).and_then(|(t, m0, m1)| {
            (m1 - m0 >= cfg.min_contrast).then_some(t.min(cfg.threshold_cap))
        }),
    };
    mask.threshold = threshold;
    match threshold {
        Some(t) => mask.data.extend(grey.iter().map(|&g| (g < t) as u8)),
        None => mask.data.resize(width * height, 0),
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
