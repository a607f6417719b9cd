//! Grey conversion and binarisation of a camera frame.
//!
//! Grey = (R + G + B) / 3 in 0..255. With the Otsu method the grey image is first flattened
//! ([`super::flatten`]: divided by a background estimate, the floor then about 230), which
//! removes lighting gradients and brightness changes; Otsu's threshold on the flattened image,
//! capped at `threshold_cap`, then splits tape from floor. A frame whose Otsu classes differ
//! by less than `min_contrast_faint` levels holds no tape: all floor; by less than
//! `min_contrast`, it is cut but flagged faint ([`Mask::faint`]: only a long region of it is
//! tape, [`super::presence`]). A frame smoothed against its
//! noise is cut below the floor's spread instead ([`below_the_floor`], or Otsu's threshold
//! where tape covers much of the frame: [`wide_dark_class`]). The fixed method thresholds the
//! raw grey at `threshold`. Output mask: 1 = tape (darker than the threshold), 0 = floor.

use super::flatten::{count4, flatten};
use super::glare::{Around, Lift};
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
    /// Otsu's classes were closer than `vision.min_contrast` (but at least
    /// `vision.min_contrast_faint` apart): a region of this mask must be seen over
    /// `presence.min_rows_faint` of the height.
    pub faint: bool,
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

/// Grey-level histogram (four interleaved counters, summed: see [`count4`]).
pub fn histogram(grey: &[u8]) -> [u32; 256] {
    let mut h4 = [[0u32; 256]; 4];
    count4(grey, &mut h4);
    std::array::from_fn(|i| h4[0][i] + h4[1][i] + h4[2][i] + h4[3][i])
}

/// On a smoothed frame, a dark class of Otsu's split holding at least this share of the
/// pixels, with its mean at most [`WIDE_DARK_MEAN`] of the lighter class's, is tape covering
/// much of the frame (see [`wide_dark_class`]).
const WIDE_DARK_SHARE: f64 = 0.1;
const WIDE_DARK_MEAN: f64 = 0.6;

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
    (smoothed, around): (bool, Option<Around>),
    mask: &mut Mask,
) -> Option<Lift> {
    let lift = if cfg.threshold_method == ThresholdMethod::Otsu {
        flatten(grey, width, height, smoothed, around)
    } else {
        None
    };
    mask.width = width;
    mask.height = height;
    mask.data.clear();
    mask.faint = false;
    let threshold = match cfg.threshold_method {
        ThresholdMethod::Fixed => Some(cfg.threshold),
        ThresholdMethod::Otsu if smoothed => {
            let hist = histogram(grey);
            let t =
                below_the_floor(&hist, cfg.denoise.sigmas).max(wide_dark_class(&hist).unwrap_or(0));
            Some(t.min(cfg.threshold_cap))
        }
        ThresholdMethod::Otsu => otsu(&histogram(grey)).and_then(|(t, m0, m1)| {
            mask.faint = m1 - m0 < cfg.min_contrast;
            (m1 - m0 >= cfg.min_contrast_faint.min(cfg.min_contrast))
                .then_some(t.min(cfg.threshold_cap))
        }),
    };
    mask.threshold = threshold;
    match threshold {
        Some(t) => below(grey, t, &mut mask.data),
        None => mask.data.resize(width * height, 0),
    }
    lift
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

    /// `grey` (`size` px) binarised with the default vision, `smoothed` or not, glare left on.
    fn cut(grey: &mut [u8], size: (usize, usize), smoothed: bool) -> Mask {
        let mut m = Mask::default();
        binarize(
            grey,
            size,
            &VisionConfig::default(),
            (smoothed, None),
            &mut m,
        );
        m
    }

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
        let m = cut(&mut grey, (w, h), false);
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
        let m = cut(&mut grey, (w, h), false);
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
        let m = cut(&mut grey, (128, 72), true);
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
        flatten(&mut grey, 128, 72, true, None);
        assert_eq!(wide_dark_class(&histogram(&grey)), None);
        let mut with_tape = dark_textured_frame(40..80);
        flatten(&mut with_tape, 128, 72, true, None);
        assert!(wide_dark_class(&histogram(&with_tape)).is_some());
    }

    #[test]
    fn flat_frame_has_no_tape() {
        let mut grey = vec![200u8; 64];
        let m = cut(&mut grey, (8, 8), false);
        assert!(m.threshold.is_none());
        assert!(m.data.iter().all(|&v| v == 0));
    }

    #[test]
    fn dark_pixels_become_tape_under_brightness_change() {
        for scale in [0.6, 1.0, 1.2] {
            let mut grey: Vec<u8> = (0..64)
                .map(|i| (if i % 8 == 3 { 25.0_f64 } else { 210.0 } * scale).min(255.0) as u8)
                .collect();
            let m = cut(&mut grey, (8, 8), false);
            for (i, &v) in m.data.iter().enumerate() {
                assert_eq!(v == 1, i % 8 == 3, "scale {scale} px {i}");
            }
        }
    }

    #[test]
    fn a_faint_frame_is_cut_and_flagged_and_a_bare_floor_is_not_cut() {
        // A floor of 2 px cells of 200 and 165 (fine texture) with a 3 px band of 140: Otsu
        // splits the texture, its classes 30-50 levels apart once flattened, and only the
        // band is under the cap. Then the band at 60 on an even floor, and that floor bare.
        let (w, h) = (128, 72);
        let frame = |band: u8, dark_cell: u8| -> Vec<u8> {
            (0..w * h)
                .map(|i| match (i % w, i / w) {
                    (x, _) if (60..63).contains(&x) => band,
                    (x, y) if (x / 2 + y / 2) % 2 == 0 => 200,
                    _ => dark_cell,
                })
                .collect()
        };
        let cut_frame = |band: u8, dark_cell: u8| cut(&mut frame(band, dark_cell), (w, h), false);
        let faint = cut_frame(140, 165);
        assert!(
            faint.faint && faint.threshold.is_some(),
            "{:?}",
            faint.threshold
        );
        let col = |x: usize| (0..h).map(|y| faint.at(x, y) as usize).sum::<usize>();
        assert!(
            col(61) == h && col(20) + col(21) == 0,
            "{:?}",
            faint.threshold
        );
        let clear = cut_frame(60, 200);
        assert!(!clear.faint && clear.threshold.is_some());
        let bare = cut_frame(200, 200);
        assert!(bare.threshold.is_none() && bare.data.iter().all(|&v| v == 0));
    }
}
