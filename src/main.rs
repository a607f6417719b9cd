//! The `sacpid` binary: parse, run, report errors with their causes, set the exit code.

// burn-flex allocates every tensor result fresh (zeroed); glibc's malloc hands large blocks
// back to the kernel and refaults them on the next GEMM. mimalloc keeps them, which cut the
// paper-size SAC update by about 10 % here (`sacpid bench train`).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// A closed stdout (`sacpid paths | head -1`) ends the process quietly with success, as
/// ripgrep does, instead of a panic with a backtrace: `println!` panics on a broken pipe.
fn quiet_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(sacpid::error::exit::OK);
        }
        default(info)
    }));
}

/// Mesa's Vulkan drivers (and so wgpu on Linux) probe for a Wayland display through
/// libwayland-client, which prints "error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment." once per probe where the variable is unset (a headless machine, a CI job,
/// a Slurm task). An empty private folder answers the probe quietly: there is no display.
/// Returns the folder made (removed again at exit).
#[cfg(all(unix, feature = "wgpu"))]
fn quiet_wayland_probe() -> Option<std::path::PathBuf> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return None;
    }
    let dir = std::env::temp_dir().join(format!("sacpid-xdg-{}", std::process::id()));
    use std::os::unix::fs::DirBuilderExt;
    if std::fs::DirBuilder::new().mode(0o700).create(&dir).is_ok() {
        // SAFETY: called first thing in main, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        return Some(dir);
    }
    None
}

fn main() {
    #[cfg(all(unix, feature = "wgpu"))]
    let xdg = quiet_wayland_probe();
    quiet_broken_pipe();
    let code = match sacpid::cli::parse().and_then(sacpid::commands::run) {
        Ok(()) => sacpid::error::exit::OK,
        Err(err) => {
            eprintln!("error: {err:#}");
            sacpid::commands::exit_code(&err)
        }
    };
    #[cfg(all(unix, feature = "wgpu"))]
    if let Some(d) = xdg {
        let _ = std::fs::remove_dir(d);
    }
    std::process::exit(code);
}
