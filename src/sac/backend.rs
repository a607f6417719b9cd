//! The one place that chooses where SAC tensors live. Inference and initialisation use
//! burn's pure-Rust CPU backend (flex, with simd, rayon and runtime-detected AVX-512
//! kernels; `--features ndarray` switches to burn's NdArray for comparison). The gradient
//! updates run where `[sac] device` (`train --device`) says: the CPU backend, or a GPU
//! backend built in with `--features wgpu` (Vulkan, Metal, DX12) or `--features cuda`.
//! Nothing else names a backend.

use crate::config::SacDevice;
use crate::error::InputError;
use burn::tensor::Device;

/// Name of the CPU backend in use (for bench tables).
pub const NAME: &str = if cfg!(feature = "ndarray") {
    "ndarray"
} else {
    "flex"
};

/// The CPU device with autodiff: inference, initial weights, and `--device cpu` training.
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

/// The autodiff device the updates of `choice` run on, or why there is none: a build
/// without the device's cargo feature, or (GPU) no adapter found when it is opened.
pub fn training_device(choice: SacDevice) -> anyhow::Result<Device> {
    if !choice.built_in() {
        return Err(InputError(format!(
            "sac.device = \"{0}\" needs a build with the {0} backend: cargo build --release \
             --features {0} (this binary has: {1})",
            choice.name(),
            built_in_names().join(", ")
        ))
        .into());
    }
    match choice {
        SacDevice::Cpu => Ok(device()),
        SacDevice::Wgpu => gpu::wgpu(),
        SacDevice::Cuda => gpu::cuda(),
    }
}

/// The devices this binary can train on.
pub fn built_in_names() -> Vec<&'static str> {
    [SacDevice::Cpu, SacDevice::Wgpu, SacDevice::Cuda]
        .into_iter()
        .filter(|d| d.built_in())
        .map(SacDevice::name)
        .collect()
}

/// A human name of the device the updates of `choice` run on (run folders, bench tables):
/// `cpu (flex)`, or the GPU backend with its adapter's name, e.g. `wgpu (llvmpipe (LLVM
/// 15.0.6, 256 bits))`.
pub fn describe(choice: SacDevice) -> String {
    match choice {
        SacDevice::Cpu => format!("cpu ({NAME})"),
        gpu => format!("{} ({})", gpu.name(), gpu::adapter_name(gpu)),
    }
}

#[cfg(any(feature = "wgpu", feature = "cuda"))]
mod gpu {
    use super::SacDevice;
    use burn::tensor::Device;

    /// The wgpu device, opened once (burn's runtime can be initialised only once).
    #[cfg(feature = "wgpu")]
    pub fn wgpu() -> anyhow::Result<Device> {
        use std::sync::OnceLock;
        static DEV: OnceLock<Result<Device, String>> = OnceLock::new();
        DEV.get_or_init(|| {
            Device::wgpu_options()
                .init()
                .map(Device::autodiff)
                .map_err(|e| {
                    format!(
                        "no wgpu adapter (Vulkan, Metal or DX12 device) could be opened: {e}; \
                         on Linux install the GPU's Vulkan driver (or mesa-vulkan-drivers for \
                         the software device) and check with vulkaninfo --summary"
                    )
                })
        })
        .clone()
        .map_err(anyhow::Error::msg)
    }

    #[cfg(not(feature = "wgpu"))]
    pub fn wgpu() -> anyhow::Result<Device> {
        unreachable!("checked by built_in")
    }

    /// The first CUDA device.
    #[cfg(feature = "cuda")]
    pub fn cuda() -> anyhow::Result<Device> {
        Ok(Device::cuda(0usize).autodiff())
    }

    #[cfg(not(feature = "cuda"))]
    pub fn cuda() -> anyhow::Result<Device> {
        unreachable!("checked by built_in")
    }

    /// The adapter's own name (opens the device), or why it cannot be opened.
    pub fn adapter_name(choice: SacDevice) -> String {
        let dev = match choice {
            SacDevice::Wgpu => wgpu(),
            _ => cuda(),
        };
        match dev {
            Ok(d) => d
                .inner()
                .identity()
                .map(|i| i.name)
                .unwrap_or_else(|| "unnamed adapter".into()),
            Err(e) => format!("unavailable: {e}"),
        }
    }
}

#[cfg(not(any(feature = "wgpu", feature = "cuda")))]
mod gpu {
    use super::SacDevice;
    use burn::tensor::Device;

    pub fn wgpu() -> anyhow::Result<Device> {
        unreachable!("checked by built_in")
    }

    pub fn cuda() -> anyhow::Result<Device> {
        unreachable!("checked by built_in")
    }

    pub fn adapter_name(_: SacDevice) -> String {
        "not built in".into()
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
