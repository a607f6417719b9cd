//! `sacpid vision`: run the pipeline on one frame (rendered at a track pose, or any PNG/JPEG
//! from a real camera), print the state and write the debug picture.

use crate::camera::Calibration;
use crate::config::Config;
use crate::error::InputError;
use crate::sim::Renderer;
use crate::track::Track;
use crate::vision::Pipeline;
use anyhow::Result;
use std::path::PathBuf;

/// Where the frame comes from.
#[derive(Debug, Clone)]
pub enum Source {
    /// Rendered at arc length `at` m of `path`, `offset` m left, `heading_deg` from the tangent.
    Track {
        path: String,
        at: f64,
        offset: f64,
        heading_deg: f64,
    },
    /// An image file; its camera calibration (`--camera`) is already merged into the config.
    Image { file: PathBuf },
}

/// Options of `sacpid vision`.
#[derive(Debug, Clone)]
pub struct VisionArgs {
    pub source: Source,
    /// Odometry given to the pipeline: forward speed m/s, yaw rate rad/s.
    pub v: f64,
    pub w: f64,
    pub output: Option<PathBuf>,
    pub json: bool,
}

/// The frame of `source` and the factor that maps an x of the padded frame back to the
/// frame's own normalisation (a frame of another aspect is padded, never stretched).
fn source_frame(cfg: &Config, source: &Source) -> Result<(image::RgbImage, f64)> {
    Ok(match source {
        Source::Track {
            path,
            at,
            offset,
            heading_deg,
        } => {
            let track = Track::load(path)?;
            let r = Renderer::new(&track, &cfg.camera);
            let pose = track.pose_at(*at, *offset, heading_deg.to_radians());
            (r.render(&pose), 1.0)
        }
        Source::Image { file } => {
            let img = image::open(file)
                .map_err(|e| InputError(format!("cannot read image {}: {e}", file.display())))?
                .to_rgb8();
            let aspect = cfg.camera.width as f64 / cfg.camera.height as f64;
            let k = crate::camera::frame::pad_to_aspect(&img, aspect).1;
            (img, k)
        }
    })
}

pub fn run(cfg: &Config, args: &VisionArgs) -> Result<()> {
    let (frame, k) = source_frame(cfg, &args.source)?;
    // The pipeline pads a frame of another aspect itself; the debug picture shows it padded.
    let aspect = cfg.camera.width as f64 / cfg.camera.height as f64;
    let shown = crate::camera::frame::pad_to_aspect(&frame, aspect).0;
    let calib = Calibration::from_config(&cfg.camera);
    let mut pipe = Pipeline::new(calib, &cfg.vision);
    let p = pipe.process_still(&frame, args.v, args.w);
    // Where labels.json measures x4: the centre at 3/4 of the frame's height, in its width.
    let x_label_row = p.state.and_then(|_| {
        super::vision_images::at_label_row(pipe.trace(), pipe.calibration(), &frame, shown.height())
    });
    let x_label_row = x_label_row.map(|x| x * k);
    if let Some(out) = &args.output {
        let dbg = crate::report::vision_debug::compose(&shown, &pipe, &p);
        crate::atomic::write_png(out, &dbg)?;
        eprintln!("wrote {}", out.display());
    }
    let names = [
        "x1", "y1", "x2", "y2", "x3", "y3", "x4", "y4", "x5", "y5", "e_c", "v_x", "v_w",
    ];
    if args.json {
        println!("{}", still_json(&p, &pipe, k, x_label_row));
    } else {
        match p.state {
            None => match p.presence.and_then(|v| v.rejected.map(|r| (v, r))) {
                Some((v, r)) => println!(
                    "line lost: the traced region is not tape ({r:?}: {} rows, {} seen, contrast \
                     {:.2} ({:.1} x the noise), sharpness {:.2}, width {:.3} m, smooth edges \
                     {:.2}, dark outside it {:.2})",
                    v.rows,
                    v.seen_rows,
                    v.contrast,
                    v.snr,
                    v.sharpness,
                    v.width.median,
                    v.smooth,
                    v.clutter
                ),
                None => println!("line lost (no tape found in the bottom third of the frame)"),
            },
            Some(s) => {
                for (n, v) in names.iter().zip(s.0.iter()) {
                    println!("{n:>4} = {v:+.4}");
                }
                if let Some(x) = x_label_row.filter(|_| k != 1.0) {
                    println!(
                        "in the frame's own width: x4 = {:+.4}, the line's centre at 3/4 of the \
                         height = {x:+.4}",
                        s.x4() * k
                    );
                } else if let Some(x) = x_label_row {
                    println!("the line's centre at 3/4 of the height = {x:+.4}");
                }
            }
        }
        println!(
            "c_line = {} 1/m, c_robot = {:+.4} 1/m, threshold = {:?}, fork pixels = {}",
            p.c_line.map_or("n/a".into(), |c| format!("{c:+.4}")),
            p.c_robot,
            pipe.mask().threshold,
            pipe.trace().forks.len()
        );
    }
    Ok(())
}

/// `vision --json`: what the pipeline perceived in a still frame, with its intermediate
/// results (`k`: the padding's factor on x; `x_label_row`: x at 3/4 of the height).
fn still_json(
    p: &crate::vision::Perception,
    pipe: &Pipeline,
    k: f64,
    x_label_row: Option<f64>,
) -> serde_json::Value {
    serde_json::json!({
        "line_lost": p.state.is_none(),
        "state": p.state.map(|s| s.0.to_vec()),
        "x4": p.state.map(|s| s.x4()),
        "x4_frame": p.state.map(|s| s.x4() * k),
        "pad_factor": k,
        "x_label_row_frame": x_label_row,
        "e_c": p.state.map(|s| s.ec()),
        "rows": p.rows,
        "c_line": p.c_line,
        "c_robot": p.c_robot,
        "threshold": pipe.mask().threshold,
        "fork_pixels": pipe.trace().forks.len(),
        "top_fork_pixels": pipe.top_trace().forks.len(),
        "presence": p.presence.map(|v| serde_json::json!({
            "rows": v.rows, "seen_rows": v.seen_rows, "contrast": v.contrast, "sharpness": v.sharpness,
            "width_m": v.width.median, "smooth": v.smooth, "snr": v.snr,
            "clutter": v.clutter, "evidence": v.evidence(),
            "rejected": v.rejected.map(|r| format!("{r:?}")),
        })),
        "spans": pipe.trace().spans.iter().map(|s| (s.row, s.left, s.right, s.fitted)).collect::<Vec<_>>(),
        "top_spans": pipe.top_trace().spans.iter().map(|s| (s.row, s.left, s.right, s.fitted)).collect::<Vec<_>>(),
    })
}
