//! `vision-eval --realism --regions FILE`: every region the presence check judged on every
//! frame ([`crate::vision::Pipeline::keep_judged`]), with its measures, its verdict and, on
//! a tape frame, whether it lies on the line; one CSV row each. What a threshold of
//! `[vision.presence]` would let through on the bare floors, and what it would win on the
//! tape frames, can then be counted without running the pipeline again.

use crate::camera::realism::Condition;
use crate::vision::verdict::Judged;

/// A region on a tape frame lies on the line where the median distance of its seen rows'
/// centres from the line's true position on the same rows is under this (x units, the
/// image's half width is 1).
pub const ON_LINE: f64 = 0.12;

/// One region judged.
#[derive(Debug, Clone)]
pub struct RegionRow {
    pub condition: String,
    /// The sample's index within its condition.
    pub sample: usize,
    /// A tape frame (false: a bare floor).
    pub tape: bool,
    /// The single conditions the frame was given, joined by `+`.
    pub applied: String,
    /// Its place among the frame's regions judged (0: first).
    pub index: usize,
    /// Whether the frame was smoothed against its noise, and cut as faint.
    pub smoothed: bool,
    pub faint: bool,
    pub judged: Judged,
    /// On a tape frame, whether it lies on the line ([`ON_LINE`]); None on a bare floor.
    pub on_line: Option<bool>,
}

/// The regions the last frame of `pipe` judged, as rows; `truth(row)` gives the line's
/// true x at an image row on a tape frame (None where it is not in view), and is None
/// itself on a bare floor.
pub(super) fn rows_of(
    pipe: &crate::vision::Pipeline,
    frame: (&str, usize, &[Condition]),
    truth: Option<&dyn Fn(usize) -> Option<f64>>,
) -> Vec<RegionRow> {
    if pipe.judged().is_empty() {
        return Vec::new();
    }
    let (condition, sample, applied) = frame;
    let names = applied
        .iter()
        .map(|c| c.name())
        .collect::<Vec<_>>()
        .join("+");
    let mut cache: Vec<Option<Option<f64>>> = vec![None; pipe.mask().height];
    let mut truth_at = |row: usize| -> Option<f64> {
        let t = truth?;
        *cache.get_mut(row)?.get_or_insert_with(|| t(row))
    };
    pipe.judged()
        .iter()
        .enumerate()
        .map(|(index, j)| {
            let on_line = truth.is_some().then(|| {
                let mut d: Vec<f64> = j
                    .centres
                    .iter()
                    .filter_map(|&(row, x)| truth_at(row).map(|t| (x - t).abs()))
                    .collect();
                !d.is_empty() && super::vision::median(&mut d) < ON_LINE
            });
            RegionRow {
                condition: condition.to_string(),
                sample,
                tape: truth.is_some(),
                applied: names.clone(),
                index,
                smoothed: pipe.noise().smoothed,
                faint: pipe.mask().faint,
                judged: j.clone(),
                on_line,
            }
        })
        .collect()
}

/// The CSV header of [`RegionRow::csv`].
pub const CSV_HEADER: &str = "condition,sample,frame,applied,region,before,smoothed,faint,\
rows,seen_rows,contrast,sharpness,smooth_edges,border,width_m,near_m,far_m,snr,clutter,\
evidence,verdict,on_line\n";

impl RegionRow {
    /// One CSV line (with its newline): the verdict is `tape` or the rejection's name
    /// (`LowContrast`, ...);
    /// `on_line` is 1 or 0 on a tape frame, empty on a bare floor.
    pub fn csv(&self) -> String {
        let v = &self.judged.verdict;
        // The rejection's name as `vision --json` and `vision-eval --images` print it.
        let verdict = v.rejected.map_or("tape".to_string(), |r| format!("{r:?}"));
        let on_line = self
            .on_line
            .map_or(String::new(), |b| (b as u8).to_string());
        format!(
            "{},{},{},{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{},{:.4},{:.4},{:.4},{:.3},{:.4},{:.3},{},{}\n",
            self.condition,
            self.sample,
            if self.tape { "tape" } else { "bare" },
            self.applied,
            self.index,
            self.judged.before,
            self.smoothed as u8,
            self.faint as u8,
            v.rows,
            v.seen_rows,
            v.contrast,
            v.sharpness,
            v.smooth,
            v.border as u8,
            v.width.median,
            v.width.near,
            v.width.far,
            v.snr,
            v.clutter,
            v.evidence(),
            verdict,
            on_line
        )
    }
}
