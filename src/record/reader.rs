//! Reading a recording back: the metadata, the episodes with their frames and steps (a
//! recording made by sacpid), or the frames and measured velocities of a frames-only file.
//!
//! A file that ends early (a run killed mid-recording: no summary, no end magic) is read up
//! to its last complete chunk and marked [`Recording::truncated`]; one that is not an MCAP
//! file, or whose messages do not decode, is an [`InputError`] naming the file.

use super::items::{Item, Items, Topics};
pub use super::items::{RecFrame, RecStep};
use super::msg::{self, EpisodeMsg};
use crate::error::InputError;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One recorded episode.
#[derive(Debug, Clone)]
pub struct RecEpisode {
    pub start: EpisodeMsg,
    /// None when the file ended (or Ctrl-C cut the run) before the episode did.
    pub end: Option<EpisodeMsg>,
    pub steps: Vec<RecStep>,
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

/// Read `path` whole (tests, small files). `replay` and `drive` stream with
/// [`super::items::Items`] instead.
pub fn open(path: &Path) -> Result<Recording> {
    open_with(path, &Topics::default())
}

/// Read `path` whole, with these topic choices.
pub fn open_with(path: &Path, topics: &Topics) -> Result<Recording> {
    let mut items = Items::open(path, topics)?;
    let mut rec = Recording {
        path: path.to_path_buf(),
        ..Default::default()
    };
    // A complete file ends with the magic; otherwise it was cut (killed run, copy cut short).
    if !super::stream::is_complete(path)? {
        rec.truncated = Some("no MCAP end magic: the file was cut short".into());
    }
    while let Some(it) = items.next_item()? {
        match it {
            Item::Metadata(m) => rec.metadata = m,
            Item::EpisodeStart(e) => rec.episodes.push(RecEpisode {
                start: e,
                end: None,
                steps: Vec::new(),
            }),
            Item::EpisodeEnd(e) => {
                if let Some(ep) = rec.episodes.last_mut() {
                    ep.end = Some(e);
                }
            }
            Item::Step(s) => {
                let Some(ep) = rec.episodes.last_mut() else {
                    return Err(InputError(format!(
                        "{}: step message {} before any episode start",
                        path.display(),
                        s.msg.step
                    ))
                    .into());
                };
                ep.steps.push(s);
            }
            Item::Frame(f) => rec.frames.push(f),
        }
    }
    if let Some(why) = items.cut.take() {
        rec.truncated = Some(match rec.truncated {
            Some(t) => format!("{t}; {why}"),
            None => why,
        });
    }
    rec.topics = std::mem::take(&mut items.topics);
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
