//! Writing a recording: [`Recorder`] takes the episodes' steps on the control thread and
//! hands them to a writer thread that encodes the images (PNG) and JSON and writes the MCAP
//! (zstd chunks of 256 KiB), so recording costs the control loop little more than a frame copy.
//!
//! The file is written as `<name>.part` and renamed to `<name>` when the recording finishes;
//! a run killed mid-recording leaves the `.part` file, which holds every chunk completed
//! before the kill (`sacpid replay --allow-truncated` and the Python reader read those).

use super::msg::{self, EpisodeMsg, StepMsg, Time};
use crate::track::Track;
use anyhow::{Context, Result, anyhow};
use base64::Engine as _;
use image::RgbImage;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Chunk size of the MCAP data section, bytes (what a killed run can lose at most).
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// One step handed to the writer thread.
pub struct StepJob {
    /// The camera frame the state was computed from (None for command-only recordings).
    pub frame: Option<RgbImage>,
    /// The top view (grey, `size` x `size`).
    pub top: Option<(Vec<u8>, u32)>,
    pub msg: StepMsg,
    /// Log time, s: the episode's offset in the file plus its simulated time (episodes of
    /// one file follow each other, 1 s apart, so log time never goes back).
    pub log_t: f64,
}

enum Job {
    Scene {
        t: f64,
        track: std::sync::Arc<Track>,
    },
    Episode {
        t: f64,
        msg: EpisodeMsg,
    },
    Step(Box<StepJob>),
}

/// An open recording.
pub struct Recorder {
    tx: Option<SyncSender<Job>>,
    worker: Option<JoinHandle<Result<()>>>,
    path: PathBuf,
    part: PathBuf,
}

/// `<path>.part`.
pub fn part_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".part");
    PathBuf::from(s)
}

impl Recorder {
    /// Start a recording at `path`; `metadata` (resolved config, controller, ...) goes into
    /// the `sacpid` metadata record at the start of the file.
    pub fn create(path: &Path, metadata: BTreeMap<String, String>) -> Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let part = part_path(path);
        let file = File::create(&part).with_context(|| format!("creating {}", part.display()))?;
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_BYTES))
            // zstd's own worker threads would compete with the control loop for the cores;
            // the writer thread compresses at level 1 (PNG payloads gain little from more).
            .compression_threads(0)
            .compression_level(1)
            .profile("")
            .library(concat!("sacpid ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .with_context(|| format!("starting MCAP {}", part.display()))?;
        w.write_metadata(&mcap::records::Metadata {
            name: msg::METADATA.into(),
            metadata,
        })?;
        let channels = Channels::add(&mut w)?;
        let (tx, rx) = sync_channel(256);
        let name = part.display().to_string();
        let worker = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || {
                write_loop(w, channels, rx).with_context(|| format!("writing {name}"))
            })?;
        Ok(Self {
            tx: Some(tx),
            worker: Some(worker),
            path: path.to_path_buf(),
            part,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn send(&mut self, job: Job) -> Result<()> {
        let tx = self
            .tx
            .as_ref()
            .ok_or_else(|| anyhow!("recording closed"))?;
        if tx.send(job).is_err() {
            // The writer stopped: its error says why.
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| anyhow!("MCAP writer stopped")));
        }
        Ok(())
    }

    /// The path's tape as a `foxglove.SceneUpdate` (entity "track", replacing the last one).
    pub fn scene(&mut self, t: f64, track: std::sync::Arc<Track>) -> Result<()> {
        self.send(Job::Scene { t, track })
    }

    pub fn episode(&mut self, t: f64, msg: EpisodeMsg) -> Result<()> {
        self.send(Job::Episode { t, msg })
    }

    pub fn step(&mut self, job: StepJob) -> Result<()> {
        self.send(Job::Step(Box::new(job)))
    }

    fn join(&mut self) -> Result<()> {
        self.tx = None;
        match self.worker.take() {
            Some(h) => h
                .join()
                .map_err(|_| anyhow!("MCAP writer thread panicked"))?,
            None => Ok(()),
        }
    }

    /// Write the summary and rename `<name>.part` to `<name>`; returns the file size, bytes.
    pub fn finish(mut self) -> Result<u64> {
        self.join()?;
        std::fs::rename(&self.part, &self.path).with_context(|| {
            format!(
                "renaming {} to {}",
                self.part.display(),
                self.path.display()
            )
        })?;
        Ok(std::fs::metadata(&self.path)?.len())
    }
}

impl Drop for Recorder {
    /// An unfinished recording (an error on the way) is closed as `<name>.part`.
    fn drop(&mut self) {
        let _ = self.join();
    }
}

struct Channels {
    camera: u16,
    top: u16,
    tf: u16,
    pose: u16,
    step: u16,
    episode: u16,
    track: u16,
}

impl Channels {
    fn add<W: std::io::Write + std::io::Seek>(w: &mut mcap::Writer<W>) -> Result<Self> {
        use super::schema as s;
        let none = BTreeMap::new();
        let mut ch = |name: &str, schema: String, topic: &str| -> Result<u16> {
            let id = w.add_schema(name, "jsonschema", schema.as_bytes())?;
            Ok(w.add_channel(id, topic, "json", &none)?)
        };
        let img = s::compressed_image();
        Ok(Self {
            camera: ch("foxglove.CompressedImage", img.clone(), msg::CAMERA)?,
            top: ch("foxglove.CompressedImage", img, msg::TOP_VIEW)?,
            tf: ch("foxglove.FrameTransform", s::frame_transform(), msg::TF)?,
            pose: ch("foxglove.PoseInFrame", s::pose_in_frame(), msg::POSE)?,
            step: ch("sacpid.Step", s::step(), msg::STEP)?,
            episode: ch("sacpid.Episode", s::episode(), msg::EPISODE)?,
            track: ch("foxglove.SceneUpdate", s::scene_update(), msg::TRACK)?,
        })
    }
}

/// PNG without deflate: the zstd chunk compresses the raw rows (a rendered frame has a
/// handful of colours) better and 3x cheaper than PNG's own fast deflate does (measured: a
/// path4 episode of 838 steps takes 1.3 MB either way; writer CPU 0.07 against 0.11 ms/step).
pub fn png(data: &[u8], w: u32, h: u32, color: image::ExtendedColorType) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut out = Vec::with_capacity(data.len() / 4);
    PngEncoder::new_with_quality(
        &mut out,
        CompressionType::Uncompressed,
        FilterType::NoFilter,
    )
    .write_image(data, w, h, color)?;
    Ok(out)
}

fn quat_z(theta: f64) -> serde_json::Value {
    serde_json::json!({"x": 0.0, "y": 0.0, "z": (theta / 2.0).sin(), "w": (theta / 2.0).cos()})
}

fn scene_json(t: f64, track: &Track) -> serde_json::Value {
    let ts = Time::from_secs(t);
    let pts = |p: &[[f64; 2]]| -> Vec<serde_json::Value> {
        p.iter()
            .map(|q| serde_json::json!({"x": q[0], "y": q[1], "z": 0.0}))
            .collect()
    };
    let identity = serde_json::json!({"position": {"x": 0.0, "y": 0.0, "z": 0.0},
        "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}});
    let black = serde_json::json!({"r": 0.05, "g": 0.05, "b": 0.05, "a": 1.0});
    let mut lines = vec![
        serde_json::json!({"type": if track.main.closed {1} else {0},
        "pose": identity, "thickness": track.line_width, "scale_invariant": false,
        "points": pts(&track.main.pts), "color": black, "colors": [], "indices": []}),
    ];
    for b in &track.branches {
        lines.push(serde_json::json!({"type": 0, "pose": identity,
            "thickness": track.line_width, "scale_invariant": false,
            "points": pts(&b.line.pts), "color": black, "colors": [], "indices": []}));
    }
    serde_json::json!({"deletions": [], "entities": [{"timestamp": ts, "frame_id": "world",
        "id": "track", "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false,
        "metadata": [{"key": "path", "value": track.name}], "arrows": [], "cubes": [],
        "spheres": [], "cylinders": [], "lines": lines, "triangles": [], "texts": [],
        "models": []}]})
}

/// A `foxglove.CompressedImage` PNG as JSON, written directly (base64 needs no escaping).
fn image_json<'b>(ts: Time, frame_id: &str, png: &[u8], buf: &'b mut Vec<u8>) -> &'b [u8] {
    use std::io::Write as _;
    buf.clear();
    // {"timestamp":{"sec":S,"nsec":N},"frame_id":"F","format":"png","data":"<base64>"}
    buf.extend_from_slice(b"{\"timestamp\":{\"sec\":");
    let _ = write!(buf, "{},\"nsec\":{}", ts.sec, ts.nsec);
    buf.extend_from_slice(b"},\"frame_id\":\"");
    buf.extend_from_slice(frame_id.as_bytes());
    buf.extend_from_slice(b"\",\"format\":\"png\",\"data\":\"");
    let start = buf.len();
    buf.resize(start + png.len().div_ceil(3) * 4, 0);
    let n = base64::engine::general_purpose::STANDARD
        .encode_slice(png, &mut buf[start..])
        .unwrap_or(0);
    buf.truncate(start + n);
    buf.extend_from_slice(b"\"}");
    buf
}

fn write_loop(mut w: mcap::Writer<BufWriter<File>>, ch: Channels, rx: Receiver<Job>) -> Result<()> {
    let mut seq: BTreeMap<u16, u32> = BTreeMap::new();
    let mut put = |w: &mut mcap::Writer<BufWriter<File>>, channel_id: u16, t: f64, data: &[u8]| {
        let s = seq.entry(channel_id).or_insert(0);
        *s += 1;
        let time = msg::nanos(t);
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id,
                sequence: *s,
                log_time: time,
                publish_time: time,
            },
            data,
        )
    };
    let mut buf = Vec::new();
    for job in rx {
        match job {
            Job::Scene { t, track } => {
                put(
                    &mut w,
                    ch.track,
                    t,
                    &serde_json::to_vec(&scene_json(t, &track))?,
                )?;
            }
            Job::Episode { t, msg } => put(&mut w, ch.episode, t, &serde_json::to_vec(&msg)?)?,
            Job::Step(job) => {
                let t = job.log_t;
                let ts = Time::from_secs(t);
                if let Some(f) = &job.frame {
                    let data = png(
                        f.as_raw(),
                        f.width(),
                        f.height(),
                        image::ExtendedColorType::Rgb8,
                    )?;
                    put(
                        &mut w,
                        ch.camera,
                        t,
                        image_json(ts, "camera", &data, &mut buf),
                    )?;
                }
                if let Some((g, n)) = &job.top {
                    let data = png(g, *n, *n, image::ExtendedColorType::L8)?;
                    put(
                        &mut w,
                        ch.top,
                        t,
                        image_json(ts, "top_view", &data, &mut buf),
                    )?;
                }
                if let Some(p) = &job.msg.pose {
                    let tr = serde_json::json!({"timestamp": ts, "parent_frame_id": "world",
                        "child_frame_id": "robot",
                        "translation": {"x": p.x, "y": p.y, "z": 0.0}, "rotation": quat_z(p.theta)});
                    put(&mut w, ch.tf, t, &serde_json::to_vec(&tr)?)?;
                    let pose = serde_json::json!({"timestamp": ts, "frame_id": "world",
                        "pose": {"position": {"x": p.x, "y": p.y, "z": 0.0}, "orientation": quat_z(p.theta)}});
                    put(&mut w, ch.pose, t, &serde_json::to_vec(&pose)?)?;
                }
                put(&mut w, ch.step, t, &serde_json::to_vec(&job.msg)?)?;
            }
        }
    }
    w.finish()?;
    let mut inner = w.into_inner();
    use std::io::Write as _;
    inner.flush()?;
    inner.get_ref().sync_all()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_image_message_is_foxglove_compressed_image_json() {
        let mut buf = Vec::new();
        let png = [0x89u8, b'P', b'N', b'G', 1, 2, 3];
        let v: serde_json::Value =
            serde_json::from_slice(image_json(Time::from_secs(2.5), "camera", &png, &mut buf))
                .unwrap();
        assert_eq!(v["timestamp"]["sec"], 2);
        assert_eq!(v["timestamp"]["nsec"], 500_000_000);
        assert_eq!(v["frame_id"], "camera");
        assert_eq!(v["format"], "png");
        let data = v["data"].as_str().unwrap();
        assert_eq!(
            base64::engine::general_purpose::STANDARD
                .decode(data)
                .unwrap(),
            png
        );
    }
}
