//! Reports: PNG plots (plotters, with a bundled DejaVu Sans so text renders on any machine)
//! and tables. Plots are written atomically through [`crate::atomic`].

pub mod intervals;
pub mod plot;
pub mod progress;
pub mod training;
pub mod vision_debug;

pub use progress::Progress;
