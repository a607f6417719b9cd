//! The `sacpid` binary: parse, run, report errors with their causes, set the exit code.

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
