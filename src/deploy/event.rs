//! What a camera source hands the drive loop: [`Event`]s over a small bounded channel from
//! the source's own thread ([`spawn`]), so memory stays bounded by a few frames.

use crate::record::msg::Velocity;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::time::Instant;

/// What a source delivers.
#[derive(Debug)]
pub enum Event {
    /// One encoded image, when its last byte arrived, with the odometry recorded with it.
    Frame {
        bytes: Vec<u8>,
        at: Instant,
        odom: Option<Velocity>,
    },
    /// Bytes that were no image (skipped garbage, a cut or oversized image).
    Bad(String),
    /// The stream ended.
    End,
    /// The source failed while reading (the message names it).
    Failed(String),
}

/// A running source: its events.
pub struct Source {
    pub events: Receiver<Event>,
}

pub fn spawn(f: impl FnOnce(SyncSender<Event>) + Send + 'static) -> Source {
    let (tx, rx) = sync_channel(2);
    std::thread::Builder::new()
        .name("sacpid-camera".into())
        .spawn(move || f(tx))
        .expect("spawning the camera thread");
    Source { events: rx }
}
