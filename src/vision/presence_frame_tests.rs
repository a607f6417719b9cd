//! Unit tests of the line-presence check ([`super::presence`]) on frames of
//! `tests/data/presence/` (realism frames the pipeline once read wrong, run through the whole
//! pipeline): a 4:3 frame's padding, a dark noisy floor, a blurred band along a side, specks
//! before the tape, a dark region along a padded frame's side, the darker part of a shadow,
//! thin tape down a blurred dark frame, a few rows of grain bridged upward, a faint frame,
//! a long region after other regions, tape through a glare spot on a dark floor, a sliver
//! down a darkened noisy side, a blob of a crowded dark floor, tape at a shadow's edge.
use super::presence::*;
use super::presence_tests::calibration;
use crate::config::PresenceConfig;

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

/// Whether a pipeline of `cfg` reads a line in the frame `file` ([`still`]).
fn reads_a_line(file: &str, cfg: &crate::config::VisionConfig) -> bool {
    still(file, cfg).0.state.is_some()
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
    // Binarised pixel by pixel (the paper's pipeline), both were wrong. The blob is one of
    // many in that mask, and the clutter rules (`presence.max_clutter`: its edges;
    // `presence.crowded_clutter`: its contrast) now reject it too, each on its own.
    assert!(
        through_the_pipeline("faint_tape_on_a_dark_noisy_floor.png", false)
            .0
            .is_none()
    );
    assert!(
        through_the_pipeline("blob_on_a_dark_noisy_floor.png", false)
            .0
            .is_none()
    );
    let mut cfg = crate::config::VisionConfig::default();
    cfg.denoise.enabled = false;
    cfg.presence.max_clutter = 1.0;
    assert!(!reads_a_line("blob_on_a_dark_noisy_floor.png", &cfg));
    cfg.presence.crowded_clutter = 1.0;
    let (p, _) = still("blob_on_a_dark_noisy_floor.png", &cfg);
    assert!(p.state.is_some(), "{:?}", p.presence);
}

#[test]
fn a_blurred_dark_band_along_the_side_is_not_tape() {
    // A realism bare floor (mixed, training paths): edge darkening along the left side,
    // blurred, its inner edge's sharpness 0.51-0.57. It was read as a line at x4 -0.93 when
    // its widening was bridged as a junction (25 of 36 rows fitted, 15 mm wide) and the side
    // bound was 0.45. It is not tape whatever the side's sharpness bound: grown whole, as a
    // band cut by the side, it is wide and widens on the floor, and its contrast against
    // the flattened floor beside it is low.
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
    assert!(
        matches!(v.rejected, Some(Rejection::Width | Rejection::LowContrast)),
        "{v:?}"
    );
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
    // thresholds and the line was lost. Held to them from the first region, and not long
    // (a region seen down half the frame is exempt), it is lost.
    specks_frame(
        "tape_beside_specks_on_a_dark_noisy_floor.png",
        -0.42..-0.28,
        |p| {
            p.strict_after = 0;
            p.long_rows = 1.1;
        },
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
        assert!(p.presence.is_none_or(|v| v.rejected.is_some()));
    }
}

#[test]
fn the_darker_part_of_a_shadow_under_a_vignette_is_not_tape() {
    // A realism bare floor (mixed: dark floor, glare, vignette, 4:3; training paths): a
    // shadow over the dark floor, rejected for its soft edges, splits by its grey levels
    // into its vignetted part and the rest. The vignetted part, measured against the lit
    // floor beyond the whole shadow, was read as a line at x4 +0.33; against the shadow's
    // lighter part beside it, its edges are soft (or, where the glare no longer dims the
    // floor around it, what is left of it is a row or two).
    let cfg = crate::config::VisionConfig::default();
    let (p, _) = still("dark_part_of_a_vignetted_shadow.png", &cfg);
    assert!(p.state.is_none(), "{:?}", p.presence);
    let v = p.presence.expect("a region was judged");
    assert!(
        matches!(v.rejected, Some(Rejection::SoftEdges | Rejection::TooShort)),
        "{v:?}"
    );
}

#[test]
fn thin_tape_down_a_blurred_dark_frame_is_found_despite_its_low_contrast() {
    // A mixed realism frame (shadow, dark floor, lens blur, 160x120 camera; training paths):
    // the tape is seen down all 72 rows with crisp edges, its contrast 0.42 under blur.
    let mut cfg = crate::config::VisionConfig::default();
    let (p, _) = still("thin_tape_on_a_blurred_dark_floor.png", &cfg);
    let x4 = p.state.expect("the tape is found").x4();
    assert!((0.05..0.2).contains(&x4), "{x4}");
    let v = p.presence.unwrap();
    assert!(
        v.contrast < cfg.presence.min_contrast && v.seen_rows == 72,
        "{v:?}"
    );
    cfg.presence.min_contrast_long = cfg.presence.min_contrast;
    assert!(!reads_a_line("thin_tape_on_a_blurred_dark_floor.png", &cfg));
}

#[test]
fn a_few_rows_of_a_smoothed_floors_grain_bridged_upward_are_not_a_line() {
    // A bare dark_textured_floor frame (training paths): two rows of the smoothed grain,
    // bridged to ten, were read as a line at x4 -0.89.
    let mut cfg = crate::config::VisionConfig::default();
    let (p, pipe) = still("grain_bridged_on_a_dark_noisy_floor.png", &cfg);
    assert!(
        pipe.noise().smoothed && p.state.is_none(),
        "{:?}",
        p.presence
    );
    cfg.presence.min_evidence_smoothed = 0.0;
    assert!(reads_a_line(
        "grain_bridged_on_a_dark_noisy_floor.png",
        &cfg
    ));
}

#[test]
fn a_faint_frame_is_cut_and_only_a_long_region_of_it_is_a_line() {
    // A mixed realism frame (dark floor, edge darkening, vignette, noise, 160x120 camera;
    // training paths) whose Otsu classes lie under `vision.min_contrast` apart: the mask was
    // empty. Cut as a faint frame, the tape is found down the whole frame.
    let mut cfg = crate::config::VisionConfig::default();
    let (p, pipe) = still("thin_tape_in_a_faint_frame.png", &cfg);
    assert!(pipe.mask().faint, "{:?}", pipe.mask().threshold);
    let x4 = p.state.expect("the tape is found").x4();
    assert!((-0.25..-0.1).contains(&x4), "{x4}");
    // A vignette's bare floor, as faint: the piece of its dark corner traced is 8 rows.
    let (p, pipe) = still("vignette_corner_in_a_faint_frame.png", &cfg);
    assert!(pipe.mask().faint && p.state.is_none(), "{:?}", p.presence);
    cfg.presence.min_rows_faint = 0.0;
    assert!(reads_a_line("vignette_corner_in_a_faint_frame.png", &cfg));
    // Not cut at all below `min_contrast`, as before: both lost.
    cfg.min_contrast_faint = cfg.min_contrast;
    assert!(!reads_a_line("thin_tape_in_a_faint_frame.png", &cfg));
    assert!(!reads_a_line("vignette_corner_in_a_faint_frame.png", &cfg));
}

#[test]
fn a_long_region_after_other_regions_is_held_to_no_stricter_thresholds() {
    // A mixed frame (dark, textured floor, edge darkening; training paths): the tape, seen
    // down most of the frame, came after two blobs of the floor and was held to the strict
    // contrast (0.7): the line was lost.
    let mut cfg = crate::config::VisionConfig::default();
    let file = "long_tape_after_other_regions_on_a_blotchy_floor.png";
    let x4 = still(file, &cfg).0.state.expect("the tape is found").x4();
    assert!((0.1..0.3).contains(&x4), "{x4}");
    // With no region long, it is lost, as before.
    cfg.presence.long_rows = 1.1;
    assert!(!reads_a_line(file, &cfg));
}

#[test]
fn tape_through_a_glare_spot_on_a_dark_floor_is_found() {
    // A realism frame (mixed: dark floor, glare, vignette, lens blur; training paths): the
    // tape runs down through the left flank of a glare spot. Divided by the floor around
    // the spot, the tape under it read as floor, the region from the bottom was one row
    // (too short) and the line was lost. With the spot's light taken off
    // ([`super::glare::Lift`]), it is tape, right of centre where it lies.
    let cfg = crate::config::VisionConfig::default();
    let (p, _) = still("tape_through_glare_on_a_dark_floor.png", &cfg);
    let x4 = p.state.expect("the tape is found").x4();
    assert!((0.1..0.35).contains(&x4), "{x4}");
}

#[test]
fn a_sliver_down_a_darkened_noisy_side_is_not_tape() {
    // A bare floor (mixed: dark floor, shadow, edge darkening, noise; training paths),
    // smoothed against its noise: the darkest columns of the right side's edge darkening
    // binarised as a sliver 7 mm wide down 8 rows and were read as a line at x4 +0.99.
    let mut cfg = crate::config::VisionConfig::default();
    let file = "sliver_along_a_darkened_noisy_side.png";
    let (p, pipe) = still(file, &cfg);
    assert!(
        pipe.noise().smoothed && p.state.is_none(),
        "{:?}",
        p.presence
    );
    cfg.presence.min_width_at_border_smoothed = 0.0;
    let (p, _) = still(file, &cfg);
    let v = p.presence.unwrap();
    assert!(v.border && v.width.median < 0.013, "{v:?}");
    assert!(p.state.expect("read as a line without the bound").x4() > 0.9);
}

#[test]
fn a_blob_of_a_crowded_dark_floor_is_not_tape() {
    // A bare floor (mixed: textured, dark floor, glare, JPEG; training paths): a blob 13
    // rows tall, contrast 0.58, with 45 % of the view dark outside it, was read as a line
    // at x4 -0.05.
    let mut cfg = crate::config::VisionConfig::default();
    let file = "blob_of_a_crowded_dark_floor.png";
    assert!(!reads_a_line(file, &cfg));
    cfg.presence.crowded_clutter = 1.0;
    let (p, _) = still(file, &cfg);
    let v = p.presence.unwrap();
    assert!(v.clutter > 0.3 && v.contrast < 0.6, "{v:?}");
    assert!(p.state.is_some(), "read as a line without the bound");
}

#[test]
fn tape_at_a_shadows_edge_on_a_dark_floor_is_found() {
    // A mixed realism frame (shadow, dark floor, edge darkening, motion blur; training
    // paths): the tape runs down just inside a shadow's edge, so the floor on its left is
    // hardly lighter than it (contrast 0.35 on that side), with crisp edges down 61 of 72
    // rows. At `min_contrast_long` 0.35 it was rejected and the line lost.
    let mut cfg = crate::config::VisionConfig::default();
    let file = "tape_at_a_shadows_edge_on_a_dark_floor.png";
    let (p, _) = still(file, &cfg);
    let x4 = p.state.expect("the tape is found").x4();
    assert!((-0.15..0.0).contains(&x4), "{x4}");
    let v = p.presence.unwrap();
    assert!(v.contrast < 0.35 && v.seen_rows > 36, "{v:?}");
    cfg.presence.min_contrast_long = 0.35;
    assert!(!reads_a_line(file, &cfg));
}
