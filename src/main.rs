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

fn main() {
    quiet_broken_pipe();
    let code = match sacpid::cli::parse().and_then(sacpid::commands::run) {
        Ok(()) => sacpid::error::exit::OK,
        Err(err) => {
            eprintln!("error: {err:#}");
            sacpid::commands::exit_code(&err)
        }
    };
    std::process::exit(code);
}
