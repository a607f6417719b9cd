//! SAC-PID: the upper controller of the paper, in two halves.
//!
//! Inference (all that deployment needs): [`action`] (actions to gains), [`policy`] (the
//! policy's forward pass and squash), [`obs`] (the observation from vision states),
//! [`controller`] ([`SacPid`], the one control chain) and [`model`] (model folders on disk).
//! Training ([`training`]): the replay buffer, the soft actor-critic agent and its gradient
//! steps, the optimiser, checkpoints. The training loop that drives episodes sits above the
//! environment, in [`crate::train`].

pub mod action;
pub mod backend;
pub mod controller;
pub mod model;
pub mod nets;
pub mod obs;
pub mod policy;
pub mod training;

pub use action::{ACT, gains_from_action};
pub use controller::{Decision, SacPid};
pub use model::Model;
