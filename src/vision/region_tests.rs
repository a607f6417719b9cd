//! Unit tests of region growing ([`super`]): straight tape, a crossing, no tape, tape
//! uncovered by the image's side.
use super::*;

/// `grow` with the default config, no heading rule and no image sides.
fn grow_plain(m: &Mask, t: &mut Trace) {
    grow(m, &VisionConfig::default(), t, &mut Vec::new(), None, None);
}

fn mask_from(w: usize, h: usize, f: impl Fn(usize, usize) -> bool) -> Mask {
    Mask {
        width: w,
        height: h,
        data: (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y) as u8)
            .collect(),
        threshold: Some(100),
        faint: false,
    }
}

#[test]
fn straight_tape_is_traced_to_the_top() {
    let m = mask_from(40, 30, |x, _| (18..=21).contains(&x));
    let mut t = Trace::default();
    grow_plain(&m, &mut t);
    assert_eq!(t.spans.len(), 30);
    assert!(
        t.spans
            .iter()
            .all(|s| s.left == 18.0 && s.right == 21.0 && !s.fitted)
    );
    assert!(t.forks.is_empty());
}

#[test]
fn crossing_is_bridged_and_does_not_pull_the_centre() {
    // Vertical tape at 18..=21 with a horizontal crossing band at rows 10..=12.
    let m = mask_from(40, 30, |x, y| {
        (18..=21).contains(&x) || (10..=12).contains(&y)
    });
    let mut t = Trace::default();
    grow_plain(&m, &mut t);
    assert_eq!(t.spans.len(), 30, "{:?}", t.spans);
    assert!(!t.forks.is_empty() && !t.restarts.is_empty());
    for s in &t.spans {
        assert!((s.centre() - 19.5).abs() < 0.51, "{s:?}");
    }
}

#[test]
fn tape_uncovered_by_the_side_of_the_image_is_grown_not_bridged() {
    // Tape entering at the bottom-left corner: cut by the image's left side, its run
    // widens upwards by a pixel a row until it is 8 px wide and leaves the side.
    let right = |y: usize| ((29 - y) as f64 * 0.9) as usize;
    let m = mask_from(40, 30, |x, y| x <= right(y) && x + 8 >= right(y));
    let mut t = Trace::default();
    let cfg = VisionConfig::default();
    grow(&m, &cfg, &mut t, &mut Vec::new(), None, Some((0, 39)));
    assert_eq!(t.spans.len(), 30, "{:?}", t.spans);
    assert!(t.spans.iter().all(|s| !s.fitted), "{:?}", t.spans);
    let top = t.spans.last().unwrap();
    assert_eq!(top.right as usize, right(0));
    // Without the image's sides (the top view) the widening is a junction's: bridged
    // by the rows below, along the side.
    grow(&m, &cfg, &mut t, &mut Vec::new(), None, None);
    assert!(t.spans.iter().any(|s| s.fitted), "{:?}", t.spans);
}

#[test]
fn only_a_run_on_one_side_widening_steadily_is_uncovered_by_it() {
    let (m, cfg) = (mask_from(40, 30, |_, _| false), VisionConfig::default());
    let pass = Pass {
        mask: &m,
        cfg: &cfg,
        suppressed: &[],
        junctions: None,
        sides: Some((0, 39)),
    };
    let below = |runs: &[(usize, usize)]| Trace {
        spans: runs
            .iter()
            .enumerate()
            .map(|(i, &r)| Span::seen(29 - i, r))
            .collect(),
        ..Default::default()
    };
    let side = below(&[(0, 3), (0, 4), (0, 5), (0, 6)]);
    assert!(pass.cut_by_side((0, 8), &side));
    assert!(
        !pass.cut_by_side((0, 12), &side),
        "a branch merging at once"
    );
    let right = below(&[(36, 39), (35, 39), (34, 39)]);
    assert!(pass.cut_by_side((32, 39), &right));
    // A crossbar across the whole view (r2d2_014's T, entered from its left end) touches
    // both sides: a junction, not tape uncovered by one.
    let across = below(&[(0, 39), (0, 39), (0, 39)]);
    assert!(!pass.cut_by_side((0, 39), &across));
}

#[test]
fn no_tape_gives_an_empty_trace() {
    let m = mask_from(40, 30, |_, _| false);
    let mut t = Trace::default();
    grow_plain(&m, &mut t);
    assert!(t.spans.is_empty());
}
