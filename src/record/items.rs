//! A recording as a stream of typed items, in file order, with memory bounded by a chunk:
//! episode starts and ends, steps (each with the camera frame it was computed from), and the
//! frames no step claims (a real robot's log) with the latest velocity at or before each.
//!
//! Frames and velocities come from this project's JSON topics (`/camera/image`,
//! `/robot/velocity`) or from a ROS 2 bag (CDR: `sensor_msgs/msg/CompressedImage` or `Image`;
//! `nav_msgs/msg/Odometry` or `geometry_msgs/msg/TwistStamped`). The topics are chosen by
//! [`Topics`] (from `--image-topic`/`--velocity-topic`), else found in the file's summary:
//! the project's own topic, or the one channel of a frame (velocity) type.

use super::msg::{self, CompressedImage, EpisodeMsg, StepMsg, Velocity};
use super::ros2;
use super::stream::{ChannelInfo, Cut, Raw, RawStream, summary_channels};
use crate::error::InputError;
use anyhow::Result;
use base64::Engine as _;
use std::collections::{BTreeMap, VecDeque};
use std::path::Path;

/// One recorded control period with the frame it saw.
#[derive(Debug, Clone)]
pub struct RecStep {
    pub msg: StepMsg,
    /// Log time of the step in the file, ns.
    pub log_time: u64,
    /// Encoded camera frame (PNG or JPEG), if recorded.
    pub image: Option<Vec<u8>>,
}

/// A frame of a frames-only recording.
#[derive(Debug, Clone)]
pub struct RecFrame {
    /// Log time, ns.
    pub log_time: u64,
    pub image: Vec<u8>,
    /// The latest `/robot/velocity` at or before the frame (None if there was none).
    pub velocity: Option<Velocity>,
}

/// Which topics hold the frames and the velocity (None: find them).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Topics {
    pub image: Option<String>,
    pub velocity: Option<String>,
}

/// One item of a recording.
#[derive(Debug, Clone)]
pub enum Item {
    Metadata(BTreeMap<String, String>),
    EpisodeStart(EpisodeMsg),
    EpisodeEnd(EpisodeMsg),
    Step(RecStep),
    Frame(RecFrame),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    JsonImage,
    RosCompressed,
    RosImage,
    JsonVelocity,
    RosOdometry,
    RosTwistStamped,
    Other,
}

fn kind(c: &ChannelInfo) -> Kind {
    match (c.message_encoding.as_str(), c.schema_name.as_str()) {
        ("json", "foxglove.CompressedImage") => Kind::JsonImage,
        ("cdr", "sensor_msgs/msg/CompressedImage") => Kind::RosCompressed,
        ("cdr", "sensor_msgs/msg/Image") => Kind::RosImage,
        ("json", "sacpid.Velocity") => Kind::JsonVelocity,
        ("cdr", "nav_msgs/msg/Odometry") => Kind::RosOdometry,
        ("cdr", "geometry_msgs/msg/TwistStamped") => Kind::RosTwistStamped,
        _ => Kind::Other,
    }
}

fn is_image(k: Kind) -> bool {
    matches!(k, Kind::JsonImage | Kind::RosCompressed | Kind::RosImage)
}

fn is_velocity(k: Kind) -> bool {
    matches!(
        k,
        Kind::JsonVelocity | Kind::RosOdometry | Kind::RosTwistStamped
    )
}

/// The topic of `what` among `channels`: the flag's, the project's own, or the only one.
fn choose(
    path: &Path,
    channels: &[ChannelInfo],
    flag: &Option<String>,
    own: &str,
    what: &str,
    pick: fn(Kind) -> bool,
) -> Result<Option<String>> {
    let cands: Vec<&str> = channels
        .iter()
        .filter(|c| pick(kind(c)))
        .map(|c| c.topic.as_str())
        .collect();
    if let Some(t) = flag {
        if !channels.is_empty() && !cands.contains(&t.as_str()) {
            return Err(InputError(format!(
                "{}: no {what} topic {t} (the file has: {})",
                path.display(),
                if cands.is_empty() {
                    "none".to_string()
                } else {
                    cands.join(", ")
                }
            ))
            .into());
        }
        return Ok(Some(t.clone()));
    }
    if cands.contains(&own) {
        return Ok(Some(own.to_string()));
    }
    let mut uniq = cands.clone();
    uniq.sort();
    uniq.dedup();
    match uniq.as_slice() {
        [] => Ok(None),
        [one] => Ok(Some(one.to_string())),
        many => Err(InputError(format!(
            "{}: several {what} topics ({}): choose one with --{}-topic",
            path.display(),
            many.join(", "),
            if what == "frame" { "image" } else { "velocity" }
        ))
        .into()),
    }
}

/// The items of one file.
pub struct Items {
    raw: RawStream,
    image_topic: Option<String>,
    velocity_topic: Option<String>,
    held: Option<RecFrame>,
    velocity: Option<Velocity>,
    queue: VecDeque<Item>,
    /// Why the file ended early (None while it has not, or for a complete file).
    pub cut: Option<String>,
    /// Message count per topic so far.
    pub topics: BTreeMap<String, usize>,
    /// Steps seen so far.
    pub steps: usize,
}

fn bad(path: &Path, what: String) -> anyhow::Error {
    InputError(format!("{}: {what}", path.display())).into()
}

impl Items {
    /// Open `path` with these topic choices.
    pub fn open(path: &Path, topics: &Topics) -> Result<Self> {
        let raw = RawStream::open(path)?;
        let channels = summary_channels(path)?;
        let image_topic = choose(
            path,
            &channels,
            &topics.image,
            msg::CAMERA,
            "frame",
            is_image,
        )?;
        let velocity_topic = choose(
            path,
            &channels,
            &topics.velocity,
            msg::VELOCITY,
            "velocity",
            is_velocity,
        )?;
        Ok(Self {
            raw,
            image_topic,
            velocity_topic,
            held: None,
            velocity: None,
            queue: VecDeque::new(),
            cut: None,
            topics: BTreeMap::new(),
            steps: 0,
        })
    }

    /// Whether `c` is the chosen topic (or, with none chosen, the first of its kind seen).
    fn wanted(slot: &mut Option<String>, c: &ChannelInfo) -> bool {
        match slot {
            Some(t) => *t == c.topic,
            None => {
                *slot = Some(c.topic.clone());
                true
            }
        }
    }

    /// The next item; None at the end of the file (see [`Items::cut`]).
    pub fn next_item(&mut self) -> Result<Option<Item>> {
        loop {
            if let Some(it) = self.queue.pop_front() {
                return Ok(Some(it));
            }
            let raw = match self.raw.next_raw()? {
                Some(Ok(r)) => r,
                Some(Err(Cut::Truncated(why))) => {
                    self.cut = Some(why);
                    return Ok(self.held.take().map(Item::Frame));
                }
                None => return Ok(self.held.take().map(Item::Frame)),
            };
            self.take(raw)?;
        }
    }

    fn flush_held(&mut self) {
        if let Some(f) = self.held.take() {
            self.queue.push_back(Item::Frame(f));
        }
    }

    fn take(&mut self, raw: Raw) -> Result<()> {
        let path = self.raw.path().to_path_buf();
        let (channel, sequence, log_time, data) = match raw {
            Raw::Metadata { name, metadata } => {
                if name == msg::METADATA {
                    self.queue.push_back(Item::Metadata(metadata));
                }
                return Ok(());
            }
            Raw::Message {
                channel,
                sequence,
                log_time,
                data,
            } => (channel, sequence, log_time, data),
        };
        let topic = channel.topic.as_str();
        *self.topics.entry(topic.to_string()).or_insert(0) += 1;
        let k = kind(&channel);
        let json = |what: &str| -> anyhow::Error {
            bad(
                &path,
                format!("message {sequence} on {topic} does not decode: {what}"),
            )
        };
        if is_image(k) && Self::wanted(&mut self.image_topic, &channel) {
            let image = frame_bytes(k, &data).map_err(|e| json(&e))?;
            self.flush_held();
            self.held = Some(RecFrame {
                log_time,
                image,
                velocity: self.velocity,
            });
        } else if is_velocity(k) && Self::wanted(&mut self.velocity_topic, &channel) {
            self.velocity = Some(velocity(k, &data).map_err(|e| json(&e))?);
        } else if topic == msg::EPISODE {
            self.flush_held();
            let e: EpisodeMsg = serde_json::from_slice(&data).map_err(|e| json(&e.to_string()))?;
            self.queue.push_back(if e.event == "start" {
                Item::EpisodeStart(e)
            } else {
                Item::EpisodeEnd(e)
            });
        } else if topic == msg::STEP {
            let s: StepMsg = serde_json::from_slice(&data).map_err(|e| json(&e.to_string()))?;
            // The frame the state came from moves into the step.
            let image = match &self.held {
                Some(f) if f.log_time == log_time => self.held.take().map(|f| f.image),
                _ => None,
            };
            self.flush_held();
            self.steps += 1;
            self.queue.push_back(Item::Step(RecStep {
                msg: s,
                log_time,
                image,
            }));
        }
        Ok(())
    }
}

/// The encoded image (PNG or JPEG) of a frame message; a raw ROS image becomes a PNG.
fn frame_bytes(k: Kind, data: &[u8]) -> std::result::Result<Vec<u8>, String> {
    match k {
        Kind::JsonImage => {
            let img: CompressedImage = serde_json::from_slice(data).map_err(|e| e.to_string())?;
            base64::engine::general_purpose::STANDARD
                .decode(img.data.as_bytes())
                .map_err(|e| format!("bad base64: {e}"))
        }
        Kind::RosCompressed => ros2::compressed_image(data).map_err(|e| e.to_string()),
        Kind::RosImage => {
            let img = ros2::raw_image(data).map_err(|e| e.to_string())?;
            let mut c = std::io::Cursor::new(Vec::new());
            img.write_to(&mut c, image::ImageFormat::Png)
                .map_err(|e| e.to_string())?;
            Ok(c.into_inner())
        }
        _ => Err("not a frame".into()),
    }
}

fn velocity(k: Kind, data: &[u8]) -> std::result::Result<Velocity, String> {
    let (v_x, v_w) = match k {
        Kind::JsonVelocity => {
            let v: Velocity = serde_json::from_slice(data).map_err(|e| e.to_string())?;
            (v.v_x, v.v_w)
        }
        Kind::RosOdometry => ros2::odometry(data).map_err(|e| e.to_string())?,
        Kind::RosTwistStamped => ros2::twist_stamped(data).map_err(|e| e.to_string())?,
        _ => return Err("not a velocity".into()),
    };
    Ok(Velocity { v_x, v_w })
}
