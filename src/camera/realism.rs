//! The realism generator: what a real camera and floor do to a clean frame. Each
//! [`Condition`] is one kind of degradation, drawn with seeded random strength; `Mixed`
//! stacks several. Used by `vision-eval --realism` (line-presence precision and recall, and
//! the x4 error, per condition), by the vision tests, and in training through
//! `camera.randomize.realism` (the simulator's frames pass through a random condition).
//!
//! Everything works on an RGB frame of any size; conditions that change the camera's
//! resolution or aspect return a frame of that size, which the vision pipeline pads and
//! resizes as it does a real camera's frame.

use image::{Rgb, RgbImage, imageops};
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// One kind of realism (ranges per frame, at the 128x72 render's scale).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Condition {
    /// The clean render.
    Clean,
    /// Radial fall-off 1 - k r^p, k 0.3-0.7, p 2-4 (r = 1 at the corners): cheap lenses.
    Vignette,
    /// Darkened bands along the left and right frame edges (40-70 % darker, 8-25 % of the width).
    EdgeDarkening,
    /// Gaussian lens blur, sigma 0.6-1.5 px.
    LensBlur,
    /// Motion blur along a line of 3-9 px, mostly along the view (robot moving and turning).
    MotionBlur,
    /// An 80x48 camera (5:3: the render's centre 120x72, scaled down).
    LowRes80x48,
    /// A 160x120 camera: 4:3, scaled.
    LowRes160x120,
    /// A 4:3 frame (the centre 96x72 of the render).
    Aspect4x3,
    /// A dark floor: floor reflectance 0.12-0.3 of white, tape at 0.2-0.5 of the floor (black
    /// vinyl tape reflects about 5 %, more where it is glossy).
    DarkFloor,
    /// Blotchy texture (value noise at 3-16 px, amplitude 15-35 % of the floor) and grain.
    TexturedFloor,
    /// A specular highlight: a saturating ellipse of 4-14 px, +80-200 grey levels.
    Glare,
    /// JPEG compression at quality 15-50.
    Jpeg,
    /// A shadow: a half-plane 35-60 % darker with a soft edge of 1-6 px.
    Shadow,
    /// Sensor noise, std 4-12 grey levels.
    Noise,
    /// Three to five of the above at once (never the clean frame).
    Mixed,
    /// A dark, blotchy floor with sensor noise: dark_floor, textured_floor and noise at
    /// once (a dim room's carpet or concrete; its blobs are the darkest thing in view).
    DarkTexturedFloor,
}

impl Condition {
    /// Every condition, in report order.
    pub const ALL: [Condition; 16] = [
        Condition::Clean,
        Condition::Vignette,
        Condition::EdgeDarkening,
        Condition::LensBlur,
        Condition::MotionBlur,
        Condition::LowRes80x48,
        Condition::LowRes160x120,
        Condition::Aspect4x3,
        Condition::DarkFloor,
        Condition::TexturedFloor,
        Condition::Glare,
        Condition::Jpeg,
        Condition::Shadow,
        Condition::Noise,
        Condition::Mixed,
        Condition::DarkTexturedFloor,
    ];

    /// The single conditions `mixed` draws from (every one but clean and the combinations).
    const SINGLE: std::ops::Range<usize> = 1..14;

    pub fn name(self) -> &'static str {
        match self {
            Condition::Clean => "clean",
            Condition::Vignette => "vignette",
            Condition::EdgeDarkening => "edge_darkening",
            Condition::LensBlur => "lens_blur",
            Condition::MotionBlur => "motion_blur",
            Condition::LowRes80x48 => "low_res_80x48",
            Condition::LowRes160x120 => "low_res_160x120",
            Condition::Aspect4x3 => "aspect_4_3",
            Condition::DarkFloor => "dark_floor",
            Condition::TexturedFloor => "textured_floor",
            Condition::Glare => "glare",
            Condition::Jpeg => "jpeg",
            Condition::Shadow => "shadow",
            Condition::Noise => "noise",
            Condition::Mixed => "mixed",
            Condition::DarkTexturedFloor => "dark_textured_floor",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == s)
    }

    /// Conditions that act on the scene (floor and light) come before the optics and the
    /// sensor; those change what "floor" is, so they are applied to the frame first.
    fn stage(self) -> u8 {
        match self {
            Condition::DarkFloor | Condition::TexturedFloor | Condition::Shadow => 0,
            Condition::Glare => 1,
            Condition::Vignette | Condition::EdgeDarkening | Condition::LensBlur => 2,
            Condition::MotionBlur => 3,
            Condition::Noise => 4,
            Condition::LowRes80x48 | Condition::LowRes160x120 | Condition::Aspect4x3 => 5,
            Condition::Jpeg => 6,
            Condition::Clean | Condition::Mixed | Condition::DarkTexturedFloor => 7,
        }
    }
}

/// The fraction of a `width` x `height` frame's width (centred) that the conditions
/// `applied` keep: a 4:3 or 5:3 camera sees the centre of the render only (1: all of it).
pub fn kept_width(applied: &[Condition], width: u32, height: u32) -> f64 {
    let kept = |aw: u32, ah: u32| (height * aw / ah).min(width) as f64 / width.max(1) as f64;
    applied
        .iter()
        .map(|c| match c {
            Condition::LowRes80x48 => kept(5, 3),
            Condition::LowRes160x120 | Condition::Aspect4x3 => kept(4, 3),
            _ => 1.0,
        })
        .fold(1.0, f64::min)
}

/// `frame` as the camera of `cond` would deliver it (a new frame; its size can differ).
pub fn apply<R: Rng>(frame: &RgbImage, cond: Condition, rng: &mut R) -> RgbImage {
    apply_traced(frame, cond, rng).0
}

/// [`apply`], with the single conditions it applied, in imaging order (the draws of a
/// combination such as `mixed`; `[cond]` for a single one). The same draws as `apply`.
pub fn apply_traced<R: Rng>(
    frame: &RgbImage,
    cond: Condition,
    rng: &mut R,
) -> (RgbImage, Vec<Condition>) {
    let picked = match cond {
        Condition::Mixed => mixed_picks(rng),
        Condition::DarkTexturedFloor => DARK_TEXTURED.to_vec(),
        single => return (apply_single(frame, single, rng), vec![single]),
    };
    let img = all_of(frame.clone(), &picked, rng);
    (img, picked)
}

/// One single condition (a combination is drawn by [`apply_traced`]).
fn apply_single<R: Rng>(frame: &RgbImage, cond: Condition, rng: &mut R) -> RgbImage {
    let mut img = frame.clone();
    match cond {
        Condition::Mixed | Condition::DarkTexturedFloor => apply(&img, cond, rng),
        Condition::Clean => img,
        Condition::Vignette => {
            let (k, p) = (rng.random_range(0.3..0.7), rng.random_range(2.0..4.0));
            let (cx, cy) = (
                rng.random_range(0.4..0.6) * img.width() as f64,
                rng.random_range(0.4..0.6) * img.height() as f64,
            );
            let rmax = (img.width() as f64).hypot(img.height() as f64) / 2.0;
            scale_by(&mut img, |x, y| {
                let r = (x - cx).hypot(y - cy) / rmax;
                1.0 - k * r.min(1.0).powf(p)
            });
            img
        }
        Condition::EdgeDarkening => {
            let w = img.width() as f64;
            let band = rng.random_range(0.08..0.25) * w;
            let (dl, dr) = (rng.random_range(0.4..0.7), rng.random_range(0.4..0.7));
            scale_by(&mut img, |x, _| {
                let l = (1.0 - x / band).max(0.0);
                let r = (1.0 - (w - x) / band).max(0.0);
                1.0 - dl * l * l - dr * r * r
            });
            img
        }
        Condition::LensBlur => imageops::blur(&img, rng.random_range(0.6..1.5)),
        Condition::MotionBlur => {
            let len = rng.random_range(3..=9);
            let angle = rng.random_range(60.0f64..120.0).to_radians();
            motion_blur(&img, len, angle)
        }
        Condition::LowRes80x48 => {
            let c = centre_crop(&img, 5, 3);
            imageops::resize(&c, 80, 48, imageops::FilterType::Triangle)
        }
        Condition::LowRes160x120 => {
            let c = centre_4x3(&img);
            imageops::resize(&c, 160, 120, imageops::FilterType::Triangle)
        }
        Condition::Aspect4x3 => centre_4x3(&img),
        Condition::DarkFloor => {
            let floor = rng.random_range(0.12..0.3);
            let tape_rel = rng.random_range(0.2..0.5);
            dark_floor(&mut img, floor, tape_rel);
            img
        }
        Condition::TexturedFloor => {
            let amp = rng.random_range(0.15..0.35);
            let cell = rng.random_range(3.0..16.0);
            texture(&mut img, amp, cell, rng);
            img
        }
        Condition::Glare => {
            glare(&mut img, rng);
            img
        }
        Condition::Jpeg => jpeg(&img, rng.random_range(15..=50)),
        Condition::Shadow => {
            shadow(&mut img, rng);
            img
        }
        Condition::Noise => {
            let n = Normal::new(0.0, rng.random_range(4.0..12.0)).expect("finite std");
            for p in img.pixels_mut() {
                let d: f64 = n.sample(rng);
                p.0 = p.0.map(|c| (c as f64 + d).clamp(0.0, 255.0) as u8);
            }
            img
        }
    }
}

/// What `dark_textured_floor` applies, in imaging order.
const DARK_TEXTURED: [Condition; 3] = [
    Condition::DarkFloor,
    Condition::TexturedFloor,
    Condition::Noise,
];

/// `conds` applied one after another.
fn all_of<R: Rng>(img: RgbImage, conds: &[Condition], rng: &mut R) -> RgbImage {
    conds.iter().fold(img, |img, &c| apply_single(&img, c, rng))
}

/// Three to five distinct conditions (one resolution change at most), in imaging order.
fn mixed_picks<R: Rng>(rng: &mut R) -> Vec<Condition> {
    let pool = &Condition::ALL[Condition::SINGLE];
    let n = rng.random_range(3..=5);
    let mut picked: Vec<Condition> = Vec::new();
    while picked.len() < n {
        let c = pool[rng.random_range(0..pool.len())];
        let second_resize = c.stage() == 5 && picked.iter().any(|p| p.stage() == 5);
        if !picked.contains(&c) && !second_resize {
            picked.push(c);
        }
    }
    picked.sort_by_key(|c| c.stage());
    picked
}

/// Multiply every pixel by `f(x + 0.5, y + 0.5)`.
fn scale_by(img: &mut RgbImage, f: impl Fn(f64, f64) -> f64) {
    for (x, y, p) in img.enumerate_pixels_mut() {
        let k = f(x as f64 + 0.5, y as f64 + 0.5).max(0.0);
        p.0 = p.0.map(|c| (c as f64 * k).clamp(0.0, 255.0) as u8);
    }
}

/// The centre 4:3 part of a frame.
fn centre_4x3(img: &RgbImage) -> RgbImage {
    centre_crop(img, 4, 3)
}

/// The centre part of a frame with aspect `aw`:`ah` (full height).
fn centre_crop(img: &RgbImage, aw: u32, ah: u32) -> RgbImage {
    let (w, h) = img.dimensions();
    let cw = (h * aw / ah).min(w);
    imageops::crop_imm(img, (w - cw) / 2, 0, cw, h).to_image()
}

/// Average along a line of `len` pixels at `angle` (rad from the image x axis).
fn motion_blur(img: &RgbImage, len: usize, angle: f64) -> RgbImage {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let (dx, dy) = (angle.cos(), angle.sin());
    let offsets: Vec<(i64, i64)> = (0..len)
        .map(|i| {
            let t = i as f64 - (len as f64 - 1.0) / 2.0;
            ((t * dx).round() as i64, (t * dy).round() as i64)
        })
        .collect();
    RgbImage::from_fn(w as u32, h as u32, |x, y| {
        let mut s = [0u32; 3];
        for (ox, oy) in &offsets {
            let (xx, yy) = (
                (x as i64 + ox).clamp(0, w - 1),
                (y as i64 + oy).clamp(0, h - 1),
            );
            let p = img.get_pixel(xx as u32, yy as u32).0;
            for k in 0..3 {
                s[k] += p[k] as u32;
            }
        }
        Rgb(s.map(|v| (v / offsets.len() as u32) as u8))
    })
}

/// Map the frame's floor (its 90th-percentile grey) to `floor` of white and anything darker
/// toward the tape at `tape_rel` of the new floor, keeping the frame's shading.
fn dark_floor(img: &mut RgbImage, floor: f64, tape_rel: f64) {
    let mut g: Vec<u8> = img.pixels().map(grey).collect();
    g.sort_unstable();
    let f0 = (g[g.len() * 9 / 10] as f64).max(1.0);
    let lo = g[g.len() / 100] as f64;
    let f1 = floor * 255.0;
    for p in img.pixels_mut() {
        p.0 = p.0.map(|c| {
            // t: 0 on the floor, 1 on the darkest tape of the frame; the ratio to the value
            // expected at that t keeps the frame's shading and noise.
            let c = c as f64;
            let t = ((f0 - c) / (f0 - lo).max(1.0)).clamp(0.0, 1.0);
            let expected = f0 + (lo - f0) * t;
            let shade = (c / expected.max(1.0)).clamp(0.5, 1.5);
            let v = f1 * (1.0 + (tape_rel - 1.0) * t) * shade;
            v.clamp(0.0, 255.0) as u8
        });
    }
}

fn grey(p: &Rgb<u8>) -> u8 {
    ((p[0] as u16 + p[1] as u16 + p[2] as u16) / 3) as u8
}

/// Multiplicative value noise of cell size `cell` px and amplitude `amp`, plus per-pixel
/// grain of a third of it.
fn texture<R: Rng>(img: &mut RgbImage, amp: f64, cell: f64, rng: &mut R) {
    let (w, h) = img.dimensions();
    let (gw, gh) = (
        (w as f64 / cell) as usize + 2,
        (h as f64 / cell) as usize + 2,
    );
    let grid: Vec<f64> = (0..gw * gh).map(|_| rng.random_range(-1.0..1.0)).collect();
    let grain: Vec<f64> = (0..(w * h) as usize)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
    for (x, y, p) in img.enumerate_pixels_mut() {
        let (fx, fy) = (x as f64 / cell, y as f64 / cell);
        let (ix, iy) = (fx as usize, fy as usize);
        let (tx, ty) = (smooth(fx - ix as f64), smooth(fy - iy as f64));
        let g = |i: usize, j: usize| grid[j * gw + i];
        let top = g(ix, iy) * (1.0 - tx) + g(ix + 1, iy) * tx;
        let bot = g(ix, iy + 1) * (1.0 - tx) + g(ix + 1, iy + 1) * tx;
        let n = top * (1.0 - ty) + bot * ty;
        let k = 1.0 + amp * n + amp / 3.0 * grain[(y * w + x) as usize];
        p.0 = p.0.map(|c| (c as f64 * k).clamp(0.0, 255.0) as u8);
    }
}

/// A saturating bright ellipse somewhere in the frame.
fn glare<R: Rng>(img: &mut RgbImage, rng: &mut R) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let (cx, cy) = (
        rng.random_range(0.1..0.9) * w,
        rng.random_range(0.1..0.9) * h,
    );
    let (sx, sy) = (
        rng.random_range(4.0..14.0) * w / 128.0,
        rng.random_range(3.0..10.0) * h / 72.0,
    );
    let amp = rng.random_range(80.0..200.0);
    for (x, y, p) in img.enumerate_pixels_mut() {
        let (dx, dy) = ((x as f64 + 0.5 - cx) / sx, (y as f64 + 0.5 - cy) / sy);
        let add = amp * (-(dx * dx + dy * dy) / 2.0).exp();
        p.0 = p.0.map(|c| (c as f64 + add).min(255.0) as u8);
    }
}

/// A half-plane darkened by 35-60 % with a soft edge.
fn shadow<R: Rng>(img: &mut RgbImage, rng: &mut R) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let (px, py) = (
        rng.random_range(0.2..0.8) * w,
        rng.random_range(0.2..0.8) * h,
    );
    let a = rng.random_range(0.0..std::f64::consts::TAU);
    let (nx, ny) = (a.cos(), a.sin());
    let dark = rng.random_range(0.35..0.6);
    let soft = rng.random_range(1.0..6.0) * w / 128.0;
    scale_by(img, |x, y| {
        let d = (x - px) * nx + (y - py) * ny;
        let t = 1.0 / (1.0 + (-d / soft).exp());
        1.0 - dark * t
    });
}

/// Encode as JPEG at `quality` and decode again.
fn jpeg(img: &RgbImage, quality: u8) -> RgbImage {
    let mut buf = Vec::new();
    let enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut buf, quality);
    match img.write_with_encoder(enc) {
        Ok(()) => image::load_from_memory(&buf).map_or_else(|_| img.clone(), |d| d.to_rgb8()),
        Err(_) => img.clone(),
    }
}

#[cfg(test)]
#[path = "realism_tests.rs"]
mod tests;
