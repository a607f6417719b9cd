//! Robot logs as real robots write them, made by the official Python writers
//! (`tests/data/ros2/make.py`): a ROS 2 bag (rosbag2's MCAP: ros2msg schemas, CDR) with
//! `sensor_msgs/msg/CompressedImage` and `nav_msgs/msg/Odometry`, one with raw
//! `sensor_msgs/msg/Image` and `geometry_msgs/msg/TwistStamped` in lz4 chunks, and the same
//! frames and velocities in this project's JSON topics. `replay` and `drive` read each and
//! compute the same commands from the bag as from its JSON twin.

mod common;

use common::{sacpid, stderr};
use sacpid::record::reader;
use std::path::Path;

fn data(name: &str) -> String {
    format!("{}/tests/data/ros2/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// (state, command) of every step `replay --controller pid -o` wrote.
fn replayed(file: &str, extra: &[&str], dir: &Path) -> Vec<(Option<[f32; 13]>, (f64, f64))> {
    let out = dir.join(format!(
        "{}.out.mcap",
        Path::new(file).file_stem().unwrap().to_string_lossy()
    ));
    let o_s = out.to_string_lossy().into_owned();
    let args = [
        &["replay", file, "--controller", "pid", "-o", &o_s][..],
        extra,
    ]
    .concat();
    let o = sacpid(dir, &args);
    assert!(o.status.success(), "{file}: {}", stderr(&o));
    let rec = reader::open(&out).unwrap();
    rec.episodes[0]
        .steps
        .iter()
        .map(|s| (s.msg.state, (s.msg.command.v_x, s.msg.command.w)))
        .collect()
}

#[test]
fn a_ros2_bag_with_compressed_images_and_odometry_replays_as_its_json_twin() {
    let d = tempfile::tempdir().unwrap();
    let bag = data("bag_compressed.mcap");
    // Two image topics: the choice is the user's, and the error says how to make it.
    let o = sacpid(d.path(), &["replay", &bag, "--controller", "pid"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--image-topic")
            && stderr(&o).contains("/camera2/image_raw/compressed"),
        "{}",
        stderr(&o)
    );
    let from_bag = replayed(
        &bag,
        &["--image-topic", "/camera/image_raw/compressed"],
        d.path(),
    );
    let from_json = replayed(&data("json_compressed_lz4.mcap"), &[], d.path());
    assert_eq!(from_bag.len(), 5);
    assert!(
        from_bag.iter().filter(|s| s.0.is_some()).count() >= 4,
        "{from_bag:?}"
    );
    assert_eq!(from_bag, from_json);
    // The odometry reached the state: v_x and v_w are the recorded ones.
    let st = from_bag[3].0.unwrap();
    assert_eq!((st[11], st[12]), (0.3, 0.2));
}

#[test]
fn a_ros2_bag_with_raw_images_and_twist_in_lz4_chunks_replays_as_its_json_twin() {
    let d = tempfile::tempdir().unwrap();
    let from_bag = replayed(&data("bag_raw_lz4.mcap"), &[], d.path());
    let from_json = replayed(&data("json_raw.mcap"), &[], d.path());
    assert_eq!(from_bag.len(), 5);
    assert_eq!(from_bag, from_json);
}

#[test]
fn drive_reads_a_ros2_bag_with_its_odometry() {
    let d = tempfile::tempdir().unwrap();
    let drive = |file: &str, extra: &[&str]| {
        let cam = format!("mcap:{file}");
        let args = [
            &[
                "drive",
                "--controller",
                "pid",
                "--camera",
                &cam,
                "--robot",
                "stdout",
                "--odom",
                "robot",
                "--ramp",
                "0",
            ][..],
            extra,
        ]
        .concat();
        let o = sacpid(d.path(), &args);
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| !l.contains("\"stop\""))
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                (v["v"].as_f64().unwrap(), v["w"].as_f64().unwrap())
            })
            .collect::<Vec<_>>()
    };
    let bag = drive(
        &data("bag_compressed.mcap"),
        &["--image-topic", "/camera/image_raw/compressed"],
    );
    let json = drive(&data("json_compressed_lz4.mcap"), &[]);
    assert_eq!(bag.len(), 5);
    assert_eq!(bag, json);
}
