//! Helpers shared by the CLI tests: run the built binary in a folder.

#![allow(dead_code)] // each test crate uses a subset

use std::path::Path;
use std::process::{Command, Output};

/// Run `sacpid args...` with `dir` as the working directory.
pub fn sacpid(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run sacpid")
}

/// The captured standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fixture under tests/data.
pub fn fixture(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A frames-only MCAP (camera and, with `velocity`, measured-velocity topics; no sacpid
/// metadata), as a real robot's log would be, from the first `n` steps of a sacpid
/// recording's first episode; returns those steps.
pub fn frames_only(
    src: &Path,
    dst: &Path,
    n: usize,
    velocity: bool,
) -> Vec<sacpid::record::reader::RecStep> {
    use base64::Engine as _;
    use sacpid::record::{msg, reader};
    let rec = reader::open(src).unwrap();
    let steps: Vec<_> = rec.episodes[0].steps.iter().take(n).cloned().collect();
    let mut w =
        mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(dst).unwrap())).unwrap();
    let none = std::collections::BTreeMap::new();
    let img = w
        .add_schema("foxglove.CompressedImage", "jsonschema", b"{}")
        .unwrap();
    let vel = w
        .add_schema("sacpid.Velocity", "jsonschema", b"{}")
        .unwrap();
    let ci = w.add_channel(img, msg::CAMERA, "json", &none).unwrap();
    let cv = w.add_channel(vel, msg::VELOCITY, "json", &none).unwrap();
    for (k, s) in steps.iter().enumerate() {
        let t = msg::nanos(s.msg.t);
        let header = |channel_id| mcap::records::MessageHeader {
            channel_id,
            sequence: k as u32,
            log_time: t,
            publish_time: t,
        };
        if velocity {
            let v = serde_json::to_vec(&s.msg.measured).unwrap();
            w.write_to_known_channel(&header(cv), &v).unwrap();
        }
        let data = base64::engine::general_purpose::STANDARD.encode(s.image.as_ref().unwrap());
        let m = serde_json::json!({"timestamp": msg::Time::from_nanos(t), "frame_id": "cam",
            "data": data, "format": "png"});
        w.write_to_known_channel(&header(ci), &serde_json::to_vec(&m).unwrap())
            .unwrap();
    }
    w.finish().unwrap();
    steps
}
