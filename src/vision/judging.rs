//! Step 2b of the pipeline: the regions of a frame judged one by one until one is tape
//! ([`presence`]), and, where asked, the log of every region judged
//! ([`Pipeline::keep_judged`], for `vision-eval --realism --regions`).

use super::verdict::Judged;
use super::{Pipeline, presence};

/// On a frame smoothed against its noise, specks too short to be tape use up no region of
/// `presence.max_regions`; at most this many times as many regions are judged in all (a
/// bound on a frame's time). 2: six of the 40 missed dark_textured_floor frames through
/// other cameras had been eight specks (docs/vision.md, "Specks before the tape").
const JUDGED_PER_REGION: usize = 2;

impl Pipeline {
    /// Keep every region each frame judges, from the next frame on ([`Self::judged`]), or
    /// stop keeping them.
    pub fn keep_judged(&mut self, keep: bool) {
        self.judged = keep.then(Vec::new);
    }

    /// The regions the last frame judged, in order (empty unless [`Self::keep_judged`]).
    pub fn judged(&self) -> &[Judged] {
        self.judged.as_deref().unwrap_or(&[])
    }

    /// Step 2b: is the traced region tape ([`presence`])? A region that is not is taken
    /// out of the mask and the line grown again from what is left (a vignette's corner, a
    /// crossing band nearer the centre than the line, a texture blob beside it), up to
    /// `presence.max_regions` regions; after that the line is lost. From the
    /// `presence.strict_after`-th region on (not counting a smoothed frame's specks, too
    /// short to be tape, which use up no region either: [`JUDGED_PER_REGION`]), a region
    /// must clear the stricter thresholds ([`presence::Verdict::clears`]) unless it is a
    /// long crisp one ([`presence::Verdict::long`]): each further region judged is one more
    /// chance for a bare floor's blob to pass, and a blob is short or soft. The first region rejected as too wide, too faint or
    /// soft-edged is split by its own grey levels instead, where they split clearly
    /// ([`presence::split_dark`]: tape inside a shadow); the regions judged after a split
    /// look for their floor close beside them. Returns the verdict on the region finally
    /// traced.
    pub(super) fn check_presence(&mut self) -> Option<presence::Verdict> {
        if let Some(log) = &mut self.judged {
            log.clear();
        }
        // Taken out of the config while the regions are judged, not cloned (it holds a Vec:
        // an allocation each frame otherwise), and put back.
        let cfg = std::mem::take(&mut self.cfg.presence);
        let verdict = self.judge_regions(&cfg);
        self.cfg.presence = cfg;
        verdict
    }

    /// The loop of [`Self::check_presence`], with its config `cfg`.
    fn judge_regions(&mut self, cfg: &crate::config::PresenceConfig) -> Option<presence::Verdict> {
        if !cfg.enabled || self.trace.spans.is_empty() {
            return None;
        }
        let mut verdict = None;
        // Whether a region was found splittable (one split a frame), and whether it split.
        let (mut split_tried, mut split) = (false, false);
        // Regions judged so far, less those of a frame smoothed against its noise rejected
        // as too short: the noise's grain, a few rows tall, is no chance for a bare floor's
        // blob to pass, and uses up neither `strict_after` nor `max_regions`.
        let mut candidates = 0;
        let most = cfg.max_regions.max(1);
        for judged in 0..most * JUDGED_PER_REGION {
            if self.trace.spans.is_empty() {
                break;
            }
            let g = presence::Grey {
                data: &self.raw_grey,
                width: self.mask.width,
                height: self.mask.height,
                content: self.content,
                noise: self.noise,
                split,
            };
            let mut v = presence::judge(&g, &self.mask, &self.trace, &self.calib, cfg);
            if candidates >= cfg.strict_after
                && v.is_tape()
                && !v.clears(&cfg.strict)
                && !v.long(self.mask.height, cfg)
            {
                v.rejected = Some(presence::Rejection::NotClearly);
            }
            if let Some(log) = &mut self.judged {
                log.push(Judged::of(v, candidates, &self.trace, self.mask.width));
            }
            let speck = self.noise.smoothed && v.rejected == Some(presence::Rejection::TooShort);
            candidates += (!speck) as usize;
            verdict = Some(v);
            if v.is_tape() {
                return verdict;
            }
            let splittable = matches!(
                v.rejected,
                Some(
                    presence::Rejection::Width
                        | presence::Rejection::LowContrast
                        | presence::Rejection::SoftEdges
                        | presence::Rejection::NotClearly
                )
            );
            // What is taken out of the mask is floor for the top view too.
            let floor = &mut self.grey;
            if splittable
                && !split_tried
                && presence::split_dark(&g, &mut self.mask, &self.trace, floor)
            {
                split = true;
            } else {
                presence::erase(&mut self.mask, &self.trace, floor);
            }
            split_tried |= splittable;
            self.trace.clear();
            self.trace_floor.clear();
            if candidates >= most || judged + 1 >= most * JUDGED_PER_REGION {
                break;
            }
            self.trace_image();
        }
        self.trace.clear();
        self.trace_floor.clear();
        verdict
    }
}
