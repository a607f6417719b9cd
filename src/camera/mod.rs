//! The camera model, below both the simulator and the vision pipeline: a pinhole
//! [`Calibration`] (intrinsics and the mount on the robot) built from `[camera]` config keys.
//! The simulator renders through it; vision inverts it for the top view. It knows nothing of
//! either, so a real robot's calibration loads the same way (`--config cam.toml`).

pub mod calibration;
pub mod frame;
pub mod realism;

pub use calibration::Calibration;
