//! `drive` on ROS 2 over DDS (`cargo test --features ros2 --test ros2_dds`; CI only checks that
//! the feature compiles): a test node publishes `sensor_msgs/msg/CompressedImage` frames on
//! /sacpid_test/image/compressed, `drive --camera ros2:... --robot ros2:/sacpid_test/cmd_vel`
//! answers with `geometry_msgs/msg/Twist`, and a zero Twist when the frames stop (watchdog).
#![cfg(feature = "ros2")]

use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

#[derive(Serialize, Deserialize, Default, Clone)]
struct Time {
    sec: i32,
    nanosec: u32,
}
#[derive(Serialize, Deserialize, Default, Clone)]
struct Header {
    stamp: Time,
    frame_id: String,
}
#[derive(Serialize, Deserialize, Clone)]
struct CompressedImage {
    header: Header,
    format: String,
    data: Vec<u8>,
}
#[derive(Serialize, Deserialize, Default, Clone, Copy, Debug)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}
#[derive(Serialize, Deserialize, Default, Clone, Copy, Debug)]
struct Twist {
    linear: Vector3,
    angular: Vector3,
}

#[test]
fn drive_answers_a_ros2_camera_topic_on_cmd_vel_and_stops_when_frames_stop() {
    let ctx = Context::new().unwrap();
    let mut node = ctx
        .new_node(
            NodeName::new("/", "sacpid_test").unwrap(),
            NodeOptions::new(),
        )
        .unwrap();
    let qos = QosProfile::publisher_default();
    let it = node
        .create_topic(
            &Name::new("/sacpid_test/image", "compressed").unwrap(),
            MessageTypeName::new("sensor_msgs", "CompressedImage"),
            &qos,
        )
        .unwrap();
    let images = node.create_publisher::<CompressedImage>(&it, None).unwrap();
    let ct = node
        .create_topic(
            &Name::new("/sacpid_test", "cmd_vel").unwrap(),
            MessageTypeName::new("geometry_msgs", "Twist"),
            &qos,
        )
        .unwrap();
    let cmds = node.create_subscription::<Twist>(&ct, None).unwrap();
    let mut drive = std::process::Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "drive",
            "--controller",
            "pid",
            "--ramp",
            "0",
            "--watchdog",
            "300",
        ])
        .args([
            "--camera",
            "ros2:/sacpid_test/image/compressed",
            "--robot",
            "ros2:/sacpid_test/cmd_vel",
        ])
        .spawn()
        .unwrap();
    let png = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/straight.png"
    ))
    .unwrap();
    let (mut moving, mut zero_after) = (0, 0);
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(20) {
        let sending = t0.elapsed() < Duration::from_secs(12);
        if sending {
            let m = CompressedImage {
                header: Header::default(),
                format: "png".into(),
                data: png.clone(),
            };
            let _ = images.publish(m);
        }
        std::thread::sleep(Duration::from_millis(100));
        while let Ok(Some((t, _))) = cmds.take() {
            if t.linear.x > 0.0 {
                moving += 1;
            } else if !sending && moving > 0 {
                zero_after += 1;
            }
        }
        if zero_after > 0 {
            break;
        }
    }
    let _ = drive.kill();
    assert!(moving > 5, "drive sent {moving} moving commands over DDS");
    assert!(zero_after > 0, "no zero Twist after the frames stopped");
}
