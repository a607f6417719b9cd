//! Which tape is the line at a junction: the heading rule of `vision.heading_weight`.
//!
//! The paper's region growing starts from the run nearest the image centre and, where the
//! tape splits, keeps the narrowest run nearest the prediction (the tape most nearly along the
//! view). Both pick the wrong tape in two places the suite has: a fork or crossing that has
//! passed under the camera (both lines start at the bottom row, and the branch can be nearer
//! the centre), and a fork leaving a bend (the branch runs straighter than the bending line).
//! The heading rule adds what the camera calibration gives: each candidate's heading on the
//! floor, followed over its first 8 rows, against the heading the line is expected to have
//! there. A candidate's score is its distance (px) plus `weight` x its heading error
//! (degrees).
//!
//! - Start (several runs in the lowest row), and a split within [`MIN_LINE_BELOW`] rows of
//!   it or above a blob of two tapes merged from the bottom row
//!   ([`Junctions::merged_below`]): expected is the previous frames' line there (its heading,
//!   and `track_weight` per cm of distance from it, [`super::previous`]), or without one the
//!   arc of the recent frames' c_l from the robot; distance from the image centre.
//! - A split further up, and a bridge that several runs could end: expected is the line
//!   below (its floor heading over its last 8 spans, [`super::below`]; with the memory on,
//!   without the rows where the branch already merges into it and without that branch's
//!   pull), bent on by the recent frames' c_l (their median, so one frame that read a branch
//!   does not turn the next toward it). With the memory on, a bridge over fewer than 8 rows
//!   of line below ends by the start rule instead, and so does a split or bridge whose line
//!   below the remembered line crosses steeply ([`Junctions::contradicts_memory`]); a run
//!   leaving the view at the image's side is judged by the edge it leaves through
//!   ([`Junctions::leaving_side_error`]). Each frame decides these alone:
//!   with the previous frames' line counted here too, a wrong sighting of a fork in a tight
//!   bend (the line leaving the view at the side, the branch still in it) was held until the
//!   robot took the branch (docs/vision.md).
//! - The top view follows the line the camera image traced: its distances are measured from
//!   where that line crosses the row ([`Junctions::column`]).

use super::below::{
    Below, HEADING_ROWS, angle_deg, floor_heading, floor_width, line_below, signed_deg,
    trace_heading,
};
use super::binarize::Mask;
use super::span::{Span, runs};

pub use super::below::FloorMap;

/// Distance (m) of a floor point (robot frame, m) from the previous frame's line and that
/// line's heading there (rad), if known.
pub type TrackMap<'a> = &'a dyn Fn((f64, f64)) -> Option<(f64, f64)>;

/// Maps an image row to the column (px) where the line is expected to cross it, if known.
pub type ColumnMap<'a> = &'a dyn Fn(usize) -> Option<f64>;

/// A split with fewer tracked rows below it than this is a junction merged in the bottom
/// rows: the line restarts there by the start rule (the rows below mix both tapes).
pub const MIN_LINE_BELOW: usize = 5;

/// A line below a split whose bottom span is wider on the floor than this many times the
/// widest candidate is two tapes merged ([`Junctions::merged_below`]): pixel quantisation
/// alone makes one tape read up to about 1.5 times its width between rows.
pub const MERGED_WIDTH: f64 = 1.6;

/// [`MERGED_WIDTH`] with the line memory on (`vision.track_weight` > 0): the previous
/// frame's line then decides such restarts, and 1.3 did better on the training paths (an X
/// crossing merged into the bottom rows is caught; docs/vision.md).
pub const MERGED_WIDTH_WITH_MEMORY: f64 = 1.3;

/// With the line memory, a start candidate whose heading is further than this from the
/// expected arc (degrees) is judged by the arc alone (docs/vision.md: without it the memory
/// took steep crossing bands).
const START_MEMORY_GATE: f64 = 45.0;

/// With the line memory, a line below a split whose heading is further than this (degrees)
/// from the remembered line's where it ends is a junction merged into the rows below, not
/// the line ([`Junctions::contradicts_memory`]).
const MEMORY_DISAGREEMENT: f64 = 30.0;

/// The remembered line must pass this close (m) to the line below's end to judge it.
const MEMORY_NEAR: f64 = 0.05;

/// Expected curvature is capped at this, 1/m (a hairpin of R = 0.33 m).
const MAX_CURVATURE: f64 = 3.0;

/// What the heading rule knows beyond the mask.
#[derive(Clone, Copy)]
pub struct Junctions<'a> {
    /// The mask's pixels on the floor.
    pub floor: FloorMap<'a>,
    /// The curvature the line is expected to have, 1/m (the median c_l of the last frames).
    pub curvature: f64,
    /// Where the line crosses each row, if known (the top view: the camera image's line).
    pub column: Option<ColumnMap<'a>>,
    /// Px of distance per degree of heading error (`vision.heading_weight`).
    pub weight: f64,
    /// Distance (m) of a floor point from the previous frame's line carried on by odometry,
    /// and its heading there ([`super::previous`]), if one is remembered.
    pub previous: Option<TrackMap<'a>>,
    /// Degrees of heading error a candidate's cost gains per cm its mid point lies from the
    /// previous frame's line (`vision.track_weight`; 0: no memory of the line).
    pub track_weight: f64,
    /// The robot's own turn, 1/m (yaw rate over forward speed, from the odometry).
    pub turning: f64,
    /// First and last column (px) of the camera's image in the mask where it does not fill
    /// the width (a 4:3 frame padded at the sides); None: the whole width.
    pub sides: Option<(usize, usize)>,
}

fn centre(run: (usize, usize)) -> f64 {
    (run.0 + run.1) as f64 / 2.0
}

fn min_by_score(
    cands: &[(usize, usize)],
    score: impl Fn((usize, usize)) -> f64,
) -> Option<(usize, usize)> {
    cands
        .iter()
        .map(|&r| (r, score(r)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(r, _)| r)
}

impl Junctions<'_> {
    /// The column the line is expected at in row `y`, if known.
    pub fn column(&self, y: usize) -> Option<f64> {
        self.column.and_then(|f| f(y))
    }

    /// Start score of `run` in row `y` (less is better): its distance from the expected column
    /// (the image centre if unknown), plus, where the row holds `several` candidates, `weight`
    /// x its heading error from the expected arc, or with the line memory (and within
    /// [`START_MEMORY_GATE`] of the arc) from the previous frame's line, plus its distance
    /// from that line.
    pub fn start_score(&self, mask: &Mask, y: usize, run: (usize, usize), several: bool) -> f64 {
        let target = self.column(y).unwrap_or(mask.width as f64 / 2.0);
        let d = (centre(run) - target).abs();
        if !several {
            return d;
        }
        let err = run_heading(mask, y, run, self.floor).map(|(heading, mid)| {
            // An arc of curvature k from the robot: its chord around x ahead points at k x
            // rad (small angles); with the previous frame's line, that line's heading there.
            let k = self.curvature.clamp(-MAX_CURVATURE, MAX_CURVATURE);
            let arc = angle_deg(heading - k * mid.0);
            // The memory chooses only among candidates near the expected heading: a band
            // crossing the line steeply is never the line by memory.
            match self.previous_at(mid).filter(|_| arc <= START_MEMORY_GATE) {
                Some((d, h)) => angle_deg(heading - h) + self.track_weight * 100.0 * d,
                None => arc,
            }
        });
        d + self.weight * err.unwrap_or(0.0)
    }

    /// The start candidate of `cands` in row `y` with the least [`Self::start_score`].
    pub fn start(&self, mask: &Mask, y: usize, cands: &[(usize, usize)]) -> Option<(usize, usize)> {
        let several = cands.len() > 1;
        min_by_score(cands, |r| self.start_score(mask, y, r, several))
    }

    /// Whether the line `below` a split into `cands` in row `y` is a junction merged in from
    /// the bottom row (a fork or crossing that has passed under the camera, both tapes one
    /// blob all the way down): its bottom span is more than [`MERGED_WIDTH`] times as wide on
    /// the floor as the widest candidate, each width taken across its own heading (a tape
    /// seen at a slant, in a hairpin, is wide along the row, not across itself). The blob's
    /// centre then runs between the tapes, and its heading is no line's.
    pub fn merged_below(
        &self,
        mask: &Mask,
        y: usize,
        cands: &[(usize, usize)],
        below: &[Span],
    ) -> bool {
        if self
            .line_below(below, mask.width)
            .is_some_and(|l| self.contradicts_memory(&l))
        {
            return true;
        }
        // The blob's heading over its first rows (the rows the bottom span belongs to).
        let Some(Below { heading, .. }) =
            trace_heading(&below[..below.len().min(HEADING_ROWS)], self.floor)
        else {
            return false;
        };
        let bottom = &below[0];
        let widest = cands
            .iter()
            .filter_map(|&(l, r)| {
                let (h, _) = run_heading(mask, y, (l, r), self.floor)?;
                floor_width(self.floor, y, l as f64, r as f64, h)
            })
            .fold(0.0, f64::max);
        match floor_width(self.floor, bottom.row, bottom.left, bottom.right, heading) {
            Some(w) => widest > 0.0 && w > self.merged_width() * widest,
            None => false,
        }
    }

    /// Where the tape splits into `cands` in row `y` above the line `below` (predicted at
    /// column `pred`): the run whose heading best continues it. `None` if a heading cannot be
    /// measured (the caller falls back to the paper's rule).
    pub fn split(
        &self,
        mask: &Mask,
        y: usize,
        cands: &[(usize, usize)],
        below: &[Span],
        pred: f64,
    ) -> Option<(usize, usize)> {
        let line = self.line_below(below, mask.width)?;
        let mut errs = Vec::with_capacity(cands.len());
        for &r in cands {
            errs.push((r, self.continuation_error(mask, y, r, line)?));
        }
        errs.into_iter()
            .map(|(r, e)| (r, (centre(r) - pred).abs() + self.weight * e))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(r, _)| r)
    }

    /// Which of `cands` (runs matching the bridge) in row `y` ends a bridge over a fork above
    /// the line `below`: the best continuation of it, or, with too little line below for a
    /// heading (a junction at the bottom of the image), the best start.
    pub fn restart(
        &self,
        mask: &Mask,
        y: usize,
        cands: &[(usize, usize)],
        below: &[Span],
    ) -> Option<(usize, usize)> {
        let line = (below.len() >= self.min_line_below_bridge())
            .then(|| self.line_below(below, mask.width))
            .flatten()
            .filter(|l| !self.contradicts_memory(l));
        match line {
            Some(line) => min_by_score(cands, |r| {
                self.continuation_error(mask, y, r, line).unwrap_or(180.0)
            }),
            None => self.start(mask, y, cands),
        }
    }

    /// How far (degrees) the heading of the tape starting with `run` in row `y` is from where
    /// the line below (its heading and end point) runs on with the expected curvature. With
    /// the line memory on, a run that leaves the view at the image's side is judged by
    /// [`Self::leaving_side_error`].
    fn continuation_error(
        &self,
        mask: &Mask,
        y: usize,
        run: (usize, usize),
        below: Below,
    ) -> Option<f64> {
        let Some((heading, mid)) = run_heading(mask, y, run, self.floor) else {
            return self
                .memory_on()
                .then(|| self.leaving_side_error(mask, y, run, below))
                .flatten();
        };
        Some(angle_deg(heading - self.expected_heading(below, mid)))
    }

    /// The heading (rad) the line below runs on with at floor point `p` (m): its own, bent
    /// by the expected curvature over the distance from its end.
    fn expected_heading(&self, below: Below, p: (f64, f64)) -> f64 {
        let dist = (p.0 - below.end.0).hypot(p.1 - below.end.1);
        let k = self.curvature.clamp(-MAX_CURVATURE, MAX_CURVATURE);
        below.heading + k * dist
    }

    /// The continuation error (degrees) of a `run` in row `y` at the image's side ([`Self::sides`]) that
    /// cannot be followed up for 2 rows: the tape leaves the view there, so it heads at least
    /// as far toward that side as the image's edge itself runs on the floor (from row `y` up
    /// [`HEADING_ROWS`] rows). Its error is how far the expected heading falls short of the
    /// edge's, 0 where the line is expected to leave that way. A line bending out of the
    /// view at the side, past a fork whose branch stays in it, had no heading before, and
    /// lost every such split to the branch (docs/vision.md). `None` for a run at neither side
    /// or both.
    fn leaving_side_error(
        &self,
        mask: &Mask,
        y: usize,
        run: (usize, usize),
        below: Below,
    ) -> Option<f64> {
        let (lo, hi) = self.sides.unwrap_or((0, mask.width - 1));
        let (left, right) = (run.0 <= lo, run.1 >= hi);
        let top = y.saturating_sub(HEADING_ROWS);
        if left == right || top == y {
            return None;
        }
        let u = if left {
            lo as f64 - 0.5
        } else {
            hi as f64 + 0.5
        };
        let (edge, _, _) = floor_heading(self.floor, (u, y), (u, top))?;
        let mid = (self.floor)(centre(run) + 0.5, y as f64 + 0.5)?;
        let expected = self.expected_heading(below, mid);
        // > 0 left of straight ahead: the left edge's tape heads left of the edge.
        let short = if left {
            edge - expected
        } else {
            expected - edge
        };
        Some(signed_deg(short).max(0.0))
    }

    /// Whether the line memory is on (`vision.track_weight` > 0): it brings the near-camera
    /// rules with it (the start rule's memory, [`super::below::line_below`]'s unmerged and
    /// unpulled headings, [`MERGED_WIDTH_WITH_MEMORY`], [`Self::min_line_below_bridge`]),
    /// measured together (docs/vision.md); off, the rules are as before it.
    fn memory_on(&self) -> bool {
        self.track_weight > 0.0
    }

    /// The line below a split for the continuation rule ([`line_below`]).
    fn line_below(&self, below: &[Span], width: usize) -> Option<Below> {
        line_below(below, self.floor, self.memory_on(), self.turning, width)
    }

    /// Rows of line below a bridge that its end is measured against; with fewer, it ends by
    /// the start rule. With the line memory on, [`HEADING_ROWS`]: below that, the rows are
    /// mostly the junction the bridge crosses (an X crossing merged into them read 39 degrees
    /// where the line ran at 5, and the bridge ended on the crossing band), and the start
    /// rule weighs the previous frames' line instead (docs/vision.md).
    fn min_line_below_bridge(&self) -> usize {
        if self.memory_on() {
            HEADING_ROWS
        } else {
            MIN_LINE_BELOW
        }
    }

    fn merged_width(&self) -> f64 {
        if self.memory_on() {
            MERGED_WIDTH_WITH_MEMORY
        } else {
            MERGED_WIDTH
        }
    }

    /// Whether the line memory says the line `below` a split is not the line: the
    /// remembered line passes within [`MEMORY_NEAR`] of its end, heading more than
    /// [`MEMORY_DISAGREEMENT`] degrees from it. An X crossing whose vertex has reached the
    /// bottom rows makes those rows one blob that reads the crossing band's heading (51
    /// degrees where the line ran at 0 on eight_crossings), and the continuation rule
    /// measured against it took the band (docs/vision.md).
    fn contradicts_memory(&self, below: &Below) -> bool {
        self.previous_at(below.end).is_some_and(|(d, h)| {
            d < MEMORY_NEAR && angle_deg(below.heading - h) > MEMORY_DISAGREEMENT
        })
    }

    /// The previous frame's line near `p` (distance m, heading rad), with the memory on.
    fn previous_at(&self, p: (f64, f64)) -> Option<(f64, f64)> {
        self.previous
            .filter(|_| self.memory_on())
            .and_then(|f| f(p))
    }
}

/// Heading on the floor (rad, > 0 left of straight ahead) and mid point (m) of the tape that
/// starts with `run` in row `y`: from its centre there to its centre up to 8 rows above,
/// following the overlapping run nearest the last centre. `None` if it cannot be followed
/// for 2 rows or mapped.
fn run_heading(
    mask: &Mask,
    y: usize,
    run: (usize, usize),
    floor: FloorMap,
) -> Option<(f64, (f64, f64))> {
    let mut row_runs = Vec::new();
    let mut cur = run;
    let mut rows = 0;
    while rows < HEADING_ROWS && y > rows {
        runs(mask, y - rows - 1, &mut row_runs);
        let c = centre(cur);
        let Some(&next) = row_runs
            .iter()
            .filter(|(l, r)| *l <= cur.1 + 1 && *r + 1 >= cur.0)
            .min_by(|a, b| (centre(**a) - c).abs().total_cmp(&(centre(**b) - c).abs()))
        else {
            break;
        };
        cur = next;
        rows += 1;
    }
    if rows < 2 {
        return None;
    }
    floor_heading(floor, (centre(run), y), (centre(cur), y - rows))
        .map(|(heading, (x0, y0), (x1, y1))| (heading, ((x0 + x1) / 2.0, (y0 + y1) / 2.0)))
}

#[cfg(test)]
#[path = "junction_tests.rs"]
mod tests;
