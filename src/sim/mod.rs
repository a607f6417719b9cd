//! Simulator: robot drive models, the rapier2d world with episode bookkeeping, and the
//! front-camera renderer (through [`crate::camera::Calibration`]). The simulator knows ground truth; the
//! vision pipeline and the controllers never read it.

pub mod appearance;
pub mod dynamics;
pub mod render;
pub mod robot;
pub mod truth;
pub mod world;

pub use render::Renderer;
pub use robot::Twist;
pub use world::{Status, Truth, World};
