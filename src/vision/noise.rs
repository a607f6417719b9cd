//! Sensor noise: how noisy a frame is, and smoothing a frame too noisy to binarise pixel by
//! pixel. On a dim floor a cheap camera's noise can reach a sixth of the floor's grey level
//! (`camera::realism`'s dark_textured_floor: 0.09-0.28, every other condition at most 0.07);
//! the Otsu split of such a frame falls inside the floor's noise and the mask is speckle in
//! which the tape breaks up. Above `vision.denoise.noise_ratio` the grey frame is smoothed by
//! a 3x3 box (the noise / 3) and binarised at the floor's median less
//! `vision.denoise.sigmas` of its spread ([`super::binarize`]).

use super::binarize::quantile;
use crate::config::DenoiseConfig;

/// What [`measure`] reads off a grey image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    /// The sensor noise, grey levels (std): the median absolute difference of horizontal
    /// neighbours, / (0.6745 sqrt 2). Texture and edges change little from one pixel to
    /// the next; noise does.
    pub noise: f64,
    /// The floor's grey level: the 90th percentile of the sampled pixels.
    pub floor: f64,
}

/// The noise and floor levels of a grey image, from one pass over every other pair of
/// every fourth row of the camera's image `content` (about 1150 pairs at 128x72).
pub fn measure(data: &[u8], width: usize, height: usize, content: (usize, usize)) -> Levels {
    let (mut diffs, mut greys) = ([0u32; 256], [0u32; 256]);
    let mut n = 0u32;
    for y in (0..height).step_by(4) {
        let row = &data[y * width..(y + 1) * width];
        for x in (content.0..content.1.min(width - 1)).step_by(2) {
            diffs[row[x].abs_diff(row[x + 1]) as usize] += 1;
            greys[row[x] as usize] += 1;
            n += 1;
        }
    }
    Levels {
        noise: median_difference(&diffs, n) / (0.6745 * std::f64::consts::SQRT_2),
        floor: quantile(&greys, 0.9),
    }
}

/// The median of a histogram of differences, interpolated within its bin (a difference d
/// stands for d - 0.5..d + 0.5, and 0 for 0..0.5): whole grey levels would step the noise
/// estimate by 1.05.
fn median_difference(hist: &[u32; 256], n: u32) -> f64 {
    let (half, mut seen) = (n as f64 / 2.0, 0.0);
    for (d, &c) in hist.iter().enumerate() {
        let c = c as f64;
        if c > 0.0 && seen + c >= half {
            let (lo, width) = if d == 0 {
                (0.0, 0.5)
            } else {
                (d as f64 - 0.5, 1.0)
            };
            return lo + width * (half - seen) / c;
        }
        seen += c;
    }
    0.0
}

/// A 3x3 box filter in place, the border replicated; `sums` is scratch. The mean of nine
/// pixels has a third of their noise.
pub fn box3(grey: &mut [u8], width: usize, height: usize, sums: &mut Vec<u16>) {
    if width < 3 || height < 3 {
        return;
    }
    sums.clear();
    sums.resize(width * height, 0);
    for (row, out) in grey.chunks(width).zip(sums.chunks_mut(width)) {
        out[0] = 2 * row[0] as u16 + row[1] as u16;
        for x in 1..width - 1 {
            out[x] = row[x - 1] as u16 + row[x] as u16 + row[x + 1] as u16;
        }
        out[width - 1] = row[width - 2] as u16 + 2 * row[width - 1] as u16;
    }
    for y in 0..height {
        let (a, c) = (y.saturating_sub(1) * width, (y + 1).min(height - 1) * width);
        let (above, here, below) = (&sums[a..a + width], &sums[y * width..], &sums[c..c + width]);
        for (x, g) in grey[y * width..(y + 1) * width].iter_mut().enumerate() {
            *g = ((above[x] + here[x] + below[x] + 4) / 9) as u8;
        }
    }
}

/// A frame's sensor noise as the pipeline binarises it, and whether it was smoothed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Noise {
    /// Sensor noise of the grey frame as the pipeline binarises it, grey levels (std): after
    /// [`box3`] a third of the frame's own.
    pub level: f64,
    /// The frame was smoothed: its grain is then about 3 px across.
    pub smoothed: bool,
}

/// Measure the sensor noise of `grey` (the camera's image in columns `content`; `upscale`:
/// how much the frame was enlarged, which hides noise by interpolation) and smooth `grey`
/// with [`box3`] where the noise exceeds `cfg.noise_ratio` of the floor's grey level.
pub fn denoise(
    grey: &mut [u8],
    (width, height): (usize, usize),
    content: (usize, usize),
    upscale: f64,
    cfg: &DenoiseConfig,
    scratch: &mut Vec<u16>,
) -> Noise {
    let levels = measure(grey, width, height, content);
    let level = levels.noise * upscale;
    if !cfg.enabled || !(level > cfg.noise_ratio * levels.floor) {
        return Noise {
            level,
            smoothed: false,
        };
    }
    box3(grey, width, height, scratch);
    Noise {
        level: level / 3.0,
        smoothed: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn noisy(floor: f64, half_range: f64, seed: u64) -> Vec<u8> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        (0..128 * 72)
            .map(|_| (floor + rng.random_range(-half_range..half_range)).clamp(0.0, 255.0) as u8)
            .collect()
    }

    #[test]
    fn the_noise_level_reads_sensor_noise_and_not_texture() {
        // A flat floor with noise of std 10 (a uniform draw of +-17.3 has std 10).
        let n = measure(&noisy(100.0, 17.3, 1), 128, 72, (0, 127)).noise;
        assert!((8.0..12.0).contains(&n), "{n}");
        // Smooth blobs and a tape edge, no noise: next to nothing.
        let blotchy: Vec<u8> = (0..128 * 72)
            .map(|i| {
                let (x, y) = ((i % 128) as f64, (i / 128) as f64);
                let b = 150.0 + 40.0 * ((x / 7.0).sin() * (y / 5.0).cos());
                if (60.0..64.0).contains(&x) {
                    30
                } else {
                    b as u8
                }
            })
            .collect();
        assert!(measure(&blotchy, 128, 72, (0, 127)).noise < 4.0);
    }

    #[test]
    fn the_box_filter_divides_noise_by_three_and_keeps_a_flat_frame() {
        let mut g = noisy(120.0, 17.3, 2);
        box3(&mut g, 128, 72, &mut Vec::new());
        let n = measure(&g, 128, 72, (1, 126)).noise;
        // Neighbouring means share six of nine pixels: the estimate reads lower still.
        assert!(n < 10.0 / 3.0, "{n}");
        let mut flat = vec![77u8; 128 * 72];
        box3(&mut flat, 128, 72, &mut Vec::new());
        assert!(flat.iter().all(|&v| v == 77));
    }

    #[test]
    fn only_a_frame_noisy_for_its_floor_is_smoothed() {
        let cfg = DenoiseConfig::default();
        // Std 10 on a floor of 225 (0.04 of its 90th percentile) and on one of 50 (0.16).
        for (floor, smoothed) in [(225.0, false), (50.0, true)] {
            let mut g = noisy(floor, 17.3, 3);
            let before = g.clone();
            let n = denoise(&mut g, (128, 72), (0, 127), 1.0, &cfg, &mut Vec::new());
            assert_eq!(n.smoothed, smoothed, "floor {floor}: {n:?}");
            assert_eq!(g != before, smoothed);
            let expect = if smoothed { 10.0 / 3.0 } else { 10.0 };
            assert!((n.level - expect).abs() < 0.2 * expect, "{n:?}");
        }
    }
}
