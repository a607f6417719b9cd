//! The verdict on a traced region: its measures ([`Verdict`], measured by
//! [`super::presence::judge`]) and, in one place, the thresholds of `[vision.presence]` they
//! must clear: rows, contrast (over the noise; lower for a long crisp region, traded
//! against sharpness along a side), sharpness, width (wider for crisp edges, and for a
//! region as dark as tape), smooth edges, and the stricter bounds of a cluttered frame; and
//! [`Judged`], one region as a frame's log keeps it.

pub use super::tape_width::FloorWidth;
use super::tape_width::width_plausible;
use crate::config::{PresenceConfig, StrictPresence};

/// Why a region was not taken for tape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    TooShort,
    LowContrast,
    SoftEdges,
    Width,
    RaggedEdges,
    /// Tape-like, but short of the stricter thresholds (`presence.strict`) where they
    /// apply: judged after `presence.strict_after` other regions of the frame, or in a
    /// frame cluttered with dark blobs (`presence.max_clutter`: strict edges;
    /// `presence.crowded_clutter`: contrast).
    NotClearly,
}

/// The measures of one traced region and the verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Rows of the region (seen and bridged).
    pub rows: usize,
    /// Rows of the region seen in the mask (not bridged).
    pub seen_rows: usize,
    /// Median over the seen rows of 1 - tape / floor beside it, on its weaker side.
    pub contrast: f64,
    /// Median sharpness of the inner edges (1: a step, low: a ramp).
    pub sharpness: f64,
    /// The lesser of: the fraction of edge points within the tolerance of their local line,
    /// and the fraction of consecutive rows whose runs continue each other (1 with too few).
    pub smooth: f64,
    /// Most of its rows touch the frame's left or right edge.
    pub border: bool,
    /// Its widths across the floor heading, m: the median, near and far (NaN without a
    /// calibration ray).
    pub width: FloorWidth,
    /// Median over the seen rows of (floor beside - tape), grey levels, on the weaker side,
    /// over the frame's sensor noise ([`super::presence::Grey::noise`]).
    pub snr: f64,
    /// Share of the camera's image dark in the mask outside the region (`presence::clutter`).
    pub clutter: f64,
    /// None: tape.
    pub rejected: Option<Rejection>,
}

impl Verdict {
    pub fn is_tape(&self) -> bool {
        self.rejected.is_none()
    }

    /// Whether its edges clear the stricter thresholds `t` (sharpness and smooth edges; its
    /// contrast need only clear the plain one: tape on a dark floor is 0.5-0.8 of it).
    pub fn crisp(&self, t: &StrictPresence) -> bool {
        self.sharpness >= t.min_sharpness && self.smooth >= t.min_smooth_edges
    }

    /// Whether it is a long crisp region: seen (not bridged) over at least
    /// `presence.long_rows` of an image `height` rows tall, away from the frame's sides,
    /// with edges that clear the strict sharpness and smooth edges ([`Self::crisp`]). Such
    /// a region needs less contrast (`presence.min_contrast_long`) and is not held to the
    /// stricter thresholds for the regions judged before it (`presence.strict_after`): a
    /// bare floor's blob is short or soft.
    pub fn long(&self, height: usize, cfg: &PresenceConfig) -> bool {
        !self.border && self.seen_rows >= rows_of(cfg.long_rows, height) && self.crisp(&cfg.strict)
    }

    /// The most it may measure across away from the frame's sides, m: the width band's upper
    /// bound; `max_width_clear` where its edges are crisp ([`Self::crisp`]); and
    /// `max_width_dark` where it is as dark as tape on a light floor (`min_contrast_dark`),
    /// crisp or blurred.
    pub fn max_width_away(&self, cfg: &PresenceConfig) -> f64 {
        let band = cfg.width[1];
        if self.contrast >= cfg.min_contrast_dark {
            band.max(cfg.max_width_clear).max(cfg.max_width_dark)
        } else if self.crisp(&cfg.strict) {
            band.max(cfg.max_width_clear)
        } else {
            band
        }
    }

    /// Its contrast over the noise times the square root of its rows seen: the evidence
    /// of a faint region grows with its length (`presence.min_evidence_smoothed`).
    pub fn evidence(&self) -> f64 {
        self.snr * (self.seen_rows as f64).sqrt()
    }

    /// The first threshold of `cfg` that its measures fall short of, in an image `height`
    /// rows tall (`smoothed` against noise, or cut from a `faint` frame:
    /// [`super::binarize::Mask`]), in the order the module docs of [`super::presence`] give
    /// them; None: tape.
    pub fn rejection(
        &self,
        height: usize,
        smoothed: bool,
        faint: bool,
        cfg: &PresenceConfig,
    ) -> Option<Rejection> {
        let rows_of = |f: f64| rows_of(f, height);
        let (min_contrast, min_sharpness) = if self.border {
            border_thresholds(self, cfg)
        } else if self.long(height, cfg) {
            (
                cfg.min_contrast.min(cfg.min_contrast_long),
                cfg.min_sharpness,
            )
        } else {
            (cfg.min_contrast, cfg.min_sharpness)
        };
        let min_snr = if self.rows < rows_of(cfg.short_rows) {
            cfg.min_snr.max(cfg.min_snr_short)
        } else {
            cfg.min_snr
        };
        let min_rows = if smoothed {
            cfg.min_rows.max(cfg.short_rows)
        } else {
            cfg.min_rows
        };
        let min_width_at_border = if smoothed {
            cfg.min_width_at_border_smoothed
        } else {
            0.0
        };
        if self.rows < rows_of(min_rows).max(2)
            || (faint && self.seen_rows < rows_of(cfg.min_rows_faint))
        {
            Some(Rejection::TooShort)
        } else if !(self.contrast >= min_contrast)
            || self.snr < min_snr
            || (smoothed && self.evidence() < cfg.min_evidence_smoothed)
        {
            Some(Rejection::LowContrast)
        } else if self.sharpness < min_sharpness {
            Some(Rejection::SoftEdges)
        } else if !width_plausible(
            &self.width,
            self.border,
            self.sharpness,
            self.max_width_away(cfg),
            min_width_at_border,
            cfg,
        ) {
            Some(Rejection::Width)
        } else if self.smooth < cfg.min_smooth_edges {
            Some(Rejection::RaggedEdges)
        } else if (self.clutter > cfg.max_clutter && !self.crisp(&cfg.strict))
            || (self.clutter > cfg.crowded_clutter && self.contrast < cfg.min_contrast_crowded)
        {
            Some(Rejection::NotClearly)
        } else {
            None
        }
    }

    /// Whether its measures clear the stricter thresholds `t`.
    pub fn clears(&self, t: &StrictPresence) -> bool {
        self.contrast >= t.min_contrast
            && self.sharpness >= t.min_sharpness
            && self.smooth >= t.min_smooth_edges
    }
}

/// Rows of an image `height` rows tall that a fraction `f` of its height asks for (rounded up).
fn rows_of(f: f64, height: usize) -> usize {
    (f * height as f64).ceil() as usize
}

/// One region a frame judged, as kept by [`super::Pipeline::keep_judged`].
#[derive(Debug, Clone, PartialEq)]
pub struct Judged {
    pub verdict: Verdict,
    /// Regions judged before it that count toward `presence.strict_after`.
    pub before: usize,
    /// The centres of its seen rows: (row, px from the top; x, -1 at the image's left edge
    /// to 1 at its right, as the state's x points).
    pub centres: Vec<(usize, f64)>,
}

impl Judged {
    /// The region of `trace` in an image `width` px wide, judged `verdict` after `before`.
    pub fn of(verdict: Verdict, before: usize, trace: &super::span::Trace, width: usize) -> Self {
        let half = width as f64 / 2.0;
        let centres = trace
            .spans
            .iter()
            .filter(|s| !s.fitted)
            .map(|s| (s.row, (s.centre() + 0.5 - half) / half))
            .collect();
        Self {
            verdict,
            before,
            centres,
        }
    }
}

/// The contrast and sharpness a region along a side must reach: the first of
/// `min_contrast_at_border` / `min_sharpness_at_border` and the `border_trades` that its
/// measures `v` clear (the first where they clear none).
fn border_thresholds(v: &Verdict, cfg: &PresenceConfig) -> (f64, f64) {
    let first = (cfg.min_contrast_at_border, cfg.min_sharpness_at_border);
    std::iter::once(first)
        .chain(cfg.border_trades.iter().map(|t| (t[0], t[1])))
        .find(|&(c, s)| v.contrast >= c && v.sharpness >= s)
        .unwrap_or(first)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A region seen down `seen` of 72 rows, along a side or not: contrast 0.6, a crisp
    /// edge (sharpness 0.9), 40 mm wide.
    fn region(seen: usize, border: bool) -> Verdict {
        wide(seen, border, 0.04)
    }

    /// [`region`], `w` m wide.
    fn wide(seen: usize, border: bool, w: f64) -> Verdict {
        Verdict {
            rows: seen,
            seen_rows: seen,
            contrast: 0.6,
            sharpness: 0.9,
            smooth: 1.0,
            border,
            width: FloorWidth {
                median: w,
                near: w,
                far: w,
                across_view: 0.0,
            },
            snr: 30.0,
            clutter: 0.0,
            rejected: None,
        }
    }

    #[test]
    fn a_region_is_long_seen_down_half_the_frame_away_from_the_sides_with_crisp_edges() {
        let cfg = PresenceConfig::default();
        assert!(region(36, false).long(72, &cfg));
        assert!(!region(35, false).long(72, &cfg));
        // A soft blob of a blotchy floor runs as far.
        let soft = Verdict {
            sharpness: 0.6,
            ..region(72, false)
        };
        assert!(!soft.long(72, &cfg));
        // Along a side it is not long: crisp bands of edge darkening on a dark floor run as
        // far, and need the side's contrast (0.7) however long.
        assert!(!region(72, true).long(72, &cfg));
        let judge = |v: Verdict| v.rejection(72, false, false, &cfg);
        assert_eq!(judge(region(72, true)), Some(Rejection::LowContrast));
        assert_eq!(judge(region(72, false)), None);
    }

    #[test]
    fn a_sliver_along_a_side_of_a_smoothed_frame_is_too_narrow() {
        let cfg = PresenceConfig::default();
        // 8 mm along a side: on a frame smoothed against noise, edge darkening's darkest
        // columns; on a plain frame, tape cut by the side may be that narrow. (Contrast 0.75
        // clears the side's thresholds.)
        let side = |w: f64| Verdict {
            contrast: 0.75,
            ..wide(24, true, w)
        };
        let sliver = side(0.008);
        assert_eq!(
            sliver.rejection(72, true, false, &cfg),
            Some(Rejection::Width)
        );
        assert_eq!(sliver.rejection(72, false, false, &cfg), None);
        assert_eq!(side(0.02).rejection(72, true, false, &cfg), None);
        // Away from the sides only the width band's lower bound (6 mm) holds.
        assert_eq!(
            wide(24, false, 0.008).rejection(72, true, false, &cfg),
            None
        );
    }

    #[test]
    fn a_region_of_a_crowded_frame_needs_more_contrast() {
        let cfg = PresenceConfig::default();
        let judge = |clutter: f64, contrast: f64| {
            Verdict {
                clutter,
                contrast,
                ..region(36, false)
            }
            .rejection(72, false, false, &cfg)
        };
        assert_eq!(judge(0.25, 0.55), None);
        assert_eq!(judge(0.35, 0.55), Some(Rejection::NotClearly));
        assert_eq!(judge(0.35, 0.65), None);
    }

    #[test]
    fn a_band_as_dark_as_tape_may_be_wider_away_from_the_sides() {
        // 0.35 m across: a close-up camera's wide tape, read with the default calibration.
        let cfg = PresenceConfig::default();
        let judge = |v: Verdict| v.rejection(72, false, false, &cfg);
        let dark = |contrast: f64, sharpness: f64| Verdict {
            contrast,
            sharpness,
            ..wide(72, false, 0.35)
        };
        assert_eq!(judge(dark(0.9, 0.9)), None);
        // Blurred, as wide tape under a soft lens is: still tape.
        assert_eq!(judge(dark(0.9, 0.6)), None);
        // As dark as a shadow: too wide, crisp (past `max_width_clear`) or soft.
        assert_eq!(judge(dark(0.8, 0.9)), Some(Rejection::Width));
        assert_eq!(
            judge(Verdict {
                width: FloorWidth {
                    median: 0.25,
                    ..dark(0.8, 0.6).width
                },
                ..dark(0.8, 0.6)
            }),
            Some(Rejection::Width)
        );
        // Along a side the band's bound holds however dark.
        assert_eq!(
            judge(Verdict {
                border: true,
                ..dark(0.9, 0.9)
            }),
            Some(Rejection::Width)
        );
        // Wider than `max_width_dark`: not tape.
        let wider = Verdict {
            contrast: 0.9,
            ..wide(72, false, 0.45)
        };
        assert_eq!(judge(wider), Some(Rejection::Width));
    }
}
