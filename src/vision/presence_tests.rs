//! Unit tests of the line-presence check ([`super::presence`]) on generated cases: tape,
//! tape at the frame edge, a faint region, a shadow-edge band, a vignette ramp, ragged edges,
//! a half-frame dark region, a one-row stub, tape inside a shadow, a band along a side,
//! noise, a few faint rows, a region across the whole view, a 4:3 frame's padding, a dark
//! region along a padded frame's side.
use super::binarize::Mask;
use super::noise::Noise;
use super::presence::*;
use super::span::{Span, Trace};
use crate::camera::Calibration;
use crate::config::PresenceConfig;

fn spans(rows: std::ops::Range<usize>, f: impl Fn(usize) -> (f64, f64)) -> Trace {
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

fn image(f: impl Fn(usize, usize) -> u8) -> Vec<u8> {
    (0..128 * 72).map(|i| f(i % 128, i / 128)).collect()
}

/// The verdict on grey image `data` with the traced spans of `t` (mask: grey < `cut`).
fn verdict(data: &[u8], cut: u8, t: &Trace) -> Verdict {
    let (mask, g) = mask_and_grey(data, cut);
    judge(&g, &mask, t, &calibration(), &PresenceConfig::default())
}

fn calibration() -> Calibration {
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
fn mask_and_grey(data: &[u8], cut: u8) -> (Mask, Grey<'_>) {
    let mask = Mask {
        width: 128,
        height: 72,
        data: data.iter().map(|&g| u8::from(g < cut)).collect(),
        threshold: Some(cut),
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
    let v = verdict(&band(80), 120, &t);
    assert!(
        v.border && v.width.far > 0.07 && v.width.far > v.width.near,
        "{v:?}"
    );
    assert!(v.sharpness > 0.6 && v.sharpness < 0.8, "{v:?}");
    assert_eq!(v.rejected, Some(Rejection::Width), "{v:?}");
    // Softer still, its edge alone is not tape's at the side.
    let v = verdict(&band(100), 120, &t);
    assert!(v.sharpness < 0.6, "{v:?}");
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
fn a_dark_band_as_faint_as_the_noise_is_not_tape() {
    // A band 12 grey levels darker than a floor of 40 (relative contrast 0.3 would pass
    // a lower threshold; against noise of std 8 it is 1.5 sigma).
    let data = image(|x, _| if (60..64).contains(&x) { 28 } else { 40 });
    let (mask, g) = mask_and_grey(&data, 34);
    let t = spans(30..72, |_| (60.0, 63.0));
    let cfg = PresenceConfig {
        min_contrast: 0.2,
        ..PresenceConfig::default()
    };
    let judge_at = |level: f64| {
        let noise = Noise {
            level,
            smoothed: false,
        };
        judge(&Grey { noise, ..g }, &mask, &t, &calibration(), &cfg)
    };
    let quiet = judge_at(1.0);
    assert!(quiet.is_tape() && quiet.snr > 10.0, "{quiet:?}");
    let noisy = judge_at(8.0);
    assert_eq!(noisy.rejected, Some(Rejection::LowContrast), "{noisy:?}");
}

/// A band 100 grey levels darker than a floor of 200 at columns 60-63 over `rows`, judged on
/// a frame of sensor noise `level` (std), `smoothed` or not, with the default thresholds.
fn judge_band(level: f64, smoothed: bool, rows: std::ops::Range<usize>) -> Verdict {
    let data = image(|x, _| if (60..64).contains(&x) { 100 } else { 200 });
    let (mask, g) = mask_and_grey(&data, 150);
    let noise = Noise { level, smoothed };
    let g = Grey {
        split: false,
        noise,
        ..g
    };
    let t = spans(rows, |_| (60.0, 63.0));
    judge(&g, &mask, &t, &calibration(), &PresenceConfig::default())
}

#[test]
fn a_few_rows_must_stand_further_above_the_noise_than_a_long_band() {
    // Against noise of std 20 the band is 5 sigma. Over 42 rows it is tape; as three rows
    // at the bottom (a noisy floor's blob is as tall) it is not, and the same three rows at
    // 25 sigma are (tape leaving the view).
    let long = judge_band(20.0, false, 30..72);
    assert!(long.is_tape() && (4.0..6.0).contains(&long.snr), "{long:?}");
    let short = judge_band(20.0, false, 69..72);
    assert_eq!(short.rejected, Some(Rejection::LowContrast), "{short:?}");
    let clear = judge_band(4.0, false, 69..72);
    assert!(clear.is_tape(), "{clear:?}");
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
fn the_padding_beside_a_4_3_frame_is_never_traced_in_either_view() {
    // A dark 4:3 frame (mixed: dark floor, vignette, glare) with a glare spot against its
    // left side: flattened beside the glare, the floor-coloured padding binarised dark, and
    // the padding itself was read as a line at x4 -0.88.
    let cfg = crate::config::VisionConfig::default();
    let (p, pipe) = still("glare_beside_4_3_padding.png", &cfg);
    assert!(p.state.is_none(), "{:?}", p.presence);
    // Neither the padding nor the rejected region is a line in the top view (c_l was -0.30
    // 1/m from them, and the heading rule remembers c_l).
    assert!(p.c_line.is_none(), "{:?}", p.c_line);
    // 96 of 128 columns are the camera's: 16 of padding on each side.
    for row in pipe.mask().data.chunks(128) {
        assert!(row[..16].iter().chain(&row[112..]).all(|&m| m == 0));
    }
}

/// A frame of `tests/data/presence/` through a pipeline of `cfg`, as a still frame: what
/// it perceived, and the pipeline (for its intermediate results).
fn still(file: &str, cfg: &crate::config::VisionConfig) -> (super::Perception, super::Pipeline) {
    let path = format!("{}/tests/data/presence/{file}", env!("CARGO_MANIFEST_DIR"));
    let frame = image::open(path).unwrap().to_rgb8();
    let mut pipe = super::Pipeline::new(calibration(), cfg);
    let p = pipe.process_still(&frame, 0.3, 0.0);
    (p, pipe)
}

/// [`still`] with the default vision, smoothing against noise on or off: the state (None:
/// line lost) and whether the frame was smoothed.
fn through_the_pipeline(file: &str, denoise: bool) -> (Option<super::State>, bool) {
    let mut cfg = crate::config::VisionConfig::default();
    cfg.denoise.enabled = denoise;
    let (p, pipe) = still(file, &cfg);
    (p.state, pipe.noise().smoothed)
}

#[test]
fn a_dark_noisy_floor_is_smoothed_its_faint_tape_found_and_its_blobs_not() {
    // Two realism frames (dark_textured_floor, training paths): tape 0.3 left of centre whose
    // mask broke up in the floor's noise (the line was lost), and a bare floor whose blobs
    // were read as a line at x4 +0.03.
    let (tape, smoothed) = through_the_pipeline("faint_tape_on_a_dark_noisy_floor.png", true);
    assert!(smoothed);
    let x4 = tape.expect("the tape is found").x4();
    assert!((-0.35..-0.23).contains(&x4), "{x4}");
    let (bare, smoothed) = through_the_pipeline("blob_on_a_dark_noisy_floor.png", true);
    assert!(smoothed && bare.is_none(), "{bare:?}");
    // Binarised pixel by pixel (the paper's pipeline), both were wrong.
    assert!(
        through_the_pipeline("faint_tape_on_a_dark_noisy_floor.png", false)
            .0
            .is_none()
    );
    assert!(
        through_the_pipeline("blob_on_a_dark_noisy_floor.png", false)
            .0
            .is_some()
    );
}

#[test]
fn on_a_smoothed_frame_a_few_rows_are_too_short_for_tape() {
    // Three rows at 25 sigma are tape (tape leaving the view) on a frame binarised as it
    // is; on a smoothed frame a blob of the noise's grain is that tall.
    assert!(judge_band(4.0, false, 69..72).is_tape());
    let v = judge_band(4.0, true, 69..72);
    assert_eq!(v.rejected, Some(Rejection::TooShort), "{v:?}");
    // Short is under 0.1 of the height: 7 of 72 rows are, 8 are not.
    assert_eq!(
        judge_band(4.0, true, 65..72).rejected,
        Some(Rejection::TooShort)
    );
    let v = judge_band(4.0, true, 64..72);
    assert!(v.is_tape(), "{v:?}");
}

#[test]
fn a_blurred_dark_band_along_the_side_is_not_tape() {
    // A realism bare floor (mixed, training paths): edge darkening along the left side,
    // blurred, its inner edge's sharpness 0.51-0.57. It was read as a line at x4 -0.93 when
    // its widening was bridged as a junction (25 of 36 rows fitted, 15 mm wide) and the side
    // bound was 0.45. Grown whole, as a band cut by the side, it is 0.17 m wide and widens
    // on the floor: rejected for its width whatever the side's sharpness bound.
    let read = |min_sharpness_at_border: f64| {
        let mut cfg = crate::config::VisionConfig::default();
        cfg.presence.min_sharpness_at_border = min_sharpness_at_border;
        still("soft_band_along_a_darkened_side.png", &cfg).0
    };
    assert!(
        read(PresenceConfig::default().min_sharpness_at_border)
            .state
            .is_none()
    );
    let p = read(0.45);
    assert!(p.state.is_none(), "{:?}", p.state);
    let v = p.presence.expect("a region was judged");
    assert_eq!(v.rejected, Some(Rejection::Width), "{v:?}");
    assert!(v.rows > 60 && v.width.median > 0.1, "{v:?}");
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

/// The frame `file` of `tests/data/presence/` is smoothed and its tape found at x4 within
/// `x4`; with the default vision changed by `without`, the line is lost.
fn specks_frame(
    file: &str,
    x4: std::ops::Range<f64>,
    without: impl Fn(&mut crate::config::PresenceConfig),
) {
    let (tape, smoothed) = through_the_pipeline(file, true);
    assert!(smoothed);
    let found = tape.expect("the tape is found").x4();
    assert!(x4.contains(&found), "{found}");
    let mut cfg = crate::config::VisionConfig::default();
    without(&mut cfg.presence);
    let (p, _) = still(file, &cfg);
    assert!(p.state.is_none(), "{:?}", p.presence);
}

#[test]
fn specks_of_a_row_or_two_do_not_make_the_tape_beside_them_clear_stricter_thresholds() {
    // A realism frame (dark_textured_floor, training paths): three specks of the floor's
    // noise, nearer the image centre, were judged before the tape (contrast 0.55, short of
    // the strict 0.7), and made it the fourth region judged: it was held to the strict
    // thresholds and the line was lost. Held to them from the first region, it is lost.
    specks_frame(
        "tape_beside_specks_on_a_dark_noisy_floor.png",
        -0.42..-0.28,
        |p| p.strict_after = 0,
    );
}

#[test]
fn specks_do_not_use_up_the_regions_a_frame_may_judge() {
    // A realism frame (dark_textured_floor, training paths): eight specks of 1-3 rows, all
    // nearer where the line is looked for first, were the eight regions `max_regions`
    // allowed, and the tape beside them was never judged. Still bounded: with room for only
    // a few specks in all, it is lost again.
    specks_frame(
        "tape_behind_eight_specks_on_a_dark_noisy_floor.png",
        -0.32..-0.16,
        |p| p.max_regions = 3,
    );
}

#[test]
fn a_dark_region_along_a_padded_frames_side_is_held_to_the_sides_thresholds() {
    // Two realism bare floors (mixed, training paths), 80x48 frames padded to 16:9: a shadow
    // over the right third of a textured floor, and a dark shadowed corner. Resized to
    // 128x72, the image's last column blends with the bright padding, so each region ended
    // a column short of the image's side and was judged as a band with floor on both sides:
    // read as lines at x4 +0.75 (crisp-edged, 0.23 m wide) and +0.69 (0.29 m, widening).
    let cfg = crate::config::VisionConfig::default();
    for file in [
        "shadow_along_the_side_of_an_80x48_frame.png",
        "dark_corner_along_the_side_of_an_80x48_frame.png",
    ] {
        let (p, pipe) = still(file, &cfg);
        // 85 px padded from 80: 3.76 columns of padding each side, the blended one too.
        assert_eq!(pipe.content, (5, 122), "{file}");
        assert!(p.state.is_none(), "{file}: {:?}", p.presence);
        assert!(p.presence.is_some_and(|v| v.rejected.is_some()));
    }
}

#[test]
fn the_darker_part_of_a_shadow_under_a_vignette_is_not_tape() {
    // A realism bare floor (mixed: dark floor, glare, vignette, 4:3; training paths): a
    // shadow over the dark floor, rejected for its soft edges, splits by its grey levels
    // into its vignetted part and the rest. The vignetted part, measured against the lit
    // floor beyond the whole shadow, was read as a line at x4 +0.33; against the shadow's
    // lighter part beside it, its edges are soft.
    let cfg = crate::config::VisionConfig::default();
    let (p, _) = still("dark_part_of_a_vignetted_shadow.png", &cfg);
    assert!(p.state.is_none(), "{:?}", p.presence);
    let v = p.presence.expect("a region was judged");
    assert_eq!(v.rejected, Some(Rejection::SoftEdges), "{v:?}");
}
