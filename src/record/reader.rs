//! Reading a recording back: the metadata, the episodes with their frames and steps (a
//! recording made by sacpid), or the frames and measured velocities of a frames-only file.
//!
//! A file that ends early (a run killed mid-recording: no summary, no end magic) is read up
//! to its last complete chunk and marked [`Recording::truncated`]; one that is not an MCAP
//! file, or whose messages do not decode, is an [`InputError`] naming the file.

use super::msg::{self, CompressedImage, EpisodeMsg, StepMsg, Velocity};
use crate::error::InputError;
use anyhow::{Context, Result};
use base64::Engine as _;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One recorded control period with the frame it saw.
#[derive(Debug, Clone)]
pub struct RecStep {
    pub msg: StepMsg,
    /// Log time of the step in the file, ns.
    pub log_time: u64,
    /// Encoded camera frame (PNG or JPEG), if recorded.
    pub image: Option<Vec<u8>>,
}

/// One recorded episode.
#[derive(Debug, Clone)]
pub struct RecEpisode {
    pub start: EpisodeMsg,
    /// None when the file ended (or Ctrl-C cut the run) before the episode did.
    pub end: Option<EpisodeMsg>,
    pub steps: Vec<RecStep>,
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

/// What a file holds.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    pub path: PathBuf,
    /// The `sacpid` metadata record (empty for a file not made by sacpid).
    pub metadata: BTreeMap<String, String>,
    pub episodes: Vec<RecEpisode>,
    /// The `/camera/image` frames in order (with velocities) that no step claimed: every
    /// frame of a frames-only file; those of a sacpid recording are in their steps.
    pub frames: Vec<RecFrame>,
    /// Message count per topic.
    pub topics: BTreeMap<String, usize>,
    /// Why the file ended early (None for a complete file).
    pub truncated: Option<String>,
}

impl Recording {
    /// Whether the file holds sacpid steps (else it is frames-only).
    pub fn has_steps(&self) -> bool {
        self.topics.get(msg::STEP).copied().unwrap_or(0) > 0
    }
}

fn bad(path: &Path, what: String) -> anyhow::Error {
    InputError(format!("{}: {what}", path.display())).into()
}

fn decode<T: serde::de::DeserializeOwned>(
    path: &Path,
    topic: &str,
    seq: u32,
    data: &[u8],
) -> Result<T> {
    serde_json::from_slice(data).map_err(|e| {
        bad(
            path,
            format!("message {seq} on {topic} does not decode: {e}"),
        )
    })
}

/// Read `path` whole.
pub fn open(path: &Path) -> Result<Recording> {
    let buf = std::fs::read(path).map_err(|e| bad(path, format!("cannot read recording: {e}")))?;
    if buf.len() < 8 || &buf[..8] != mcap::MAGIC {
        return Err(bad(
            path,
            "not an MCAP file (no MCAP magic at the start)".into(),
        ));
    }
    let lenient = || mcap::read::Options::IgnoreEndMagic.into();
    let mut rec = Recording {
        path: path.to_path_buf(),
        ..Default::default()
    };
    // A complete file ends with the magic; otherwise it was cut (killed run, copy cut short).
    if !buf.ends_with(mcap::MAGIC) {
        rec.truncated = Some("no MCAP end magic: the file was cut short".into());
    }
    // Metadata: the records before the first chunk.
    for r in mcap::read::LinearReader::new_with_options(&buf, lenient())
        .map_err(|e| bad(path, format!("unreadable MCAP: {e}")))?
    {
        match r {
            Ok(mcap::records::Record::Metadata(m)) if m.name == msg::METADATA => {
                rec.metadata = m.metadata;
                break;
            }
            Ok(mcap::records::Record::Chunk { .. }) | Err(_) => break,
            Ok(_) => {}
        }
    }
    let stream = mcap::read::MessageStream::new_with_options(&buf, lenient())
        .map_err(|e| bad(path, format!("unreadable MCAP: {e}")))?;
    let b64 = base64::engine::general_purpose::STANDARD;
    let mut velocity: Option<Velocity> = None;
    let mut count = 0usize;
    for m in stream {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                let why = format!("after {count} complete messages: {e}");
                if rec.truncated.is_none() && count == 0 {
                    return Err(bad(path, format!("corrupt MCAP: {e}")));
                }
                rec.truncated = Some(match rec.truncated {
                    Some(t) => format!("{t}; read {why}"),
                    None => format!("corrupt data {why}"),
                });
                break;
            }
        };
        count += 1;
        let topic = m.channel.topic.as_str();
        *rec.topics.entry(topic.to_string()).or_insert(0) += 1;
        match topic {
            msg::CAMERA => {
                let img: CompressedImage = decode(path, topic, m.sequence, &m.data)?;
                let bytes = b64.decode(img.data.as_bytes()).map_err(|e| {
                    bad(
                        path,
                        format!("message {} on {topic}: bad base64: {e}", m.sequence),
                    )
                })?;
                rec.frames.push(RecFrame {
                    log_time: m.log_time,
                    image: bytes,
                    velocity,
                });
            }
            msg::VELOCITY => velocity = Some(decode(path, topic, m.sequence, &m.data)?),
            msg::EPISODE => {
                let e: EpisodeMsg = decode(path, topic, m.sequence, &m.data)?;
                if e.event == "start" {
                    rec.episodes.push(RecEpisode {
                        start: e,
                        end: None,
                        steps: Vec::new(),
                    });
                } else if let Some(ep) = rec.episodes.last_mut() {
                    ep.end = Some(e);
                }
            }
            msg::STEP => {
                let s: StepMsg = decode(path, topic, m.sequence, &m.data)?;
                // The frame the state came from moves into the step (held once, not twice).
                let image = match rec.frames.last() {
                    Some(f) if f.log_time == m.log_time => rec.frames.pop().map(|f| f.image),
                    _ => None,
                };
                let Some(ep) = rec.episodes.last_mut() else {
                    return Err(bad(
                        path,
                        format!("step message {} before any episode start", m.sequence),
                    ));
                };
                ep.steps.push(RecStep {
                    msg: s,
                    log_time: m.log_time,
                    image,
                });
            }
            _ => {}
        }
    }
    Ok(rec)
}

/// The resolved config stored in a recording's metadata.
pub fn config(rec: &Recording) -> Result<Option<crate::config::Config>> {
    let Some(text) = rec.metadata.get("config") else {
        return Ok(None);
    };
    let name = format!("{} (metadata `config`)", rec.path.display());
    crate::config::Config::from_toml_str(text, &name)
        .map(Some)
        .with_context(|| format!("reading the config of {}", rec.path.display()))
}
