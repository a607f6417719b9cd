//! The `[vision]` section: how a frame is binarised, grown, bridged and fitted (paper section
//! 3.1), and `[vision.presence]`, the checks a traced region must pass to be reported as tape.

use serde::{Deserialize, Serialize};

/// How the grey frame is binarised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThresholdMethod {
    /// Otsu's threshold per frame, capped by `threshold_cap` (robust to brightness changes).
    Otsu,
    /// The fixed `threshold`.
    Fixed,
}

/// Perception parameters (paper section 3.1, state representations).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionConfig {
    pub threshold_method: ThresholdMethod,
    /// Fixed threshold, grey level 0..255 (pixels darker are tape).
    pub threshold: u8,
    /// Upper cap on the Otsu threshold, grey level 0..255.
    pub threshold_cap: u8,
    /// Minimum contrast between Otsu's two class means for a frame to be cut as it is, grey
    /// levels.
    pub min_contrast: f64,
    /// Below `min_contrast`, down to this: the frame is cut all the same, but a region of it
    /// must be seen over `presence.min_rows_faint` of the height. Thin tape on a dark,
    /// blotchy floor is a few per cent of the pixels, and Otsu splits the blotches 30-50
    /// levels apart; a vignette's corner in such a frame gave short pieces (docs/vision.md,
    /// "Faint frames: cut, but only a long region").
    pub min_contrast_faint: f64,
    /// Lower fork threshold tau1 (paper section 4.1: 41), in the window-sum scale below.
    pub tau1: u32,
    /// Upper fork threshold tau2 (paper section 4.1: 82).
    pub tau2: u32,
    /// Value a floor (white) pixel contributes to the 5x5 window sum; tape pixels contribute 0.
    /// With 8, a full window sums to 200 and the paper's 41..82 marks boundary pixels with 6..10
    /// floor pixels of 25 as fork pixels, >= 11 as normal boundary pixels (see vision/fork.rs).
    pub floor_value: u32,
    /// Rows used by the polynomial extension of the boundaries across a fork.
    pub fit_rows: usize,
    /// Max rows bridged by the polynomial before the line is declared ended.
    pub max_bridge_rows: usize,
    /// Top view: size, px (paper: 72 x 72).
    pub topview_size: u32,
    /// Top view: nearest floor distance ahead of the robot centre, m.
    pub topview_near: f64,
    /// Top view: farthest floor distance ahead of the robot centre, m.
    pub topview_far: f64,
    /// Curvature normalisation: e_c in the state = (c_r - c_l) / ec_scale clamped to [-1, 1], 1/m.
    pub ec_scale: f64,
    /// Minimum speed used for the robot curvature c_r = w / v, m/s.
    pub min_speed_for_curvature: f64,
    /// How c_l comes from the top-view centreline: `quadratic` (the curvature of a fitted
    /// y(x) parabola at the nearest point) or `circle` (of the least-squares circle: exact on
    /// any arc, also where the bend leaves the view at a steep angle).
    pub curvature_fit: CurvatureFit,
    /// The heading rule at junctions (see `vision/junction.rs`), px per degree: where several
    /// runs could be the line (at the bottom row, where the tape splits, where a bridge over a
    /// fork ends), each scores its distance (px) + `heading_weight` x |its heading on the
    /// floor - the heading the line is expected to have| (degrees). 0: the paper's rule (the
    /// run nearest the image centre or the prediction, the narrowest). 0.5 was the best of
    /// 0.3-1 on the training suite (README).
    pub heading_weight: f64,
    /// With the heading rule: frames of c_l whose median is the curvature the rule expects
    /// (1: the previous frame's alone). One frame that reads a branch at a fork leaving a
    /// bend then does not turn the next frames toward it (docs/vision.md).
    pub c_line_memory: usize,
    /// With the heading rule: the previous frames' line, carried on by odometry, decides
    /// where a fork or crossing has come under the camera (`vision/previous.rs`,
    /// `vision/junction.rs`): a start candidate is measured against that line's heading, and
    /// its cost gains this many degrees of heading error per cm it lies from the line (deg/cm).
    /// 0 (default): off, each frame decides alone. 5 is on in configs/robot.toml and
    /// models/robot (docs/vision.md: the training paths 568 -> 597 of 600 for robot; held out
    /// mixed, general's own vision keeps it off).
    pub track_weight: f64,
    /// With `track_weight` > 0: how many previous frames' lines the memory keeps (count). A
    /// candidate is judged against the median of them by distance, so one frame that traced
    /// a crossing band or a branch does not lead the next onto it (docs/vision.md).
    pub track_frames: usize,
    /// With the heading rule: a bridge over a fork may also end on a run with normal
    /// boundaries whose centre lies within this many predicted tape widths (at least 10 px)
    /// of the bridge's straight prediction, the heading rule choosing among them (on a bend
    /// the straight prediction drifts outward, onto a branch leaving it outward). 0: only
    /// runs matching the prediction (the paper's bridge).
    pub bridge_window: f64,
    /// Smoothing of a frame too noisy to binarise pixel by pixel (see `vision/noise.rs`).
    pub denoise: DenoiseConfig,
    /// When a traced region counts as tape (see `vision/presence.rs`): a line is reported
    /// only where one does.
    pub presence: PresenceConfig,
}

/// `[vision.denoise]`: on a dim floor a camera's sensor noise can be a sixth of the floor's
/// grey level, and the Otsu split of such a frame falls inside the noise. Such a frame is
/// smoothed by a 3x3 box filter (the noise / 3) and binarised at the floor's median grey
/// less `sigmas` of its spread. Not in the paper (its frames are clean); chosen on the
/// realism generator's frames of the training paths (docs/vision.md, "Noisy frames").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DenoiseConfig {
    /// Off: every frame is binarised as it is (the paper's pipeline).
    pub enabled: bool,
    /// Sensor noise (std, grey levels) over the floor's grey level (its 90th percentile)
    /// above which the frame is smoothed, a fraction.
    pub noise_ratio: f64,
    /// The threshold of a smoothed frame, in standard deviations of the flattened floor's
    /// grey below its median (the spread from the median to the lower quartile / 0.674).
    pub sigmas: f64,
}

impl Default for DenoiseConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            noise_ratio: 0.05,
            sigmas: 2.5,
        }
    }
}

/// See [`VisionConfig::curvature_fit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CurvatureFit {
    Quadratic,
    Circle,
}

impl Default for VisionConfig {
    fn default() -> Self {
        Self {
            threshold_method: ThresholdMethod::Otsu,
            threshold: 100,
            threshold_cap: 180,
            min_contrast: 50.0,
            min_contrast_faint: 30.0,
            tau1: 41,
            tau2: 82,
            floor_value: 8,
            fit_rows: 8,
            max_bridge_rows: 24,
            topview_size: 72,
            topview_near: 0.45,
            topview_far: 1.35,
            ec_scale: 2.0,
            min_speed_for_curvature: 0.05,
            curvature_fit: CurvatureFit::Quadratic,
            heading_weight: 0.0,
            c_line_memory: 5,
            track_weight: 0.0,
            track_frames: 5,
            bridge_window: 3.0,
            denoise: DenoiseConfig::default(),
            presence: PresenceConfig::default(),
        }
    }
}

/// `[vision.presence]`: what a traced region must look like to be reported as a line. Tape
/// is a band darker than the floor on either side of it, of a plausible width on the floor,
/// growing from the lowest rows with smooth edges; vignetting, frame-edge darkening, shadow
/// edges, dark textured floors and glare rings fail one of these. Not in the paper (its
/// frames were all of tape); chosen on the realism generator's frames of the training paths
/// and the development part of the shared real frames (docs/vision.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PresenceConfig {
    /// Off: every traced region is the line (the paper's pipeline).
    pub enabled: bool,
    /// Rows the region must span (seen or bridged), as a fraction of the image height.
    pub min_rows: f64,
    /// Median contrast of the region against the floor beside it, 1 - tape / floor (grey
    /// of the frame), on the side of the region with less of it: a shadow's or a vignette's
    /// edge is darker than the floor on one side only.
    pub min_contrast: f64,
    /// Median sharpness of the region's inner edges, (floor - edge) / (floor - tape) one
    /// pixel inside the edge: tape's edge is a step (about 1, 0.5 under strong blur), a
    /// vignette's or a soft shadow's a ramp.
    pub min_sharpness: f64,
    /// `min_contrast` and `min_sharpness` for a region most of whose rows touch the frame's
    /// left or right edge (floor on one side only: where vignetting and a lens's dark rim
    /// lie; tape there still has its full contrast and a sharp inner edge). 0.7 / 0.7 at
    /// the side: a blurred band of edge darkening or vignetting measured sharpness 0.5-0.73
    /// and contrast 0.66-0.81 (docs/vision.md, "A side region needs a sharper edge" and "A
    /// glare spot on a dark floor").
    pub min_contrast_at_border: f64,
    pub min_sharpness_at_border: f64,
    /// Further (contrast, sharpness) pairs that suffice along a side instead: tape cut by
    /// the side under a close-up camera's blur keeps a contrast of 0.9 with sharpness
    /// 0.57-0.68, and on a dark floor a crisp edge (0.95 and more) with contrast 0.55-0.65;
    /// the bands of a vignette or edge darkening measured contrast 0.46-0.84 with sharpness
    /// 0.54-0.81 (docs/vision.md, "Tape cut by a side: contrast for sharpness").
    pub border_trades: Vec<[f64; 2]>,
    /// Median width of the region across its floor heading, m: [min, max] (tape is 19-60 mm;
    /// the band allows for blur, binarisation and a roughly calibrated camera). Along a
    /// frame side, which cuts tape, only the upper bound.
    pub width: [f64; 2],
    /// Along a frame side on a frame smoothed against its noise (`vision.denoise`), the
    /// least a region may measure across, m: the darkest column or two of edge darkening
    /// under noise binarise as a sliver 4-12 mm wide down the side; tape cut by the side
    /// measured 13.8 mm and more there (docs/vision.md, "Slivers along a side, crowded
    /// frames").
    pub min_width_at_border_smoothed: f64,
    /// The most a region away from the frame's sides whose edges clear the strict
    /// thresholds (`[vision.presence.strict]`: sharpness, smooth edges) may measure across, m: a camera nobody calibrated,
    /// closer to the floor than the default calibration's, sees 60 mm tape 0.2-0.3 m wide
    /// (`vision-eval --realism --other-cameras`, docs/vision.md); a shadow's or a dark
    /// band's edge is softer.
    pub max_width_clear: f64,
    /// The most a region away from the sides as dark as tape on a light floor (contrast at
    /// least `min_contrast_dark`), crisp or blurred, may measure across, m: through cameras
    /// nobody calibrated, tape rejected as too wide read 0.2-0.46 m with such contrast; the
    /// generator's shadows are 35-60 % darker than the floor, and none of its bare floors'
    /// regions away from the sides reached such contrast (docs/vision.md, "Close-ups: a
    /// wide band as dark as tape").
    pub max_width_dark: f64,
    pub min_contrast_dark: f64,
    /// Along a frame side: the most the farthest third of a soft-edged region may measure
    /// across on the floor where it is wider than the nearest third, m (a vignette's band
    /// keeps its width in pixels and so widens on the floor; tape cut by the side does not).
    pub max_far_width_at_border: f64,
    /// Sharpness from which a region along a side is exempt from that test: a crisp step is
    /// tape's (the test needs a calibrated camera: a close-up camera read with the default
    /// calibration sees tape cut by the side widen too).
    pub crisp_sharpness: f64,
    /// Fraction of a region's rows that may span the camera's whole view, side to side (a
    /// crossing tape does for a few rows; a shadow or a flattened dark floor for many).
    pub max_across_view: f64,
    /// Edge points within `edge_tolerance` of the line through their 7-row neighbourhood,
    /// and rows whose run continues the one below (overlapping, width within 30 % + 2 px),
    /// fractions, the lesser of the two (texture blobs and speckle are ragged, tape smooth).
    pub min_smooth_edges: f64,
    /// Edge tolerance, px at the 128-px-wide image scale, widened by half the edge's local
    /// slope in px per row.
    pub edge_tolerance: f64,
    /// Median contrast of the region in grey levels (floor beside - tape) over the frame's
    /// sensor noise (std), at least: on a dark, noisy floor the relative contrast of the
    /// noise's own darker blobs is high, their contrast over the noise is not.
    pub min_snr: f64,
    /// A region spanning fewer rows than this fraction of the image height is short: its
    /// contrast over the noise must reach `min_snr_short` (a few rows are little evidence,
    /// and a dark, noisy floor's blobs are a few rows tall; tape leaving the view at a
    /// corner stands far above the noise). On a frame smoothed against noise
    /// (`vision.denoise`) the noise's blobs are a few rows tall, and a short region is
    /// not tape at all. 0.1: 8 rows at 72 (docs/vision.md, "Short regions of a smoothed
    /// frame").
    pub short_rows: f64,
    pub min_snr_short: f64,
    /// Regions judged per frame at most: each one rejected is taken out of the mask and
    /// the line grown again from what is left; after the last, the line is lost.
    pub max_regions: usize,
    /// From this many regions rejected on, a region must also clear `strict`: every
    /// further region judged is one more chance for a bare floor's blob to pass. On a frame
    /// smoothed against its noise (`vision.denoise`), a region rejected as too short (a
    /// speck of the noise's grain) is no such chance and is not counted: three specks nearer
    /// the centre held the tape beside them to the strict thresholds (docs/vision.md,
    /// "Specks before the tape").
    pub strict_after: usize,
    pub strict: StrictPresence,
    /// Share of the camera's image dark in the mask outside the region, above which the
    /// region's edges must clear `strict` too (sharpness and smooth edges; not its
    /// contrast, which on a dark floor is 0.5-0.8 of tape's on a light one). Where a
    /// blotchy floor's texture is cut by the threshold, the region is one blob among many as
    /// dark as it; tape is seldom a fifth of the view away from the rest of the mask
    /// (docs/vision.md, "A region among many as dark").
    pub max_clutter: f64,
    /// Share of the view dark outside the region above which the region must also reach
    /// `min_contrast_crowded`: in a frame this crowded a blotchy dark floor's blobs measure
    /// 0.40-0.60, and tape on such floors mostly more (docs/vision.md, "Slivers along a
    /// side, crowded frames").
    pub crowded_clutter: f64,
    pub min_contrast_crowded: f64,
    /// A region away from the frame's sides seen (not bridged) over at least this fraction
    /// of the image height, with edges that clear `strict` (sharpness and smooth edges),
    /// need only reach `min_contrast_long`: thin tape on a dark floor under blur keeps a
    /// crisp, straight edge down the whole frame but measures a contrast of 0.3-0.45; a
    /// bare floor's blob of that contrast is short or ragged (docs/vision.md, "Long, crisp
    /// regions of low contrast"; 0.35 -> 0.30 in "Slivers along a side, crowded frames").
    pub long_rows: f64,
    pub min_contrast_long: f64,
    /// On a frame smoothed against its noise (`vision.denoise`): the region's contrast over
    /// the noise (`min_snr`'s measure) times the square root of its rows seen, at least. A
    /// few rows of the smoothed grain bridged into a longer region are as faint as one; a
    /// longer region of the same contrast is more evidence (docs/vision.md, "Few rows of
    /// grain, bridged").
    pub min_evidence_smoothed: f64,
    /// Rows a region of a faint frame (`vision.min_contrast_faint`) must be seen over, as a
    /// fraction of the image height.
    pub min_rows_faint: f64,
}

/// `[vision.presence.strict]`: the thresholds for a region judged after
/// `presence.strict_after` others in the same frame (fractions, as in `[vision.presence]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StrictPresence {
    pub min_contrast: f64,
    pub min_sharpness: f64,
    pub min_smooth_edges: f64,
}

impl Default for StrictPresence {
    fn default() -> Self {
        Self {
            min_contrast: 0.7,
            min_sharpness: 0.7,
            min_smooth_edges: 0.9,
        }
    }
}

impl Default for PresenceConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            min_rows: 0.02,
            min_contrast: 0.45,
            min_sharpness: 0.45,
            min_contrast_at_border: 0.7,
            min_sharpness_at_border: 0.7,
            border_trades: vec![[0.8, 0.6], [0.6, 0.95]],
            width: [0.006, 0.2],
            min_width_at_border_smoothed: 0.013,
            max_width_clear: 0.3,
            max_width_dark: 0.4,
            min_contrast_dark: 0.85,
            max_far_width_at_border: 0.07,
            crisp_sharpness: 0.8,
            max_across_view: 0.25,
            min_smooth_edges: 0.6,
            edge_tolerance: 1.5,
            min_snr: 3.0,
            short_rows: 0.1,
            min_snr_short: 6.0,
            max_regions: 8,
            strict_after: 2,
            strict: StrictPresence::default(),
            max_clutter: 0.2,
            crowded_clutter: 0.3,
            min_contrast_crowded: 0.6,
            long_rows: 0.5,
            min_contrast_long: 0.3,
            min_evidence_smoothed: 8.0,
            min_rows_faint: 0.33,
        }
    }
}
