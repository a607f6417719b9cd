//! Replay as a library: vision and a controller open-loop on a recording's frames, read as
//! a stream (memory bounded by a chunk, not the file; [`crate::record::items`]).
//!
//! On a sacpid recording (`Session::replay_step`) each step's frame goes through the vision
//! pipeline with the recorded odometry, the controller answers it, and state, gains and
//! command are compared with what was recorded, field by field ([`Diffs`]). On a frames-only
//! file (a real robot's log, `Session::replay_frame`) the controller runs on every frame; without
//! `/robot/velocity`, the odometry fed to vision is the previous command (as if the robot
//! tracked it exactly), which only affects e_c through c_robot = w / v.

use super::ControllerChoice;
use crate::camera::Calibration;
use crate::config::{Config, Overrides};
use crate::control::{Controller, FixedPid, FuzzyPid};
use crate::error::InputError;
use crate::record::items::{Item, Items, RecFrame, RecStep, Topics};
use crate::record::msg::{Command, EpisodeMsg, StepMsg, Velocity};
use crate::record::{Recorder, StepJob, stream};
use crate::vision::{Perception, Pipeline};
use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::collections::BTreeMap;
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
    /// `--image-topic`, `--velocity-topic` (None: found in the file).
    pub topics: Topics,
    /// Write each frame's vision debug picture, as the pipeline saw it in sequence (with
    /// the previous frames' memory), into this folder.
    pub debug_frames: Option<PathBuf>,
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

fn decode_frame(bytes: &[u8], what: &str, file: &Path) -> Result<image::RgbImage> {
    let img = image::load_from_memory(bytes)
        .map_err(|e| InputError(format!("{}: {what}: bad image: {e}", file.display())))?
        .to_rgb8();
    // Frames of another aspect are padded, never stretched, by the pipeline.
    Ok(img)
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
    pipe: Pipeline,
    out: Option<Recorder>,
    file: PathBuf,
    debug_frames: Option<PathBuf>,
}

/// The controller a replay runs: `--model`/`--controller`, else the one the recording names.
fn choose_controller(
    meta: &BTreeMap<String, String>,
    args: &ReplayArgs,
) -> Result<ControllerChoice> {
    let get = |k: &str| meta.get(k).map(String::as_str);
    Ok(match (&args.controller, get("controller")) {
        (Some(c), _) => c.clone(),
        (None, Some("pid")) => ControllerChoice::Pid,
        (None, Some("fuzzy")) => ControllerChoice::Fuzzy,
        (None, Some(_)) if !get("model").is_none_or(str::is_empty) => {
            ControllerChoice::Model(meta["model"].clone())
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

/// The resolved config: the recording's; for a robot's log (none recorded) with a model, the
/// model's own, as `eval --model` and `drive --model` run it; else the command line's.
fn resolve_config(
    cli_cfg: &Config,
    meta: &BTreeMap<String, String>,
    args: &ReplayArgs,
) -> Result<Config> {
    let recorded = match meta.get("config") {
        Some(text) => {
            let name = format!("{} (metadata `config`)", args.file.display());
            Some(Config::from_toml_str(text, &name)?)
        }
        None => None,
    };
    Ok(match (recorded, &args.controller) {
        (Some(c), _) => args
            .overrides
            .apply(&c, &format!("config of {}", args.file.display()))?,
        (None, Some(ControllerChoice::Model(m))) => {
            let model = crate::sac::Model::open(m)?;
            let origin = format!("model config {}", model.dir.join("config.toml").display());
            args.overrides.apply(&model.config, &origin)?
        }
        (None, _) => cli_cfg.clone(),
    })
}

/// Step 1: open the recording as a stream (refusing a cut one unless allowed), read its
/// metadata, resolve the config, build the controller, vision and the output recording.
/// Returns the stream, the first item after the metadata, and the session.
pub fn open(cli_cfg: &Config, args: &ReplayArgs) -> Result<(Items, Option<Item>, Session)> {
    let mut items = Items::open(&args.file, &args.topics)?;
    if !stream::is_complete(&args.file)? && !args.allow_truncated {
        return Err(InputError(format!(
            "{} is truncated (no MCAP end magic: the file was cut short); a run killed \
             mid-recording leaves such a file (named .part): pass --allow-truncated to replay \
             the complete episodes in it",
            args.file.display()
        ))
        .into());
    }
    let mut meta = BTreeMap::new();
    let first = loop {
        match items.next_item()? {
            Some(Item::Metadata(m)) => meta = m,
            other => break other,
        }
    };
    let cfg = resolve_config(cli_cfg, &meta, args)?;
    let choice = choose_controller(&meta, args)?;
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
        pipe: Pipeline::new(calib, &cfg.vision).with_frame_period(cfg.sim.control_period),
        cfg,
        label,
        ctrl,
        out,
        file: args.file.clone(),
        debug_frames: args.debug_frames.clone(),
    };
    if let Some(dir) = &args.debug_frames {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating --debug-frames folder {}", dir.display()))?;
    }
    Ok((items, first, session))
}

/// Counts of a replay.
#[derive(Default)]
struct Counts {
    episodes: usize,
    steps: usize,
    frames: usize,
    /// An episode start whose first step has not come yet (its log time starts it).
    pending_start: Option<EpisodeMsg>,
    /// The velocity fed to vision on a robot's log without one: the previous command.
    last: Velocity,
}

impl Session {
    /// With `--debug-frames DIR`: the debug picture of the frame just processed, DIR/`name`.
    fn debug_picture(&self, frame: &image::RgbImage, p: &Perception, name: &str) -> Result<()> {
        let Some(dir) = &self.debug_frames else {
            return Ok(());
        };
        let aspect = self.cfg.camera.width as f64 / self.cfg.camera.height as f64;
        let shown = crate::camera::frame::pad_to_aspect(frame, aspect).0;
        let dbg = crate::report::vision_debug::compose(&shown, &self.pipe, p);
        crate::atomic::write_png(&dir.join(name), &dbg)
    }

    /// Step 2a: one recorded step: recompute it from its frame and compare.
    fn replay_step(&mut self, st: &RecStep, c: &mut Counts, diffs: &mut Diffs) -> Result<()> {
        if let (Some(o), Some(start)) = (self.out.as_mut(), c.pending_start.take()) {
            o.episode(st.log_time as f64 * 1e-9, start)?;
        }
        let what = format!("episode {} step {}", st.msg.episode, st.msg.step);
        let Some(bytes) = &st.image else {
            bail!("{}: {what} has no camera frame", self.file.display());
        };
        let frame = decode_frame(bytes, &what, &self.file)?;
        let m = st.msg.measured;
        let p = self.pipe.process(&frame, m.v_x, m.v_w);
        let name = format!("ep{:03}-step{:04}.png", st.msg.episode, st.msg.step);
        self.debug_picture(&frame, &p, &name)?;
        let out = self.ctrl.step(p.state.as_ref());
        let cmd = Command {
            v_x: out.v,
            w: out.w,
        };
        let got = values(p.state.as_ref().map(|x| &x.0), &out.gains, &cmd);
        let want = values(st.msg.state.as_ref(), &st.msg.gains, &st.msg.command);
        diffs.add(&got, &want, p.state.is_some() != st.msg.state.is_some());
        c.steps += 1;
        if let Some(o) = self.out.as_mut() {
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
        Ok(())
    }

    /// Step 2b: one frame of a robot's log: the command the controller would have sent.
    fn replay_frame(&mut self, f: &RecFrame, t0: u64, c: &mut Counts) -> Result<()> {
        if c.frames == 0 {
            self.ctrl.reset();
            c.episodes = 1;
            if let Some(o) = self.out.as_mut() {
                let start = EpisodeMsg {
                    episode: 1,
                    event: "start".into(),
                    path: String::new(),
                    controller: self.label.clone(),
                    seed: 0,
                    metrics: None,
                };
                o.episode(0.0, start)?;
            }
        }
        c.frames += 1;
        let frame = decode_frame(&f.image, &format!("frame {}", c.frames), &self.file)?;
        let m = f.velocity.unwrap_or(c.last);
        let p = self.pipe.process(&frame, m.v_x, m.v_w);
        self.debug_picture(&frame, &p, &format!("frame{:05}.png", c.frames))?;
        let out = self.ctrl.step(p.state.as_ref());
        c.last = Velocity {
            v_x: out.v,
            v_w: out.w,
        };
        let t = f.log_time.saturating_sub(t0) as f64 * 1e-9;
        if let Some(o) = self.out.as_mut() {
            let msg = StepMsg::from_output(1, c.frames as u32, t, m, p.state.as_ref(), &out);
            o.step(StepJob {
                frame: None,
                top: None,
                log_t: t,
                msg,
            })?;
        }
        Ok(())
    }
}

/// Replay `args.file` as a stream: recompute (and compare, on a sacpid recording) item by
/// item, close the output, and report. The caller decides what a failed comparison means.
pub fn run(cli_cfg: &Config, args: &ReplayArgs) -> Result<Report> {
    let (mut items, first, mut s) = open(cli_cfg, args)?;
    let mut diffs = Diffs::default();
    let mut c = Counts::default();
    // The first frame or step decides: a sacpid recording (steps) or a robot's log (frames).
    let mut compared: Option<bool> = None;
    let mut t0 = None;
    let mut next = first;
    while let Some(it) = next {
        match it {
            Item::EpisodeStart(e) => {
                s.ctrl.reset();
                c.episodes += 1;
                c.pending_start = Some(e);
            }
            Item::Step(st) if compared != Some(false) => {
                compared = Some(true);
                s.replay_step(&st, &mut c, &mut diffs)?;
            }
            Item::Frame(f) if compared != Some(true) => {
                compared = Some(false);
                let t0 = *t0.get_or_insert(f.log_time);
                s.replay_frame(&f, t0, &mut c)?;
            }
            _ => {}
        }
        next = items.next_item()?;
    }
    let compared = compared.unwrap_or(false);
    if !compared && c.frames == 0 {
        return Err(InputError(format!(
            "{} holds no frames on {} (topics: {})",
            args.file.display(),
            crate::record::msg::CAMERA,
            items.topics.keys().cloned().collect::<Vec<_>>().join(", ")
        ))
        .into());
    }
    if let Some(o) = s.out.take() {
        let path = o.path().to_path_buf();
        let bytes = o.finish()?;
        eprintln!("wrote {} ({:.1} kB)", path.display(), bytes as f64 / 1e3);
    }
    let fields = diffs.fields();
    let worst = fields.iter().map(|f| f.1.max).fold(0.0, f64::max);
    let truncated = (!stream::is_complete(&args.file)?).then(|| {
        let why = items.cut.clone().unwrap_or_default();
        format!("no MCAP end magic: the file was cut short; {why}")
    });
    Ok(Report {
        file: args.file.clone(),
        controller: s.label,
        episodes: c.episodes,
        steps: if compared { c.steps } else { c.frames },
        lost_mismatches: diffs.lost_mismatches,
        pass: !compared || (worst <= args.tolerance && diffs.lost_mismatches == 0),
        compared,
        fields,
        tolerance: args.tolerance,
        truncated,
    })
}
