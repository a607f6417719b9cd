//! The row-level pieces of a traced line, shared by region growing ([`super::region`]) and the
//! junction heading rule ([`super::junction`]): a [`Span`] of tape in one row, the grown
//! [`Trace`], [`runs`], the maximal tape runs of a mask row, and [`join_fragments`], which
//! makes one run of a tape a camera's last row broke in two.

use super::binarize::Mask;

/// The tape's extent in one image row (pixel columns, inclusive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// Image row, px from the top.
    pub row: usize,
    /// Leftmost tape column, px.
    pub left: f64,
    /// Rightmost tape column, px.
    pub right: f64,
    /// Predicted by the polynomial across a fork rather than seen.
    pub fitted: bool,
}

impl Span {
    /// A span seen in the mask (not fitted): the run `(l, r)` of row `row`.
    pub fn seen(row: usize, (l, r): (usize, usize)) -> Self {
        Self {
            row,
            left: l as f64,
            right: r as f64,
            fitted: false,
        }
    }
    /// Centre column, px.
    pub fn centre(&self) -> f64 {
        (self.left + self.right) / 2.0
    }
    /// Width, px.
    pub fn width(&self) -> f64 {
        self.right - self.left + 1.0
    }
    /// Whether it reaches both sides of the camera's image `content` (first and last
    /// column): a crossbar, a shadow across the view, never the line's own width.
    pub fn spans_view(&self, content: (usize, usize)) -> bool {
        self.left <= content.0 as f64 && self.right >= content.1 as f64
    }
}

/// The grown line: spans from the bottom row upwards (one per row, contiguous rows).
#[derive(Debug, Clone, Default)]
pub struct Trace {
    pub spans: Vec<Span>,
    /// Fork pixels that started a bridge (p1/p2) and the pixels where growth restarted (p3/p4).
    pub forks: Vec<(usize, usize)>,
    pub restarts: Vec<(usize, usize)>,
}

impl Trace {
    /// The line's centre column (px) in image row `row`, or in its lowest row where the line
    /// does not reach `row` (None: nothing traced).
    pub fn centre_at_row(&self, row: usize) -> Option<f64> {
        let bottom = self.spans.first()?.row;
        let span = match bottom.checked_sub(row) {
            Some(i) if i < self.spans.len() => &self.spans[i],
            _ => &self.spans[0],
        };
        Some(span.centre())
    }

    /// Forget everything (a new pass).
    pub fn clear(&mut self) {
        self.spans.clear();
        self.forks.clear();
        self.restarts.clear();
    }
}

/// Maximal runs of tape in row `y`, inclusive column ranges. Floor is skipped eight pixels
/// at a time (a row is mostly floor).
pub fn runs(mask: &Mask, y: usize, out: &mut Vec<(usize, usize)>) {
    out.clear();
    let row = &mask.data[y * mask.width..(y + 1) * mask.width];
    let n = row.len();
    let mut x = 0;
    while x < n {
        while let Some(word) = row.get(x..x + 8) {
            if u64::from_ne_bytes(word.try_into().unwrap()) != 0 {
                break;
            }
            x += 8;
        }
        let Some(k) = row[x..].iter().position(|&p| p == 1) else {
            return;
        };
        let s = x + k;
        x = row[s..].iter().position(|&p| p != 1).map_or(n, |k| s + k);
        out.push((s, x - 1));
    }
}

/// Runs of the start row `y` at most this many px apart that one run of the row above joins
/// are one tape broken by the sensor's edge row or noise, not two tapes.
const FRAGMENT_GAP: usize = 3;

/// Joins the runs `rs` of row `y` that are pieces of one tape: at most [`FRAGMENT_GAP`] px
/// apart, one at most half as wide as the other, and both overlapped by the same run of the
/// row above. A real camera's last row is often lighter or noisier than the rest (r2d2's
/// frames), and breaks the tape there into a piece and a sliver; started on the sliver, the
/// line never held the tape above it.
pub fn join_fragments(mask: &Mask, y: usize, rs: &mut Vec<(usize, usize)>) {
    if y == 0 || rs.len() < 2 {
        return;
    }
    // One run of the row above overlaps both `a` and `b` (a left of `b`) exactly when that
    // row is tape from `a`'s right end to `b`'s left end.
    let above = &mask.data[(y - 1) * mask.width..y * mask.width];
    let one_above = |a: (usize, usize), b: (usize, usize)| above[a.1..=b.0].iter().all(|&p| p == 1);
    // Two tapes meeting (an X crossing right above the bottom row) are two runs of about the
    // same width; a broken tape is a piece and a sliver.
    let sliver = |a: (usize, usize), b: (usize, usize)| {
        let (wa, wb) = (a.1 - a.0 + 1, b.1 - b.0 + 1);
        2 * wa.min(wb) <= wa.max(wb)
    };
    // In place: `kept` runs so far, the last of them open to a join.
    let mut kept = 1;
    for i in 1..rs.len() {
        let (last, run) = (rs[kept - 1], rs[i]);
        if run.0 - last.1 - 1 <= FRAGMENT_GAP && sliver(last, run) && one_above(last, run) {
            rs[kept - 1].1 = run.1;
        } else {
            rs[kept] = run;
            kept += 1;
        }
    }
    rs.truncate(kept);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_maximal_and_inclusive() {
        let m = Mask {
            width: 8,
            height: 1,
            data: vec![1, 1, 0, 0, 1, 0, 1, 1],
            threshold: Some(100),
            faint: false,
        };
        let mut out = Vec::new();
        runs(&m, 0, &mut out);
        assert_eq!(out, vec![(0, 1), (4, 4), (6, 7)]);
        let s = Span::seen(3, (4, 6));
        assert_eq!((s.centre(), s.width(), s.fitted), (5.0, 3.0, false));
    }

    #[test]
    fn only_a_sliver_joined_from_above_is_one_tape_with_its_piece() {
        // Row 1: the runs; row 0 above them.
        let joined = |bottom: &[(usize, usize)], above: &[(usize, usize)]| {
            let m = Mask {
                width: 40,
                height: 2,
                data: (0..2)
                    .flat_map(|y| (0..40).map(move |x| (x, y)))
                    .map(|(x, y)| {
                        let rs = if y == 1 { bottom } else { above };
                        rs.iter().any(|&(l, r)| (l..=r).contains(&x)) as u8
                    })
                    .collect(),
                threshold: Some(100),
                faint: false,
            };
            let mut rs = bottom.to_vec();
            join_fragments(&m, 1, &mut rs);
            rs
        };
        assert_eq!(joined(&[(10, 19), (22, 24)], &[(10, 24)]), vec![(10, 24)]);
        // Two tapes of a width meeting above (an X right above the bottom row) stay two.
        assert_eq!(
            joined(&[(10, 15), (18, 23)], &[(10, 23)]),
            vec![(10, 15), (18, 23)]
        );
        // Too far apart, or not joined above.
        assert_eq!(
            joined(&[(10, 19), (24, 25)], &[(10, 25)]),
            vec![(10, 19), (24, 25)]
        );
        assert_eq!(
            joined(&[(10, 19), (22, 24)], &[(10, 19), (22, 24)]),
            vec![(10, 19), (22, 24)]
        );
    }

    #[test]
    fn runs_skipping_floor_by_words_equal_a_pixel_scan() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut out = Vec::new();
        for _ in 0..500 {
            let w = rng.random_range(1..70);
            let p = rng.random_range(0.02..0.9);
            let data: Vec<u8> = (0..w).map(|_| rng.random_bool(p) as u8).collect();
            let mut expected = Vec::new();
            for (x, &v) in data.iter().enumerate() {
                match expected.last_mut() {
                    Some((_, r)) if v == 1 && *r + 1 == x => *r = x,
                    _ if v == 1 => expected.push((x, x)),
                    _ => {}
                }
            }
            let m = Mask {
                width: w,
                height: 1,
                data,
                threshold: Some(100),
                faint: false,
            };
            runs(&m, 0, &mut out);
            assert_eq!(out, expected);
        }
    }
}
