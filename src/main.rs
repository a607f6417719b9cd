//! The `sacpid` binary: parse, run, report errors with their causes, set the exit code.

// burn-flex allocates every tensor result fresh (zeroed); glibc's malloc hands large blocks
// back to the kernel and refaults them on the next GEMM. mimalloc keeps them, which cut the
// paper-size SAC update by about 10 % here (`sacpid bench train`).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let code = match sacpid::cli::parse().and_then(sacpid::commands::run) {
        Ok(()) => 0,
        Err(err) => {
            eprintln!("error: {err:#}");
            sacpid::commands::exit_code(&err)
        }
    };
    std::process::exit(code);
}
