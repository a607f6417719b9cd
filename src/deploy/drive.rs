//! The drive loop: one frame in, one command out, through the same vision pipeline and
//! controller as the simulator, behind the safety rules of [`super::guard`]. Named steps:
//! [`Drive::wait`] (the next source event, the watchdog, Ctrl-C / SIGTERM),
//! [`Drive::on_frame`] (decode, vision, controller, guard, send) and [`Drive::finish`]
//! (the stop, the report). The stop is the last message on the wire on every exit path:
//! [`Wire`] sends one when it is dropped after anything else.

use super::guard::{Guard, Limits, Verdict};
use super::sink::Sink;
use super::source::{Event, Source};
use super::wire::ToRobot;
use crate::camera::Calibration;
use crate::control::Controller;
use crate::vision::Pipeline;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::{Duration, Instant};

/// The time between frames the vision carries its line memory over is the measured one,
/// clamped to this range, s (a replayed file can deliver frames back to back).
const MIN_FRAME_PERIOD: f64 = 0.01;
const MAX_FRAME_PERIOD: f64 = 0.5;

/// Where the odometry in the state comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OdomMode {
    /// The robot's latest odometry (the sink's, or the recording's for `mcap:`).
    Robot,
    /// The previous command sent, as `replay` does without `/robot/velocity`.
    Cmd,
}

/// How a drive runs (besides its source, sink and controller).
#[derive(Debug, Clone)]
pub struct DriveSpec {
    pub limits: Limits,
    pub odom: OdomMode,
    /// A stop when no frame arrived for this long.
    pub watchdog: Duration,
    /// End after this many frames (None: until the stream ends).
    pub frames: Option<u64>,
    /// Send only stops; print the commands it would have sent.
    pub dry_run: bool,
    /// Record every frame with its state, gains and command (`sacpid replay` reads it).
    pub record: Option<std::path::PathBuf>,
}

/// What a drive did (printed on exit; `--json`).
#[derive(Debug, Clone, Default, Serialize)]
pub struct DriveReport {
    pub frames: u64,
    /// Frames without a line.
    pub lost_frames: u64,
    /// Truncated or corrupt images (skipped, counted as lost frames).
    pub bad_frames: u64,
    pub commands: u64,
    /// Stops sent, by reason.
    pub stops: BTreeMap<String, u64>,
    /// Why the run ended: `end`, `frames`, `interrupt`, `error`.
    pub ended: String,
    /// Complete frame to command sent, ms.
    pub latency_ms: Latency,
    pub bad_odometry: u64,
}

/// Percentiles of the frame-to-command latency, ms.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Latency {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

impl Latency {
    pub fn of(samples: &mut [f64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        samples.sort_by(f64::total_cmp);
        let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
        Self {
            p50: at(0.5),
            p99: at(0.99),
            max: samples[samples.len() - 1],
        }
    }
}

/// The sink with the message counter; sends a stop when dropped after anything else.
pub struct Wire {
    sink: Sink,
    seq: u64,
    t0: Instant,
    last_was_stop: bool,
    pub report: DriveReport,
}

impl Wire {
    pub fn new(sink: Sink) -> Self {
        Self {
            sink,
            seq: 0,
            t0: Instant::now(),
            last_was_stop: false,
            report: DriveReport::default(),
        }
    }

    /// Seconds since drive started.
    pub fn t(&self) -> f64 {
        self.t0.elapsed().as_secs_f64()
    }

    pub fn command(&mut self, v: f64, w: f64, frame: u64) -> std::io::Result<()> {
        let m = ToRobot::Command {
            seq: self.seq,
            t: self.t(),
            v,
            w,
            frame: Some(frame),
        };
        self.report.commands += 1;
        self.send(&m)
    }

    pub fn stop(&mut self, why: &str, frame: Option<u64>) -> std::io::Result<()> {
        let m = ToRobot::Stop {
            seq: self.seq,
            t: self.t(),
            stop: true,
            why: Some(why.to_string()),
            frame,
        };
        *self.report.stops.entry(why.to_string()).or_insert(0) += 1;
        self.send(&m)
    }

    fn send(&mut self, m: &ToRobot) -> std::io::Result<()> {
        self.seq += 1;
        self.last_was_stop = m.is_stop();
        self.sink.send(m)
    }

    pub fn sink(&mut self) -> &mut Sink {
        &mut self.sink
    }
}

impl Drop for Wire {
    fn drop(&mut self) {
        if !self.last_was_stop {
            let _ = self.stop("error", None);
        }
    }
}

/// One drive: source, wire, vision, controller, guard.
pub struct Drive<'a> {
    pub spec: DriveSpec,
    pub source: Source,
    pub wire: Wire,
    pub pipe: Pipeline,
    pub calib: Calibration,
    pub ctrl: &'a mut dyn Controller,
    guard: Guard,
    /// The odometry for the next frame's state, (v m/s, w rad/s).
    odom: (f64, f64),
    /// When the last frame arrived: the vision's frame period is the time since.
    last_frame: Option<Instant>,
    /// When the watchdog fires next (a complete frame pushes it back).
    next_watchdog: Instant,
    /// No complete frame within the watchdog period: only stops go out.
    watchdog_fired: bool,
    latency: Vec<f64>,
    rec: Option<crate::record::Recorder>,
}

/// What [`Drive::wait`] found.
enum Wait {
    Event(Event),
    Watchdog,
    Interrupt,
}

impl<'a> Drive<'a> {
    pub fn new(
        spec: DriveSpec,
        source: Source,
        wire: Wire,
        calib: Calibration,
        vision: &crate::config::VisionConfig,
        ctrl: &'a mut dyn Controller,
    ) -> Self {
        ctrl.reset();
        Self {
            next_watchdog: Instant::now() + spec.watchdog,
            guard: Guard::new(spec.limits),
            spec,
            source,
            wire,
            pipe: Pipeline::new(calib, vision),
            calib,
            ctrl,
            odom: (0.0, 0.0),
            last_frame: None,
            watchdog_fired: false,
            latency: Vec::new(),
            rec: None,
        }
    }

    /// Record to `--record` (metadata: the resolved config and the controller).
    pub fn record_to(
        &mut self,
        cfg: &crate::config::Config,
        model: Option<&str>,
    ) -> anyhow::Result<()> {
        if let Some(p) = &self.spec.record {
            let label = model.map_or_else(|| self.ctrl.label(), str::to_string);
            let mut r =
                crate::record::Recorder::create(p, crate::record::metadata(cfg, &label, model))?;
            let start = crate::record::msg::EpisodeMsg {
                episode: 1,
                event: "start".into(),
                path: String::new(),
                controller: label,
                seed: 0,
                metrics: None,
            };
            r.episode(0.0, start)?;
            self.rec = Some(r);
        }
        Ok(())
    }

    /// Run until the stream ends, `--frames` are done, Ctrl-C / SIGTERM, or an error.
    pub fn run(mut self, stop: &AtomicBool) -> anyhow::Result<DriveReport> {
        let ended = loop {
            match self.wait(stop) {
                Wait::Interrupt => break "interrupt",
                Wait::Watchdog => self.on_watchdog()?,
                Wait::Event(Event::End) => break "end",
                Wait::Event(Event::Failed(why)) => {
                    self.finish("error")?;
                    anyhow::bail!("{why}");
                }
                Wait::Event(Event::Bad(why)) => self.on_bad(&why)?,
                Wait::Event(Event::Frame { bytes, at, odom }) => self.on_frame(&bytes, at, odom)?,
            }
            if self
                .spec
                .frames
                .is_some_and(|n| self.wire.report.frames >= n)
            {
                break "frames";
            }
        };
        self.finish(ended)
    }

    /// Step 1: the next event, in slices of 20 ms so that Ctrl-C and the watchdog are seen.
    fn wait(&mut self, stop: &AtomicBool) -> Wait {
        loop {
            if stop.load(Ordering::SeqCst) {
                return Wait::Interrupt;
            }
            let now = Instant::now();
            if now >= self.next_watchdog {
                return Wait::Watchdog;
            }
            let slice = (self.next_watchdog - now).min(Duration::from_millis(20));
            match self.source.events.recv_timeout(slice) {
                Ok(ev) => return Wait::Event(ev),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return Wait::Event(Event::End),
            }
        }
    }

    /// No complete frame for `--watchdog`: stop (again every period while none comes), and
    /// ramp up again when frames return.
    fn on_watchdog(&mut self) -> std::io::Result<()> {
        self.watchdog_fired = true;
        self.next_watchdog += self.spec.watchdog;
        self.guard.standstill();
        self.wire.stop("watchdog", None)
    }

    /// A truncated or corrupt image: counted, and a lost frame for the guard. While the
    /// watchdog holds the robot (no good frame in time) it is answered with a stop.
    fn on_bad(&mut self, why: &str) -> std::io::Result<()> {
        eprintln!("drive: skipped {why}");
        self.wire.report.bad_frames += 1;
        let frame = self.wire.report.frames;
        self.wire.report.frames += 1;
        self.wire.report.lost_frames += 1;
        if self.watchdog_fired {
            return self.wire.stop("watchdog", Some(frame));
        }
        let out = self.ctrl.step(None);
        self.send(frame, false, out.v, out.w, Instant::now())
    }

    /// Step 2: one frame: decode (padded to the pipeline's aspect), vision with the odometry,
    /// the controller, the guard, the message.
    fn on_frame(
        &mut self,
        bytes: &[u8],
        at: Instant,
        recorded: Option<crate::record::msg::Velocity>,
    ) -> anyhow::Result<()> {
        let img = match image::load_from_memory(bytes) {
            Ok(i) => i.to_rgb8(),
            Err(e) => return Ok(self.on_bad(&format!("a frame that does not decode ({e})"))?),
        };
        self.next_watchdog = at + self.spec.watchdog;
        self.watchdog_fired = false;
        let frame_no = self.wire.report.frames;
        self.wire.report.frames += 1;
        // A frame of another size or aspect is padded and resized by the pipeline.
        let mut bad = 0;
        if let (OdomMode::Robot, Some(o)) =
            (self.spec.odom, self.wire.sink().poll_odometry(&mut bad))
        {
            self.odom = (o.v, o.w);
        }
        self.wire.report.bad_odometry += bad;
        if let (OdomMode::Robot, Some(r)) = (self.spec.odom, recorded) {
            self.odom = (r.v_x, r.v_w);
        }
        let (v, w) = self.odom;
        if let Some(last) = self.last_frame.replace(at) {
            let dt = at.saturating_duration_since(last).as_secs_f64();
            self.pipe
                .set_frame_period(dt.clamp(MIN_FRAME_PERIOD, MAX_FRAME_PERIOD));
        }
        let p = self.pipe.process(&img, v, w);
        let seen = p.state.is_some();
        self.wire.report.lost_frames += u64::from(!seen);
        let out = self.ctrl.step(p.state.as_ref());
        self.send(frame_no, seen, out.v, out.w, at)?;
        if let Some(r) = self.rec.as_mut() {
            let t = self.wire.t();
            let measured = crate::record::msg::Velocity { v_x: v, v_w: w };
            let msg = crate::record::msg::StepMsg::from_output(
                1,
                frame_no as u32 + 1,
                t,
                measured,
                p.state.as_ref(),
                &out,
            );
            r.step(crate::record::StepJob {
                frame: Some(img),
                top: None,
                log_t: t,
                msg,
            })?;
        }
        Ok(())
    }

    /// Step 3: the guard's verdict on (v, w) goes on the wire (a stop in a dry run).
    fn send(&mut self, frame: u64, seen: bool, v: f64, w: f64, at: Instant) -> std::io::Result<()> {
        let verdict = self.guard.decide(self.wire.t(), seen, v, w);
        let sent = match verdict {
            Verdict::Drive { v, w } if self.spec.dry_run => {
                let would = serde_json::json!({"frame": frame, "v": v, "w": w});
                if self.wire.sink().is_stdout() {
                    eprintln!("{would}");
                } else {
                    println!("{would}");
                }
                self.wire.stop("dry-run", Some(frame))?;
                (0.0, 0.0)
            }
            Verdict::Drive { v, w } => {
                self.wire.command(v, w, frame)?;
                (v, w)
            }
            Verdict::Stop(why) => {
                self.wire.stop(why, Some(frame))?;
                (0.0, 0.0)
            }
        };
        if self.spec.odom == OdomMode::Cmd {
            self.odom = sent;
        }
        self.latency.push(at.elapsed().as_secs_f64() * 1e3);
        Ok(())
    }

    /// Step 4: the final stop, the recording closed, and the report.
    fn finish(&mut self, ended: &str) -> anyhow::Result<DriveReport> {
        self.wire.stop(ended, None)?;
        if let Some(r) = self.rec.take() {
            let path = r.path().to_path_buf();
            let bytes = r.finish()?;
            eprintln!(
                "recording: {} ({:.1} MB)",
                path.display(),
                bytes as f64 / 1e6
            );
        }
        let mut r = self.wire.report.clone();
        r.ended = ended.to_string();
        r.latency_ms = Latency::of(&mut self.latency);
        Ok(r)
    }
}
