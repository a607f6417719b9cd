//! Replay as a library: vision and a controller open-loop on a recording's frames.
//!
//! On a sacpid recording ([`replay_steps`]) each step's frame goes through the vision
//! pipeline with the recorded odometry, the controller answers it, and state, gains and
//! command are compared with what was recorded, field by field ([`Diffs`]). On a frames-only
//! file (a real robot's log, [`replay_frames`]) the controller runs on every frame; without
//! `/robot/velocity`, the odometry fed to vision is the previous command (as if the robot
//! tracked it exactly), which only affects e_c through c_robot = w / v.

use super::ControllerChoice;
use crate::camera::Calibration;
use crate::config::{Config, Overrides};
use crate::control::{Controller, FixedPid, FuzzyPid};
use crate::error::InputError;
use crate::record::msg::{Command, EpisodeMsg, StepMsg, Velocity};
use crate::record::reader::Recording;
use crate::record::{Recorder, StepJob, reader};
use crate::vision::Pipeline;
use anyhow::{Result, bail};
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
    /// False for a frames-only recording (nothing to compare).
    pub compared: bool,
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
    Ok(crate::vision::frame::pad_to_aspect(&img, calib.width as f64 / calib.height as f64).0)
}

fn build_controller(choice: &ControllerChoice, cfg: &Config) -> Result<Box<dyn Controller>> {
    Ok(match choice {
        ControllerChoice::Pid => Box::new(FixedPid::new(&cfg.control)),
        ControllerChoice::Fuzzy => Box::new(FuzzyPid::new(&cfg.control)),
        ControllerChoice::Model(m) => Box::new(crate::sac::Model::open(m)?.controller(cfg)?),
    })
}

/// Running sums of the per-field differences.
#[derive(Debug, Clone, Default)]
pub struct Diffs {
    sums: [f64; 21],
    maxs: [f64; 21],
    counts: [usize; 21],
    /// Steps compared.
    pub steps: usize,
    /// Steps where one side lost the line and the other did not.
    pub lost_mismatches: usize,
}

impl Diffs {
    /// Add one step: what the replay computed against what was recorded.
    pub fn add(&mut self, got: &[Option<f64>; 21], want: &[Option<f64>; 21], lost_mismatch: bool) {
        self.steps += 1;
        self.lost_mismatches += usize::from(lost_mismatch);
        for k in 0..21 {
            if let (Some(a), Some(b)) = (got[k], want[k]) {
                let d = (a - b).abs();
                self.sums[k] += d;
                self.counts[k] += 1;
                self.maxs[k] = self.maxs[k].max(if d.is_nan() { f64::INFINITY } else { d });
            }
        }
    }

    /// Max and mean |difference| per field of [`FIELDS`].
    pub fn fields(&self) -> Vec<(String, FieldDiff)> {
        FIELDS
            .iter()
            .enumerate()
            .map(|(k, n)| {
                let mean = if self.counts[k] > 0 {
                    self.sums[k] / self.counts[k] as f64
                } else {
                    0.0
                };
                let d = FieldDiff {
                    max: self.maxs[k],
                    mean,
                };
                (n.to_string(), d)
            })
            .collect()
    }
}

/// What a replay runs with: the resolved config, the controller, vision, the output file.
pub struct Session {
    pub cfg: Config,
    pub label: String,
    ctrl: Box<dyn Controller>,
    calib: Calibration,
    pipe: Pipeline,
    out: Option<Recorder>,
    file: PathBuf,
}

/// The controller a replay runs: `--model`/`--controller`, else the one the recording names.
fn choose_controller(rec: &Recording, args: &ReplayArgs) -> Result<ControllerChoice> {
    let meta = |k: &str| rec.metadata.get(k).map(String::as_str);
    Ok(match (&args.controller, meta("controller")) {
        (Some(c), _) => c.clone(),
        (None, Some("pid")) => ControllerChoice::Pid,
        (None, Some("fuzzy")) => ControllerChoice::Fuzzy,
        (None, Some(_)) if !meta("model").is_none_or(str::is_empty) => {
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
    })
}

/// Step 1: open the recording (refusing a truncated one unless allowed), resolve its config
/// with the user's overrides, build the controller, vision and the output recording.
pub fn open(cli_cfg: &Config, args: &ReplayArgs) -> Result<(Recording, Session)> {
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
    // The recording's config; for a robot's log (none recorded) with a model, the model's own
    // config, as `eval --model` and `drive --model` run it; else the command line's.
    let cfg = match (reader::config(&rec)?, &args.controller) {
        (Some(c), _) => args
            .overrides
            .apply(&c, &format!("config of {}", args.file.display()))?,
        (None, Some(ControllerChoice::Model(m))) => {
            let model = crate::sac::Model::open(m)?;
            let origin = format!("model config {}", model.dir.join("config.toml").display());
            args.overrides.apply(&model.config, &origin)?
        }
        (None, _) => cli_cfg.clone(),
    };
    let choice = choose_controller(&rec, args)?;
    let ctrl = build_controller(&choice, &cfg)?;
    let model = match &choice {
        ControllerChoice::Model(m) => Some(m.as_str()),
        _ => None,
    };
    let label = model.map_or_else(|| ctrl.label(), str::to_string);
    let out = match &args.out {
        Some(p) => Some(Recorder::create(
            p,
            crate::record::metadata(&cfg, &ctrl.label(), model),
        )?),
        None => None,
    };
    let calib = Calibration::from_config(&cfg.camera);
    let session = Session {
        pipe: Pipeline::new(calib, &cfg.vision),
        calib,
        cfg,
        label,
        ctrl,
        out,
        file: args.file.clone(),
    };
    Ok((rec, session))
}

/// Step 2a: a sacpid recording, episode by episode: recompute every step and compare.
pub fn replay_steps(s: &mut Session, rec: &Recording, diffs: &mut Diffs) -> Result<usize> {
    for ep in &rec.episodes {
        // An episode the file cut short (truncated) is replayed as far as it goes.
        s.ctrl.reset();
        if let Some(o) = s.out.as_mut() {
            let t0 = ep.steps.first().map_or(0.0, |st| st.log_time as f64 * 1e-9);
            o.episode(t0, ep.start.clone())?;
        }
        for st in &ep.steps {
            let what = format!("episode {} step {}", st.msg.episode, st.msg.step);
            let Some(bytes) = &st.image else {
                bail!("{}: {what} has no camera frame", s.file.display());
            };
            let frame = decode_frame(bytes, &s.calib, &what, &s.file)?;
            let m = st.msg.measured;
            let p = s.pipe.process(&frame, m.v_x, m.v_w);
            let out = s.ctrl.step(p.state.as_ref());
            let cmd = Command {
                v_x: out.v,
                w: out.w,
            };
            let got = values(p.state.as_ref().map(|x| &x.0), &out.gains, &cmd);
            let want = values(st.msg.state.as_ref(), &st.msg.gains, &st.msg.command);
            diffs.add(&got, &want, p.state.is_some() != st.msg.state.is_some());
            if let Some(o) = s.out.as_mut() {
                let msg = StepMsg::from_output(
                    st.msg.episode,
                    st.msg.step,
                    st.msg.t,
                    m,
                    p.state.as_ref(),
                    &out,
                );
                o.step(StepJob {
                    frame: None,
                    top: None,
                    log_t: st.log_time as f64 * 1e-9,
                    msg,
                })?;
            }
        }
    }
    Ok(rec.episodes.len())
}

/// Step 2b: a frames-only recording (a real robot's camera log): the commands the controller
/// would have sent, one episode. Returns the frames replayed.
pub fn replay_frames(s: &mut Session, rec: &Recording) -> Result<usize> {
    if rec.frames.is_empty() {
        return Err(InputError(format!(
            "{} holds no frames on {} (topics: {})",
            s.file.display(),
            crate::record::msg::CAMERA,
            rec.topics.keys().cloned().collect::<Vec<_>>().join(", ")
        ))
        .into());
    }
    s.ctrl.reset();
    let t0 = rec.frames[0].log_time;
    let mut last = Velocity::default();
    if let Some(o) = s.out.as_mut() {
        let start = EpisodeMsg {
            episode: 1,
            event: "start".into(),
            path: String::new(),
            controller: s.label.clone(),
            seed: 0,
            metrics: None,
        };
        o.episode(0.0, start)?;
    }
    for (i, f) in rec.frames.iter().enumerate() {
        let frame = decode_frame(&f.image, &s.calib, &format!("frame {}", i + 1), &s.file)?;
        let m = f.velocity.unwrap_or(last);
        let p = s.pipe.process(&frame, m.v_x, m.v_w);
        let out = s.ctrl.step(p.state.as_ref());
        last = Velocity {
            v_x: out.v,
            v_w: out.w,
        };
        let t = (f.log_time - t0) as f64 * 1e-9;
        if let Some(o) = s.out.as_mut() {
            let msg = StepMsg::from_output(1, i as u32 + 1, t, m, p.state.as_ref(), &out);
            o.step(StepJob {
                frame: None,
                top: None,
                log_t: t,
                msg,
            })?;
        }
    }
    Ok(rec.frames.len())
}

/// Replay `args.file`: open, recompute (and compare, on a sacpid recording), close the
/// output, and report. The caller decides what a failed comparison means.
pub fn run(cli_cfg: &Config, args: &ReplayArgs) -> Result<Report> {
    let (rec, mut s) = open(cli_cfg, args)?;
    let compared = rec.has_steps();
    let mut diffs = Diffs::default();
    let (episodes, steps) = if compared {
        let e = replay_steps(&mut s, &rec, &mut diffs)?;
        (e, diffs.steps)
    } else {
        (1, replay_frames(&mut s, &rec)?)
    };
    if let Some(o) = s.out.take() {
        let path = o.path().to_path_buf();
        let bytes = o.finish()?;
        eprintln!("wrote {} ({:.1} kB)", path.display(), bytes as f64 / 1e3);
    }
    let fields = diffs.fields();
    let worst = fields.iter().map(|f| f.1.max).fold(0.0, f64::max);
    Ok(Report {
        file: args.file.clone(),
        controller: s.label,
        episodes,
        steps,
        lost_mismatches: diffs.lost_mismatches,
        pass: !compared || (worst <= args.tolerance && diffs.lost_mismatches == 0),
        compared,
        fields,
        tolerance: args.tolerance,
        truncated: rec.truncated.clone(),
    })
}
