//! Unit tests of the junction rules' private measures ([`super::Junctions`]): the side rule
//! and the memory's check of the line below.

use super::*;
use crate::vision::heading_tests::{rule, test_mask};

/// 64 x 40 mask: a run at the left side in row 20 that leaves the view there (nothing
/// above it), and a branch straight up the image at columns 30..=33 from row 20.
fn side_and_branch() -> Mask {
    let (w, h) = (64, 40);
    let data = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| ((y == 20 && x <= 2) || (y <= 20 && (30..=33).contains(&x))) as u8)
        .collect();
    test_mask(w, h, data)
}

#[test]
fn a_line_leaving_the_view_at_the_side_is_judged_by_the_edge_it_leaves_through() {
    let mask = side_and_branch();
    // A perspective-like floor: 1 cm rows, lateral scale growing with distance, so the
    // image's left edge runs 47 degrees left of straight ahead.
    let floor = |u: f64, v: f64| {
        let x = 0.3 + (40.0 - v) * 0.01;
        Some((x, (32.0 - u) * 0.01 * x / 0.3))
    };
    let j = |track_weight| rule(&floor, track_weight);
    let end = floor(31.5, 21.5).unwrap();
    let (side, branch) = ((0, 2), (30, 33));
    let below = |deg: f64| Below {
        heading: deg.to_radians(),
        end,
    };
    let err = |j: &Junctions, run, deg| j.continuation_error(&mask, 20, run, below(deg));
    // The line below bends left past the edge's 47 degrees: leaving there is expected.
    let memory = j(5.0);
    assert_eq!(err(&memory, side, 60.0), Some(0.0));
    assert!(err(&memory, branch, 60.0).unwrap() > 55.0);
    // Straight below: the side run is 47 degrees off, the branch runs on.
    let e = err(&memory, side, 0.0).unwrap();
    assert!((e - 46.8).abs() < 1.0, "{e}");
    assert!(err(&memory, branch, 0.0).unwrap() < 2.0);
    // Without the line memory the side run has no heading, as before.
    assert_eq!(err(&j(0.0), side, 60.0), None);
}

#[test]
fn a_line_below_that_the_remembered_line_crosses_steeply_is_a_merged_junction() {
    let floor = |u: f64, v: f64| Some((0.3 + (40.0 - v) * 0.01, (32.0 - u) * 0.01));
    // The remembered line runs straight ahead along y = 0.
    let track = |p: (f64, f64)| Some((p.1.abs(), 0.0));
    let j = |track_weight| Junctions {
        previous: Some(&track),
        ..rule(&floor, track_weight)
    };
    let below = |deg: f64, y: f64| Below {
        heading: deg.to_radians(),
        end: (0.5, y),
    };
    // An X's band merged into the rows below reads 51 degrees where the line runs at 0.
    assert!(j(5.0).contradicts_memory(&below(51.0, 0.0)));
    // A line below pulled 10 degrees by a branch is still the line.
    assert!(!j(5.0).contradicts_memory(&below(10.0, 0.0)));
    // Far from the remembered line, or without the memory, nothing is judged.
    assert!(!j(5.0).contradicts_memory(&below(51.0, 0.2)));
    assert!(!j(0.0).contradicts_memory(&below(51.0, 0.0)));
}

#[test]
fn on_a_padded_frame_the_side_is_the_camera_image_s_edge() {
    // The side run of `side_and_branch` moved to columns 10..=12: a 4:3 frame padded with
    // floor left of column 10.
    let mut mask = side_and_branch();
    for x in 0..=2 {
        mask.data[20 * 64 + x] = 0;
    }
    for x in 10..=12 {
        mask.data[20 * 64 + x] = 1;
    }
    let floor = |u: f64, v: f64| {
        let x = 0.3 + (40.0 - v) * 0.01;
        Some((x, (32.0 - u) * 0.01 * x / 0.3))
    };
    let mut j = rule(&floor, 5.0);
    let below = Below {
        heading: 60f64.to_radians(),
        end: floor(31.5, 21.5).unwrap(),
    };
    assert_eq!(j.continuation_error(&mask, 20, (10, 12), below), None);
    j.sides = Some((10, 53));
    assert_eq!(j.continuation_error(&mask, 20, (10, 12), below), Some(0.0));
}
