//! The deployment verbs' arguments (`drive`, `sim-robot`) and their typed commands.

use super::common::{ConfigArgs, load_config};
use crate::commands::Command;
use crate::deploy::drive::OdomMode;
use crate::deploy::sim_robot::{Clock, FramesOut};
use crate::deploy::sink::SinkSpec;
use crate::deploy::source::SourceSpec;
use crate::error::InputError;
use crate::evaluate::ControllerChoice;
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;

/// `sacpid drive` arguments.
#[derive(Args, Debug)]
pub(super) struct DriveCli {
    /// A trained SAC-PID model (name under models/ or a folder), in its training config.
    #[arg(
        long,
        conflicts_with = "controller",
        required_unless_present = "controller"
    )]
    model: Option<String>,
    /// Or a baseline in the command line's config (`--config` a tuned file for a tuned PID).
    #[arg(long, value_parser = ["pid", "fuzzy"])]
    controller: Option<String>,
    /// Camera: pipe:- (PNG/JPEG stream on stdin), tcp:HOST:PORT, dir:FOLDER, mcap:FILE.
    #[arg(long)]
    camera: String,
    /// Robot: stdout (JSON lines) or udp:HOST:PORT.
    #[arg(long, default_value = "stdout")]
    robot: String,
    /// Odometry in the state: the robot's (robot) or the previous command (cmd).
    #[arg(long, value_parser = ["robot", "cmd"], default_value = "robot")]
    odom: String,
    /// Largest |v| sent, m/s (default: robot.max_linear_speed).
    #[arg(long)]
    max_v: Option<f64>,
    /// Largest |w| sent, rad/s (default: robot.max_angular_speed).
    #[arg(long)]
    max_w: Option<f64>,
    /// Stop after this many frames in a row without a line (0: never).
    #[arg(long, default_value_t = 5)]
    lost_stop: u32,
    /// Stop when no frame arrives for this long, ms.
    #[arg(long, default_value_t = 300)]
    watchdog: u64,
    /// Ramp from standstill to the full command over this long, s (0: none).
    #[arg(long, default_value_t = 1.0)]
    ramp: f64,
    /// End after this many frames.
    #[arg(long)]
    frames: Option<u64>,
    /// Record every frame with its state, gains and command to this MCAP (replay reads it).
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    /// Send only stops; print the commands it would have sent (check a set-up first).
    #[arg(long)]
    dry_run: bool,
    /// mcap: camera: the topic of the frames (default: found in the file).
    #[arg(long)]
    image_topic: Option<String>,
    /// mcap: camera: the topic of the measured velocity (default: found in the file).
    #[arg(long)]
    velocity_topic: Option<String>,
    /// Print the report as one JSON object (to stderr when the robot is stdout).
    #[arg(long)]
    json: bool,
    /// Allow overrides that change what the model's policy inputs or outputs mean.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    cfg: ConfigArgs,
}

/// `sacpid sim-robot` arguments.
#[derive(Args, Debug)]
pub(super) struct SimRobotCli {
    /// The path the simulated robot drives (name or TOML file).
    #[arg(long)]
    path: String,
    /// Episode seed (start jitter), as `eval --seed`.
    #[arg(long)]
    seed: Option<u64>,
    /// Start exactly at the start pose (no seeded jitter).
    #[arg(long)]
    no_jitter: bool,
    /// Where commands arrive: udp:HOST:PORT (odometry goes back to the sender).
    #[arg(long, default_value = "udp:127.0.0.1:5600")]
    listen: String,
    /// Where frames go: stdout or tcp:HOST:PORT (listens; drive connects).
    #[arg(long, default_value = "stdout")]
    frames: String,
    /// Step only when the command for the frame has arrived (deterministic; the default).
    #[arg(long, conflicts_with = "realtime")]
    lockstep: bool,
    /// Step on the wall clock every control period, holding the last command.
    #[arg(long)]
    realtime: bool,
    /// Write the episode's result (JSON) here instead of stderr.
    #[arg(long)]
    result: Option<PathBuf>,
    /// Lockstep: give up when no command arrives for this long, s.
    #[arg(long, default_value_t = 10.0)]
    command_timeout: f64,
    #[command(flatten)]
    cfg: ConfigArgs,
}

fn address(flag: &str, value: &str, kind: &str) -> Result<String, InputError> {
    value
        .strip_prefix(kind)
        .and_then(|r| r.strip_prefix(':'))
        .filter(|a| a.contains(':'))
        .map(str::to_string)
        .ok_or_else(|| InputError(format!("{flag} {value}: expected {kind}:HOST:PORT")))
}

pub(super) fn drive(a: DriveCli) -> Result<Command> {
    let config = load_config(&a.cfg)?;
    let controller = match (a.model, a.controller.as_deref()) {
        (Some(m), _) => ControllerChoice::Model(m),
        (None, Some("pid")) => ControllerChoice::Pid,
        (None, _) => ControllerChoice::Fuzzy,
    };
    for (flag, v) in [("--max-v", a.max_v), ("--max-w", a.max_w)] {
        if v.is_some_and(|v| !(v.is_finite() && v >= 0.0)) {
            return Err(InputError(format!("{flag} must be a number >= 0")).into());
        }
    }
    if !(a.ramp.is_finite() && a.ramp >= 0.0) {
        return Err(InputError("--ramp must be a number of seconds >= 0".into()).into());
    }
    Ok(Command::Drive {
        args: crate::commands::drive::DriveArgs {
            controller,
            overrides: a.cfg.overrides(),
            force: a.force,
            camera: SourceSpec::parse(&a.camera)?,
            topics: crate::record::items::Topics {
                image: a.image_topic,
                velocity: a.velocity_topic,
            },
            robot: SinkSpec::parse(&a.robot)?,
            odom: if a.odom == "cmd" {
                OdomMode::Cmd
            } else {
                OdomMode::Robot
            },
            max_v: a.max_v,
            max_w: a.max_w,
            lost_stop: a.lost_stop,
            watchdog_ms: a.watchdog,
            ramp_s: a.ramp,
            frames: a.frames,
            dry_run: a.dry_run,
            json: a.json,
            record: a.record,
        },
        config,
    })
}

pub(super) fn sim_robot(a: SimRobotCli) -> Result<Command> {
    let config = load_config(&a.cfg)?;
    let frames = match a.frames.as_str() {
        "stdout" => FramesOut::Stdout,
        f => FramesOut::Tcp(address("--frames", f, "tcp").context("--frames")?),
    };
    if !(a.command_timeout.is_finite() && a.command_timeout > 0.0) {
        return Err(InputError("--command-timeout must be > 0 s".into()).into());
    }
    Ok(Command::SimRobot {
        args: crate::commands::sim_robot::SimRobotArgs {
            spec: crate::deploy::sim_robot::SimRobotSpec {
                path: a.path,
                seed: a.seed.unwrap_or(config.seed),
                jitter: !a.no_jitter,
                listen: address("--listen", &a.listen, "udp")?,
                frames,
                clock: if a.realtime {
                    Clock::Realtime
                } else {
                    Clock::Lockstep
                },
                command_timeout: std::time::Duration::from_secs_f64(a.command_timeout),
            },
            result: a.result,
        },
        config,
    })
}
