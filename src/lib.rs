//! sacpid: train, evaluate and deploy a self-adaptive SAC-PID line-following controller.
//!
//! Data flow of one control period: [`sim::World`] (rapier2d body, ground truth) ->
//! [`sim::Renderer`] (camera frame) -> `vision` (13-dim state) -> controller (gains, w, v)
//! -> back to the world. `commands` holds the CLI verbs; `cli` turns arguments into typed
//! run configs and is the only module that knows clap.

pub mod atomic;
pub mod camera;
pub mod cli;
pub mod commands;
pub mod config;
pub mod control;
pub mod deploy;
pub mod env;
pub mod episode;
pub mod error;
pub mod evaluate;
pub mod interrupt;
pub mod record;
pub mod report;
pub mod rundir;
pub mod sac;
pub mod seed;
pub mod sim;
pub mod stats;
pub mod sweep;
pub mod track;
pub mod train;
pub mod tune;
pub mod vision;
