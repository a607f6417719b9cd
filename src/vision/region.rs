//! Region growing of the tape from the bottom of a binary image, with fork bridging.
//!
//! Row by row upwards, the tape run connected to the one below gives the left and right
//! boundary. When a boundary pixel is a fork pixel (p1/p2, [`super::fork`]), the run widens
//! abruptly or splits in two, the boundaries are extended by a straight-line fit of the rows below (a straight
//! tape projects to straight boundaries, so degree 1 is exact there) until a run that matches
//! the prediction with normal boundary pixels appears again (p3/p4); growth restarts from it.
//! A bridge that finds no such run, and runs over floor, was a curve, not a junction: it is
//! undone and that row is grown as plain connected tape.

use super::binarize::Mask;
use super::fork::{BoundaryKind, classify};
use super::junction::{Junctions, MIN_LINE_BELOW};
use super::polyfit::{Poly, fit};
pub use super::span::{Span, Trace};
use super::span::{join_fragments, runs};
use crate::config::VisionConfig;

fn boundary_normal(mask: &Mask, x: isize, y: usize, cfg: &VisionConfig) -> bool {
    if x < 0 || x >= mask.width as isize {
        return true; // the tape leaves the image here: no boundary pixel to test
    }
    classify(mask, x, y as isize, cfg.tau1, cfg.tau2, cfg.floor_value) == BoundaryKind::Normal
}

/// Weight of a run's width against its distance from the prediction (px per px) when the
/// tape splits: the continuation that runs most nearly along the view is the narrowest.
const WIDTH_WEIGHT: f64 = 2.0;

/// The most (px) the inner edge of a tape cut by the image's side moves from one row to the
/// next as the side uncovers it (a tape at 27 degrees to the image rows; steeper tape moves
/// it less).
const UNCOVER_STEP: f64 = 2.0;

/// The least half-width (px) of `vision.bridge_window`'s window.
const WIDE_BRIDGE_MIN: f64 = 10.0;

/// A bridge over a fork: the boundary fits carried across it.
struct Bridge {
    fork_row: usize,
    /// Index of the first bridged span in the trace.
    start: usize,
    left: Poly,
    right: Poly,
    /// Bridged rows whose predicted centre lies on floor.
    floor_rows: usize,
}

enum Mode {
    Tracking,
    Bridging(Bridge),
}

/// What one row's step decided.
enum Step {
    /// Go on to the next row up.
    Next,
    /// Switch mode; `redo` runs this row again in the new mode.
    Switch { mode: Mode, redo: bool },
    /// The line ends here.
    Stop,
    /// The bridge from this fork row failed: grow it plainly in the next pass.
    Failed(usize),
}

/// Grow the tape region of `mask` into `trace`; `scratch` is a reusable run buffer. With
/// `junctions`, the heading rule of [`super::junction`] picks the line where several runs
/// could be it; without, the paper's rule (nearest the centre, narrowest). `sides`: the
/// first and last column of the camera's image where the mask is a camera image (a frame
/// padded at the sides has its own), None for the top view.
pub fn grow(
    mask: &Mask,
    cfg: &VisionConfig,
    trace: &mut Trace,
    scratch: &mut Vec<(usize, usize)>,
    junctions: Option<&Junctions>,
    sides: Option<(usize, usize)>,
) {
    let mut suppressed: Vec<usize> = Vec::new();
    for _ in 0..4 {
        let pass = Pass {
            mask,
            cfg,
            suppressed: &suppressed,
            junctions,
            sides,
        };
        match pass.grow_once(trace, scratch) {
            None => return,
            Some(failed_row) => suppressed.push(failed_row),
        }
    }
}

/// One growing pass over the mask; `suppressed` rows are grown without bridging.
struct Pass<'a, 'j> {
    mask: &'a Mask,
    cfg: &'a VisionConfig,
    suppressed: &'a [usize],
    junctions: Option<&'a Junctions<'j>>,
    sides: Option<(usize, usize)>,
}

impl Pass<'_, '_> {
    /// One pass: start, then row by row upwards; returns the fork row of a failed bridge
    /// (to be grown plainly in the next pass).
    fn grow_once(&self, trace: &mut Trace, rs: &mut Vec<(usize, usize)>) -> Option<usize> {
        trace.clear();
        let mut y = self.start(trace, rs)?;
        let mut mode = Mode::Tracking;
        while y > 0 {
            y -= 1;
            runs(self.mask, y, rs);
            let step = match &mut mode {
                Mode::Tracking => self.track_row(y, rs, trace),
                Mode::Bridging(b) => self.bridge_row(y, rs, trace, b),
            };
            match step {
                Step::Next => {}
                Step::Switch { mode: m, redo } => {
                    mode = m;
                    if redo {
                        y += 1;
                    }
                }
                Step::Stop => break,
                Step::Failed(row) => return Some(row),
            }
        }
        // Reached the top while bridging: keep the bridge only if it ran over tape.
        if let Mode::Bridging(b) = mode {
            let bridged = trace.spans.len() - b.start;
            if b.floor_rows * 3 > bridged {
                return Some(b.fork_row);
            }
        }
        None
    }

    /// The start: the run nearest the image centre in the lowest row (of the bottom third)
    /// with tape, pushed as the first span; returns its row. With the heading rule, a tape
    /// the row broke into a piece and a sliver is one run ([`join_fragments`]): the rule
    /// scores each run's own heading, and a sliver started on traced the tape above it only
    /// through the piece, so that the presence check, rejecting it, erased the tape too. A run across the whole width is
    /// a crossing under the camera, not the line: its ends are the image borders, and a
    /// boundary fit through them points anywhere.
    fn start(&self, trace: &mut Trace, rs: &mut Vec<(usize, usize)>) -> Option<usize> {
        let (w, h) = (self.mask.width, self.mask.height);
        let centre = w as f64 / 2.0;
        let mut y = h;
        while y > h - h / 3 {
            y -= 1;
            runs(self.mask, y, rs);
            if self.junctions.is_some() {
                join_fragments(self.mask, y, rs);
            }
            let cands = rs.iter().filter(|r| !(r.0 == 0 && r.1 == w - 1));
            let run = match self.junctions {
                Some(j) => j.start(self.mask, y, &cands.copied().collect::<Vec<_>>()),
                None => cands.copied().min_by(|a, b| {
                    let ca = (a.0 + a.1) as f64 / 2.0 - centre;
                    let cb = (b.0 + b.1) as f64 / 2.0 - centre;
                    ca.abs().total_cmp(&cb.abs())
                }),
            };
            if let Some(run) = run {
                trace.spans.push(Span::seen(y, run));
                return Some(y);
            }
        }
        None
    }

    fn expected_column(&self, row: usize) -> Option<f64> {
        self.junctions.and_then(|j| j.column(row))
    }

    /// Tracking, one row: the run that continues the line, or a bridge where it forks.
    fn track_row(&self, y: usize, rs: &[(usize, usize)], trace: &mut Trace) -> Step {
        let prev = *trace.spans.last().unwrap();
        let n = trace.spans.len();
        let slope = if n >= 3 {
            (prev.centre() - trace.spans[n - 3].centre()) / 2.0
        } else {
            0.0
        };
        let pred = prev.centre() + slope;
        let overlaps = |(l, r): &&(usize, usize)| {
            (*l as f64) <= prev.right + 1.0 && (*r as f64) >= prev.left - 1.0
        };
        let cands: Vec<(usize, usize)> = rs.iter().filter(overlaps).copied().collect();
        let split = cands.len() > 1;
        let expected = self.expected_column(y);
        let mut chosen = None;
        if let Some(j) = self.junctions.filter(|_| split) {
            // A split this close to the start, or above a blob of two tapes merged from the
            // bottom row: the start was a junction that has passed under the camera. The line
            // restarts here, from the run that best starts a line.
            if (n < MIN_LINE_BELOW || j.merged_below(self.mask, y, &cands, &trace.spans))
                && !self.suppressed.contains(&y)
            {
                if let Some(run) = j.start(self.mask, y, &cands) {
                    trace.spans.clear();
                    trace.spans.push(Span::seen(y, run));
                    return Step::Next;
                }
            }
            if expected.is_none() {
                chosen = j.split(self.mask, y, &cands, &trace.spans, pred);
            }
        }
        let Some(run) = chosen.or_else(|| nearest_run(&cands, expected, pred)) else {
            return Step::Stop;
        };
        if let Some(bridge) = self.begin_bridge(y, run, split, trace) {
            return Step::Switch {
                mode: Mode::Bridging(bridge),
                redo: true,
            };
        }
        trace.spans.push(Span::seen(y, run));
        Step::Next
    }

    /// Where the run `(l, r)` of row `y` marks a fork (a fork pixel on a boundary, an abrupt
    /// widening, a split), the bridge across it: straight boundary fits of the rows below.
    fn begin_bridge(
        &self,
        y: usize,
        (l, r): (usize, usize),
        split: bool,
        trace: &mut Trace,
    ) -> Option<Bridge> {
        let (mask, cfg) = (self.mask, self.cfg);
        let n = trace.spans.len();
        let width = (r - l + 1) as f64;
        let left_fork = !boundary_normal(mask, l as isize - 1, y, cfg);
        let right_fork = !boundary_normal(mask, r as isize + 1, y, cfg);
        // Widening against the recent narrowest width (perspective only narrows the tape
        // upwards): a branch or crossing merging in, gradually or abruptly.
        let recent = trace
            .spans
            .iter()
            .rev()
            .take(5)
            .map(|s| s.width())
            .fold(f64::MAX, f64::min);
        // A tape cut by the image's side widens upwards as the side uncovers it: not a jump
        // while it stays on that side (a branch merging still shows as fork pixels).
        let jump = width > 1.3 * recent + 1.5 && !self.cut_by_side((l, r), trace);
        let tracked = trace.spans.iter().rev().take_while(|s| !s.fitted).count();
        if !(left_fork || right_fork || jump || split)
            || tracked < 1
            || self.suppressed.contains(&y)
        {
            return None;
        }
        // Fit on the rows before the widening began: drop trailing rows already wider than
        // the recent narrowest.
        let mut end = n;
        while end > n - tracked + 2 && trace.spans[end - 1].width() > recent + 0.5 {
            end -= 1;
        }
        // A straight line (degree 1) through at least 3 rows; with fewer (a crossing right
        // above the bottom row) the boundaries are held constant.
        let avail = end - (n - tracked);
        let (k, degree) = if avail >= 3 {
            (cfg.fit_rows.min(avail), 1)
        } else {
            (avail.max(1), 0)
        };
        let tail = &trace.spans[end - k..end];
        let xs: Vec<f64> = tail.iter().map(|s| s.row as f64).collect();
        let ls: Vec<f64> = tail.iter().map(|s| s.left).collect();
        let rr: Vec<f64> = tail.iter().map(|s| s.right).collect();
        let (lp, rp) = (fit(&xs, &ls, degree)?, fit(&xs, &rr, degree)?);
        if left_fork {
            trace.forks.push((l.saturating_sub(1), y));
        }
        if right_fork {
            trace.forks.push(((r + 1).min(mask.width - 1), y));
        }
        if (jump || split) && !left_fork && !right_fork {
            trace.forks.push(((l + r) / 2, y));
        }
        Some(Bridge {
            fork_row: y,
            start: trace.spans.len(),
            left: lp,
            right: rp,
            floor_rows: 0,
        })
    }

    /// Whether the run `(l, r)` and the three spans below it all touch the same side of the
    /// camera's image, and only that side (within a pixel: resizing blurs the side's column),
    /// their other edge moving on by at most [`UNCOVER_STEP`] a row: a straight tape
    /// uncovered by the side, not a crossing or a branch merging at once.
    fn cut_by_side(&self, (l, r): (usize, usize), trace: &Trace) -> bool {
        let Some((lo, hi)) = self.sides else {
            return false;
        };
        let (lo, hi) = ((lo + 1) as f64, hi as f64 - 1.0);
        let below = trace.spans.iter().rev().take(3).map(|s| (s.left, s.right));
        let rows = std::iter::once((l as f64, r as f64)).chain(below);
        let on_left = rows.clone().all(|(l, r)| l <= lo && r < hi);
        if !on_left && !rows.clone().all(|(l, r)| r >= hi && l > lo) {
            return false;
        }
        let inner = |(l, r): (f64, f64)| if on_left { r } else { l };
        let next = rows.clone().skip(1).map(inner);
        rows.map(inner)
            .zip(next)
            .all(|(a, b)| (a - b).abs() <= UNCOVER_STEP)
    }

    /// Bridging, one row: a run matching the prediction with normal boundaries ends the
    /// bridge; otherwise the predicted span is pushed as fitted.
    fn bridge_row(
        &self,
        y: usize,
        rs: &[(usize, usize)],
        trace: &mut Trace,
        b: &mut Bridge,
    ) -> Step {
        let (mask, cfg, w) = (self.mask, self.cfg, self.mask.width);
        let (lp, rp) = (b.left.eval(y as f64), b.right.eval(y as f64));
        let bridged = trace.spans.len() - b.start;
        let out_of_image = rp < 0.0 || lp > (w - 1) as f64;
        if bridged > cfg.max_bridge_rows || out_of_image {
            return Step::Failed(b.fork_row);
        }
        let wp = (rp - lp + 1.0).max(1.0);
        let tol = (0.4 * wp).max(1.5);
        // Where the line's column is known (the top view), the run there with normal
        // boundaries ends the bridge, whatever the fit predicted.
        let expected = self.expected_column(y);
        let matches = |(l, r): &&(usize, usize)| {
            let near = match expected {
                Some(c) => {
                    ((*l + *r) as f64 / 2.0 - c).abs() <= (0.5 * (*r - *l + 1) as f64).max(2.0)
                }
                None => (*l as f64 - lp).abs() <= tol && (*r as f64 - rp).abs() <= tol,
            };
            near && boundary_normal(mask, *l as isize - 1, y, cfg)
                && boundary_normal(mask, *r as isize + 1, y, cfg)
        };
        // Several runs could end the bridge: the heading rule picks (not in the top view,
        // where the expected column already decides). On a bend the straight fit drifts
        // outward, toward a branch leaving the bend outward, so the rule also weighs the
        // runs with normal boundaries within a wider window: the line bending on is one.
        let window = cfg.bridge_window;
        let wide = |run: &&(usize, usize)| {
            if window <= 0.0 {
                return matches(run);
            }
            let (l, r) = **run;
            ((l + r) as f64 / 2.0 - (lp + rp) / 2.0).abs() <= (window * wp).max(WIDE_BRIDGE_MIN)
                && boundary_normal(mask, l as isize - 1, y, cfg)
                && boundary_normal(mask, r as isize + 1, y, cfg)
        };
        let hit = match self.junctions {
            Some(j) if expected.is_none() && rs.iter().filter(wide).count() > 1 => {
                let cands: Vec<(usize, usize)> = rs.iter().filter(wide).copied().collect();
                j.restart(mask, y, &cands, &trace.spans[..b.start])
            }
            _ => rs.iter().find(matches).copied(),
        };
        if let Some(run) = hit
            && bridged >= 1
        {
            trace.restarts.push((run.0, y));
            trace.spans.push(Span::seen(y, run));
            return Step::Switch {
                mode: Mode::Tracking,
                redo: false,
            };
        }
        let cx = ((lp + rp) / 2.0).round();
        if cx >= 0.0 && cx < w as f64 && mask.at(cx as usize, y) == 0 {
            b.floor_rows += 1;
        }
        trace.spans.push(Span {
            row: y,
            left: lp,
            right: rp,
            fitted: true,
        });
        Step::Next
    }
}

/// The paper's continuation rule: of the runs overlapping the line below, the one nearest
/// the prediction and, of those, the narrowest (the tape that runs most nearly along the
/// view, not a branch or crossing leaving sideways). Where the line's column is known (the
/// top view), the run nearest it.
fn nearest_run(
    cands: &[(usize, usize)],
    expected: Option<f64>,
    pred: f64,
) -> Option<(usize, usize)> {
    let score = |r: &(usize, usize)| match expected {
        Some(c) => ((r.0 + r.1) as f64 / 2.0 - c).abs(),
        None => ((r.0 + r.1) as f64 / 2.0 - pred).abs() + WIDTH_WEIGHT * (r.1 - r.0 + 1) as f64,
    };
    cands
        .iter()
        .copied()
        .min_by(|a, b| score(a).total_cmp(&score(b)))
}

#[cfg(test)]
#[path = "region_tests.rs"]
mod tests;
