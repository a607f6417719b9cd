//! The state contract on adversarial frames: every state entry stays in [-1, 1].

use super::*;
use rand::{Rng, SeedableRng, rngs::StdRng};

fn check(pipe: &mut Pipeline, img: &RgbImage, what: &str) {
    for (v, w) in [(0.3, 0.0), (0.0, 2.0), (-0.2, -1.5), (f64::NAN, 0.1)] {
        let p = pipe.process(img, v, w);
        if let Some(s) = p.state {
            for (k, x) in s.0[..11].iter().enumerate() {
                assert!(
                    x.is_finite() && (-1.0..=1.0).contains(x),
                    "{what}: s[{k}] = {x}"
                );
            }
        }
    }
}

fn frame(w: u32, h: u32, mut f: impl FnMut(u32, u32) -> u8) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| {
        let g = f(x, y);
        image::Rgb([g, g, g])
    })
}

#[test]
fn every_state_point_stays_in_the_unit_box_on_adversarial_frames() {
    let cfg = crate::config::Config::default();
    let calib = Calibration::from_config(&cfg.camera);
    let mut pipe = Pipeline::new(calib, &cfg.vision);
    let (w, h) = (calib.width, calib.height);
    let mut rng = StdRng::seed_from_u64(7);
    let mut cases: Vec<(String, RgbImage)> = vec![
        ("black".into(), frame(w, h, |_, _| 0)),
        ("white".into(), frame(w, h, |_, _| 255)),
        (
            "checkerboard".into(),
            frame(w, h, |x, y| if (x / 8 + y / 8) % 2 == 0 { 0 } else { 255 }),
        ),
        (
            "pixel checkerboard".into(),
            frame(w, h, |x, y| if (x + y) % 2 == 0 { 0 } else { 255 }),
        ),
        (
            "single-pixel line".into(),
            frame(w, h, |x, _| if x == w / 2 { 0 } else { 230 }),
        ),
        (
            "single pixel".into(),
            frame(w, h, |x, y| if x == 3 && y == h - 1 { 0 } else { 230 }),
        ),
        (
            "left edge band".into(),
            frame(w, h, |x, _| if x < 3 { 0 } else { 230 }),
        ),
        (
            "right edge band".into(),
            frame(w, h, |x, _| if x + 3 >= w { 0 } else { 230 }),
        ),
        (
            "bottom half dark".into(),
            frame(w, h, |_, y| if y > h / 2 { 10 } else { 230 }),
        ),
        ("1x1".into(), frame(1, 1, |_, _| 0)),
        ("640x480 noise".into(), {
            let mut r = StdRng::seed_from_u64(1);
            frame(640, 480, |_, _| r.random())
        }),
    ];
    for k in 0..300 {
        let kind = k % 3;
        let img = match kind {
            // Uniform noise.
            0 => frame(w, h, |_, _| rng.random()),
            // Random dark bands and blobs on a floor: lines leaving at every edge, forks.
            1 => {
                let bands: Vec<(f64, f64, f64, f64)> = (0..rng.random_range(1..5))
                    .map(|_| {
                        (
                            rng.random_range(-40.0..170.0),
                            rng.random_range(-3.0..3.0),
                            rng.random_range(1.0..60.0),
                            rng.random_range(0.0..72.0),
                        )
                    })
                    .collect();
                frame(w, h, |x, y| {
                    let dark = bands.iter().any(|&(x0, slope, width, y0)| {
                        let c = x0 + slope * (y as f64 - y0);
                        (x as f64 - c).abs() < width / 2.0
                    });
                    if dark { 20 } else { 220 }
                })
            }
            // Salt-and-pepper on a gradient.
            _ => frame(w, h, |x, _| {
                let g = (60 + x * 190 / w) as u8;
                if rng.random_bool(0.05) { 0 } else { g }
            }),
        };
        cases.push((format!("random {k} (kind {kind})"), img));
    }
    for (what, img) in &cases {
        check(&mut pipe, img, what);
    }
}
