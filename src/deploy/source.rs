//! Camera sources for `drive --camera SRC`, each read on its own thread and handed to the
//! drive loop as [`Event`]s over a small bounded channel (memory stays bounded by a few
//! frames):
//!
//! - `pipe:-`: concatenated PNG or JPEG images on stdin (ffmpeg's `image2pipe`, GStreamer's
//!   `fdsink`, `rpicam-vid --codec mjpeg -o -`);
//! - `tcp:HOST:PORT`: the same stream over TCP (drive connects, retrying for a few seconds);
//! - `dir:FOLDER`: the folder's PNG and JPEG files in name order;
//! - `mcap:FILE`: the `/camera/image` frames of a recording or a robot's log, with the
//!   recorded `/robot/velocity` as odometry when present.
//!
//! - `v4l:/dev/videoN` (built with `--features v4l`): a V4L2 camera's MJPEG frames.
//!
//! - `ros2:/TOPIC` (built with `--features ros2`): a ROS 2 camera topic
//!   ([`super`]`::ros2`); without the feature, `examples/ros2_bridge.py` feeds `pipe:-`.

use super::event::spawn;
pub use super::event::{Event, Source};
use super::frames::{Piece, Splitter};
use crate::error::InputError;
use std::io::Read;
use std::net::TcpStream;
use std::path::PathBuf;
use std::sync::mpsc::SyncSender;
use std::time::{Duration, Instant};

/// Where frames come from.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceSpec {
    Pipe,
    Tcp(String),
    Dir(PathBuf),
    Mcap(PathBuf),
    /// A V4L2 device (`--features v4l`).
    V4l(PathBuf),
    /// A ROS 2 camera topic (`--features ros2`).
    Ros2(String),
}

impl SourceSpec {
    /// Parse `--camera`.
    pub fn parse(s: &str) -> Result<Self, InputError> {
        let (kind, rest) = s.split_once(':').unwrap_or((s, ""));
        match (kind, rest) {
            ("pipe", "-") => Ok(SourceSpec::Pipe),
            ("tcp", a) if a.contains(':') => Ok(SourceSpec::Tcp(a.to_string())),
            ("dir", d) if !d.is_empty() => Ok(SourceSpec::Dir(d.into())),
            ("mcap", f) if !f.is_empty() => Ok(SourceSpec::Mcap(f.into())),
            ("v4l", d) if cfg!(feature = "v4l") && !d.is_empty() => Ok(SourceSpec::V4l(d.into())),
            ("v4l", _) => Err(InputError(format!(
                "--camera {s}: this sacpid was built without the `v4l` feature; rebuild with \
                 `cargo build --release --features v4l`, or pipe the camera in: \
                 `ffmpeg -f v4l2 -i /dev/video0 -f image2pipe -c:v mjpeg - | sacpid drive --camera pipe:- ...`"
            ))),
            ("ros2", t) if cfg!(feature = "ros2") && t.starts_with('/') => {
                Ok(SourceSpec::Ros2(t.into()))
            }
            ("ros2", _) => Err(InputError(format!(
                "--camera {s}: expected ros2:/TOPIC in a sacpid built with `--features ros2`; \
                 without it, bridge: `python3 examples/ros2_bridge.py --image TOPIC -- sacpid drive --camera pipe:- ...`"
            ))),
            _ => Err(InputError(format!(
                "--camera {s}: expected pipe:-, tcp:HOST:PORT, dir:FOLDER or mcap:FILE"
            ))),
        }
    }
}

/// Split a byte stream into frames until it ends or the drive loop goes away.
fn read_stream(mut r: impl Read, name: String, tx: SyncSender<Event>) {
    let mut split = Splitter::new();
    let mut buf = vec![0u8; 64 << 10];
    loop {
        let n = match r.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => {
                let _ = tx.send(Event::Failed(format!("reading {name}: {e}")));
                return;
            }
        };
        split.push(&buf[..n]);
        while let Some(p) = split.next_piece() {
            let ev = match p {
                Piece::Image(bytes) => Event::Frame {
                    bytes,
                    at: Instant::now(),
                    odom: None,
                },
                Piece::Garbage(n) => Event::Bad(format!("{n} bytes of {name} that are no image")),
            };
            if tx.send(ev).is_err() {
                return;
            }
        }
    }
    if let Some(Piece::Garbage(n)) = split.finish() {
        let _ = tx.send(Event::Bad(format!(
            "{n} bytes of a cut image at the end of {name}"
        )));
    }
    let _ = tx.send(Event::End);
}

/// Connect to `addr`, retrying for `wait` (the camera process may still be starting).
fn connect(addr: &str, wait: Duration) -> Result<TcpStream, InputError> {
    let t0 = Instant::now();
    loop {
        match TcpStream::connect(addr) {
            Ok(s) => return Ok(s),
            Err(e) if t0.elapsed() >= wait => {
                return Err(InputError(format!(
                    "--camera tcp:{addr}: cannot connect: {e}"
                )));
            }
            Err(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// The PNG and JPEG files of `dir` in name order (also `vision-eval --images`).
pub fn image_files(dir: &std::path::Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| matches!(x.to_ascii_lowercase().as_str(), "png" | "jpg" | "jpeg"))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// Open a source: errors (no such folder, nothing listening) come back at once.
pub fn open(spec: &SourceSpec, topics: &crate::record::items::Topics) -> anyhow::Result<Source> {
    Ok(match spec.clone() {
        SourceSpec::Pipe => spawn(|tx| read_stream(std::io::stdin().lock(), "stdin".into(), tx)),
        SourceSpec::Tcp(addr) => {
            let s = connect(&addr, Duration::from_secs(5))?;
            spawn(move |tx| read_stream(s, format!("tcp:{addr}"), tx))
        }
        SourceSpec::Dir(dir) => {
            let files = image_files(&dir)
                .map_err(|e| InputError(format!("--camera dir:{}: {e}", dir.display())))?;
            if files.is_empty() {
                let e = format!("--camera dir:{}: no PNG or JPEG files", dir.display());
                return Err(InputError(e).into());
            }
            spawn(move |tx| {
                for f in files {
                    let ev = match std::fs::read(&f) {
                        Ok(bytes) => Event::Frame {
                            bytes,
                            at: Instant::now(),
                            odom: None,
                        },
                        Err(e) => Event::Bad(format!("{}: {e}", f.display())),
                    };
                    if tx.send(ev).is_err() {
                        return;
                    }
                }
                let _ = tx.send(Event::End);
            })
        }
        SourceSpec::V4l(dev) => v4l::open(&dev)?,
        #[cfg(feature = "ros2")]
        SourceSpec::Ros2(topic) => super::ros2::open_source(&topic)?,
        #[cfg(not(feature = "ros2"))]
        SourceSpec::Ros2(topic) => {
            return Err(InputError(format!("--camera ros2:{topic}: built without `ros2`")).into());
        }
        SourceSpec::Mcap(file) => {
            let frames = super::mcap_frames::open(&file, topics)?;
            spawn(move |tx| {
                for f in frames {
                    let ev = match f {
                        Ok((bytes, odom)) => Event::Frame {
                            bytes,
                            at: Instant::now(),
                            odom,
                        },
                        Err(e) => Event::Failed(format!("{e:#}")),
                    };
                    let failed = matches!(ev, Event::Failed(_));
                    if tx.send(ev).is_err() || failed {
                        return;
                    }
                }
                let _ = tx.send(Event::End);
            })
        }
    })
}

/// V4L2 capture with the pure-Rust `linuxvideo` crate: MJPEG (or JPEG) at the camera's
/// current size, one frame per dequeued buffer.
#[cfg(feature = "v4l")]
mod v4l {
    use super::super::event::{Event, Source, spawn};
    use crate::error::InputError;
    use linuxvideo::format::{PixFormat, PixelFormat};
    use linuxvideo::{BufType, Device};
    use std::path::Path;
    use std::time::Instant;

    pub fn open(dev: &Path) -> anyhow::Result<Source> {
        let bad = |e: String| InputError(format!("--camera v4l:{}: {e}", dev.display()));
        let device = Device::open(dev).map_err(|e| bad(e.to_string()))?;
        let formats: Vec<PixelFormat> = device
            .formats(BufType::VIDEO_CAPTURE)
            .filter_map(|f| f.ok().map(|f| f.pixel_format()))
            .collect();
        let fmt = [PixelFormat::MJPG, PixelFormat::JPEG]
            .into_iter()
            .find(|f| formats.contains(f))
            .ok_or_else(|| {
                bad(format!(
                    "the camera offers no MJPEG ({formats:?}); convert with ffmpeg into pipe:-"
                ))
            })?;
        let current = device
            .format(BufType::VIDEO_CAPTURE)
            .map_err(|e| bad(e.to_string()))?;
        let (w, h) = match current {
            linuxvideo::format::Format::VideoCapture(p) => (p.width(), p.height()),
            _ => (640, 480),
        };
        let capture = device
            .video_capture(PixFormat::new(w, h, fmt))
            .map_err(|e| bad(e.to_string()))?;
        let mut stream = capture.into_stream().map_err(|e| bad(e.to_string()))?;
        let name = dev.display().to_string();
        Ok(spawn(move |tx| {
            loop {
                let got = stream.dequeue(|buf| Ok((buf.is_error(), buf.to_vec())));
                let ev = match got {
                    Ok((false, bytes)) => Event::Frame {
                        bytes,
                        at: Instant::now(),
                        odom: None,
                    },
                    Ok((true, _)) => Event::Bad(format!("a buffer of {name} flagged as an error")),
                    Err(e) => Event::Failed(format!("reading {name}: {e}")),
                };
                let failed = matches!(ev, Event::Failed(_));
                if tx.send(ev).is_err() || failed {
                    return;
                }
            }
        }))
    }
}

#[cfg(not(feature = "v4l"))]
mod v4l {
    pub fn open(dev: &std::path::Path) -> anyhow::Result<super::Source> {
        Err(crate::error::InputError(format!(
            "--camera v4l:{}: built without the `v4l` feature",
            dev.display()
        ))
        .into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_bad_ones_say_what_is_expected() {
        assert_eq!(SourceSpec::parse("pipe:-").unwrap(), SourceSpec::Pipe);
        assert_eq!(
            SourceSpec::parse("tcp:127.0.0.1:5000").unwrap(),
            SourceSpec::Tcp("127.0.0.1:5000".into())
        );
        assert_eq!(
            SourceSpec::parse("dir:frames").unwrap(),
            SourceSpec::Dir("frames".into())
        );
        assert!(
            SourceSpec::parse("webcam")
                .unwrap_err()
                .0
                .contains("expected pipe:-")
        );
        assert!(
            SourceSpec::parse("v4l:/dev/video0")
                .unwrap_err()
                .0
                .contains("--features v4l")
        );
    }
}
