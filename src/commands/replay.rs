//! `sacpid replay rec.mcap`: run vision and a controller open-loop on recorded frames.
//!
//! On a sacpid recording, each step's frame goes through the vision pipeline with the
//! recorded odometry, and the controller (the recorded one, or `--model`/`--controller`)
//! answers it; state, gains and command are compared with what was recorded, field by
//! field (max and mean absolute difference). Exit 1 beyond `--tolerance`, 2 on a bad file.
//!
//! On a frames-only file (`/camera/image`, optionally `/robot/velocity`: a real robot's
//! log) the controller runs on every frame and `-o` writes the commands it would have sent.
//! Without `/robot/velocity`, the odometry fed to vision is the previous command (as if the
//! robot tracked it exactly), which only affects e_c through c_robot = w / v.

use crate::camera::Calibration;
use crate::config::{Config, Overrides};
use crate::control::{Controller, FixedPid, FuzzyPid};
use crate::error::InputError;
use crate::evaluate::ControllerChoice;
use crate::record::msg::{Command, EpisodeMsg, StepMsg, Velocity};
use crate::record::{Recorder, StepJob, reader};
use crate::vision::Pipeline;
use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Options of `sacpid replay`.
#[derive(Debug, Clone)]
pub struct ReplayArgs {
    pub file: PathBuf,
    /// None: the controller the recording names.
    pub controller: Option<ControllerChoice>,
    pub json: bool,
    /// Write the replayed steps (state, gains, command) to this MCAP.
    pub out: Option<PathBuf>,
    /// Largest absolute difference per field that still passes.
    pub tolerance: f64,
    /// Replay a truncated file's complete episodes instead of refusing it.
    pub allow_truncated: bool,
    /// `--config`/`--set`, applied onto the recording's config (or the defaults).
    pub overrides: Overrides,
}

/// Names of the compared fields, in order.
pub const FIELDS: [&str; 21] = [
    "x1", "y1", "x2", "y2", "x3", "y3", "x4", "y4", "x5", "y5", "e_c", "v_x", "v_w", "k_mp",
    "k_mi", "k_md", "k_cp", "k_ci", "k_cd", "cmd_v_x", "cmd_w",
];

/// Max and mean absolute difference of one field.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct FieldDiff {
    pub max: f64,
    pub mean: f64,
}

/// What `replay` found.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub file: PathBuf,
    pub controller: String,
    pub episodes: usize,
    pub steps: usize,
    /// Steps where one side lost the line and the other did not.
    pub lost_mismatches: usize,
    pub fields: Vec<(String, FieldDiff)>,
    pub tolerance: f64,
    pub pass: bool,
    pub truncated: Option<String>,
}

fn values(state: Option<&[f32; 13]>, gains: &[f64; 6], cmd: &Command) -> [Option<f64>; 21] {
    let mut v = [None; 21];
    if let Some(s) = state {
        for (k, x) in s.iter().enumerate() {
            v[k] = Some(*x as f64);
        }
    }
    for k in 0..6 {
        v[13 + k] = Some(gains[k]);
    }
    v[19] = Some(cmd.v_x);
    v[20] = Some(cmd.w);
    v
}

fn decode_frame(
    bytes: &[u8],
    calib: &Calibration,
    what: &str,
    file: &Path,
) -> Result<image::RgbImage> {
    let img = image::load_from_memory(bytes)
        .map_err(|e| InputError(format!("{}: {what}: bad image: {e}", file.display())))?
        .to_rgb8();
    if img.dimensions() == (calib.width, calib.height) {
        return Ok(img);
    }
    // Frames of another aspect are padded, never stretched (as `vision --image`).
    Ok(super::vision_images::pad_to_aspect(&img, calib.width as f64 / calib.height as f64).0)
}

fn build_controller(choice: &ControllerChoice, cfg: &Config) -> Result<Box<dyn Controller>> {
    Ok(match choice {
        ControllerChoice::Pid => Box::new(FixedPid::new(&cfg.control)),
        ControllerChoice::Fuzzy => Box::new(FuzzyPid::new(&cfg.control)),
        ControllerChoice::Model(m) => Box::new(crate::sac::Model::open(m)?.controller(cfg)?),
    })
}

pub fn run(cli_cfg: &Config, args: &ReplayArgs) -> Result<()> {
    let rec = reader::open(&args.file)?;
    if let Some(why) = &rec.truncated
        && !args.allow_truncated
    {
        return Err(InputError(format!(
            "{} is truncated ({why}); a run killed mid-recording leaves such a file (named \
             .part): pass --allow-truncated to replay the complete episodes in it",
            args.file.display()
        ))
        .into());
    }
    let cfg = match reader::config(&rec)? {
        Some(c) => args
            .overrides
            .apply(&c, &format!("config of {}", args.file.display()))?,
        None => cli_cfg.clone(),
    };
    let choice = match (
        &args.controller,
        rec.metadata.get("controller").map(String::as_str),
    ) {
        (Some(c), _) => c.clone(),
        (None, Some("pid")) => ControllerChoice::Pid,
        (None, Some("fuzzy")) => ControllerChoice::Fuzzy,
        (None, Some(_)) if !rec.metadata.get("model").is_none_or(|m| m.is_empty()) => {
            ControllerChoice::Model(rec.metadata["model"].clone())
        }
        _ => {
            return Err(InputError(format!(
                "{} names no controller (a frames-only recording?): pass --model M or \
                 --controller pid|fuzzy",
                args.file.display()
            ))
            .into());
        }
    };
    let mut ctrl = build_controller(&choice, &cfg)?;
    let label = match &choice {
        ControllerChoice::Model(m) => m.clone(),
        _ => ctrl.label(),
    };
    let calib = Calibration::from_config(&cfg.camera);
    let mut pipe = Pipeline::new(calib, &cfg.vision);
    let mut out_rec = match &args.out {
        Some(p) => Some(Recorder::create(
            p,
            crate::record::metadata(
                &cfg,
                &ctrl.label(),
                match &choice {
                    ControllerChoice::Model(m) => Some(m.as_str()),
                    _ => None,
                },
            ),
        )?),
        None => None,
    };
    let mut sums = [0.0f64; 21];
    let mut maxs = [0.0f64; 21];
    let mut counts = [0usize; 21];
    let (mut steps, mut lost_mismatches, mut episodes) = (0usize, 0usize, 0usize);

    if rec.has_steps() {
        for ep in &rec.episodes {
            // An episode the file cut short (truncated) is replayed as far as it goes.
            episodes += 1;
            ctrl.reset();
            if let Some(o) = out_rec.as_mut() {
                o.episode(
                    ep.steps.first().map_or(0.0, |s| s.log_time as f64 * 1e-9),
                    ep.start.clone(),
                )?;
            }
            for s in &ep.steps {
                let what = format!("episode {} step {}", s.msg.episode, s.msg.step);
                let Some(bytes) = &s.image else {
                    bail!("{}: {what} has no camera frame", args.file.display());
                };
                let frame = decode_frame(bytes, &calib, &what, &args.file)?;
                let m = s.msg.measured;
                let p = pipe.process(&frame, m.v_x, m.v_w);
                let out = ctrl.step(p.state.as_ref());
                steps += 1;
                if p.state.is_some() != s.msg.state.is_some() {
                    lost_mismatches += 1;
                }
                let got = values(
                    p.state.as_ref().map(|s| &s.0),
                    &out.gains,
                    &Command {
                        v_x: out.v,
                        w: out.w,
                    },
                );
                let want = values(s.msg.state.as_ref(), &s.msg.gains, &s.msg.command);
                for k in 0..21 {
                    if let (Some(a), Some(b)) = (got[k], want[k]) {
                        let d = (a - b).abs();
                        sums[k] += d;
                        counts[k] += 1;
                        maxs[k] = maxs[k].max(if d.is_nan() { f64::INFINITY } else { d });
                    }
                }
                if let Some(o) = out_rec.as_mut() {
                    o.step(StepJob {
                        frame: None,
                        top: None,
                        log_t: s.log_time as f64 * 1e-9,
                        msg: StepMsg::from_output(
                            s.msg.episode,
                            s.msg.step,
                            s.msg.t,
                            m,
                            p.state.as_ref(),
                            &out,
                        ),
                    })?;
                }
            }
        }
    } else {
        if rec.frames.is_empty() {
            return Err(InputError(format!(
                "{} holds no frames on {} (topics: {})",
                args.file.display(),
                crate::record::msg::CAMERA,
                rec.topics.keys().cloned().collect::<Vec<_>>().join(", ")
            ))
            .into());
        }
        episodes = 1;
        ctrl.reset();
        let t0 = rec.frames[0].log_time;
        let mut last = Velocity::default();
        if let Some(o) = out_rec.as_mut() {
            o.episode(
                0.0,
                EpisodeMsg {
                    episode: 1,
                    event: "start".into(),
                    path: String::new(),
                    controller: label.clone(),
                    seed: 0,
                    metrics: None,
                },
            )?;
        }
        for (i, f) in rec.frames.iter().enumerate() {
            let frame = decode_frame(&f.image, &calib, &format!("frame {}", i + 1), &args.file)?;
            let m = f.velocity.unwrap_or(last);
            let p = pipe.process(&frame, m.v_x, m.v_w);
            let out = ctrl.step(p.state.as_ref());
            last = Velocity {
                v_x: out.v,
                v_w: out.w,
            };
            steps += 1;
            let t = (f.log_time - t0) as f64 * 1e-9;
            if let Some(o) = out_rec.as_mut() {
                o.step(StepJob {
                    frame: None,
                    top: None,
                    log_t: t,
                    msg: StepMsg::from_output(1, i as u32 + 1, t, m, p.state.as_ref(), &out),
                })?;
            }
        }
    }
    if let Some(o) = out_rec {
        let path = o.path().to_path_buf();
        let bytes = o.finish()?;
        eprintln!("wrote {} ({:.1} kB)", path.display(), bytes as f64 / 1e3);
    }
    let compared = rec.has_steps();
    let fields: Vec<(String, FieldDiff)> = FIELDS
        .iter()
        .enumerate()
        .map(|(k, n)| {
            (
                n.to_string(),
                FieldDiff {
                    max: maxs[k],
                    mean: if counts[k] > 0 {
                        sums[k] / counts[k] as f64
                    } else {
                        0.0
                    },
                },
            )
        })
        .collect();
    let worst = fields
        .iter()
        .max_by(|a, b| a.1.max.total_cmp(&b.1.max))
        .cloned()
        .unwrap_or_default();
    let pass = !compared || (worst.1.max <= args.tolerance && lost_mismatches == 0);
    let report = Report {
        file: args.file.clone(),
        controller: label,
        episodes,
        steps,
        lost_mismatches,
        fields,
        tolerance: args.tolerance,
        pass,
        truncated: rec.truncated.clone(),
    };
    print_report(&report, compared, args.json);
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&report).context("encoding the report")?
        );
    }
    if !pass {
        return Err(crate::error::CheckFailed(format!(
            "replay of {} differs from the recording: {} max |diff| {:.3e} > tolerance {:.1e}, {} \
             steps where only one side lost the line",
            args.file.display(),
            worst.0,
            worst.1.max,
            args.tolerance,
            lost_mismatches
        ))
        .into());
    }
    Ok(())
}

fn print_report(r: &Report, compared: bool, to_stderr: bool) {
    let mut t = format!(
        "{}: {} episode(s), {} steps replayed with {}{}\n",
        r.file.display(),
        r.episodes,
        r.steps,
        r.controller,
        r.truncated
            .as_ref()
            .map_or(String::new(), |w| format!(" (truncated: {w})"))
    );
    if compared {
        t.push_str(&format!(
            "{:<8} {:>12} {:>12}\n",
            "field", "max |diff|", "mean |diff|"
        ));
        for (n, d) in &r.fields {
            t.push_str(&format!("{n:<8} {:>12.3e} {:>12.3e}\n", d.max, d.mean));
        }
        t.push_str(&format!(
            "line lost on one side only: {} steps; tolerance {:.1e}: {}\n",
            r.lost_mismatches,
            r.tolerance,
            if r.pass { "pass" } else { "FAIL" }
        ));
    } else {
        t.push_str("frames-only recording: nothing to compare (use -o to keep the commands)\n");
    }
    if to_stderr {
        eprint!("{t}");
    } else {
        print!("{t}");
    }
}
