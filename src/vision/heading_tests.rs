//! Tests of the junction heading rule ([`super::junction`]) through region growing
//! ([`super::region::grow`]): the rule only shows in a grown trace, so these sit above both.

use super::binarize::Mask;
use super::junction::*;
use super::region::grow;
use super::span::{Span, Trace};
use crate::config::VisionConfig;

/// A binary mask (1: tape) of `w` x `h` pixels, for the heading rule's tests.
pub(super) fn test_mask(w: usize, h: usize, data: Vec<u8>) -> Mask {
    Mask {
        width: w,
        height: h,
        data,
        threshold: Some(100),
        faint: false,
    }
}

/// The heading rule at weight 0.5 on `floor`, expecting a straight line, with the line
/// memory at `track_weight` (none remembered); shared with [`super::junction`]'s tests.
pub(super) fn rule<'a>(floor: FloorMap<'a>, track_weight: f64) -> Junctions<'a> {
    Junctions {
        floor,
        curvature: 0.0,
        column: None,
        weight: 0.5,
        previous: None,
        track_weight,
        turning: 0.0,
        sides: None,
    }
}

/// 64 x 40 mask: a straight line at columns 40..=43 and, nearer the centre at the bottom,
/// a branch leaving at 45 degrees (one column per row to the left).
fn fork_passed_under_the_camera() -> Mask {
    let (w, h) = (64, 40);
    let mut data = vec![0u8; w * h];
    for y in 0..h {
        for x in 40..=43 {
            data[y * w + x] = 1;
        }
        let shift = h - 1 - y;
        for x in 26usize.saturating_sub(shift)..=29usize.saturating_sub(shift) {
            if shift <= 26 {
                data[y * w + x] = 1;
            }
        }
    }
    test_mask(w, h, data)
}

#[test]
fn the_start_is_the_run_that_heads_along_the_expected_line_not_the_nearest_one() {
    let mask = fork_passed_under_the_camera();
    // A top-view-like floor map: 1 cm pixels, row 39 at 0.3 m ahead.
    let floor = |u: f64, v: f64| Some((0.3 + (40.0 - v) * 0.01, (32.0 - u) * 0.01));
    let cfg = VisionConfig::default();
    let mut t = Trace::default();
    grow(&mask, &cfg, &mut t, &mut Vec::new(), None, None);
    assert_eq!(
        t.spans[0].centre(),
        27.5,
        "the paper's rule: nearest the centre"
    );
    let j = rule(&floor, 0.0);
    grow(&mask, &cfg, &mut t, &mut Vec::new(), Some(&j), None);
    assert_eq!(
        t.spans[0].centre(),
        41.5,
        "the heading rule: the straight line"
    );
    assert!(t.spans.iter().all(|s| s.centre() == 41.5));
    // Expecting a bend to the left at 1/0.45 m, the branch is the better start.
    let bend = Junctions {
        curvature: 1.0 / 0.45,
        ..j
    };
    grow(&mask, &cfg, &mut t, &mut Vec::new(), Some(&bend), None);
    assert_eq!(t.spans[0].centre(), 27.5);
}

#[test]
fn the_previous_frames_line_decides_the_start_over_the_expected_bend() {
    let mask = fork_passed_under_the_camera();
    let floor = |u: f64, v: f64| Some((0.3 + (40.0 - v) * 0.01, (32.0 - u) * 0.01));
    let cfg = VisionConfig::default();
    // Expecting a bend to the left, the branch starts the line (as in the test above) ...
    let mut j = Junctions {
        floor: &floor,
        curvature: 1.0 / 0.45,
        column: None,
        weight: 0.5,
        previous: None,
        track_weight: 5.0,
        turning: 0.0,
        sides: None,
    };
    let mut t = Trace::default();
    grow(&mask, &cfg, &mut t, &mut Vec::new(), Some(&j), None);
    assert_eq!(t.spans[0].centre(), 27.5);
    // ... unless the previous frame's line ran straight along the other tape (its centre,
    // column 42, lies 0.1 m to the right).
    let mut previous = super::previous::PreviousLine::with_depth(1);
    let line: Vec<[f64; 2]> = (0..40).map(|i| [0.3 + 0.01 * i as f64, -0.10]).collect();
    previous.remember(&line);
    let track = |p: (f64, f64)| previous.nearest(p);
    j.previous = Some(&track);
    grow(&mask, &cfg, &mut t, &mut Vec::new(), Some(&j), None);
    assert_eq!(t.spans[0].centre(), 41.5);
    // With the memory off (track_weight 0) the expected bend decides again.
    j.track_weight = 0.0;
    grow(&mask, &cfg, &mut t, &mut Vec::new(), Some(&j), None);
    assert_eq!(t.spans[0].centre(), 27.5);
}

#[test]
fn a_line_below_as_wide_across_itself_as_two_tapes_is_merged() {
    // Two straight tapes, 4 px (4 cm) wide, in rows 0..=30.
    let (w, h) = (64, 40);
    let mut data = vec![0u8; w * h];
    for y in 0..=30 {
        for x in (28..=31).chain(40..=43) {
            data[y * w + x] = 1;
        }
    }
    let mask = test_mask(w, h, data);
    let floor = |u: f64, v: f64| Some((0.3 + (40.0 - v) * 0.01, (32.0 - u) * 0.01));
    let j = rule(&floor, 0.0);
    let cands = [(28, 31), (40, 43)];
    // Rows 39..=31 below the split, `left..=right` shifted `slope` px per row.
    let below = |left: f64, right: f64, slope: f64| -> Vec<Span> {
        (31..=39)
            .rev()
            .map(|row| {
                let dx = slope * (39 - row) as f64;
                Span {
                    row,
                    left: left + dx,
                    right: right + dx,
                    fitted: false,
                }
            })
            .collect()
    };
    assert!(
        j.merged_below(&mask, 30, &cands, &below(37.0, 43.0, 0.0)),
        "7 cm across, below 4 cm tapes"
    );
    assert!(
        !j.merged_below(&mask, 30, &cands, &below(40.0, 43.0, 0.0)),
        "one tape below"
    );
    assert!(
        !j.merged_below(&mask, 30, &cands, &below(20.0, 26.0, -2.0)),
        "one tape at a slant: 7 cm along the row, 3 cm across"
    );
    assert!(!j.merged_below(&mask, 30, &cands, &[]));
}

#[test]
fn the_expected_curvature_is_the_median_of_the_last_frames() {
    let calib = crate::camera::Calibration::from_config(&crate::config::CameraConfig::default());
    let mut pipe = super::Pipeline::new(calib, &VisionConfig::default());
    // On a bend (c_l 1.2-1.3 1/m), one frame that read a branch (c_l 0) ...
    for c in [1.2, 1.25, 1.3, 1.2, 0.0] {
        pipe.remember_c_line(c);
    }
    // ... leaves the next frame still expecting the bend.
    assert_eq!(pipe.last_c_line, 1.2);
    // Three frames that agree (the line really straightened) take over.
    pipe.remember_c_line(0.0);
    pipe.remember_c_line(0.0);
    assert_eq!(pipe.last_c_line, 0.0);
    assert_eq!(
        pipe.c_line_history.len(),
        VisionConfig::default().c_line_memory
    );
    pipe.reset();
    assert!(pipe.c_line_history.is_empty() && pipe.last_c_line == 0.0);
}

#[test]
fn with_the_memory_a_bridge_over_a_few_rows_of_junction_ends_by_the_start_rule() {
    let mask = fork_passed_under_the_camera();
    let floor = |u: f64, v: f64| Some((0.3 + (40.0 - v) * 0.01, (32.0 - u) * 0.01));
    // Six rows below the bridge, their centres turning left 1 px per row: a crossing merged
    // into them, not the line's heading.
    let below: Vec<Span> = (34..=39)
        .rev()
        .map(|row| {
            let dx = (39 - row) as f64;
            Span {
                row,
                left: 38.0 - dx,
                right: 43.0 - dx,
                fitted: false,
            }
        })
        .collect();
    // Row 20: the branch (7..=10) and the straight tape (40..=43).
    let cands = [(7, 10), (40, 43)];
    let mut previous = super::previous::PreviousLine::with_depth(1);
    let line: Vec<[f64; 2]> = (0..40).map(|i| [0.3 + 0.01 * i as f64, -0.10]).collect();
    previous.remember(&line);
    let track = |p: (f64, f64)| previous.nearest(p);
    let j = Junctions {
        floor: &floor,
        curvature: 0.0,
        column: None,
        weight: 0.5,
        previous: Some(&track),
        track_weight: 0.0,
        turning: 0.0,
        sides: None,
    };
    // Without the memory, six rows are enough for a heading: the branch continues them.
    assert_eq!(j.restart(&mask, 20, &cands, &below), Some((7, 10)));
    // With it, they are too few: the previous frame's line decides.
    let memory = Junctions {
        track_weight: 5.0,
        ..j
    };
    assert_eq!(memory.restart(&mask, 20, &cands, &below), Some((40, 43)));
}

#[test]
fn with_the_heading_rule_a_tape_broken_in_the_bottom_row_starts_whole() {
    // Tape at columns 20..=29 of a 40 x 30 mask; the sensor's last row breaks it into a
    // piece and a sliver (column 27 is floor in row 29).
    let (w, h) = (40, 30);
    let data = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| ((20..=29).contains(&x) && !(y == 29 && x == 27)) as u8)
        .collect();
    let mask = test_mask(w, h, data);
    let floor = |u: f64, v: f64| Some((0.3 + (30.0 - v) * 0.01, (20.0 - u) * 0.01));
    let cfg = VisionConfig::default();
    let mut t = Trace::default();
    grow(&mask, &cfg, &mut t, &mut Vec::new(), None, None);
    let start = |t: &Trace| (t.spans[0].left, t.spans[0].right);
    assert_eq!(start(&t), (20.0, 26.0), "the paper's rule");
    grow(
        &mask,
        &cfg,
        &mut t,
        &mut Vec::new(),
        Some(&rule(&floor, 0.0)),
        None,
    );
    assert_eq!(start(&t), (20.0, 29.0));
    assert_eq!(t.spans.len(), 30);
}
