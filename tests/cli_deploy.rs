//! Deployment over the wire, with no hardware: `sim-robot` and `drive` as two processes on
//! loopback (the lockstep lap equals the in-process episode bit for bit), `drive` on a
//! recording against `replay`, and every safety rule: the stop is the last message on the
//! wire after Ctrl-C, SIGTERM, the watchdog, a lost line and the end of the stream; a bad
//! frame is skipped; nothing out of range is ever sent.

mod common;

use common::{fixture, sacpid, stderr};
use sacpid::deploy::wire::{ToRobot, parse_to_robot};
use std::io::Write;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sacpid"));
    c.current_dir(repo());
    c
}

/// Two free loopback ports (bound, then released).
fn ports() -> (u16, u16) {
    let a = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    (
        a.local_addr().unwrap().port(),
        b.local_addr().unwrap().port(),
    )
}

fn messages(stdout: &[u8]) -> Vec<ToRobot> {
    String::from_utf8_lossy(stdout)
        .lines()
        .map(|l| parse_to_robot(l).unwrap_or_else(|e| panic!("{e}")))
        .collect()
}

fn last_is_stop(msgs: &[ToRobot], why: &str) {
    match msgs.last() {
        Some(ToRobot::Stop { why: w, .. }) => assert_eq!(w.as_deref(), Some(why), "{msgs:?}"),
        other => panic!("the last message is not a stop: {other:?}"),
    }
}

/// The in-process episode: the first row of `eval --json`.
fn eval_row(ctrl: &[&str], path: &str) -> serde_json::Value {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run").to_string_lossy().into_owned();
    let mut args = vec![
        "eval",
        "--path",
        path,
        "--episodes",
        "1",
        "--seed",
        "1",
        "--json",
        "--out",
        &out,
    ];
    args.extend_from_slice(ctrl);
    let o = sacpid(repo(), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["rows"][0].clone()
}

/// `sim-robot --lockstep` and `drive` on loopback; returns sim-robot's result.
fn lap_over_the_wire(
    ctrl: &[&str],
    sim_config: &[&str],
    path: &str,
    tcp: bool,
) -> serde_json::Value {
    let d = tempfile::tempdir().unwrap();
    let result = d.path().join("result.json");
    let (udp, tcp_port) = ports();
    let listen = format!("udp:127.0.0.1:{udp}");
    let frames = if tcp {
        format!("tcp:127.0.0.1:{tcp_port}")
    } else {
        "stdout".into()
    };
    let mut sim = bin();
    sim.args([
        "sim-robot",
        "--path",
        path,
        "--seed",
        "1",
        "--lockstep",
        "--listen",
        &listen,
    ])
    .args(["--frames", &frames, "--result", &result.to_string_lossy()])
    .args(sim_config)
    .stderr(Stdio::piped());
    let mut drive = bin();
    drive
        .args([
            "drive",
            "--robot",
            &listen[..],
            "--odom",
            "robot",
            "--ramp",
            "0",
            "--json",
        ])
        .args(ctrl)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let (sim_out, drive_out) = if tcp {
        let sim = sim.stdout(Stdio::null()).spawn().unwrap();
        drive.args(["--camera", &format!("tcp:127.0.0.1:{tcp_port}")]);
        let drive = drive.spawn().unwrap();
        (
            sim.wait_with_output().unwrap(),
            drive.wait_with_output().unwrap(),
        )
    } else {
        let mut sim = sim.stdout(Stdio::piped()).spawn().unwrap();
        drive
            .args(["--camera", "pipe:-"])
            .stdin(sim.stdout.take().unwrap());
        let drive = drive.spawn().unwrap();
        (
            sim.wait_with_output().unwrap(),
            drive.wait_with_output().unwrap(),
        )
    };
    assert!(sim_out.status.success(), "sim-robot: {}", stderr(&sim_out));
    assert!(drive_out.status.success(), "drive: {}", stderr(&drive_out));
    let report: serde_json::Value = serde_json::from_slice(&drive_out.stdout).unwrap();
    assert_eq!(report["ended"], "end", "{report}");
    assert!(report["commands"].as_u64().unwrap() > 100, "{report}");
    serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap()
}

fn assert_same_episode(wire: &serde_json::Value, local: &serde_json::Value) {
    for k in ["successes", "velocity_mean", "velocity_std", "x4_abs_mean"] {
        assert_eq!(
            wire[k], local[k],
            "{k}: over the wire {wire}, in process {local}"
        );
    }
    assert_eq!(wire["successes"], 1, "{wire}");
}

#[test]
fn a_lockstep_lap_over_the_wire_equals_the_in_process_episode_bit_for_bit() {
    // model4 on path4, frames over TCP.
    let wire = lap_over_the_wire(
        &["--model", "model4"],
        &["--config", "models/model4/config.toml"],
        "path4",
        true,
    );
    assert_same_episode(&wire, &eval_row(&["--model", "model4"], "path4"));
    // general on a held-out suite path, frames on a pipe.
    let wire = lap_over_the_wire(
        &["--model", "general"],
        &["--config", "models/general/config.toml"],
        "hairpin_s",
        false,
    );
    assert_same_episode(&wire, &eval_row(&["--model", "general"], "hairpin_s"));
    // A fixed PID in the command line's config.
    let tuned = ["--config", "configs/tuned/path2.toml"];
    let wire = lap_over_the_wire(
        &[&["--controller", "pid"][..], &tuned].concat(),
        &tuned,
        "path2",
        true,
    );
    assert_same_episode(
        &wire,
        &eval_row(&[&["--controller", "pid"][..], &tuned].concat(), "path2"),
    );
}

#[test]
fn drive_on_a_recording_sends_exactly_the_commands_replay_computes() {
    use sacpid::record::reader;
    let d = tempfile::tempdir().unwrap();
    let log = d.path().join("robot.mcap");
    common::frames_only(
        &repo().join("tests/data/recordings/path4-model4.mcap"),
        &log,
        150,
        false,
    );
    let cmds = d.path().join("cmds.mcap");
    let (log_s, cmds_s) = (
        log.to_string_lossy().into_owned(),
        cmds.to_string_lossy().into_owned(),
    );
    let o = sacpid(
        repo(),
        &["replay", &log_s, "--model", "model4", "-o", &cmds_s],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let want: Vec<(f64, f64)> = reader::open(&cmds).unwrap().episodes[0]
        .steps
        .iter()
        .map(|s| (s.msg.command.v_x, s.msg.command.w))
        .collect();
    let camera = format!("mcap:{log_s}");
    let o = sacpid(
        repo(),
        &[
            "drive", "--model", "model4", "--camera", &camera, "--robot", "stdout", "--odom",
            "cmd", "--ramp", "0",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let msgs = messages(&o.stdout);
    last_is_stop(&msgs, "end");
    let got: Vec<(f64, f64)> = msgs
        .iter()
        .filter(|m| !m.is_stop())
        .map(|m| m.velocity())
        .collect();
    assert_eq!(want.len(), 150);
    assert_eq!(got, want, "drive and replay differ");
}

/// A drive on `pipe:-` fed by the test; returns the child (stdin open) for the test to script.
fn drive_on_pipe(extra: &[&str]) -> Child {
    bin()
        .args([
            "drive",
            "--controller",
            "pid",
            "--camera",
            "pipe:-",
            "--robot",
            "stdout",
            "--json",
        ])
        .args(extra)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn png(name: &str) -> Vec<u8> {
    std::fs::read(fixture(name)).unwrap()
}

fn signal(child: &Child, sig: &str) {
    Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
}

#[test]
fn the_stop_is_the_last_message_at_the_end_of_the_stream() {
    let mut c = drive_on_pipe(&[]);
    let mut stdin = c.stdin.take().unwrap();
    for f in ["straight.png", "curve_left.png", "straight.png"] {
        stdin.write_all(&png(f)).unwrap();
    }
    drop(stdin);
    let o = c.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let msgs = messages(&o.stdout);
    assert_eq!(msgs.iter().filter(|m| !m.is_stop()).count(), 3, "{msgs:?}");
    last_is_stop(&msgs, "end");
    // The first second ramps from standstill: the first command is zero.
    assert_eq!(msgs[0].velocity(), (0.0, 0.0));
    // seq counts every message from 0.
    for (k, m) in msgs.iter().enumerate() {
        let seq = match m {
            ToRobot::Stop { seq, .. } | ToRobot::Command { seq, .. } => *seq,
        };
        assert_eq!(seq, k as u64);
    }
}

#[test]
fn ctrl_c_and_sigterm_stop_the_robot_and_exit_130() {
    for sig in ["-INT", "-TERM"] {
        let mut c = drive_on_pipe(&[]);
        let mut stdin = c.stdin.take().unwrap();
        stdin.write_all(&png("straight.png")).unwrap();
        stdin.flush().unwrap();
        std::thread::sleep(Duration::from_millis(400));
        signal(&c, sig);
        let o = c.wait_with_output().unwrap();
        drop(stdin);
        assert_eq!(o.status.code(), Some(130), "{sig}: {}", stderr(&o));
        last_is_stop(&messages(&o.stdout), "interrupt");
    }
}

#[test]
fn no_frame_for_the_watchdog_period_stops_and_garbage_never_drives() {
    let mut c = drive_on_pipe(&["--watchdog", "200"]);
    let mut stdin = c.stdin.take().unwrap();
    stdin.write_all(&png("straight.png")).unwrap();
    stdin.flush().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    // A stream of garbage that never yields a frame.
    let junk: Vec<u8> = (0..200_000u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    stdin.write_all(&junk).unwrap();
    stdin.flush().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    drop(stdin);
    let o = c.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let msgs = messages(&o.stdout);
    let watchdog = msgs
        .iter()
        .position(|m| matches!(m, ToRobot::Stop { why: Some(w), .. } if w == "watchdog"));
    assert_eq!(
        watchdog,
        Some(1),
        "a watchdog stop right after the one command: {msgs:?}"
    );
    assert_eq!(
        msgs.iter().filter(|m| !m.is_stop()).count(),
        1,
        "garbage drove the robot: {msgs:?}"
    );
    last_is_stop(&msgs, "end");
}

#[test]
fn a_lost_line_stops_after_lost_stop_frames_and_a_bad_frame_is_skipped() {
    let mut c = drive_on_pipe(&["--lost-stop", "3", "--ramp", "0"]);
    let mut stdin = c.stdin.take().unwrap();
    let straight = png("straight.png");
    stdin.write_all(&straight).unwrap();
    // A truncated PNG and a corrupt one: skipped, counted, lost frames.
    stdin.write_all(&straight[..straight.len() / 2]).unwrap();
    let mut corrupt = straight.clone();
    let n = corrupt.len();
    for b in &mut corrupt[100..n - 20] {
        *b ^= 0x5a;
    }
    stdin.write_all(&corrupt).unwrap();
    for _ in 0..4 {
        stdin.write_all(&png("line_lost.png")).unwrap();
    }
    stdin.write_all(&straight).unwrap();
    drop(stdin);
    let o = c.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let msgs = messages(&o.stdout);
    let rep: serde_json::Value = serde_json::from_str(stderr(&o).lines().last().unwrap()).unwrap();
    assert!(rep["bad_frames"].as_u64().unwrap() >= 1, "{rep}");
    let lost_stops = msgs
        .iter()
        .filter(|m| matches!(m, ToRobot::Stop { why: Some(w), .. } if w == "lost"))
        .count();
    assert!(lost_stops >= 2, "{msgs:?}");
    // The line back: driving resumes, then the stream ends with a stop.
    assert!(!msgs[msgs.len() - 2].is_stop(), "{msgs:?}");
    last_is_stop(&msgs, "end");
}

#[test]
fn adversarial_frames_never_give_a_non_finite_or_out_of_range_command() {
    let d = tempfile::tempdir().unwrap();
    let frames = d.path().join("frames");
    std::fs::create_dir(&frames).unwrap();
    let mut k = 0;
    let mut save = |img: image::RgbImage| {
        img.save(frames.join(format!("{k:03}.png"))).unwrap();
        k += 1;
    };
    for (w, h) in [(1, 1), (128, 72), (640, 480), (80, 48), (7, 300)] {
        save(image::RgbImage::from_pixel(w, h, image::Rgb([0, 0, 0])));
        save(image::RgbImage::from_pixel(
            w,
            h,
            image::Rgb([255, 255, 255]),
        ));
        save(image::RgbImage::from_fn(w, h, |x, y| {
            if (x / 3 + y / 3) % 2 == 0 {
                image::Rgb([0, 0, 0])
            } else {
                image::Rgb([255, 255, 255])
            }
        }));
        save(image::RgbImage::from_fn(w, h, |x, y| {
            image::Rgb([
                (x * 37 % 256) as u8,
                (y * 91 % 256) as u8,
                ((x ^ y) % 256) as u8,
            ])
        }));
    }
    for name in ["straight.png", "branch.png", "crossing.png", "s_bend.png"] {
        save(image::open(fixture(name)).unwrap().to_rgb8());
    }
    let camera = format!("dir:{}", frames.display());
    for ctrl in [&["--model", "general"][..], &["--controller", "fuzzy"][..]] {
        let o = sacpid(
            repo(),
            &[
                &[
                    "drive", "--camera", &camera, "--robot", "stdout", "--max-v", "0.3", "--max-w",
                    "1.0", "--ramp", "0",
                ][..],
                ctrl,
            ]
            .concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let msgs = messages(&o.stdout);
        assert_eq!(msgs.len(), k + 1);
        for m in &msgs {
            let (v, w) = m.velocity();
            assert!(
                v.is_finite() && w.is_finite() && v.abs() <= 0.3 && w.abs() <= 1.0,
                "{m:?}"
            );
        }
        last_is_stop(&msgs, "end");
    }
}

#[test]
fn a_source_that_cannot_be_opened_is_bad_input_after_a_stop() {
    let o = sacpid(
        repo(),
        &[
            "drive",
            "--controller",
            "pid",
            "--camera",
            "dir:/no/such/folder",
            "--robot",
            "stdout",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("/no/such/folder"), "{}", stderr(&o));
    last_is_stop(&messages(&o.stdout), "error");
    for (flag, bad) in [("--camera", "webcam"), ("--robot", "carrier-pigeon")] {
        let mut args = vec![
            "drive",
            "--controller",
            "pid",
            "--camera",
            "pipe:-",
            "--robot",
            "stdout",
        ];
        let i = args.iter().position(|a| *a == flag).unwrap();
        args[i + 1] = bad;
        let o = sacpid(repo(), &args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(bad), "{}", stderr(&o));
    }
}

#[test]
fn a_drive_recording_replays_without_difference() {
    let d = tempfile::tempdir().unwrap();
    let rec = d.path().join("drive.mcap");
    let rec_s = rec.to_string_lossy().into_owned();
    let camera = format!("dir:{}/tests/data", env!("CARGO_MANIFEST_DIR"));
    let o = sacpid(
        repo(),
        &[
            "drive", "--model", "general", "--camera", &camera, "--robot", "stdout", "--record",
            &rec_s,
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = sacpid(repo(), &["replay", &rec_s, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["steps"], 6, "{r}");
    assert_eq!(r["pass"], true, "{r}");
}
