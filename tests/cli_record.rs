//! Recordings: `--record` on eval/compare/train, `sacpid replay`, the regression recordings
//! in tests/data/recordings (replayed with their controllers: zero difference expected),
//! frames-only replay, and clear errors for cut or corrupt files.

mod common;

use common::{fixture, sacpid, stderr};
use sacpid::record::{msg, reader};
use std::path::{Path, PathBuf};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn recordings() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(repo().join("tests/data/recordings"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    v.sort();
    v
}

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", stderr(o)))
}

#[test]
fn every_regression_recording_replays_with_its_controller_without_difference() {
    let files = recordings();
    // pid and fuzzy on each of the five shipped paths, a shipped model on each.
    assert_eq!(files.len(), 15, "{files:?}");
    for f in &files {
        let size = std::fs::metadata(f).unwrap().len();
        assert!(size <= 1_000_000, "{} is {size} bytes", f.display());
        let o = sacpid(repo(), &["replay", &f.to_string_lossy(), "--json"]);
        assert!(o.status.success(), "{}: {}", f.display(), stderr(&o));
        let r = json(&o);
        assert_eq!(r["pass"], true);
        assert_eq!(r["lost_mismatches"], 0);
        assert!(r["steps"].as_u64().unwrap() >= 250, "{r}");
        for field in r["fields"].as_array().unwrap() {
            // Same machine: bit-identical. Another CPU: within the tolerance (checked by pass).
            assert!(
                field[1]["max"].as_f64().unwrap() <= 1e-4,
                "{}: {field}",
                f.display()
            );
        }
    }
}

#[test]
fn regression_recordings_cover_a_fork_or_crossing_of_their_path() {
    for f in recordings() {
        let rec = reader::open(&f).unwrap();
        assert!(rec.truncated.is_none());
        let name = rec.episodes[0].start.path.clone();
        let track = sacpid::track::Track::load(&name).unwrap();
        let junctions = track.junctions();
        if junctions.is_empty() {
            continue; // path1 has none
        }
        let s: Vec<f64> = rec.episodes[0]
            .steps
            .iter()
            .filter_map(|s| s.msg.pose)
            .map(|p| track.main.project([p.x, p.y]).s)
            .collect();
        // Arc length driven from the first pose, around the loop (the start may sit at s = L).
        let len = track.main.length;
        let ahead = |x: f64| (x - s[0]).rem_euclid(len);
        let driven = ahead(s[s.len() - 1]);
        assert!(
            junctions
                .iter()
                .any(|&j| ahead(j) > 0.2 && ahead(j) < driven - 0.2),
            "{}: segment from s {:.2} m over {driven:.2} m passes none of {junctions:?}",
            f.display(),
            s[0]
        );
    }
}

/// `eval --record` on a short segment into `dir`.
fn record_segment(dir: &Path, name: &str, controller: &[&str]) -> PathBuf {
    let file = dir.join(name);
    let out = dir.join(format!("run-{name}"));
    let mut args = vec![
        "eval",
        "--path",
        "path2",
        "--episodes",
        "2",
        "--seed",
        "3",
        "--set",
        "sim.timeout=8",
        "--out",
    ];
    let (out_s, file_s) = (
        out.to_string_lossy().into_owned(),
        file.to_string_lossy().into_owned(),
    );
    args.extend([out_s.as_str(), "--record", file_s.as_str()]);
    args.extend_from_slice(controller);
    let o = sacpid(dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("recording:"), "{}", stderr(&o));
    assert!(!reader_part(&file).exists(), "the .part file was renamed");
    file
}

fn reader_part(f: &Path) -> PathBuf {
    sacpid::record::writer::part_path(f)
}

#[test]
fn a_recording_holds_every_topic_schema_and_the_resolved_config() {
    let d = tempfile::tempdir().unwrap();
    let f = record_segment(d.path(), "fuzzy.mcap", &["--controller", "fuzzy"]);
    let rec = reader::open(&f).unwrap();
    assert_eq!(rec.episodes.len(), 2);
    let steps = rec.episodes[0].steps.len();
    assert!(steps >= 70, "{steps}");
    for t in [msg::CAMERA, msg::TOP_VIEW, msg::TF, msg::POSE, msg::STEP] {
        assert_eq!(
            rec.topics[t],
            rec.episodes.iter().map(|e| e.steps.len()).sum::<usize>(),
            "{t}"
        );
    }
    assert_eq!(rec.topics[msg::EPISODE], 4);
    assert_eq!(rec.topics[msg::TRACK], 1);
    let cfg = reader::config(&rec).unwrap().unwrap();
    assert_eq!(cfg.sim.timeout, 8.0);
    assert_eq!(rec.metadata["controller"], "fuzzy");
    // Every step carries its frame, a state in [-1, 1] (x, y, e_c), and its reward.
    for s in &rec.episodes[0].steps {
        assert!(s.image.is_some());
        let st = s.msg.state.unwrap();
        assert!(st[..11].iter().all(|v| (-1.0..=1.0).contains(v)), "{st:?}");
        assert!(s.msg.reward.is_some());
    }
    assert_eq!(rec.episodes[1].end.as_ref().unwrap().event, "end");
    // Log time never goes back across episodes.
    let t_end0 = rec.episodes[0].steps.last().unwrap().msg.t;
    assert!(t_end0 > 7.0);
}

#[test]
fn a_cut_recording_is_refused_then_replayed_up_to_its_last_chunk() {
    let d = tempfile::tempdir().unwrap();
    let f = record_segment(d.path(), "pid.mcap", &["--controller", "pid"]);
    let bytes = std::fs::read(&f).unwrap();
    let cut = d.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let cut_s = cut.to_string_lossy().into_owned();
    let o = sacpid(d.path(), &["replay", &cut_s]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cut.mcap") && stderr(&o).contains("truncated"),
        "{}",
        stderr(&o)
    );
    let o = sacpid(d.path(), &["replay", &cut_s, "--allow-truncated", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = json(&o);
    let full = reader::open(&f).unwrap();
    let all: usize = full.episodes.iter().map(|e| e.steps.len()).sum();
    let got = r["steps"].as_u64().unwrap() as usize;
    assert!(got > all / 3 && got < all, "{got} of {all}");
    assert_eq!(r["pass"], true);
    // Not an MCAP file at all; a missing file.
    let junk = d.path().join("junk.mcap");
    std::fs::write(&junk, b"this is not mcap").unwrap();
    let o = sacpid(d.path(), &["replay", &junk.to_string_lossy()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("junk.mcap: not an MCAP file"),
        "{}",
        stderr(&o)
    );
    let o = sacpid(d.path(), &["replay", "missing.mcap"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.mcap"), "{}", stderr(&o));
}

#[test]
fn replay_with_another_controller_reports_the_difference_and_exits_1() {
    let d = tempfile::tempdir().unwrap();
    let f = record_segment(d.path(), "pid.mcap", &["--controller", "pid"]);
    let o = sacpid(
        d.path(),
        &[
            "replay",
            &f.to_string_lossy(),
            "--controller",
            "fuzzy",
            "--json",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let r = json(&o);
    assert_eq!(r["pass"], false);
    let cmd_w = r["fields"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f[0] == "cmd_w")
        .unwrap();
    assert!(cmd_w[1]["max"].as_f64().unwrap() > 1e-3, "{cmd_w}");
    assert!(
        stderr(&o).contains("differs from the recording"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_frames_only_log_gets_the_commands_the_controller_would_have_sent() {
    let d = tempfile::tempdir().unwrap();
    let f = record_segment(d.path(), "pid.mcap", &["--controller", "pid"]);
    let frames = d.path().join("robot.mcap");
    let steps = common::frames_only(&f, &frames, usize::MAX, true);
    let out = d.path().join("commands.mcap");
    let fr = frames.to_string_lossy().into_owned();
    // No controller named in a frames-only file: exit 2 and say what to pass.
    let o = sacpid(d.path(), &["replay", &fr]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--controller"), "{}", stderr(&o));
    let o = sacpid(
        d.path(),
        &[
            "replay",
            &fr,
            "--controller",
            "pid",
            "--set",
            "sim.timeout=8",
            "-o",
            &out.to_string_lossy(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let got = reader::open(&out).unwrap();
    let got: Vec<&reader::RecStep> = got.episodes.iter().flat_map(|e| &e.steps).collect();
    assert_eq!(got.len(), steps.len());
    // Same frames, same odometry, same controller: the commands recorded in simulation.
    for (a, b) in got.iter().zip(&steps) {
        assert_eq!(a.msg.command, b.msg.command);
        assert_eq!(a.msg.state, b.msg.state);
    }
}

#[test]
fn compare_records_one_file_per_row_and_each_replays() {
    let d = tempfile::tempdir().unwrap();
    let o = sacpid(
        repo(),
        &[
            "compare",
            "--fuzzy",
            "--model",
            "model4",
            "--path",
            "path4",
            "--episodes",
            "1",
            "--set",
            "sim.timeout=5",
            "--out",
            &d.path().join("cmp").to_string_lossy(),
            "--record",
            &d.path().join("rec.mcap").to_string_lossy(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for row in ["sac-pid", "fuzzy", "pid-tuned"] {
        let f = d.path().join(format!("rec-{row}.mcap"));
        let o = sacpid(repo(), &["replay", &f.to_string_lossy()]);
        assert!(o.status.success(), "{row}: {}", stderr(&o));
    }
}

#[test]
fn training_records_its_evaluation_episodes_when_asked() {
    let d = tempfile::tempdir().unwrap();
    let tiny = fixture("tiny.toml");
    let run = d.path().join("run");
    let o = sacpid(
        d.path(),
        &[
            "train",
            "--path",
            "path1",
            "--config",
            &tiny,
            "--set",
            "train.record_eval=true",
            "--out",
            &run.to_string_lossy(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let files: Vec<PathBuf> = std::fs::read_dir(run.join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(!files.is_empty());
    for f in &files {
        assert_eq!(f.extension().unwrap(), "mcap", "{}", f.display());
        let rec = reader::open(f).unwrap();
        assert!(rec.truncated.is_none() && !rec.episodes.is_empty());
    }
}

#[test]
fn the_python_mcap_reader_reads_every_message_and_schema() {
    let probe = std::process::Command::new("python3")
        .args(["-c", "import mcap"])
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        eprintln!(
            "skipped: python3 with the `mcap` package not found (pip install mcap zstandard)"
        );
        return;
    }
    let f = &recordings()[0];
    let script = r#"
import sys, json
from mcap.reader import make_reader
n, schemas = 0, set()
with open(sys.argv[1], 'rb') as fh:
    r = make_reader(fh)
    for schema, channel, message in r.iter_messages():
        json.loads(message.data)
        schemas.add(schema.name)
        n += 1
print(json.dumps({"messages": n, "schemas": sorted(schemas)}))
"#;
    let o = std::process::Command::new("python3")
        .args(["-c", script, &f.to_string_lossy()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rec = reader::open(f).unwrap();
    assert_eq!(
        v["messages"].as_u64().unwrap() as usize,
        rec.topics.values().sum::<usize>()
    );
    let names: Vec<&str> = v["schemas"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    for s in [
        "foxglove.CompressedImage",
        "foxglove.FrameTransform",
        "foxglove.PoseInFrame",
        "foxglove.SceneUpdate",
        "sacpid.Step",
        "sacpid.Episode",
    ] {
        assert!(names.contains(&s), "{names:?}");
    }
}

#[test]
fn ctrl_c_mid_recording_closes_the_file_with_the_cut_episode_marked() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("long.mcap");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .current_dir(d.path())
        .args([
            "eval",
            "--controller",
            "pid",
            "--path",
            "path4",
            "--episodes",
            "500",
            "--out",
        ])
        .arg(d.path().join("run"))
        .arg("--record")
        .arg(&file)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until it is recording (the .part file exists and grows), then press Ctrl-C.
    let part = reader_part(&file);
    let t0 = std::time::Instant::now();
    while !(part.exists() && std::fs::metadata(&part).unwrap().len() > 2_000_000) {
        assert!(t0.elapsed().as_secs() < 60, "no recording started");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let t1 = std::time::Instant::now();
    let o = child.wait_with_output().unwrap();
    assert!(
        t1.elapsed().as_secs() < 5,
        "took {:?} to stop",
        t1.elapsed()
    );
    assert_eq!(
        o.status.code(),
        Some(130),
        "Ctrl-C exits 130: {}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    assert!(!part.exists());
    let rec = reader::open(&file).unwrap();
    assert!(rec.truncated.is_none());
    let last = rec.episodes.last().unwrap();
    assert_eq!(last.end.as_ref().unwrap().event, "interrupted");
    assert!(rec.episodes.len() < 500);
    // The complete episodes are in the run folder's results.
    let rows = std::fs::read_to_string(d.path().join("run/episodes.csv")).unwrap();
    assert!(rec.episodes.len() >= 2);
    assert_eq!(
        rows.lines().count().saturating_sub(1),
        rec.episodes.len() - 1
    );
    let o = sacpid(d.path(), &["replay", &file.to_string_lossy()]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn replay_output_keeps_the_recordings_log_times() {
    let d = tempfile::tempdir().unwrap();
    let f = record_segment(d.path(), "pid.mcap", &["--controller", "pid"]);
    let out = d.path().join("replayed.mcap");
    let o = sacpid(
        d.path(),
        &["replay", &f.to_string_lossy(), "-o", &out.to_string_lossy()],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (reader::open(&f).unwrap(), reader::open(&out).unwrap());
    let times = |r: &reader::Recording| -> Vec<u64> {
        r.episodes
            .iter()
            .flat_map(|e| e.steps.iter().map(|s| s.log_time))
            .collect()
    };
    assert_eq!(b.episodes.len(), 2);
    assert_eq!(times(&a), times(&b));
    assert!(
        times(&b).windows(2).all(|w| w[0] < w[1]),
        "log time goes back"
    );
}

#[test]
fn replay_writes_each_frames_debug_picture_with_the_line_memory() {
    let d = tempfile::tempdir().unwrap();
    // models/robot runs the line memory (vision.track_weight): the pictures show it.
    let model = repo().join("models/robot");
    let model = model.to_string_lossy();
    let ctrl = ["--model", &model, "--set", "camera.randomize.enabled=false"];
    let f = record_segment(d.path(), "robot.mcap", &ctrl);
    let dir = d.path().join("frames");
    let o = sacpid(
        d.path(),
        &[
            "replay",
            &f.to_string_lossy(),
            "--model",
            &model,
            "--json",
            "--debug-frames",
            &dir.to_string_lossy(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r = json(&o);
    assert_eq!(r["pass"], true, "{r}");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len() as u64, r["steps"].as_u64().unwrap());
    assert_eq!(names[0], "ep001-step0001.png");
    let yellow = image::Rgb([240u8, 210, 0]);
    let with_memory = names
        .iter()
        .filter(|n| {
            let img = image::open(dir.join(n)).unwrap().to_rgb8();
            assert_eq!(img.dimensions(), (1024, 576));
            img.pixels().any(|p| *p == yellow)
        })
        .count();
    // Every frame after an episode's first has a remembered line to draw.
    assert!(
        with_memory * 10 >= names.len() * 9,
        "{with_memory} of {}",
        names.len()
    );
}
