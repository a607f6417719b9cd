//! Frames from a real camera: [`pad_to_aspect`] brings a frame of another aspect to the
//! pipeline's (4:3 padded left and right, wider frames at the top), never stretching it, so
//! rows keep their meaning and x4 maps back exactly; the padding is the frame's floor colour.

use image::{Rgb, RgbImage};

/// Pad `img` to `aspect` (width / height) with grey `fill`; returns the image and the factor
/// padded width / width.
pub fn pad_to_aspect(img: &RgbImage, aspect: f64) -> (RgbImage, f64) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let (pw, ph) = if w / h < aspect - 1e-9 {
        ((h * aspect).round(), h)
    } else if w / h > aspect + 1e-9 {
        (w, (w / aspect).round())
    } else {
        return (img.clone(), 1.0);
    };
    let mut greys: Vec<u8> = img
        .pixels()
        .map(|p| ((p[0] as u32 + p[1] as u32 + p[2] as u32) / 3) as u8)
        .collect();
    greys.sort_unstable();
    let g = greys[(greys.len() * 9 / 10).min(greys.len() - 1)];
    let mut out = RgbImage::from_pixel(pw as u32, ph as u32, Rgb([g, g, g]));
    let (ox, oy) = (((pw - w) / 2.0) as i64, (ph - h) as i64);
    image::imageops::overlay(&mut out, img, ox, oy);
    (out, pw / w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_4_3_frame_is_padded_left_and_right_never_stretched() {
        let mut img = RgbImage::from_pixel(160, 120, Rgb([230, 230, 230]));
        for y in 0..120 {
            img.put_pixel(100, y, Rgb([0, 0, 0]));
        }
        let (p, k) = pad_to_aspect(&img, 16.0 / 9.0);
        assert_eq!((p.width(), p.height()), (213, 120));
        assert!((k - 213.0 / 160.0).abs() < 1e-12);
        // The tape column keeps its offset from the centre, scaled back by k.
        let ox = (213 - 160) / 2;
        assert_eq!(p.get_pixel(100 + ox, 60)[0], 0);
        let x_pad = ((100 + ox) as f64 - 213.0 / 2.0) / (213.0 / 2.0);
        let x_orig = (100.0 - 80.0) / 80.0;
        assert!(
            (x_pad * k - x_orig).abs() < 0.01,
            "{} vs {x_orig}",
            x_pad * k
        );
        // The padding is the frame's floor colour.
        assert_eq!(p.get_pixel(0, 0)[0], 230);
    }
}
