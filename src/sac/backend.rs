//! The one place that chooses where SAC tensors live: burn's pure-Rust CPU backend (flex,
//! with simd, rayon and runtime-detected AVX-512 kernels) with autodiff. Building with
//! `--features ndarray` switches to burn's NdArray CPU backend for comparison
//! (`cargo run --release --features ndarray -- bench train`). A GPU backend is a change here
//! plus the matching burn cargo feature (`cuda`/`wgpu`): nothing else names a backend.

use burn::tensor::Device;

/// Name of the backend in use (for bench tables).
pub const NAME: &str = if cfg!(feature = "ndarray") {
    "ndarray"
} else {
    "flex"
};

/// The training device (autodiff over the CPU backend).
pub fn device() -> Device {
    #[cfg(feature = "ndarray")]
    {
        #[allow(deprecated)] // burn marks ndarray deprecated; kept only for the comparison
        Device::ndarray().autodiff()
    }
    #[cfg(not(feature = "ndarray"))]
    {
        Device::flex().autodiff()
    }
}
