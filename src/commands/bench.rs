//! `sacpid bench`: a table of per-stage timings and the closed-loop throughput
//! (render + vision + controller + sim) on one core, measured on path4.

use crate::config::Config;
use crate::control::{Controller, DualPid, FixedPid, FuzzyPid};
use crate::env::Env;
use crate::sim::{Renderer, World};
use crate::track::Track;
use crate::vision::Pipeline;
use anyhow::Result;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

/// Median of per-call wall times (microseconds) of `f` over `n` calls after a warm-up.
pub(super) fn median_us(n: usize, mut f: impl FnMut(usize)) -> f64 {
    for i in 0..n / 10 {
        f(i);
    }
    let mut t: Vec<f64> = (0..n)
        .map(|i| {
            let t0 = Instant::now();
            f(i);
            t0.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    t[n / 2]
}

/// Closed-loop steps per second of `ctrl` over `steps` control periods.
fn closed_loop(cfg: &Config, track: Arc<Track>, ctrl: &mut dyn Controller, steps: usize) -> f64 {
    let mut env = Env::new(cfg, track);
    let mut seed = 0;
    let mut state = env.reset(seed);
    ctrl.reset();
    let t0 = Instant::now();
    for _ in 0..steps {
        let out = ctrl.step(state.as_ref());
        let st = env.step(out.v, out.w);
        state = st.state;
        if st.done || st.truncated {
            seed += 1;
            ctrl.reset();
            state = env.reset(seed);
        }
    }
    steps as f64 / t0.elapsed().as_secs_f64()
}

pub fn closed_loop_table(cfg: &Config) -> Result<()> {
    let track = Arc::new(Track::load("path4")?);
    let r = Renderer::new(&track, &cfg.camera);
    let poses: Vec<_> = (0..64)
        .map(|i| track.pose_at(i as f64 * track.main.length / 64.0, 0.02, 0.03))
        .collect();
    let frames: Vec<_> = poses.iter().map(|p| r.render(p)).collect();
    let mut img = r.blank();
    let render = median_us(3000, |i| r.render_into(black_box(&poses[i % 64]), &mut img));
    let mut pipe = Pipeline::new(r.calib, &cfg.vision);
    let vision = median_us(3000, |i| {
        black_box(pipe.process(&frames[i % 64], 0.3, 0.1));
    });
    let mut world = World::new(&track, &cfg.sim, &cfg.robot);
    let sim = median_us(3000, |i| {
        if i % 500 == 0 {
            world.reset(&track, track.start);
        }
        black_box(world.step(&track, 0.3, 0.05));
    });
    let states: Vec<_> = frames
        .iter()
        .filter_map(|f| pipe.process(f, 0.3, 0.1).state)
        .collect();
    let mut fz = FuzzyPid::new(&cfg.control);
    let fuzzy = median_us(20000, |i| {
        black_box(fz.step(Some(&states[i % states.len()])));
    });
    let mut dual = DualPid::new(&cfg.control);
    let k = [2.5, 0.35, 0.3, 0.05, 0.02, 0.0];
    let t0 = Instant::now();
    let n = 1_000_000;
    for i in 0..n {
        black_box(dual.step(black_box(0.001 * (i % 100) as f64), 0.01, &k));
    }
    let dual_us = t0.elapsed().as_secs_f64() * 1e6 / n as f64;
    let drive_us = drive_step_us(&frames)?;
    let pid_sps = closed_loop(cfg, track.clone(), &mut FixedPid::new(&cfg.control), 5000);
    let fuzzy_sps = closed_loop(cfg, track.clone(), &mut FuzzyPid::new(&cfg.control), 5000);
    println!("sacpid bench (path4, one thread; medians)");
    println!("{:<40} {:>12}", "stage", "time");
    println!(
        "{:<40} {:>9.1} us",
        format!(
            "render 128x72, {}x{} supersampling",
            cfg.camera.supersample, cfg.camera.supersample
        ),
        render
    );
    println!(
        "{:<40} {:>9.1} us",
        "vision frame -> state (both views)", vision
    );
    println!(
        "{:<40} {:>9.1} us",
        "sim control period (physics + truth)", sim
    );
    println!(
        "{:<40} {:>9.2} us",
        "fuzzy PID step (2 Mamdani + dual PID)", fuzzy
    );
    println!("{:<40} {:>9.3} us", "dual PID step (mean)", dual_us);
    match drive_us {
        Some(us) => println!(
            "{:<40} {:>9.1} us",
            "drive: PNG -> command sent (general)", us
        ),
        None => println!(
            "{:<40} {:>12}",
            "drive: PNG -> command sent", "no models/general"
        ),
    }
    println!("{:<40} {:>9.0} steps/s", "closed loop, fixed PID", pid_sps);
    println!(
        "{:<40} {:>9.0} steps/s",
        "closed loop, fuzzy PID", fuzzy_sps
    );
    Ok(())
}

/// `drive`'s frame-to-command step with the shipped general, median us: decode a 128x72 PNG,
/// vision, policy and dual PID, the guard, one JSON line sent as a UDP datagram on loopback.
fn drive_step_us(frames: &[image::RgbImage]) -> Result<Option<f64>> {
    use crate::deploy::guard::{Guard, Limits, Verdict};
    use crate::deploy::wire::ToRobot;
    let Ok(model) = crate::sac::Model::open("general") else {
        return Ok(None);
    };
    let cfg = &model.config;
    let mut ctrl = model.controller(cfg)?;
    let pngs: Vec<Vec<u8>> = frames
        .iter()
        .map(|f| {
            let mut c = std::io::Cursor::new(Vec::new());
            f.write_to(&mut c, image::ImageFormat::Png)
                .map(|_| c.into_inner())
        })
        .collect::<Result<_, _>>()?;
    let calib = crate::camera::Calibration::from_config(&cfg.camera);
    let mut pipe = Pipeline::new(calib, &cfg.vision);
    let rx = std::net::UdpSocket::bind("127.0.0.1:0")?;
    let tx = std::net::UdpSocket::bind("127.0.0.1:0")?;
    let to = rx.local_addr()?;
    let limits = Limits {
        max_v: 0.7,
        max_w: 2.44,
        ramp_s: 0.0,
        lost_stop: 5,
    };
    let mut guard = Guard::new(limits);
    let mut buf = [0u8; 512];
    rx.set_nonblocking(true)?;
    Ok(Some(median_us(3000, |i| {
        let img = image::load_from_memory(&pngs[i % pngs.len()])
            .expect("own PNG")
            .to_rgb8();
        let p = pipe.process(&img, 0.3, 0.1);
        let out = ctrl.step(p.state.as_ref());
        let (v, w) = match guard.decide(i as f64 * 0.1, p.state.is_some(), out.v, out.w) {
            Verdict::Drive { v, w } => (v, w),
            Verdict::Stop(_) => (0.0, 0.0),
        };
        let m = ToRobot::Command {
            seq: i as u64,
            t: 0.0,
            v,
            w,
            frame: Some(i as u64),
        };
        let _ = tx.send_to(m.to_line().as_bytes(), to);
        while rx.recv(&mut buf).is_ok() {}
    })))
}

/// The CPU's model name (from /proc/cpuinfo; "unknown" elsewhere).
pub fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// Median of a list (NaN-free).
pub fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}
