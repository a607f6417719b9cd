//! The row-level pieces of a traced line, shared by region growing ([`super::region`]) and the
//! junction heading rule ([`super::junction`]): a [`Span`] of tape in one row, the grown
//! [`Trace`], and [`runs`], the maximal tape runs of a mask row.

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
    /// Forget everything (a new pass).
    pub fn clear(&mut self) {
        self.spans.clear();
        self.forks.clear();
        self.restarts.clear();
    }
}

/// Maximal runs of tape in row `y`, inclusive column ranges.
pub fn runs(mask: &Mask, y: usize, out: &mut Vec<(usize, usize)>) {
    out.clear();
    let row = &mask.data[y * mask.width..(y + 1) * mask.width];
    let mut x = 0;
    while x < row.len() {
        if row[x] == 1 {
            let s = x;
            while x < row.len() && row[x] == 1 {
                x += 1;
            }
            out.push((s, x - 1));
        } else {
            x += 1;
        }
    }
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
        };
        let mut out = Vec::new();
        runs(&m, 0, &mut out);
        assert_eq!(out, vec![(0, 1), (4, 4), (6, 7)]);
        let s = Span::seen(3, (4, 6));
        assert_eq!((s.centre(), s.width(), s.fitted), (5.0, 3.0, false));
    }
}
