//! The one place that chooses where SAC tensors live: burn's pure-Rust CPU backend (flex)
//! with autodiff. A GPU backend is a change here plus the matching burn cargo feature
//! (`cuda`/`wgpu`): nothing else names a backend.

use burn::tensor::Device;

/// The training device (autodiff over flex).
pub fn device() -> Device {
    Device::flex().autodiff()
}
