//! `sacpid drive`: a trained model (or a baseline) on a live camera, sending (v, w) to a
//! robot. Resolves the controller and its config exactly as `eval --model` does, opens the
//! sink (so a stop can always be sent) and the source, runs [`crate::deploy::drive`], and
//! reports.

use crate::config::{Config, Overrides};
use crate::deploy::drive::{Drive, DriveReport, DriveSpec, OdomMode, Wire};
use crate::deploy::guard::Limits;
use crate::deploy::sink::{Sink, SinkSpec};
use crate::deploy::source::{self, SourceSpec};
use crate::evaluate::{ControllerChoice, Prepared, prepare, print_changes};
use anyhow::Result;
use std::time::Duration;

/// Options of `sacpid drive`.
#[derive(Debug, Clone)]
pub struct DriveArgs {
    pub controller: ControllerChoice,
    /// `--config`/`--set`, applied onto a model's own config (as `eval --model`).
    pub overrides: Overrides,
    pub force: bool,
    pub camera: SourceSpec,
    /// The topics of an `mcap:` camera.
    pub topics: crate::record::items::Topics,
    pub robot: SinkSpec,
    pub odom: OdomMode,
    /// m/s and rad/s; None: the robot config's limits.
    pub max_v: Option<f64>,
    pub max_w: Option<f64>,
    pub lost_stop: u32,
    pub watchdog_ms: u64,
    pub ramp_s: f64,
    pub frames: Option<u64>,
    pub dry_run: bool,
    pub json: bool,
    pub record: Option<std::path::PathBuf>,
}

pub fn run(cli_cfg: &Config, args: &DriveArgs) -> Result<()> {
    // The sink first: every later failure can still be answered with a stop.
    let mut wire = Wire::new(Sink::open(&args.robot)?);
    let prepared = match prepare(cli_cfg, &args.overrides, &args.controller, args.force) {
        Ok(p) => p,
        Err(e) => {
            let _ = wire.stop("error", None);
            return Err(e);
        }
    };
    let Prepared {
        mut ctrl,
        model,
        cfg,
        changes,
    } = prepared;
    if let Some(m) = &model {
        print_changes(m, &changes);
    }
    let source = match source::open(&args.camera, &args.topics) {
        Ok(s) => s,
        Err(e) => {
            let _ = wire.stop("error", None);
            return Err(e);
        }
    };
    let spec = DriveSpec {
        limits: Limits {
            max_v: args.max_v.unwrap_or(cfg.robot.max_linear_speed),
            max_w: args.max_w.unwrap_or(cfg.robot.max_angular_speed),
            ramp_s: args.ramp_s,
            lost_stop: args.lost_stop,
        },
        odom: args.odom,
        watchdog: Duration::from_millis(args.watchdog_ms),
        frames: args.frames,
        dry_run: args.dry_run,
        record: args.record.clone(),
    };
    crate::interrupt::install();
    let calib = crate::camera::Calibration::from_config(&cfg.camera);
    let to_stdout = !wire.sink().is_stdout();
    let mut drive = Drive::new(spec, source, wire, calib, &cfg.vision, ctrl.as_mut());
    drive.record_to(&cfg, model.as_deref())?;
    let report = drive.run(crate::interrupt::flag())?;
    print_report(&report, args.json, to_stdout)?;
    if report.ended == "interrupt" {
        return Err(crate::error::Interrupted("the robot was sent a stop".into()).into());
    }
    Ok(())
}

fn print_report(r: &DriveReport, json: bool, to_stdout: bool) -> Result<()> {
    if json {
        let line = serde_json::to_string(r)?;
        if to_stdout {
            println!("{line}");
        } else {
            eprintln!("{line}");
        }
        return Ok(());
    }
    let stops: Vec<String> = r.stops.iter().map(|(k, n)| format!("{k} {n}")).collect();
    eprintln!(
        "drive: {} frames ({} without a line, {} bad), {} commands, stops: {}; ended: {}; \
         frame-to-command latency p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        r.frames,
        r.lost_frames,
        r.bad_frames,
        r.commands,
        stops.join(", "),
        r.ended,
        r.latency_ms.p50,
        r.latency_ms.p99,
        r.latency_ms.max
    );
    Ok(())
}
