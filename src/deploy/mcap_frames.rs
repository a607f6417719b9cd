//! The frames of a recording or a robot's log for `drive --camera mcap:FILE`: a sacpid
//! recording's step frames with their measured velocity, or a frames-only file's
//! `/camera/image` frames with the latest `/robot/velocity` (read by [`crate::record::reader`]).

use crate::record::msg::Velocity;
use crate::record::reader;
use anyhow::Result;
use std::path::Path;

/// One encoded frame and the odometry recorded with it.
pub type RecordedFrame = (Vec<u8>, Option<Velocity>);

/// The frames of `file` in log-time order (a cut file: up to its last complete chunk).
pub fn open(file: &Path) -> Result<impl Iterator<Item = Result<RecordedFrame>> + Send + 'static> {
    let rec = reader::open(file)?;
    let mut frames: Vec<RecordedFrame> = Vec::new();
    for ep in rec.episodes {
        for s in ep.steps {
            if let Some(img) = s.image {
                frames.push((img, Some(s.msg.measured)));
            }
        }
    }
    frames.extend(rec.frames.into_iter().map(|f| (f.image, f.velocity)));
    if frames.is_empty() {
        return Err(crate::error::InputError(format!(
            "--camera mcap:{}: no frames on {}",
            file.display(),
            crate::record::msg::CAMERA
        ))
        .into());
    }
    Ok(frames.into_iter().map(Ok))
}
