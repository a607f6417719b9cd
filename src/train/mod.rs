//! The SAC-PID training loop (paper Algorithm 1), above the environment: [`trainer`] collects
//! episodes through the same [`crate::sac::SacPid`] chain that evaluation steps, updates the
//! agent of [`crate::sac::training`], evaluates and checkpoints; [`sampling`] picks each
//! episode's training path.

pub mod sampling;
pub mod stats;
pub mod trainer;

pub use trainer::{EpisodeStats, RunEnd, Trainer};
