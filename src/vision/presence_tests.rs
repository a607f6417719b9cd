//! Unit tests of the line-presence check ([`super::presence`]) on generated cases: tape,
//! tape at the frame edge, a faint region, a shadow-edge band, a vignette ramp, ragged edges,
//! a half-frame dark region, a one-row stub, tape inside a shadow, a band along a side,
//! a region across the whole view, a wide band away from the sides, a region among blobs as
//! dark, a long crisp band of low contrast, tape cut by a side (against the frame's noise:
//! `presence_noise_tests`; realism frames through the whole pipeline: `presence_frame_tests`).
use super::binarize::Mask;
use super::noise::Noise;
use super::presence::*;
use super::span::{Span, Trace};
use crate::camera::Calibration;
use crate::config::PresenceConfig;

pub(super) fn spans(rows: std::ops::Range<usize>, f: impl Fn(usize) -> (f64, f64)) -> Trace {
    Trace {
        spans: rows
            .rev()
            .map(|row| {
                let (left, right) = f(row);
                Span {
                    row,
                    left,
                    right,
                    fitted: false,
                }
            })
            .collect(),
        ..Default::default()
    }
}

pub(super) fn image(f: impl Fn(usize, usize) -> u8) -> Vec<u8> {
    (0..128 * 72).map(|i| f(i % 128, i / 128)).collect()
}

/// The verdict on grey image `data` with the traced spans of `t` (mask: grey < `cut`).
fn verdict(data: &[u8], cut: u8, t: &Trace) -> Verdict {
    let (mask, g) = mask_and_grey(data, cut);
    judge(&g, &mask, t, &calibration(), &PresenceConfig::default())
}

pub(super) fn calibration() -> Calibration {
    Calibration::from_config(&crate::config::CameraConfig::default())
}

#[test]
fn a_dark_band_with_floor_on_both_sides_is_tape() {
    let data = image(|x, _| if (60..64).contains(&x) { 40 } else { 200 });
    let v = verdict(&data, 120, &spans(30..72, |_| (60.0, 63.0)));
    assert!(v.is_tape(), "{v:?}");
    assert!(v.contrast > 0.75 && v.sharpness > 0.9, "{v:?}");
}

#[test]
fn tape_against_the_frame_edge_is_tape() {
    let data = image(|x, _| if x < 10 { 40 } else { 200 });
    let v = verdict(&data, 120, &spans(30..72, |_| (0.0, 9.0)));
    assert!(v.is_tape(), "{v:?}");
}

#[test]
fn a_faint_region_is_not_tape() {
    // The dark side of a texture: 150 against a floor of 190.
    let data = image(|x, _| if (60..64).contains(&x) { 150 } else { 190 });
    let v = verdict(&data, 170, &spans(30..72, |_| (60.0, 63.0)));
    assert_eq!(v.rejected, Some(Rejection::LowContrast), "{v:?}");
}

#[test]
fn a_band_darker_than_the_floor_on_one_side_only_is_a_shadow_edge() {
    // Floor 200 left of x = 60, the shadow (90) to the right. Flattening divides the
    // shadow's inside back to floor, leaving a band along its edge in the mask.
    let data = image(|x, _| if x < 60 { 200 } else { 90 });
    let mask = Mask {
        width: 128,
        height: 72,
        data: (0..128 * 72)
            .map(|i| u8::from((60..66).contains(&(i % 128))))
            .collect(),
        threshold: Some(120),
        faint: false,
    };
    let g = Grey {
        split: false,
        data: &data,
        width: 128,
        height: 72,
        content: (0, 127),
        noise: Noise::default(),
    };
    let calib = Calibration::from_config(&crate::config::CameraConfig::default());
    let t = spans(30..72, |_| (60.0, 65.0));
    let v = judge(&g, &mask, &t, &calib, &PresenceConfig::default());
    assert_eq!(v.rejected, Some(Rejection::LowContrast), "{v:?}");
}

#[test]
fn a_vignette_ramp_against_the_frame_edge_is_not_tape() {
    // Darkening from 60 at the left edge to the floor's 200 over 30 px.
    let data = image(|x, _| (60 + (x.min(30) * 140 / 30)) as u8);
    let v = verdict(&data, 120, &spans(30..72, |_| (0.0, 12.0)));
    assert!(v.border && !v.is_tape() && v.sharpness < 0.6, "{v:?}");
}

#[test]
fn a_region_with_ragged_edges_is_not_tape() {
    let left = |y: usize| 50 + 4 * (y % 2);
    let right = |y: usize| left(y) + 5 + if y % 3 == 0 { 3 } else { 0 };
    let data = image(|x, y| {
        if x >= left(y) && x <= right(y) {
            40
        } else {
            200
        }
    });
    let v = verdict(
        &data,
        120,
        &spans(30..72, |y| (left(y) as f64, right(y) as f64)),
    );
    assert_eq!(v.rejected, Some(Rejection::RaggedEdges), "{v:?}");
}

#[test]
fn a_half_frame_dark_region_is_too_wide_for_tape() {
    let data = image(|x, _| if x < 64 { 40 } else { 200 });
    let v = verdict(&data, 120, &spans(30..72, |_| (0.0, 63.0)));
    assert_eq!(v.rejected, Some(Rejection::Width), "{v:?}");
}

#[test]
fn a_one_row_stub_is_too_short() {
    let data = image(|x, _| if (60..64).contains(&x) { 40 } else { 200 });
    let v = verdict(&data, 120, &spans(71..72, |_| (60.0, 63.0)));
    assert_eq!(v.rejected, Some(Rejection::TooShort), "{v:?}");
}

/// The mask (grey < `cut`) and grey view (no noise) of a 128 x 72 grey image.
pub(super) fn mask_and_grey(data: &[u8], cut: u8) -> (Mask, Grey<'_>) {
    let mask = Mask {
        width: 128,
        height: 72,
        data: data.iter().map(|&g| u8::from(g < cut)).collect(),
        threshold: Some(cut),
        faint: false,
    };
    let g = Grey {
        split: false,
        data,
        width: 128,
        height: 72,
        content: (0, 127),
        noise: Noise::default(),
    };
    (mask, g)
}

#[test]
fn tape_inside_a_shadow_is_split_out_of_it_and_a_bare_shadow_is_not() {
    // A shadow over the left half (floor 90, light floor 200) with tape at 30..=33 (25).
    let data = image(|x, _| match x {
        30..=33 => 25,
        0..=63 => 90 + (x % 3) as u8,
        _ => 200,
    });
    let (mut mask, g) = mask_and_grey(&data, 150);
    // The traced region is the whole shadow: rejected, and split down to the tape.
    let shadow = spans(20..72, |_| (0.0, 63.0));
    let v = verdict(&data, 150, &shadow);
    assert!(!v.is_tape(), "{v:?}");
    let mut floor = data.clone();
    assert!(split_dark(&g, &mut mask, &shadow, &mut floor));
    for y in 20..72 {
        let row = &mask.data[y * 128..(y + 1) * 128];
        let kept: Vec<usize> = (0..64).filter(|&x| row[x] == 1).collect();
        assert_eq!(kept, vec![30, 31, 32, 33], "row {y}");
        // What left the mask is floor in the grey the top view is warped from.
        let grey = &floor[y * 128..(y + 1) * 128];
        assert!(
            (0..64).all(|x| (grey[x] == 255) == (row[x] == 0)),
            "row {y}"
        );
    }
    // A shadow with no tape in it does not split (its grey levels are one class).
    let bare = image(|x, _| if x < 64 { 90 + (x % 3) as u8 } else { 200 });
    let (mut mask, g) = mask_and_grey(&bare, 150);
    let before = mask.data.clone();
    let mut floor = bare.clone();
    assert!(!split_dark(&g, &mut mask, &shadow, &mut floor));
    assert_eq!(mask.data, before);
    assert_eq!(floor, bare);
}

#[test]
fn a_soft_band_along_the_side_that_widens_on_the_floor_is_not_tape_and_cut_tape_is() {
    // A band of constant width in pixels up the whole left side, its inner edge a 2-px
    // ramp (edge darkening, a lens's rim): on the floor it widens with distance.
    let rim = 14usize;
    let band = |edge: u8| {
        image(move |x, _| match x {
            x if x + 1 < rim => 40,
            x if x + 1 == rim => edge,
            x if x == rim => edge + 10,
            _ => 200,
        })
    };
    let t = spans(0..72, |_| (0.0, rim as f64));
    // Its edge (sharpness 0.73) clears the side's bound (0.7) and is not a crisp step (0.8).
    let v = verdict(&band(74), 120, &t);
    assert!(
        v.border && v.width.far > 0.07 && v.width.far > v.width.near,
        "{v:?}"
    );
    assert!(v.sharpness > 0.7 && v.sharpness < 0.8, "{v:?}");
    assert_eq!(v.rejected, Some(Rejection::Width), "{v:?}");
    // Softer still, its edge alone is not tape's at the side.
    let v = verdict(&band(100), 120, &t);
    assert!(v.sharpness < 0.7, "{v:?}");
    assert_eq!(v.rejected, Some(Rejection::SoftEdges), "{v:?}");
    // The same band with a crisp step: tape cut by the side of a close-up camera, read with
    // the default calibration, widens on the floor too, and is tape.
    let v = verdict(&band(40), 120, &t);
    assert!(
        v.width.far > 0.07 && v.sharpness >= 0.8 && v.is_tape(),
        "{v:?}"
    );
    // Tape leaving the frame by its left side: the part in view narrows as it goes.
    let cut = |y: usize| 3 + y / 6;
    let data = image(|x, y| if x <= cut(y) { 40 } else { 200 });
    let v = verdict(&data, 120, &spans(20..72, |y| (0.0, cut(y) as f64)));
    assert!(v.border && v.width.far < v.width.near, "{v:?}");
    assert!(v.is_tape(), "{v:?}");
}

#[test]
fn the_strict_thresholds_ask_more_of_every_measure() {
    let data = image(|x, _| if (60..64).contains(&x) { 40 } else { 200 });
    let v = verdict(&data, 120, &spans(30..72, |_| (60.0, 63.0)));
    let strict = crate::config::StrictPresence::default();
    assert!(v.clears(&strict), "{v:?}");
    // Tape-like but faint (contrast about 0.5): tape, yet short of the strict thresholds.
    let data = image(|x, _| if (60..64).contains(&x) { 100 } else { 200 });
    let v = verdict(&data, 150, &spans(30..72, |_| (60.0, 63.0)));
    assert!(v.is_tape() && !v.clears(&strict), "{v:?}");
}

#[test]
fn a_region_across_the_whole_view_is_not_tape_and_a_crossing_through_tape_is() {
    let both = |y: usize, full: std::ops::Range<usize>| full.contains(&y);
    // A shadow across the lower 14 of 42 rows (the median row is the band above it); tape
    // crossed by a band for 4.
    let shadow = image(|x, y| {
        if both(y, 58..72) || (60..64).contains(&x) {
            40
        } else {
            200
        }
    });
    let t = spans(
        30..72,
        |r| if r >= 58 { (0.0, 127.0) } else { (60.0, 63.0) },
    );
    let v = verdict(&shadow, 120, &t);
    assert_eq!(v.rejected, Some(Rejection::Width), "{v:?}");
    assert!(v.width.across_view > 0.25, "{v:?}");
    let crossed = image(|x, y| {
        if both(y, 60..64) || (60..64).contains(&x) {
            40
        } else {
            200
        }
    });
    let t = spans(30..72, |r| {
        if (60..64).contains(&r) {
            (0.0, 127.0)
        } else {
            (60.0, 63.0)
        }
    });
    let v = verdict(&crossed, 120, &t);
    assert!(v.is_tape() && v.width.across_view > 0.0, "{v:?}");
}

#[test]
fn a_wide_band_away_from_the_sides_is_tape_only_where_it_is_clearly_tape() {
    // 60 mm tape under a camera closer to the floor than the default calibration's reads
    // 0.2-0.3 m wide (`vision-eval --realism --other-cameras`): a crisp, dark band with floor
    // on both sides may be that wide; a soft-edged one (a shadow, a dark band) may not.
    let crisp = image(|x, _| if (34..84).contains(&x) { 40 } else { 200 });
    let t = spans(30..72, |_| (34.0, 83.0));
    let v = verdict(&crisp, 120, &t);
    let w = v.width.median;
    let cfg = PresenceConfig::default();
    assert!(w > cfg.width[1] && w < cfg.max_width_clear, "{v:?}");
    assert!(v.is_tape(), "{v:?}");
    // Tape on a dark floor (0.6 of it) with the same crisp edges: its contrast is under the
    // strict thresholds', its edges are not.
    let dim = image(|x, _| if (34..84).contains(&x) { 80 } else { 200 });
    let v = verdict(&dim, 140, &t);
    assert!(v.contrast < cfg.strict.min_contrast && v.is_tape(), "{v:?}");
    // The same band with 7-px ramps for edges: sharpness under the strict 0.7.
    let soft = image(|x, _| {
        let d = (34i32 - x as i32).max(x as i32 - 83).max(-7);
        (40 + (d + 7).clamp(0, 7) * 22) as u8
    });
    let v = verdict(&soft, 120, &t);
    assert!(v.sharpness < cfg.strict.min_sharpness, "{v:?}");
    assert_eq!(v.rejected, Some(Rejection::Width), "{v:?}");
}

#[test]
fn a_region_among_many_as_dark_needs_crisp_edges() {
    // A band with soft edges (2 px of ramp inside the mask on either side) alone, and among
    // 8 x 8 px blobs as dark covering a quarter of the view (a blotchy floor cut by the
    // threshold); then the band with crisp edges among the same blobs.
    let blobs = |x: usize, y: usize| (x < 36 || x >= 88) && (x / 8 + y / 8) % 2 == 0;
    let ramp = [40u8, 90, 95];
    let band = |x: usize, soft: bool| {
        let d = (60i32 - x as i32).max(x as i32 - 67).max(0) as usize;
        match (d, soft) {
            (0, _) => Some(40),
            (1..=2, true) => Some(ramp[d]),
            _ => None,
        }
    };
    let frame = |soft: bool, cluttered: bool| {
        image(|x, y| match band(x, soft) {
            Some(v) => v,
            None if cluttered && blobs(x, y) => 40,
            None => 200,
        })
    };
    let t = |soft: bool| {
        let (l, r) = if soft { (58.0, 69.0) } else { (60.0, 67.0) };
        spans(20..72, move |_| (l, r))
    };
    let strict = PresenceConfig::default().strict;
    let alone = verdict(&frame(true, false), 100, &t(true));
    assert!(alone.is_tape() && !alone.crisp(&strict), "{alone:?}");
    assert!(alone.clutter < 0.05, "{alone:?}");
    let among = verdict(&frame(true, true), 100, &t(true));
    assert!(
        among.clutter > PresenceConfig::default().max_clutter,
        "{among:?}"
    );
    assert_eq!(among.rejected, Some(Rejection::NotClearly), "{among:?}");
    let crisp = verdict(&frame(false, true), 100, &t(false));
    assert!(crisp.is_tape(), "{crisp:?}");
}

#[test]
fn a_long_crisp_band_of_low_contrast_is_tape_and_a_short_or_soft_one_is_not() {
    // Contrast 0.4 (120 against a floor of 200): under `min_contrast`. Seen down the whole
    // frame with step edges it is thin tape on a dark floor under blur; over 22 rows, or
    // with 2 px of ramp inside either edge, it is not clearly tape.
    let band = |soft: bool| {
        image(move |x, _| match x {
            60..=67 => 120,
            58..=59 | 68..=69 if soft => 150,
            _ => 200,
        })
    };
    let long = verdict(&band(false), 170, &spans(0..72, |_| (60.0, 67.0)));
    assert!(
        long.is_tape() && (0.35..0.45).contains(&long.contrast),
        "{long:?}"
    );
    let short = verdict(&band(false), 170, &spans(50..72, |_| (60.0, 67.0)));
    assert_eq!(short.rejected, Some(Rejection::LowContrast), "{short:?}");
    let soft = verdict(&band(true), 170, &spans(0..72, |_| (58.0, 69.0)));
    assert!(
        soft.sharpness < PresenceConfig::default().strict.min_sharpness,
        "{soft:?}"
    );
    assert_eq!(soft.rejected, Some(Rejection::LowContrast), "{soft:?}");
}

#[test]
fn tape_cut_by_a_side_trades_contrast_for_sharpness() {
    // Tape leaving the frame by its left side (the part in view narrows as it goes), its
    // inner edge pixel at `edge`: under a close-up camera's blur (contrast 0.9, sharpness
    // 0.6-0.7), a band as soft but fainter (contrast 0.75), and crisp tape on a dark floor
    // (contrast 0.62, a step).
    let cut = |y: usize| 4 + y / 6;
    let judge_cut = |tape: u8, edge: u8, cfg: &PresenceConfig| {
        // The run ends at cut(y); one pixel inside its edge the grey is `edge`.
        let data = image(|x, y| match x {
            x if x + 1 < cut(y) => tape,
            x if x + 1 == cut(y) => edge,
            x if x == cut(y) => edge.saturating_add(10),
            _ => 200,
        });
        let (mask, g) = mask_and_grey(&data, 190);
        judge(
            &g,
            &mask,
            &spans(20..72, |y| (0.0, cut(y) as f64)),
            &calibration(),
            cfg,
        )
    };
    let cfg = PresenceConfig::default();
    let none = PresenceConfig {
        border_trades: Vec::new(),
        ..PresenceConfig::default()
    };
    let blurred = judge_cut(20, 65, &cfg);
    assert!(blurred.border && blurred.contrast > 0.85, "{blurred:?}");
    assert!((0.6..0.7).contains(&blurred.sharpness), "{blurred:?}");
    assert!(blurred.is_tape(), "{blurred:?}");
    assert_eq!(
        judge_cut(20, 65, &none).rejected,
        Some(Rejection::SoftEdges)
    );
    let faint = judge_cut(50, 88, &cfg);
    assert!((0.7..0.8).contains(&faint.contrast), "{faint:?}");
    assert!((0.6..0.7).contains(&faint.sharpness), "{faint:?}");
    assert_eq!(faint.rejected, Some(Rejection::SoftEdges), "{faint:?}");
    let crisp = judge_cut(76, 76, &cfg);
    assert!(
        (0.6..0.7).contains(&crisp.contrast) && crisp.sharpness > 0.95,
        "{crisp:?}"
    );
    assert!(crisp.is_tape(), "{crisp:?}");
    assert_eq!(
        judge_cut(76, 76, &none).rejected,
        Some(Rejection::LowContrast)
    );
}
