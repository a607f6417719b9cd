//! `sacpid vision-eval --images DIR [--labels labels.json] [--split split.toml]`: the vision
//! pipeline on a folder of real camera frames, scored against labelled x4 intervals and line
//! presence (the format of `shared/data/real_frames/labels.json`), with a contact sheet of the
//! debug views; with a split, the development and check parts are scored apart.
//!
//! Aspect ratio: a frame whose aspect differs from the pipeline's (128x72, 16:9) is padded with
//! its own floor colour (the 90th-percentile grey level), never stretched: a narrower frame
//! (4:3) on the left and right, so its rows keep their places and x4 maps back to the original
//! frame's width exactly (x4_frame = x4_padded * padded_width / width); a wider one at the top,
//! so the rows nearest the robot stay at the bottom. The score is a report, not a pass/fail.

use crate::config::Config;
use crate::error::InputError;
use crate::vision::Pipeline;
use anyhow::{Context, Result};
use image::{Rgb, RgbImage};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Options of `sacpid vision-eval --images`.
#[derive(Debug, Clone)]
pub struct ImagesArgs {
    pub dir: PathBuf,
    /// Labels (default: DIR/labels.json when it exists).
    pub labels: Option<PathBuf>,
    /// A development / check split (`check = [names]`): the score is given per part.
    pub split: Option<PathBuf>,
    pub json: bool,
    pub out: Option<PathBuf>,
}

/// One frame's result.
#[derive(Debug, Clone, Serialize)]
pub struct FrameRow {
    pub file: String,
    pub width: u32,
    pub height: u32,
    /// The state's x4 (the paper's: 3/4 of the way down the line's own rows) in the original
    /// frame's normalisation (None: line lost).
    pub x4: Option<f64>,
    /// The traced line's centre at the labels' row (3/4 of the frame's height from its top;
    /// the line's lowest row where it does not reach that row; the stem below a junction
    /// between that row and the bottom), in the original frame's
    /// normalisation: what a label's interval gives, and what `right` is judged by (None: lost).
    pub x_label_row: Option<f64>,
    pub label_line: Option<bool>,
    pub label_x4: Option<[f64; 2]>,
    /// `x_label_row` within 0.05 of the labelled interval (or lost where there is no line);
    /// None without a label.
    pub right: Option<bool>,
    /// The same judged by the state's x4 instead.
    pub right_by_state_x4: Option<bool>,
    /// State entries x1..y5 outside [-1, 1].
    pub out_of_range: usize,
    /// The presence check's measures of the traced region (None: nothing traced).
    pub presence: Option<PresenceRow>,
    /// With a split: "development" or "check".
    pub part: Option<&'static str>,
}

/// [`crate::vision::presence::Verdict`] for the results file.
#[derive(Debug, Clone, Serialize)]
pub struct PresenceRow {
    pub rows: usize,
    pub contrast: f64,
    pub sharpness: f64,
    pub width_m: f64,
    pub smooth: f64,
    /// Contrast in grey levels over the frame's sensor noise.
    pub snr: f64,
    /// Why the region was not taken for tape (None: it was).
    pub rejected: Option<String>,
}

fn read_labels(file: &Path) -> Result<serde_json::Map<String, serde_json::Value>> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| InputError(format!("cannot read labels {}: {e}", file.display())))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| InputError(format!("invalid labels {}: {e}", file.display())))?;
    match v.get("frames") {
        Some(serde_json::Value::Object(m)) => Ok(m.clone()),
        _ => Err(InputError(format!(
            "invalid labels {}: expected {{\"frames\": {{name: {{\"line\": bool, \"x4\": [lo, hi] | null}}}}}}",
            file.display()
        ))
        .into()),
    }
}

/// The split file: `check = ["name.png", ...]`, every name a frame of `files`.
fn read_split(file: &Path, files: &[PathBuf]) -> Result<std::collections::BTreeSet<String>> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Split {
        check: Vec<String>,
    }
    let text = std::fs::read_to_string(file)
        .map_err(|e| InputError(format!("cannot read split {}: {e}", file.display())))?;
    let split: Split = toml::from_str(&text)
        .map_err(|e| InputError(format!("invalid split {}: {e}", file.display())))?;
    let names: std::collections::BTreeSet<String> = files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    if let Some(n) = split.check.iter().find(|n| !names.contains(*n)) {
        return Err(InputError(format!(
            "invalid split {}: check frame {n} is not in the folder",
            file.display()
        ))
        .into());
    }
    Ok(split.check.into_iter().collect())
}

/// (labelled, right) among the rows of one part (`None`: all rows).
fn score(rows: &[FrameRow], part: Option<&str>) -> (usize, usize) {
    let of = |r: &&FrameRow| part.is_none() || r.part == part;
    let labelled = rows.iter().filter(of).filter(|r| r.right.is_some()).count();
    let right = rows
        .iter()
        .filter(of)
        .filter(|r| r.right == Some(true))
        .count();
    (labelled, right)
}

/// Frames right when judged by the state's x4 instead of the labels' row.
fn right_by_state_x4(rows: &[FrameRow]) -> usize {
    rows.iter()
        .filter(|r| r.right_by_state_x4 == Some(true))
        .count()
}

/// The PNG and JPEG files of `dir`, in name order.
fn frame_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let files = crate::deploy::source::image_files(dir)
        .map_err(|e| InputError(format!("cannot read image folder {}: {e}", dir.display())))?;
    if files.is_empty() {
        return Err(InputError(format!("no PNG or JPEG frames in {}", dir.display())).into());
    }
    Ok(files)
}

/// Score one frame against its label (if any); returns the row and the padded frame with its
/// perception (for the contact sheet).
fn score_frame(
    pipe: &mut Pipeline,
    f: &Path,
    aspect: f64,
    label: Option<&serde_json::Value>,
) -> Result<(FrameRow, RgbImage, crate::vision::Perception)> {
    let img = image::open(f)
        .map_err(|e| InputError(format!("cannot read image {}: {e}", f.display())))?
        .to_rgb8();
    let (padded, k) = crate::camera::frame::pad_to_aspect(&img, aspect);
    // The pipeline pads the frame itself (and knows where the padding is).
    // Unrelated frames: each is its own previous frame (no memory carried between files).
    let p = pipe.process_still(&img, 0.3, 0.0);
    let name = f
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let x4 = p.state.map(|s| s.x4() * k);
    let out_of_range = p
        .state
        .map_or(0, |s| s.0[..10].iter().filter(|v| v.abs() > 1.0).count());
    let label_line = label.and_then(|l| l["line"].as_bool());
    let label_x4 = label.and_then(|l| {
        let a = l["x4"].as_array()?;
        Some([a.first()?.as_f64()?, a.get(1)?.as_f64()?])
    });
    let x_label_row = p
        .state
        .and_then(|_| at_label_row(pipe.trace(), pipe.calibration(), &img, padded.height()))
        .map(|x| x * k);
    let judge = |x: Option<f64>| {
        label_line.map(|line| match (line, x, label_x4) {
            (false, None, _) => true,
            (true, Some(x), Some([lo, hi])) => x >= lo - 0.05 && x <= hi + 0.05,
            _ => false,
        })
    };
    let row = FrameRow {
        file: name,
        width: img.width(),
        height: img.height(),
        x4,
        x_label_row,
        label_line,
        label_x4,
        right: judge(x_label_row),
        right_by_state_x4: judge(x4),
        out_of_range,
        presence: p.presence.map(|v| PresenceRow {
            rows: v.rows,
            contrast: v.contrast,
            sharpness: v.sharpness,
            width_m: v.width.median,
            smooth: v.smooth,
            snr: v.snr,
            rejected: v.rejected.map(|r| format!("{r:?}")),
        }),
        part: None,
    };
    Ok((row, padded, p))
}

/// The traced line's centre at the labels' row, normalised to the padded frame's width: 3/4
/// of the original frame `img`'s height from its top, where `pad_to_aspect` put it in the
/// pipeline's frame; the line's lowest row where it does not reach that row, and the row
/// below a junction that lies between that row and the bottom (labels.json).
/// `padded_height`: the padded frame's height, px.
pub fn at_label_row(
    trace: &crate::vision::span::Trace,
    calib: &crate::camera::Calibration,
    img: &RgbImage,
    padded_height: u32,
) -> Option<f64> {
    let (h, ph) = (img.height() as f64, padded_height as f64);
    let (w, rows) = (calib.width as f64, calib.height as f64);
    let row_padded = (ph - h) + 0.75 * h;
    let row = ((row_padded * rows / ph).floor() as usize).min(calib.height as usize - 1);
    // A junction between that row and the bottom (a T's crossbar over the row): the line
    // is the stem coming up to it, judged in the row below the lowest fork.
    let junction = trace.forks.iter().map(|f| f.1).filter(|&y| y >= row).max();
    let centre = trace.centre_at_row(junction.map_or(row, |y| y + 1))?;
    Some(((centre + 0.5 - w / 2.0) / (w / 2.0)).clamp(-1.0, 1.0))
}

pub fn run(cfg: &Config, args: &ImagesArgs) -> Result<()> {
    let files = frame_files(&args.dir)?;
    let label_file = args
        .labels
        .clone()
        .or_else(|| Some(args.dir.join("labels.json")).filter(|p| p.is_file()));
    let labels = match &label_file {
        Some(f) => read_labels(f)?,
        None => Default::default(),
    };
    let check = match &args.split {
        Some(f) => Some(read_split(f, &files)?),
        None => None,
    };
    let dir = crate::rundir::create(args.out.as_deref(), "vision-images", cfg)?;
    let calib = crate::camera::Calibration::from_config(&cfg.camera);
    let aspect = cfg.camera.width as f64 / cfg.camera.height as f64;
    let mut pipe = Pipeline::new(calib, &cfg.vision);
    let (tw, th) = (384u32, 216u32);
    let cols = 4u32;
    let rows_n = (files.len() as u32).div_ceil(cols);
    let mut sheet = RgbImage::from_pixel(cols * tw, rows_n * th, Rgb([255, 255, 255]));
    let mut rows = Vec::new();
    for (i, f) in files.iter().enumerate() {
        let name = f.file_name().map(|n| n.to_string_lossy().into_owned());
        let part = check.as_ref().map(|c| match name.as_ref() {
            Some(n) if c.contains(n) => "check",
            _ => "development",
        });
        let label = name.and_then(|n| labels.get(&n));
        let (mut row, padded, p) = score_frame(&mut pipe, f, aspect, label)?;
        row.part = part;
        let dbg = crate::report::vision_debug::compose(&padded, &pipe, &p);
        let small = image::imageops::resize(&dbg, tw, th, image::imageops::FilterType::Triangle);
        let (x, y) = ((i as u32 % cols) * tw, (i as u32 / cols) * th);
        image::imageops::overlay(&mut sheet, &small, x as i64, y as i64);
        rows.push(row);
    }
    crate::atomic::write_png(&dir.join("contact_sheet.png"), &sheet).context("contact sheet")?;
    report(&dir, &rows, check.is_some(), args.json)
}

/// Writes results.json (the frames, the score, each part's with a split) and prints the
/// table and the score, or the JSON with `json_out`.
fn report(dir: &Path, rows: &[FrameRow], split: bool, json_out: bool) -> Result<()> {
    let (labelled, right) = score(rows, None);
    // With a split: (labelled, right) of the development and the check part.
    let parts = split.then(|| (score(rows, Some("development")), score(rows, Some("check"))));
    let parts_json = parts.map(|((dl, dr), (cl, cr))| {
        serde_json::json!({"development": {"labelled": dl, "right": dr},
                           "check": {"labelled": cl, "right": cr}})
    });
    let oor = rows.iter().filter(|r| r.out_of_range > 0).count();
    let json = serde_json::json!({
        "frames": rows,
        "labelled": labelled,
        "right": right,
        "right_by_state_x4": right_by_state_x4(rows),
        "parts": parts_json,
        "frames_with_state_outside_unit_range": oor,
        "run_dir": dir,
    });
    crate::atomic::write(
        &dir.join("results.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    if json_out {
        println!("{json}");
    } else {
        print_table(rows);
        println!(
            "right: {right} of {labelled} labelled frames (the line's centre at 3/4 of the height, x_3/4, within 0.05 of the interval, lost where there is no line); by the state's x4: {}; frames with a state entry outside [-1, 1]: {oor}",
            right_by_state_x4(rows)
        );
        if let Some(((dl, dr), (cl, cr))) = parts {
            println!("development part: {dr} of {dl}; check part: {cr} of {cl}");
        }
    }
    eprintln!(
        "run folder: {} (contact_sheet.png: the debug views, row by row in table order)",
        dir.display()
    );
    Ok(())
}

fn print_table(rows: &[FrameRow]) {
    println!(
        "{:<22} {:>9} {:>8} {:>8} {:>16} {:>6} {:>12}  presence",
        "frame", "size", "x4", "x_3/4", "label", "right", "outside_1"
    );
    for r in rows {
        let label = match (r.label_line, r.label_x4) {
            (Some(false), _) => "no line".to_string(),
            (Some(true), Some([a, b])) => format!("[{a:+.2}, {b:+.2}]"),
            _ => "-".to_string(),
        };
        let presence = r.presence.as_ref().map_or("-".to_string(), |p| {
            format!(
                "rows {} contrast {:.2} snr {:.1} sharp {:.2} width {:.3} m smooth {:.2}{}",
                p.rows,
                p.contrast,
                p.snr,
                p.sharpness,
                p.width_m,
                p.smooth,
                p.rejected
                    .as_ref()
                    .map_or(String::new(), |r| format!(": {r}"))
            )
        });
        println!(
            "{:<22} {:>9} {:>8} {:>8} {:>16} {:>6} {:>12}  {presence}",
            match r.part {
                Some("check") => format!("{} (check)", r.file),
                _ => r.file.clone(),
            },
            format!("{}x{}", r.width, r.height),
            r.x4.map_or("lost".into(), |x| format!("{x:+.3}")),
            r.x_label_row.map_or("lost".into(), |x| format!("{x:+.3}")),
            label,
            r.right.map_or("-", |b| if b { "yes" } else { "NO" }),
            r.out_of_range
        );
    }
}
