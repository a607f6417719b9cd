//! The vision debug picture (1024 x 576): top row the frame with the five centre points and
//! the binary mask with boundaries; bottom row the top view and its mask with the traced
//! centreline and the fitted curve. Colours: green = tracked boundary, orange = boundary
//! bridged by the polynomial fit, red = fork pixels p1/p2, blue = restart pixels p3/p4,
//! magenta = the five centre points (x4 larger), cyan = fitted top-view centreline, yellow =
//! the previous frame's line, the latest the junctions were judged against (`vision.track_weight`).

use crate::vision::Pipeline;
use crate::vision::binarize::Mask;
use crate::vision::span::Trace;
use image::{Rgb, RgbImage};

const GREEN: Rgb<u8> = Rgb([0, 200, 0]);
const ORANGE: Rgb<u8> = Rgb([255, 140, 0]);
const RED: Rgb<u8> = Rgb([230, 0, 0]);
const BLUE: Rgb<u8> = Rgb([30, 90, 255]);
const MAGENTA: Rgb<u8> = Rgb([230, 0, 230]);
const CYAN: Rgb<u8> = Rgb([0, 200, 220]);
const YELLOW: Rgb<u8> = Rgb([240, 210, 0]);

fn put(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

/// Fill the scaled cell of source pixel (x, y) at offset `(ox, oy)` with scale `k`.
fn cell(img: &mut RgbImage, ox: i64, oy: i64, k: i64, x: f64, y: f64, c: Rgb<u8>, r: i64) {
    let (cx, cy) = (ox + (x * k as f64) as i64, oy + (y * k as f64) as i64);
    for dy in -r..=r {
        for dx in -r..=r {
            put(img, cx + dx, cy + dy, c);
        }
    }
}

fn blit_scaled(
    dst: &mut RgbImage,
    ox: u32,
    oy: u32,
    k: u32,
    w: usize,
    h: usize,
    px: impl Fn(usize, usize) -> Rgb<u8>,
) {
    for y in 0..h {
        for x in 0..w {
            let c = px(x, y);
            for dy in 0..k {
                for dx in 0..k {
                    dst.put_pixel(ox + x as u32 * k + dx, oy + y as u32 * k + dy, c);
                }
            }
        }
    }
}

fn mask_px(m: &Mask) -> impl Fn(usize, usize) -> Rgb<u8> + '_ {
    move |x, y| {
        if m.at(x, y) == 1 {
            Rgb([40, 40, 40])
        } else {
            Rgb([235, 235, 235])
        }
    }
}

fn overlay_trace(img: &mut RgbImage, ox: i64, oy: i64, k: i64, t: &Trace) {
    for s in &t.spans {
        let c = if s.fitted { ORANGE } else { GREEN };
        let y = s.row as f64 + 0.5;
        cell(img, ox, oy, k, s.left + 0.5, y, c, 1);
        cell(img, ox, oy, k, s.right + 0.5, y, c, 1);
    }
    for &(x, y) in &t.forks {
        cell(img, ox, oy, k, x as f64 + 0.5, y as f64 + 0.5, RED, 3);
    }
    for &(x, y) in &t.restarts {
        cell(img, ox, oy, k, x as f64 + 0.5, y as f64 + 0.5, BLUE, 3);
    }
}

/// Compose the debug picture of the last frame `frame` processed by `pipe`.
pub fn compose(
    frame: &RgbImage,
    pipe: &Pipeline,
    perception: &crate::vision::Perception,
) -> RgbImage {
    let mut out = RgbImage::from_pixel(1024, 576, Rgb([255, 255, 255]));
    let (w, h) = (pipe.mask().width, pipe.mask().height);
    let frame = if frame.dimensions() != (w as u32, h as u32) {
        image::imageops::resize(
            frame,
            w as u32,
            h as u32,
            image::imageops::FilterType::Triangle,
        )
    } else {
        frame.clone()
    };
    let k = (512 / w).min(288 / h).max(1) as u32;
    blit_scaled(&mut out, 0, 0, k, w, h, |x, y| {
        *frame.get_pixel(x as u32, y as u32)
    });
    blit_scaled(&mut out, 512, 0, k, w, h, mask_px(pipe.mask()));
    overlay_trace(&mut out, 512, 0, k as i64, pipe.trace());
    for &p in pipe.expected_line() {
        let seen = |[u, v]: [f64; 2]| u >= 0.0 && u < w as f64 && v >= 0.0 && v < h as f64;
        if let Some([u, v]) = pipe.calibration().project(p).filter(|&q| seen(q)) {
            cell(&mut out, 0, 0, k as i64, u, v, YELLOW, 1);
            cell(&mut out, 512, 0, k as i64, u, v, YELLOW, 1);
        }
    }
    if let Some(st) = perception.state {
        for d in 1..=5 {
            let (x, y) = st.point(d);
            let (u, v) = ((x + 1.0) * w as f64 / 2.0, (y + 1.0) * h as f64 / 2.0);
            let r = if d == 4 { 5 } else { 3 };
            cell(&mut out, 0, 0, k as i64, u, v, MAGENTA, r);
            cell(&mut out, 512, 0, k as i64, u, v, MAGENTA, r);
        }
    }
    // Top view.
    let tv = pipe.top_view();
    let n = tv.size;
    let kt = (288 / n).max(1) as u32;
    let g = pipe.top_grey();
    blit_scaled(&mut out, 0, 288, kt, n, n, |x, y| {
        let v = g[y * n + x];
        Rgb([v, v, v])
    });
    blit_scaled(&mut out, 512, 288, kt, n, n, mask_px(pipe.top_mask()));
    overlay_trace(&mut out, 512, 288, kt as i64, pipe.top_trace());
    if let Some(p) = pipe.top_poly() {
        for j in 0..n * kt as usize {
            let v = j as f64 / kt as f64;
            let (x, _) = tv.floor_point(0.0, v);
            let y = p.eval(x);
            let u = n as f64 / 2.0 - y / tv.res;
            cell(&mut out, 512, 288, kt as i64, u, v, CYAN, 0);
        }
    }
    out
}
