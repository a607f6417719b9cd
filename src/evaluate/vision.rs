//! Vision against ground truth on sampled poses of a path (`sacpid vision-eval`).
//!
//! Each sample is a still frame (processed as its own previous frame), or with `history` the
//! last of that many more frames driven up to it one control period apart (the pipeline's
//! memory filled as on a robot). Per path, 70 % of the samples are uniform along the main loop (lateral offset within
//! +-5 cm, heading error within +-8 deg) and 30 % are placed 0.35..1.3 m before a fork or
//! crossing (+-3 cm, +-5 deg), so every junction is seen from many distances. "At forks" are
//! all samples with a junction 0.35..1.4 m ahead. The pipeline gets v = 0.3 m/s, w = 0, so
//! e_c = -c_line / ec_scale and its sign is compared with the loop's mean curvature over the
//! top view's range on samples where that range is one curve (|mean k| > 0.4 1/m and no
//! vertex of the other sign: S-bend transitions and curve entries are not counted). A lost line counts as a
//! false alarm only when the loop truly crosses the bottom third of the frame (in the R = 0.5 m
//! turn of path4 a robot that is not yet turning can have the line outside its view).

use crate::config::Config;
use crate::sim::{Renderer, truth};
use crate::track::Track;
use crate::vision::{Perception, Pipeline, State};
use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct PathRow {
    pub path: String,
    pub samples: usize,
    pub x4_err_mean: f64,
    pub x4_err_p95: f64,
    pub fork_samples: usize,
    pub fork_x4_err_p95: f64,
    pub fork_capture_rate: f64,
    pub curve_samples: usize,
    pub ec_sign_agreement: f64,
    /// Median |c_l - true curvature| on the curve samples, 1/m (the truth: the main loop's
    /// mean curvature over the top view's range ahead).
    pub c_line_err_median: f64,
    /// Median |c_l| on samples where the main loop is straight over the top view's range
    /// ahead (every vertex curvature below 0.05 1/m), 1/m: a straight must not read as a bend.
    pub c_line_straight_median: f64,
    pub line_lost_false: usize,
    pub randomize: bool,
    /// Frames driven up to each sample (0: still frames).
    pub history: usize,
}

/// A sampled pose: arc length s (m), lateral offset (m), heading error (rad).
fn sample_pose(track: &Track, junctions: &[f64], i: usize, rng: &mut StdRng) -> (f64, f64, f64) {
    let at_fork = !junctions.is_empty() && rng.random_bool(0.3);
    let (s, off, hd) = if at_fork {
        let j = junctions[i % junctions.len()];
        (
            j - rng.random_range(0.35..1.3),
            rng.random_range(-0.03..0.03),
            rng.random_range(-5.0f64..5.0).to_radians(),
        )
    } else {
        (
            rng.random_range(0.0..track.main.length),
            rng.random_range(-0.05..0.05),
            rng.random_range(-8.0f64..8.0).to_radians(),
        )
    };
    (track.main.wrap_s(s), off, hd)
}

/// The running counts of one path.
#[derive(Default)]
struct Tally {
    errs: Vec<f64>,
    fork_errs: Vec<f64>,
    cl_errs: Vec<f64>,
    cl_straight: Vec<f64>,
    curve_n: usize,
    curve_ok: usize,
    lost_false: usize,
    captured: usize,
}

impl Tally {
    /// One sample where vision found the line: x4 against the truth, fork capture, the
    /// curvature read on straights and curves, the sign of e_c on curves.
    fn add(
        &mut self,
        track: &Track,
        s: f64,
        state: &State,
        p: &Perception,
        x4_true: f64,
        range: (f64, f64),
    ) {
        let (near, far) = range;
        let err = (state.x4() - x4_true).abs();
        self.errs.push(err);
        let fork_ahead = truth::junction_ahead(track, s, 1.4).is_some_and(|d| d >= 0.35);
        if fork_ahead {
            self.fork_errs.push(err);
            if err > 0.2 {
                self.captured += 1;
            }
        }
        if truth::is_straight(track, s, near, far, 0.05)
            && let Some(c) = p.c_line
        {
            self.cl_straight.push(c.abs());
        }
        if truth::is_curve(track, s, near, far, 0.4) {
            let k = truth::curvature_ahead(track, s, near, far);
            self.curve_n += 1;
            if let Some(c) = p.c_line {
                self.cl_errs.push((c - k).abs());
            }
            if (state.ec() < 0.0) == (k > 0.0) && state.ec() != 0.0 {
                self.curve_ok += 1;
            }
        }
    }

    fn into_row(mut self, path: &str, samples: usize, randomize: bool, history: usize) -> PathRow {
        let mean = if self.errs.is_empty() {
            0.0
        } else {
            self.errs.iter().sum::<f64>() / self.errs.len() as f64
        };
        let ratio =
            |a: usize, b: usize, empty: f64| if b == 0 { empty } else { a as f64 / b as f64 };
        PathRow {
            path: path.to_string(),
            samples,
            x4_err_mean: mean,
            x4_err_p95: p95(&mut self.errs),
            fork_samples: self.fork_errs.len(),
            fork_x4_err_p95: p95(&mut self.fork_errs),
            fork_capture_rate: ratio(self.captured, self.fork_errs.len(), 0.0),
            curve_samples: self.curve_n,
            ec_sign_agreement: ratio(self.curve_ok, self.curve_n, 1.0),
            c_line_err_median: median(&mut self.cl_errs),
            c_line_straight_median: median(&mut self.cl_straight),
            line_lost_false: self.lost_false,
            randomize,
            history,
        }
    }
}

/// The middle element (upper median) of `v`, sorted in place; 0 when empty.
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// The 95th-percentile element of `v`, sorted in place; 0 when empty.
pub fn p95(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[((v.len() as f64 * 0.95).ceil() as usize).clamp(1, v.len()) - 1]
}

/// Evaluate the pipeline on `samples` seeded poses of one path.
pub fn eval_path(
    cfg: &Config,
    track: &Track,
    samples: usize,
    seed: u64,
    randomize: bool,
    history: usize,
) -> Result<PathRow> {
    let mut cam = cfg.camera.clone();
    cam.randomize.enabled = randomize;
    let renderer = Renderer::new(track, &cam);
    let mut pipe = Pipeline::new(renderer.calib, &cfg.vision);
    let mut rng = StdRng::seed_from_u64(seed);
    let junctions = track.junctions();
    let range = (cfg.vision.topview_near, cfg.vision.topview_far);
    let mut frame = renderer.blank();
    let mut tally = Tally::default();
    for i in 0..samples {
        let (s, off, hd) = sample_pose(track, junctions, i, &mut rng);
        let pose = track.pose_at(s, off, hd);
        let p = if history == 0 {
            renderer.render_random(&pose, &mut frame, &mut rng);
            pipe.process_still(&frame, 0.3, 0.0)
        } else {
            // The robot drove up to the sample along the same offset and heading error.
            pipe.reset();
            let step = cfg.control.b_x * cfg.sim.control_period;
            for k in (1..=history).rev() {
                let before = track.pose_at(track.main.wrap_s(s - k as f64 * step), off, hd);
                renderer.render_random(&before, &mut frame, &mut rng);
                pipe.process(&frame, 0.3, 0.0);
            }
            renderer.render_random(&pose, &mut frame, &mut rng);
            pipe.process(&frame, 0.3, 0.0)
        };
        let Some(state) = p.state else {
            // A false alarm only if the loop really crosses the bottom third of the frame.
            let h = renderer.calib.height as usize;
            let visible = [h - 1, h - 1 - h / 6, h - h / 3]
                .iter()
                .any(|&r| truth::x_at_row(track, &pose, s, &renderer.calib, r).is_some());
            tally.lost_false += usize::from(visible);
            continue;
        };
        let Some(x4_true) = truth::x_at_row(track, &pose, s, &renderer.calib, p.rows[3]) else {
            continue;
        };
        tally.add(track, s, &state, &p, x4_true, range);
    }
    Ok(tally.into_row(&track.name, samples, randomize, history))
}
