//! Simulator: robot drive models, the rapier2d world with episode bookkeeping, and the
//! front-camera renderer with its calibration. The simulator knows ground truth; the
//! vision pipeline and the controllers never read it.

pub mod camera;
pub mod render;
pub mod robot;
pub mod truth;
pub mod world;

pub use camera::Calibration;
pub use render::Renderer;
pub use robot::Twist;
pub use world::{Status, Truth, World};
