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

/// Run `f` on a worker of this crate's rayon pool (one thread per core).
///
/// burn-flex's large GEMMs split across the current rayon pool. Called from a thread outside
/// the pool (the main thread), the caller blocks while the pool's workers compute, and
/// between GEMMs the workers spin on both cores while the caller runs the element-wise ops
/// and autodiff bookkeeping: three threads on two cores. From inside the pool the caller is
/// itself a worker, so there are as many threads as cores. Measured on the 2-core Xeon
/// (`sacpid bench train`, paper 2x512 SAC-v1 update, 3 interleaved rounds): 64 ms outside,
/// 51 ms inside. Results are bit-identical (the split never changes a GEMM's summation order).
pub fn in_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    static POOL: std::sync::OnceLock<Option<rayon::ThreadPool>> = std::sync::OnceLock::new();
    match POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .thread_name(|i| format!("sacpid-{i}"))
            .build()
            .ok()
    }) {
        Some(pool) => pool.install(f),
        None => f(),
    }
}
