//! `sacpid vision-eval`: the vision pipeline against ground truth on sampled poses.
//!
//! Per path, 70 % of the samples are uniform along the main loop (lateral offset within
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
use crate::vision::Pipeline;
use anyhow::Result;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// Options of `sacpid vision-eval`.
#[derive(Debug, Clone)]
pub struct VisionEvalArgs {
    /// `--path` (see [`crate::track::load_many`]).
    pub paths: String,
    pub samples: usize,
    pub seed: u64,
    pub randomize: bool,
    pub json: bool,
}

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
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn p95(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[((v.len() as f64 * 0.95).ceil() as usize).clamp(1, v.len()) - 1]
}

/// Evaluate one path.
pub fn eval_path(
    cfg: &Config,
    track: &Track,
    samples: usize,
    seed: u64,
    randomize: bool,
) -> Result<PathRow> {
    let mut cam = cfg.camera.clone();
    cam.randomize.enabled = randomize;
    let renderer = Renderer::new(track, &cam);
    let mut pipe = Pipeline::new(renderer.calib, &cfg.vision);
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let junctions = track.junctions();
    let (near, far) = (cfg.vision.topview_near, cfg.vision.topview_far);
    let mut frame = renderer.blank();
    let (mut errs, mut fork_errs) = (Vec::new(), Vec::new());
    let mut cl_errs: Vec<f64> = Vec::new();
    let mut cl_straight: Vec<f64> = Vec::new();
    let (mut curve_n, mut curve_ok, mut lost_false, mut captured) =
        (0usize, 0usize, 0usize, 0usize);
    for i in 0..samples {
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
        let s = track.main.wrap_s(s);
        let pose = track.pose_at(s, off, hd);
        renderer.render_random(&pose, &mut frame, &mut rng);
        let p = pipe.process_still(&frame, 0.3, 0.0);
        let Some(state) = p.state else {
            // A false alarm only if the loop really crosses the bottom third of the frame.
            let h = renderer.calib.height as usize;
            let visible = [h - 1, h - 1 - h / 6, h - h / 3]
                .iter()
                .any(|&r| truth::x_at_row(track, &pose, s, &renderer.calib, r).is_some());
            if visible {
                lost_false += 1;
            }
            continue;
        };
        let Some(x4_true) = truth::x_at_row(track, &pose, s, &renderer.calib, p.rows[3]) else {
            continue;
        };
        let err = (state.x4() - x4_true).abs();
        errs.push(err);
        let fork_ahead = truth::junction_ahead(track, s, 1.4).is_some_and(|d| d >= 0.35);
        if fork_ahead {
            fork_errs.push(err);
            if err > 0.2 {
                captured += 1;
            }
        }
        if truth::is_straight(track, s, near, far, 0.05)
            && let Some(c) = p.c_line
        {
            cl_straight.push(c.abs());
        }
        if truth::is_curve(track, s, near, far, 0.4) {
            let k = truth::curvature_ahead(track, s, near, far);
            curve_n += 1;
            if let Some(c) = p.c_line {
                cl_errs.push((c - k).abs());
            }
            if (state.ec() < 0.0) == (k > 0.0) && state.ec() != 0.0 {
                curve_ok += 1;
            }
        }
    }
    let mean = if errs.is_empty() {
        0.0
    } else {
        errs.iter().sum::<f64>() / errs.len() as f64
    };
    Ok(PathRow {
        path: track.name.clone(),
        samples,
        x4_err_mean: mean,
        x4_err_p95: p95(&mut errs),
        fork_samples: fork_errs.len(),
        fork_x4_err_p95: p95(&mut fork_errs),
        fork_capture_rate: if fork_errs.is_empty() {
            0.0
        } else {
            captured as f64 / fork_errs.len() as f64
        },
        curve_samples: curve_n,
        ec_sign_agreement: if curve_n == 0 {
            1.0
        } else {
            curve_ok as f64 / curve_n as f64
        },
        c_line_err_median: median(&mut cl_errs),
        c_line_straight_median: median(&mut cl_straight),
        line_lost_false: lost_false,
        randomize,
    })
}

pub fn run(cfg: &Config, args: &VisionEvalArgs) -> Result<()> {
    let tracks = crate::track::load_many(&args.paths)?;
    let mut rows = Vec::new();
    let bar = crate::report::Progress::stderr("vision-eval", "paths", tracks.len() as u64);
    for (k, track) in tracks.iter().enumerate() {
        bar.set_message(format!("{} ({} samples each)", track.name, args.samples));
        rows.push(eval_path(
            cfg,
            track,
            args.samples,
            args.seed.wrapping_add(k as u64),
            args.randomize,
        )?);
        bar.item_done(None);
    }
    bar.finish();
    if args.json {
        println!("{}", serde_json::json!({ "paths": rows }));
        return Ok(());
    }
    let pw = rows.iter().map(|r| r.path.len()).max().unwrap_or(0).max(7);
    println!(
        "{:<pw$} {:>7} {:>8} {:>8} {:>6} {:>9} {:>8} {:>6} {:>8} {:>7} {:>7} {:>5}",
        "path",
        "samples",
        "x4_mean",
        "x4_p95",
        "forks",
        "fork_p95",
        "capture",
        "curves",
        "ec_sign",
        "cl_err",
        "cl_str",
        "lost"
    );
    for r in &rows {
        println!(
            "{:<pw$} {:>7} {:>8.4} {:>8.4} {:>6} {:>9.4} {:>7.1}% {:>6} {:>7.1}% {:>7.3} {:>7.3} {:>5}",
            r.path,
            r.samples,
            r.x4_err_mean,
            r.x4_err_p95,
            r.fork_samples,
            r.fork_x4_err_p95,
            100.0 * r.fork_capture_rate,
            r.curve_samples,
            100.0 * r.ec_sign_agreement,
            r.c_line_err_median,
            r.c_line_straight_median,
            r.line_lost_false
        );
    }
    Ok(())
}
