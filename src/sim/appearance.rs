//! The pixel-level parts of the camera's appearance randomisation (`camera.randomize`): the
//! floor speckle's hash, a 3x3 blur, and a pass through the realism generator.

use image::RgbImage;
use rand::Rng;

/// `out` through a random condition of the realism generator (not the clean one), brought
/// back to its size as a real camera's frame would be (padded, then scaled).
pub fn realistic<R: Rng>(out: &mut RgbImage, rng: &mut R) {
    use crate::camera::realism::{Condition, apply};
    let pool = &Condition::ALL[1..];
    let c = pool[rng.random_range(0..pool.len())];
    let img = apply(out, c, rng);
    let (w, h) = out.dimensions();
    if img.dimensions() == (w, h) {
        *out = img;
        return;
    }
    let (padded, _) = crate::camera::frame::pad_to_aspect(&img, w as f64 / h as f64);
    *out = image::imageops::resize(&padded, w, h, image::imageops::FilterType::Triangle);
}

/// Cheap deterministic value in [-0.5, 0.5) from an integer.
pub fn hash_noise(k: u64) -> f32 {
    let mut x = k ^ 0x9E37_79B9_7F4A_7C15;
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    (x >> 40) as f32 / (1u64 << 24) as f32 - 0.5
}

pub fn box_blur3(img: &mut RgbImage) {
    let src = img.clone();
    let (w, h) = (img.width() as i64, img.height() as i64);
    for y in 0..h {
        for x in 0..w {
            let mut s = [0u32; 3];
            let mut n = 0;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (xx, yy) = (x + dx, y + dy);
                    if xx >= 0 && yy >= 0 && xx < w && yy < h {
                        let p = src.get_pixel(xx as u32, yy as u32).0;
                        for k in 0..3 {
                            s[k] += p[k] as u32;
                        }
                        n += 1;
                    }
                }
            }
            img.put_pixel(x as u32, y as u32, image::Rgb(s.map(|v| (v / n) as u8)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    #[test]
    fn a_realism_pass_keeps_the_render_size_and_is_seeded() {
        let base = RgbImage::from_fn(128, 72, |x, _| {
            if (60..66).contains(&x) {
                image::Rgb([20, 20, 20])
            } else {
                image::Rgb([210, 205, 200])
            }
        });
        for seed in 0..40 {
            let (mut a, mut b) = (base.clone(), base.clone());
            realistic(&mut a, &mut StdRng::seed_from_u64(seed));
            realistic(&mut b, &mut StdRng::seed_from_u64(seed));
            assert_eq!(a.dimensions(), (128, 72));
            assert_eq!(a, b);
        }
    }
}
