//! Vision: from one RGB camera frame and the camera calibration to the 13-dim state
//! (paper section 3.1). Inputs are the frame and [`Calibration`] only, never simulator truth,
//! so the same code runs on a real robot's camera.
//!
//! Steps: resize to the calibrated size if needed -> grey -> binarise ([`binarize`]) -> region
//! growing from the bottom with the 24-neighbourhood fork test and polynomial bridging
//! ([`region`], [`fork`]) -> five centre points -> top view by inverse perspective
//! ([`topview`]) -> the same binarise/grow steps there -> centreline curvature c_l ->
//! e_c = c_r - c_l with c_r = w / v. Infallible: a lost line is `None`. With
//! `vision.heading_weight > 0` ([`junction`]) the pipeline remembers the last five frames' c_l
//! (their median is the curvature the heading rule expects), and with `vision.track_weight >
//! 0` the previous frame's line ([`previous`]); [`Pipeline::reset`] forgets both (the
//! environment calls it at every episode start).

mod below;
pub mod binarize;
pub mod flatten;
pub mod fork;
pub mod glare;
#[cfg(test)]
mod glare_tests;
#[cfg(test)]
mod heading_tests;
mod judging;
pub mod junction;
pub mod noise;
pub mod polyfit;
pub mod presence;
#[cfg(test)]
mod presence_frame_tests;
#[cfg(test)]
mod presence_noise_tests;
#[cfg(test)]
mod presence_tests;
mod previous;
pub mod region;
pub mod span;
mod state;
mod tape_edges;
mod tape_width;
pub mod topview;
pub mod verdict;

use crate::camera::Calibration;
use crate::config::VisionConfig;
use binarize::Mask;
use image::RgbImage;
use span::Trace;
pub use state::{Perception, STATE_DIM, State};
use topview::TopView;

/// Columns at each side of a padded frame's camera image that the resize to the
/// calibration's size blends with the padding, px: left out of the image's `content`. A
/// shadow or a dark corner along a side then ended a column short of it and was not held to
/// the side's stricter thresholds (docs/vision.md, "The padding's blended column").
const PADDING_BLEND: usize = 1;

/// The vision pipeline with its reusable buffers.
#[derive(Debug, Clone)]
pub struct Pipeline {
    cfg: VisionConfig,
    calib: Calibration,
    top: TopView,
    grey: Vec<u8>,
    /// The grey frame before the lighting is flattened (for the presence check's contrast).
    raw_grey: Vec<u8>,
    /// Columns of the frame that hold only the camera's image, first and last (a frame of
    /// another aspect is padded at the sides: the padding, and the column on each side the
    /// resize blends with it, [`PADDING_BLEND`], are no evidence of floor).
    content: (usize, usize),
    /// How much the frame was enlarged to the calibration's size (1 when not): enlarging
    /// interpolates, and neighbouring pixels then differ by less than the sensor noise.
    upscale: f64,
    /// The frame's sensor noise and whether it was smoothed ([`noise::denoise`]).
    noise: noise::Noise,
    /// Scratch for the box filter.
    sums: Vec<u16>,
    padded: Option<RgbImage>,
    mask: Mask,
    trace: Trace,
    top_grey: Vec<u8>,
    top_mask: Mask,
    top_trace: Trace,
    top_poly: Option<polyfit::Poly>,
    runs: Vec<(usize, usize)>,
    resized: Option<RgbImage>,
    /// The median c_l of the last `vision.c_line_memory` frames, 1/m (0 after [`Pipeline::reset`];
    /// a frame without c_l counts 0): how the line is expected to turn, for the heading rule.
    last_c_line: f64,
    /// c_l of the last `vision.c_line_memory` frames (most recent last; a frame without one adds 0).
    c_line_history: Vec<f64>,
    /// The camera-image trace's centres on the floor (robot frame, m).
    trace_floor: Vec<[f64; 2]>,
    /// The previous frame's line on the floor (`vision.track_weight`).
    previous: previous::PreviousLine,
    /// The latest remembered line this frame was judged against: [`Self::previous`]'s as
    /// carried on, before this frame's trace joined it (for the debug picture).
    expected: Vec<[f64; 2]>,
    /// Time between frames, s ([`Pipeline::with_frame_period`]).
    frame_period: f64,
    /// The robot's turn for this frame, 1/m: c_robot, the yaw rate over the forward speed
    /// (for the heading rule's merging-branch correction, [`junction::Junctions::turning`]).
    turning: f64,
    /// Every region the last frame judged, where kept ([`Pipeline::keep_judged`]).
    judged: Option<Vec<verdict::Judged>>,
}

impl Pipeline {
    pub fn new(calib: Calibration, cfg: &VisionConfig) -> Self {
        Self {
            top: TopView::new(&calib, cfg),
            cfg: cfg.clone(),
            calib,
            grey: Vec::new(),
            raw_grey: Vec::new(),
            content: (0, calib.width.max(1) as usize - 1),
            upscale: 1.0,
            noise: noise::Noise::default(),
            sums: Vec::new(),
            padded: None,
            mask: Mask::default(),
            trace: Trace::default(),
            top_grey: Vec::new(),
            top_mask: Mask::default(),
            top_trace: Trace::default(),
            top_poly: None,
            runs: Vec::new(),
            resized: None,
            last_c_line: 0.0,
            c_line_history: Vec::with_capacity(cfg.c_line_memory.max(1)),
            trace_floor: Vec::new(),
            previous: previous::PreviousLine::with_depth(cfg.track_frames),
            expected: Vec::new(),
            frame_period: 0.1,
            turning: 0.0,
            judged: None,
        }
    }

    /// The time between frames, s (0.1 unless set: the paper's control period, Sec. 4), by
    /// which the odometry carries the previous frame's line on.
    pub fn with_frame_period(mut self, dt: f64) -> Self {
        self.set_frame_period(dt);
        self
    }

    /// See [`Self::with_frame_period`] (a live camera: the time since the last frame).
    pub fn set_frame_period(&mut self, dt: f64) {
        self.frame_period = dt;
    }

    /// Forget the previous frame (call at the start of an episode, or between unrelated frames).
    pub fn reset(&mut self) {
        self.last_c_line = 0.0;
        self.c_line_history.clear();
        self.trace_floor.clear();
        self.previous.clear();
        self.expected.clear();
    }

    /// Process a still frame with no history (a debug picture, a vision-eval sample): the
    /// frame is its own previous frame, as when the robot stands on it, so the heading rule
    /// has the c_l it would have had (with the rule off, one plain pass).
    pub fn process_still(&mut self, frame: &RgbImage, v: f64, w: f64) -> Perception {
        self.reset();
        if self.cfg.heading_weight > 0.0 {
            self.process(frame, v, w);
            self.previous.clear(); // a still frame's line is its own decision
        }
        self.process(frame, v, w)
    }

    /// The expected curvature for the next frame: the median of the last
    /// `vision.c_line_memory` c_l. One frame that reads a branch (c_l near 0 at a fork leaving a
    /// bend) does not make the next frame expect a straight line and follow the branch.
    fn remember_c_line(&mut self, c: f64) {
        if self.c_line_history.len() >= self.cfg.c_line_memory.max(1) {
            self.c_line_history.remove(0);
        }
        self.c_line_history.push(c);
        let mut sorted = self.c_line_history.clone();
        sorted.sort_by(f64::total_cmp);
        self.last_c_line = sorted[sorted.len() / 2];
    }

    pub fn calibration(&self) -> &Calibration {
        &self.calib
    }

    /// Process one frame; `v` (m/s) and `w` (rad/s) are the robot's odometry: binarise,
    /// trace the line in the image, trace and fit it in the top view, build the state.
    pub fn process(&mut self, frame: &RgbImage, v: f64, w: f64) -> Perception {
        if self.cfg.track_weight > 0.0 {
            self.previous.advance(v, w, self.frame_period);
            self.expected.clear();
            self.expected.extend_from_slice(self.previous.points());
        }
        self.turning = w / v.abs().max(self.cfg.min_speed_for_curvature);
        self.binarize_frame(frame);
        self.trace_image();
        let presence = self.check_presence();
        if self.cfg.track_weight > 0.0 {
            let calib = self.calib;
            let floor = |u, v| calib.unproject(u, v);
            self.previous.remember_trace(&self.trace, floor);
        }
        self.trace_top_view();
        let fitted = self.top.curvature(&self.top_trace, self.cfg.curvature_fit);
        let c_line = fitted.as_ref().map(|f| f.0);
        self.top_poly = fitted.map(|f| f.1);
        self.remember_c_line(c_line.filter(|c| c.is_finite()).unwrap_or(0.0));
        let c_robot = self.turning;
        let (state, rows) = self.state_from_trace(c_line, c_robot, v, w);
        Perception {
            state,
            rows,
            c_line,
            c_robot,
            presence,
        }
    }

    /// Step 1: the frame at the calibration's size (resized if it is not), grey, binarised.
    fn binarize_frame(&mut self, frame: &RgbImage) {
        let (cw, ch) = (self.calib.width, self.calib.height);
        self.content = (0, cw as usize - 1);
        let (aspect, (fw, fh)) = (cw as f64 / ch as f64, frame.dimensions());
        let frame = if fh > 0 && (fw as f64 / fh as f64 - aspect).abs() > 1e-9 {
            // Padded, never stretched (crate::camera::frame); 4:3 at the sides.
            let (padded, k) = crate::camera::frame::pad_to_aspect(frame, aspect);
            if k > 1.0 {
                // The resize blends the padding into the image's outermost column: that
                // column, half floor-coloured, is neither image nor padding.
                let lo = ((1.0 - 1.0 / k) / 2.0 * cw as f64).ceil() as usize + PADDING_BLEND;
                self.content = (
                    lo.min(cw as usize / 2),
                    (cw as usize - 1 - lo).max(cw as usize / 2),
                );
            }
            &*self.padded.insert(padded)
        } else {
            frame
        };
        self.upscale = (cw as f64 / frame.width().max(1) as f64).max(1.0);
        let rgb: &[u8] = if frame.dimensions() != (cw, ch) {
            let r = image::imageops::resize(frame, cw, ch, image::imageops::FilterType::Triangle);
            self.resized.insert(r).as_raw()
        } else {
            frame.as_raw()
        };
        binarize::grey_from_rgb(rgb, &mut self.grey);
        let (wd, ht) = (cw as usize, ch as usize);
        let (grey, cfg) = (&mut self.grey, &self.cfg);
        let (content, upscale) = (self.content, self.upscale);
        self.noise = noise::denoise(
            grey,
            (wd, ht),
            content,
            upscale,
            &cfg.denoise,
            &mut self.sums,
        );
        if cfg.presence.enabled {
            self.raw_grey.clone_from(grey);
        }
        let around = glare::Around {
            content,
            noise: self.noise.level,
        };
        let frame = (self.noise.smoothed, Some(around));
        let lift = binarize::binarize(grey, (wd, ht), cfg, frame, &mut self.mask);
        if let Some(lift) = lift.filter(|_| cfg.presence.enabled) {
            lift.apply(&mut self.raw_grey, wd);
        }
        // The padding is floor: flattened beside a glare spot it can binarise dark.
        let (lo, hi) = self.content;
        if (lo, hi) != (0, wd - 1) {
            for (row, grey) in self.mask.data.chunks_mut(wd).zip(self.grey.chunks_mut(wd)) {
                row[..lo].fill(0);
                row[hi + 1..].fill(0);
                grey[..lo].fill(255);
                grey[hi + 1..].fill(255);
            }
        }
    }

    /// The heading rule's context (`vision.heading_weight` > 0), else None.
    fn junctions<'a>(
        &self,
        floor: junction::FloorMap<'a>,
        column: Option<junction::ColumnMap<'a>>,
    ) -> Option<junction::Junctions<'a>> {
        (self.cfg.heading_weight > 0.0).then_some(junction::Junctions {
            floor,
            curvature: self.last_c_line,
            column,
            weight: self.cfg.heading_weight,
            previous: None,
            track_weight: self.cfg.track_weight,
            turning: self.turning,
            sides: None,
        })
    }

    /// Step 2: grow the line in the camera image; with the heading rule, also map the traced
    /// line to the floor (x ahead increasing) for the top view's start.
    fn trace_image(&mut self) {
        let calib = self.calib;
        let image_floor = move |u: f64, v: f64| calib.unproject(u, v).map(|p| (p[0], p[1]));
        let previous = &self.previous;
        let track = |p: (f64, f64)| previous.nearest(p);
        let mut j = self.junctions(&image_floor, None);
        if let Some(j) = j.as_mut() {
            j.previous = Some(&track);
            j.sides = (self.content != (0, self.mask.width - 1)).then_some(self.content);
        }
        region::grow(
            &self.mask,
            &self.cfg,
            &mut self.trace,
            &mut self.runs,
            j.as_ref(),
            Some(self.content),
        );
        self.trace_floor.clear();
        if j.is_some() {
            self.trace_floor.extend(
                self.trace
                    .spans
                    .iter()
                    .filter_map(|s| calib.unproject(s.centre() + 0.5, s.row as f64 + 0.5)),
            );
        }
    }

    /// Step 3: the top view, binarised with the main frame's threshold, and its line grown
    /// (following the line the camera image traced, with the heading rule).
    fn trace_top_view(&mut self) {
        let n = self.top.size;
        self.top.warp(&self.grey, &mut self.top_grey);
        self.top_mask.width = n;
        self.top_mask.height = n;
        self.top_mask.threshold = self.mask.threshold;
        self.top_mask.data.clear();
        match self.mask.threshold {
            Some(t) => binarize::below(&self.top_grey, t, &mut self.top_mask.data),
            None => self.top_mask.data.resize(n * n, 0),
        }
        let top = &self.top;
        let top_floor = |u: f64, v: f64| Some(top.floor_point(u, v));
        let traced = &self.trace_floor;
        let top_column = |row: usize| top.column_of(traced, row);
        let j = self.junctions(&top_floor, Some(&top_column));
        region::grow(
            &self.top_mask,
            &self.cfg,
            &mut self.top_trace,
            &mut self.runs,
            j.as_ref(),
            None,
        );
    }

    /// Step 4: the state from the image trace ([`state::from_trace`]), e_c from the
    /// curvatures.
    fn state_from_trace(
        &self,
        c_line: Option<f64>,
        c_robot: f64,
        v: f64,
        w: f64,
    ) -> (Option<State>, [usize; 5]) {
        let size = (self.calib.width as f64, self.calib.height as f64);
        let ec = (c_robot - c_line.unwrap_or(0.0)) / self.cfg.ec_scale;
        state::from_trace(&self.trace.spans, size, ec, v, w)
    }

    /// Intermediate results of the last frame (for debug pictures).
    pub fn mask(&self) -> &Mask {
        &self.mask
    }
    pub fn trace(&self) -> &Trace {
        &self.trace
    }
    /// The last frame's sensor noise and whether it was smoothed.
    pub fn noise(&self) -> noise::Noise {
        self.noise
    }
    /// The previous frame's line (m, robot frame), the latest the last frame's junctions were
    /// judged against (`vision.track_weight` > 0; empty otherwise, or when none was remembered).
    pub fn expected_line(&self) -> &[[f64; 2]] {
        &self.expected
    }
    pub fn top_grey(&self) -> &[u8] {
        &self.top_grey
    }
    pub fn top_mask(&self) -> &Mask {
        &self.top_mask
    }
    pub fn top_trace(&self) -> &Trace {
        &self.top_trace
    }
    pub fn top_view(&self) -> &TopView {
        &self.top
    }
    pub fn top_poly(&self) -> Option<&polyfit::Poly> {
        self.top_poly.as_ref()
    }
}

#[cfg(test)]
mod contract_tests;
