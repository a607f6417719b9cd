//! Deployment: the trained controller on a real robot, and the simulator standing in for
//! one over the same wire.
//!
//! `sacpid drive` ([`drive`]) reads frames from a camera source ([`source`], split from a
//! byte stream by [`frames`]), runs the same vision pipeline and controller as the simulator,
//! passes the command through the safety rules ([`guard`]) and sends it in the JSON-lines
//! wire format ([`wire`]) to a sink ([`sink`]). `sacpid sim-robot` ([`sim_robot`]) is the
//! simulator as a robot process: frames out, commands in, odometry back.

pub mod drive;
pub mod event;
pub mod frames;
pub mod guard;
pub mod mcap_frames;
#[cfg(feature = "ros2")]
pub mod ros2;
pub mod sim_robot;
pub mod sink;
pub mod source;
pub mod wire;
