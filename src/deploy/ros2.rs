//! ROS 2 without a ROS installation (`--features ros2`, the pure-Rust `ros2-client` over
//! DDS): a camera topic in (`sensor_msgs/msg/CompressedImage`, or `sensor_msgs/msg/Image`
//! rgb8/bgr8/mono8 on a topic not ending in `compressed`; best-effort QoS, latest frames),
//! and `/cmd_vel` out (`geometry_msgs/msg/Twist`, or `TwistStamped` with `,stamped`; a stop
//! is a zero Twist), with the robot's odometry from `/odom` (`nav_msgs/msg/Odometry`).

use super::event::{Event, Source};
use super::wire::Odometry;
use crate::error::InputError;
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Header {
    stamp: Time,
    frame_id: String,
}

#[derive(Debug, Clone, Deserialize)]
struct CompressedImage {
    _header: Header,
    _format: String,
    data: Vec<u8>,
}

#[derive(Debug, Clone, Deserialize)]
struct Image {
    _header: Header,
    height: u32,
    width: u32,
    encoding: String,
    _is_bigendian: u8,
    step: u32,
    data: Vec<u8>,
}

#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct Twist {
    linear: Vector3,
    angular: Vector3,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct TwistStamped {
    header: Header,
    twist: Twist,
}

#[derive(Debug, Clone, Deserialize)]
struct Odom {
    _header: Header,
    _child_frame_id: String,
    _pose: [f64; 7],
    _pose_covariance: [[f64; 6]; 6],
    twist: Twist,
    _twist_covariance: [[f64; 6]; 6],
}

fn node(name: &str) -> Result<Node, InputError> {
    let bad = |e: String| InputError(format!("ROS 2: {e}"));
    let ctx = Context::new().map_err(|e| bad(format!("{e:?}")))?;
    let name = NodeName::new("/", name).map_err(|e| bad(format!("{e:?}")))?;
    ctx.new_node(name, NodeOptions::new())
        .map_err(|e| bad(format!("{e:?}")))
}

fn topic_name(t: &str) -> Result<Name, InputError> {
    let (ns, base) = t.rsplit_once('/').unwrap_or(("", t));
    let ns = if ns.is_empty() { "/" } else { ns };
    Name::new(ns, base).map_err(|e| InputError(format!("ROS 2 topic {t}: {e:?}")))
}

fn best_effort() -> QosProfile {
    use ros2_client::qos::{Durability, History, Reliability};
    QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 2 })
}

/// `--camera ros2:TOPIC`.
pub fn open_source(topic: &str) -> anyhow::Result<Source> {
    let mut node = node("sacpid_camera")?;
    let compressed = topic.ends_with("compressed");
    let ty = if compressed {
        "CompressedImage"
    } else {
        "Image"
    };
    let t = node
        .create_topic(
            &topic_name(topic)?,
            MessageTypeName::new("sensor_msgs", ty),
            &best_effort(),
        )
        .map_err(|e| InputError(format!("--camera ros2:{topic}: {e:?}")))?;
    let name = topic.to_string();
    let (tx, rx) = std::sync::mpsc::sync_channel(2);
    let sub_c = compressed
        .then(|| node.create_subscription::<CompressedImage>(&t, None))
        .transpose()
        .map_err(|e| InputError(format!("--camera ros2:{topic}: {e:?}")))?;
    let sub_r = (!compressed)
        .then(|| node.create_subscription::<Image>(&t, None))
        .transpose()
        .map_err(|e| InputError(format!("--camera ros2:{topic}: {e:?}")))?;
    std::thread::spawn(move || {
        let _node = node;
        loop {
            let got = match (&sub_c, &sub_r) {
                (Some(s), _) => s.take().map(|m| m.map(|(m, _)| Ok(m.data))),
                (_, Some(s)) => s.take().map(|m| m.map(|(m, _)| raw_png(&m))),
                _ => return,
            };
            let ev = match got {
                Ok(Some(Ok(bytes))) => Event::Frame {
                    bytes,
                    at: Instant::now(),
                    odom: None,
                },
                Ok(Some(Err(why))) => Event::Bad(format!("{name}: {why}")),
                Ok(None) => {
                    std::thread::sleep(Duration::from_millis(2));
                    continue;
                }
                Err(e) => Event::Failed(format!("{name}: {e:?}")),
            };
            let failed = matches!(ev, Event::Failed(_));
            if tx.send(ev).is_err() || failed {
                return;
            }
        }
    });
    Ok(Source { events: rx })
}

/// A raw `sensor_msgs/msg/Image` as PNG bytes (the drive loop decodes encoded frames).
fn raw_png(m: &Image) -> Result<Vec<u8>, String> {
    let ch = match m.encoding.as_str() {
        "rgb8" | "bgr8" => 3,
        "mono8" => 1,
        e => return Err(format!("unsupported encoding {e}")),
    };
    let (w, h, step) = (m.width as usize, m.height as usize, m.step as usize);
    if w == 0 || h == 0 || step < w * ch || m.data.len() < step * (h - 1) + w * ch {
        return Err(format!(
            "{w}x{h} {} does not fit {} bytes",
            m.encoding,
            m.data.len()
        ));
    }
    let img = image::RgbImage::from_fn(m.width, m.height, |x, y| {
        let p = &m.data[y as usize * step + x as usize * ch..];
        match (m.encoding.as_str(), ch) {
            (_, 1) => image::Rgb([p[0], p[0], p[0]]),
            ("bgr8", _) => image::Rgb([p[2], p[1], p[0]]),
            _ => image::Rgb([p[0], p[1], p[2]]),
        }
    });
    let mut c = std::io::Cursor::new(Vec::new());
    img.write_to(&mut c, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(c.into_inner())
}

/// `--robot ros2:/cmd_vel[,stamped]`: publishes each command, a zero Twist for a stop, and
/// reads `/odom`.
pub struct Ros2Sink {
    _node: Node,
    twist: Option<ros2_client::Publisher<Twist>>,
    stamped: Option<ros2_client::Publisher<TwistStamped>>,
    odom: ros2_client::Subscription<Odom>,
}

impl Ros2Sink {
    pub fn open(spec: &str) -> Result<Self, InputError> {
        let (topic, stamped) = match spec.strip_suffix(",stamped") {
            Some(t) => (t, true),
            None => (spec, false),
        };
        let bad = |e: String| InputError(format!("--robot ros2:{spec}: {e}"));
        let mut node = node("sacpid_drive")?;
        let qos = QosProfile::publisher_default();
        let ty = if stamped { "TwistStamped" } else { "Twist" };
        let t = node
            .create_topic(
                &topic_name(topic)?,
                MessageTypeName::new("geometry_msgs", ty),
                &qos,
            )
            .map_err(|e| bad(format!("{e:?}")))?;
        let (twist, stamped) = if stamped {
            (
                None,
                Some(
                    node.create_publisher(&t, None)
                        .map_err(|e| bad(format!("{e:?}")))?,
                ),
            )
        } else {
            (
                Some(
                    node.create_publisher(&t, None)
                        .map_err(|e| bad(format!("{e:?}")))?,
                ),
                None,
            )
        };
        let ot = node
            .create_topic(
                &topic_name("/odom")?,
                MessageTypeName::new("nav_msgs", "Odometry"),
                &best_effort(),
            )
            .map_err(|e| bad(format!("{e:?}")))?;
        let odom = node
            .create_subscription(&ot, None)
            .map_err(|e| bad(format!("{e:?}")))?;
        Ok(Self {
            _node: node,
            twist,
            stamped,
            odom,
        })
    }

    pub fn send(&mut self, v: f64, w: f64) -> std::io::Result<()> {
        let twist = Twist {
            linear: Vector3 {
                x: v,
                ..Vector3::default()
            },
            angular: Vector3 {
                z: w,
                ..Vector3::default()
            },
        };
        let r = match (&self.twist, &self.stamped) {
            (Some(p), _) => p.publish(twist).map_err(|e| format!("{e:?}")),
            (_, Some(p)) => p
                .publish(TwistStamped {
                    header: Header::default(),
                    twist,
                })
                .map_err(|e| format!("{e:?}")),
            _ => Ok(()),
        };
        r.map_err(std::io::Error::other)
    }

    pub fn poll_odometry(&mut self) -> Option<Odometry> {
        let mut latest = None;
        while let Ok(Some((m, _))) = self.odom.take() {
            latest = Some(Odometry {
                t: 0.0,
                v: m.twist.linear.x,
                w: m.twist.angular.z,
            });
        }
        latest
    }
}
