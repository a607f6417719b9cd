//! `sacpid sim-robot`: the simulator as a robot process. Each control period it sends the
//! odometry of the robot's state (on the command socket, to whoever sent the last command),
//! then that state's camera frame (PNG, lossless) on the frame stream; it takes commands in
//! the wire format on UDP. The episode runs through the same [`crate::episode::run`] as
//! `eval`, with a controller that is the remote drive process, so with `--lockstep` a lap
//! over the wire is bit-identical to the in-process one.
//!
//! - `--lockstep`: the world steps only when the command answering frame n (its `frame`
//!   field) has arrived: deterministic.
//! - `--realtime`: the world steps on the wall clock every control period, holding the last
//!   command it got (a latency test).

use super::wire::{Odometry, ToRobot, parse_to_robot};
use crate::config::Config;
use crate::control::{Controller, Output};
use crate::env::{Env, Step};
use crate::episode::{EpisodeMetrics, Observer};
use crate::error::InputError;
use crate::track::Track;
use crate::vision::State;
use anyhow::{Context, Result};
use std::cell::RefCell;
use std::io::Write;
use std::net::{SocketAddr, TcpListener, UdpSocket};
use std::rc::Rc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Where frames go.
#[derive(Debug, Clone, PartialEq)]
pub enum FramesOut {
    Stdout,
    /// Listen here; the drive process connects.
    Tcp(String),
}

/// How the world is clocked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    Lockstep,
    Realtime,
}

/// A sim-robot run.
#[derive(Debug, Clone)]
pub struct SimRobotSpec {
    pub path: String,
    pub seed: u64,
    /// Start jitter as `eval` applies it (on by default).
    pub jitter: bool,
    pub listen: String,
    pub frames: FramesOut,
    pub clock: Clock,
    /// Lockstep: give up when no command arrives for this long.
    pub command_timeout: Duration,
}

/// The shared end of the wire: the command socket, the frame stream, the clock.
struct Link {
    sock: UdpSocket,
    peer: Option<SocketAddr>,
    out: Box<dyn Write>,
    clock: Clock,
    period: Duration,
    next_tick: Instant,
    timeout: Duration,
    frame: u64,
    /// The command in force, m/s and rad/s.
    cmd: (f64, f64),
    commands: u64,
}

impl Link {
    /// Take one datagram (blocking up to `wait`); returns the message if it parsed.
    fn recv(&mut self, wait: Option<Duration>) -> std::io::Result<Option<ToRobot>> {
        self.sock
            .set_read_timeout(wait.map(|w| w.max(Duration::from_micros(1))))?;
        let mut buf = [0u8; 2048];
        match self.sock.recv_from(&mut buf) {
            Ok((n, from)) => {
                self.peer = Some(from);
                let line = String::from_utf8_lossy(&buf[..n]);
                match parse_to_robot(&line) {
                    Ok(m) => Ok(Some(m)),
                    Err(e) => {
                        eprintln!("sim-robot: ignored {e}");
                        Ok(None)
                    }
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(e),
        }
    }

    /// Lockstep: wait for the message answering frame `self.frame`.
    fn await_answer(&mut self) -> Result<()> {
        let t0 = Instant::now();
        loop {
            let left = self.timeout.checked_sub(t0.elapsed()).ok_or_else(|| {
                anyhow::anyhow!(
                    "sim-robot: no command for frame {} within {:?}",
                    self.frame,
                    self.timeout
                )
            })?;
            if let Some(m) = self.recv(Some(left))? {
                if m.frame() == Some(self.frame) {
                    self.cmd = m.velocity();
                    self.commands += 1;
                    return Ok(());
                }
                if m.is_stop() {
                    self.cmd = (0.0, 0.0);
                }
            }
        }
    }

    /// Realtime: take whatever arrived until the next tick, then hold the latest.
    fn until_tick(&mut self) -> Result<()> {
        loop {
            let now = Instant::now();
            if now >= self.next_tick {
                self.next_tick += self.period;
                if self.next_tick < now {
                    self.next_tick = now + self.period; // fell behind: do not burst
                }
                return Ok(());
            }
            if let Some(m) = self.recv(Some(self.next_tick - now))? {
                self.cmd = m.velocity();
                self.commands += 1;
            }
        }
    }

    /// Odometry of the state about to be seen, then its frame.
    fn send_frame(&mut self, env: &Env) -> Result<()> {
        let t = env.truth();
        if let Some(peer) = self.peer {
            let o = Odometry {
                t: t.time,
                v: t.twist.vx,
                w: t.twist.w,
            };
            let line = serde_json::to_string(&o).expect("numbers encode");
            let _ = self.sock.send_to(line.as_bytes(), peer);
        }
        let mut png = std::io::Cursor::new(Vec::new());
        env.frame()
            .write_to(&mut png, image::ImageFormat::Png)
            .context("encoding a frame")?;
        self.out
            .write_all(png.get_ref())
            .context("writing a frame")?;
        self.out.flush().context("writing a frame")?;
        Ok(())
    }
}

/// The episode's observer: sends each frame (errors are kept for the end).
struct FrameOut(Rc<RefCell<Link>>, Rc<RefCell<Option<anyhow::Error>>>);

impl Observer for FrameOut {
    fn start(&mut self, _env: &Env, _seed: u64) {}
    fn frame(&mut self, env: &Env) {
        if self.1.borrow().is_some() {
            return;
        }
        if let Err(e) = self.0.borrow_mut().send_frame(env) {
            *self.1.borrow_mut() = Some(e);
        }
    }
    fn act(&mut self, _env: &Env, _state: Option<&State>, _out: &Output) {}
    fn outcome(&mut self, _step: &Step) {}
    fn end(&mut self, _metrics: Option<&EpisodeMetrics>) {}
}

/// The controller: the drive process on the other end of the wire.
struct Remote(Rc<RefCell<Link>>, Rc<RefCell<Option<anyhow::Error>>>);

impl Controller for Remote {
    fn label(&self) -> String {
        "remote".into()
    }
    fn reset(&mut self) {}
    fn step(&mut self, _state: Option<&State>) -> Output {
        let mut link = self.0.borrow_mut();
        if self.1.borrow().is_none() {
            let r = match link.clock {
                Clock::Lockstep => link.await_answer(),
                Clock::Realtime => link.until_tick(),
            };
            if let Err(e) = r {
                *self.1.borrow_mut() = Some(e);
                link.cmd = (0.0, 0.0);
            }
        }
        link.frame += 1;
        Output {
            v: link.cmd.0,
            w: link.cmd.1,
            ..Output::default()
        }
    }
}

fn open_frames(f: &FramesOut) -> Result<Box<dyn Write>> {
    Ok(match f {
        FramesOut::Stdout => Box::new(std::io::stdout()),
        FramesOut::Tcp(addr) => {
            let l = TcpListener::bind(addr)
                .map_err(|e| InputError(format!("--frames tcp:{addr}: cannot listen: {e}")))?;
            eprintln!("sim-robot: frames on tcp:{addr}, waiting for drive to connect");
            let (s, _) = l.accept().with_context(|| format!("--frames tcp:{addr}"))?;
            s.set_nodelay(true)?;
            Box::new(s)
        }
    })
}

/// Run one episode with the drive process as its controller; returns its metrics.
pub fn run(cfg: &Config, spec: &SimRobotSpec) -> Result<EpisodeMetrics> {
    let track = Arc::new(Track::load(&spec.path)?);
    let sock = UdpSocket::bind(&spec.listen)
        .map_err(|e| InputError(format!("--listen udp:{}: {e}", spec.listen)))?;
    let out = open_frames(&spec.frames)?;
    let mut cfg = cfg.clone();
    cfg.sim.start_jitter.enabled |= spec.jitter;
    let period = Duration::from_secs_f64(cfg.sim.control_period);
    let link = Rc::new(RefCell::new(Link {
        sock,
        peer: None,
        out,
        clock: spec.clock,
        period,
        next_tick: Instant::now() + period,
        timeout: spec.command_timeout,
        frame: 0,
        cmd: (0.0, 0.0),
        commands: 0,
    }));
    let failed = Rc::new(RefCell::new(None));
    let mut env = Env::new(&cfg, track);
    let mut remote = Remote(link.clone(), failed.clone());
    let mut obs = FrameOut(link.clone(), failed.clone());
    let m = crate::episode::run(&mut env, &mut remote, spec.seed, None, Some(&mut obs));
    if let Some(e) = failed.borrow_mut().take() {
        return Err(e);
    }
    Ok(m)
}
