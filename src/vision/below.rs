//! The traced line below a split, on the floor: its heading over its last rows, for the
//! junction heading rule's continuation ([`super::junction`]). With the line memory on, the
//! rows where a branch already merges into it are left out ([`unmerged`]), and so is the
//! pull such a branch still has on the rows that are kept ([`without_merging_pull`]).

use super::span::Span;

/// Maps an image position (px, pixel centres at +0.5) to the floor in the robot frame
/// (m, x forward, y left); `None` where the pixel sees no floor.
pub type FloorMap<'a> = &'a dyn Fn(f64, f64) -> Option<(f64, f64)>;

/// Rows a candidate or the line below is followed to measure its heading.
pub const HEADING_ROWS: usize = 8;

/// A row of the line below a split this many times as wide on the floor as its bottom rows
/// holds the branch as well ([`unmerged`]).
const MERGE_WIDENING: f64 = 1.3;

/// An edge of the line below a split that turns outward by more than this (degrees, its
/// last [`HEADING_ROWS`] rows against the rows below) while the other edge runs on is pulled
/// by a branch merging into it ([`without_merging_pull`]).
const MIN_PULL: f64 = 6.0;

/// The far edge's outward turn (degrees) that still counts as running on with the line.
const MAX_FAR_EDGE_TURN: f64 = 3.0;

/// The far edge's inward turn (degrees) that still counts as running on with the line:
/// quantised edges over 8 rows turn by up to about this on a straight line (more is a bend).
const MAX_FAR_EDGE_INWARD: f64 = 12.0;

/// The robot's turn (1/m) below which it drives straight for [`without_merging_pull`]
/// (R = 2 m).
const STRAIGHT_TURNING: f64 = 0.5;

/// The traced line below a split: its heading (rad) and end point (m) over its last up to
/// 8 spans.
#[derive(Clone, Copy)]
pub struct Below {
    /// Floor heading, rad (> 0 left of straight ahead).
    pub heading: f64,
    /// The last span's centre on the floor, m (robot frame).
    pub end: (f64, f64),
}

/// The line below a split for the continuation rule; with the line memory on (`memory`),
/// of its [`unmerged`] part and [`without_merging_pull`] (`turning`: the robot's turn, 1/m;
/// `width`: the image's, px).
pub fn line_below(
    below: &[Span],
    floor: FloorMap,
    memory: bool,
    turning: f64,
    width: usize,
) -> Option<Below> {
    if !memory {
        return trace_heading(below, floor);
    }
    let clean = unmerged(below, floor);
    let line = trace_heading(clean, floor)?;
    let heading = without_merging_pull(clean, floor, line.heading, turning, width);
    Some(Below {
        heading: heading.unwrap_or(line.heading),
        ..line
    })
}

/// The heading (rad) of the line below a split, `centre` (its centres' heading over the last
/// [`HEADING_ROWS`] rows of `spans`), without the pull of a branch merging into one side.
///
/// Where a branch merges at a shallow angle into wide tape, rows up to [`MERGE_WIDENING`]
/// times as wide still hold part of it, and their centres turn toward it (8-14 degrees at a
/// 25-degree fork on 50 mm tape): the branch turns its own side's edge outward (away from the
/// other edge) against the rows below, while the far edge runs on with the line. Where one
/// edge turns outward by more than [`MIN_PULL`] degrees and the other runs on (between
/// [`MAX_FAR_EDGE_INWARD`] inward and [`MAX_FAR_EDGE_TURN`] outward), the centre heading is
/// taken back by half the difference: to about the heading of the rows below. Only while the
/// robot drives straight (|`turning`| below [`STRAIGHT_TURNING`], 1/m): on a bend both edges
/// turn with it, and which one a branch pulls is not told apart from the bend's own turn.
/// `None` (the centres' heading holds) otherwise, with too few rows, or with tape touching
/// the side of the image (`width` px), whose edge there is the image's.
pub fn without_merging_pull(
    spans: &[Span],
    floor: FloorMap,
    centre: f64,
    turning: f64,
    width: usize,
) -> Option<f64> {
    let n = spans.len();
    if n < HEADING_ROWS + 3 || turning.abs() >= STRAIGHT_TURNING {
        return None;
    }
    let lower = &spans[n.saturating_sub(2 * HEADING_ROWS)..];
    let border = |s: &Span| s.left <= 0.0 || s.right >= (width - 1) as f64;
    if lower.iter().any(border) {
        return None;
    }
    let last = &spans[n - HEADING_ROWS..];
    let lower = &lower[..=lower.len() - HEADING_ROWS];
    let heading = |part: &[Span], edge: fn(&Span) -> f64| {
        let (a, b) = (&part[0], &part[part.len() - 1]);
        floor_heading(floor, (edge(a), a.row), (edge(b), b.row)).map(|(h, _, _)| h)
    };
    let (left, right): (fn(&Span) -> f64, fn(&Span) -> f64) = (|s| s.left - 0.5, |s| s.right + 0.5);
    let turn = |edge| Some(signed_deg(heading(last, edge)? - heading(lower, edge)?));
    // Outward: the left edge turning left, the right edge turning right.
    let (out_left, out_right) = (turn(left)?, -turn(right)?);
    let (pulled, far, sign) = if out_left >= out_right {
        (out_left, out_right, 1.0)
    } else {
        (out_right, out_left, -1.0)
    };
    if pulled <= MIN_PULL || !(-MAX_FAR_EDGE_INWARD..=MAX_FAR_EDGE_TURN).contains(&far) {
        return None;
    }
    Some(centre - sign * ((pulled - far) / 2.0).to_radians())
}

/// Floor width (m), across a tape of floor heading `heading` (rad), of the run from column
/// `left` to `right` (inclusive) in row `y`.
pub fn floor_width(floor: FloorMap, y: usize, left: f64, right: f64, heading: f64) -> Option<f64> {
    let v = y as f64 + 0.5;
    let (a, b) = (floor(left, v)?, floor(right + 1.0, v)?);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    Some((dx * heading.sin() - dy * heading.cos()).abs())
}

/// An angle in degrees, wrapped to [-180, 180).
pub fn signed_deg(rad: f64) -> f64 {
    (rad.to_degrees() + 180.0).rem_euclid(360.0) - 180.0
}

/// |angle| in degrees, wrapped to [0, 180].
pub fn angle_deg(rad: f64) -> f64 {
    signed_deg(rad).abs()
}

/// The line `below` a split without the rows where the branch already merges into it: the
/// rows from the first of two running whose floor width (across the line's heading) exceeds
/// [`MERGE_WIDENING`] times the width of its bottom rows. Those rows' centres lie between the
/// tapes, so a heading through them already turns toward the branch.
pub fn unmerged<'s>(below: &'s [Span], floor: FloorMap) -> &'s [Span] {
    let Some(Below { heading, .. }) = trace_heading(&below[..below.len().min(HEADING_ROWS)], floor)
    else {
        return below;
    };
    let width = |s: &Span| floor_width(floor, s.row, s.left, s.right, heading);
    let mut base: Vec<f64> = below.iter().take(3).filter_map(width).collect();
    if base.is_empty() {
        return below;
    }
    base.sort_by(f64::total_cmp);
    let limit = MERGE_WIDENING * base[base.len() / 2];
    let wide: Vec<bool> = below
        .iter()
        .map(|s| width(s).is_some_and(|w| w > limit))
        .collect();
    match (1..below.len()).find(|&i| wide[i] && wide.get(i + 1).copied().unwrap_or(true)) {
        Some(i) if i >= 3 => &below[..i],
        _ => below,
    }
}

/// Heading (rad) and end point (m) on the floor of the traced line's last up to 8 spans.
pub fn trace_heading(spans: &[Span], floor: FloorMap) -> Option<Below> {
    let n = spans.len();
    if n < 3 {
        return None;
    }
    let (a, b) = (&spans[n.saturating_sub(HEADING_ROWS)], &spans[n - 1]);
    floor_heading(floor, (a.centre(), a.row), (b.centre(), b.row))
        .map(|(heading, _, end)| Below { heading, end })
}

/// Floor heading (rad) from image position `from` to `to` (column px, row), and both floor
/// points (m); `None` if either is off the floor.
#[allow(clippy::type_complexity)]
pub fn floor_heading(
    floor: FloorMap,
    from: (f64, usize),
    to: (f64, usize),
) -> Option<(f64, (f64, f64), (f64, f64))> {
    let p0 = floor(from.0 + 0.5, from.1 as f64 + 0.5)?;
    let p1 = floor(to.0 + 0.5, to.1 as f64 + 0.5)?;
    let heading = (p1.1 - p0.1).atan2(p1.0 - p0.0);
    heading.is_finite().then_some((heading, p0, p1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight tape 8 px wide at columns 30..=37, rows 59 up to 30, whose left edge moves
    /// out by one column every `rows_per_px` rows over the last 8 rows (a branch merging in
    /// from the left), or both edges (a bend to the left) with `bend`.
    fn below(rows_per_px: usize, bend: bool) -> Vec<Span> {
        (30..=59)
            .rev()
            .map(|row| {
                let shift = 37usize.saturating_sub(row) as f64 / rows_per_px as f64;
                let shift = shift.floor();
                Span {
                    row,
                    left: 30.0 - shift,
                    right: 37.0 - if bend { shift } else { 0.0 },
                    fitted: false,
                }
            })
            .collect()
    }

    #[test]
    fn a_branch_merging_into_one_side_does_not_turn_the_line_below() {
        let floor = |u: f64, v: f64| Some((0.3 + (60.0 - v) * 0.01, (32.0 - u) * 0.01));
        let heading = |memory: bool, turning: f64, spans: &[Span]| {
            line_below(spans, &floor, memory, turning, 64)
                .unwrap()
                .heading
        };
        let merging = below(2, false);
        let centres = trace_heading(unmerged(&merging, &floor), &floor)
            .unwrap()
            .heading;
        assert!(
            centres.to_degrees() > 5.0,
            "the centres turn toward the branch"
        );
        assert!(
            heading(true, 0.0, &merging).to_degrees().abs() < 1.0,
            "the line runs straight on"
        );
        // Without the memory, or while the robot turns, the centres' heading holds.
        assert!(heading(false, 0.0, &merging).to_degrees() > 5.0);
        assert_eq!(heading(true, 1.0, &merging), centres);
        // A bend turns both edges alike: nothing is taken back.
        let bend = below(2, true);
        let bend_centres = trace_heading(unmerged(&bend, &floor), &floor)
            .unwrap()
            .heading;
        assert_eq!(heading(true, 0.0, &bend), bend_centres);
        assert!(bend_centres.to_degrees() > 20.0);
        // A tape touching the image's side: its edge there is the image's.
        let mut at_side = merging.clone();
        at_side[merging.len() - 12].left = 0.0;
        assert!(heading(true, 0.0, &at_side).to_degrees() > 5.0);
    }

    #[test]
    fn angles_wrap() {
        assert!((angle_deg(-0.5f64.to_radians()) - 0.5).abs() < 1e-9);
        assert!((angle_deg(359f64.to_radians()) - 1.0).abs() < 1e-9);
    }
}
