//! The frames of a recording or a robot's log for `drive --camera mcap:FILE`, streamed (memory
//! bounded by a chunk): a sacpid recording's step frames with their measured velocity, or a
//! log's frames (this project's JSON topics or a ROS 2 bag) with the latest velocity.

use crate::record::items::{Item, Items, Topics};
use crate::record::msg::Velocity;
use anyhow::Result;
use std::path::Path;

/// One encoded frame and the odometry recorded with it.
pub type RecordedFrame = (Vec<u8>, Option<Velocity>);

/// The frames of `file` in file order (a cut file: up to its last complete chunk).
pub fn open(
    file: &Path,
    topics: &Topics,
) -> Result<impl Iterator<Item = Result<RecordedFrame>> + Send + 'static> {
    let mut items = Items::open(file, topics)?;
    let mut done = false;
    Ok(std::iter::from_fn(move || {
        while !done {
            match items.next_item() {
                Ok(Some(Item::Step(s))) => {
                    if let Some(img) = s.image {
                        return Some(Ok((img, Some(s.msg.measured))));
                    }
                }
                Ok(Some(Item::Frame(f))) => return Some(Ok((f.image, f.velocity))),
                Ok(Some(_)) => {}
                Ok(None) => done = true,
                Err(e) => {
                    done = true;
                    return Some(Err(e));
                }
            }
        }
        None
    }))
}
