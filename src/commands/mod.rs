//! The CLI verbs, each a function over a typed [`Command`]. Errors carry context naming the
//! file and the problem; [`exit_code`] maps bad input to exit code 2.

mod bench;
pub mod bench_torch;
pub mod bench_train;
pub mod compare;
pub mod drive;
pub mod eval;
mod paths;
pub mod render;
pub mod replay;
pub mod sim_robot;
pub mod sweep;
pub mod table1;
pub mod train;
pub mod tune;
pub mod vision;
pub mod vision_eval;
pub mod vision_images;

use crate::config::Config;
use anyhow::Result;
use std::path::PathBuf;

/// A parsed, typed command.
#[derive(Debug, Clone)]
pub enum Command {
    Paths,
    Show {
        path: String,
        output: PathBuf,
    },
    Render {
        config: Config,
        args: render::RenderArgs,
    },
    Config {
        config: Config,
    },
    Vision {
        config: Config,
        args: vision::VisionArgs,
    },
    Eval {
        config: Config,
        args: eval::EvalArgs,
    },
    Train {
        config: Config,
        args: train::TrainArgs,
    },
    Bench {
        config: Config,
        what: String,
        json: bool,
        repeat: usize,
    },
    BenchTorch {
        config: Config,
        args: bench_torch::TorchArgs,
    },
    Tune {
        config: Config,
        args: tune::TuneArgs,
    },
    Compare {
        config: Config,
        args: compare::CompareArgs,
    },
    Table1 {
        config: Config,
        args: table1::Table1Args,
    },
    VisionRealism {
        config: Config,
        args: vision_eval::RealismArgs,
    },
    VisionEval {
        config: Config,
        args: vision_eval::VisionEvalArgs,
    },
    VisionImages {
        config: Config,
        args: vision_images::ImagesArgs,
    },
    Replay {
        config: Config,
        args: replay::ReplayArgs,
    },
    Drive {
        config: Config,
        args: drive::DriveArgs,
    },
    SimRobot {
        config: Config,
        args: sim_robot::SimRobotArgs,
    },
    Sweep {
        args: sweep::SweepArgs,
    },
    SweepReport {
        args: sweep::ReportArgs,
    },
}

/// Run one command.
pub fn run(cmd: Command) -> Result<()> {
    match cmd {
        Command::Paths => paths::list(),
        Command::Show { path, output } => paths::show(&path, &output),
        Command::Render { config, args } => render::render(&config, &args),
        Command::Vision { config, args } => vision::run(&config, &args),
        Command::VisionEval { config, args } => vision_eval::run(&config, &args),
        Command::VisionRealism { config, args } => vision_eval::realism(&config, &args),
        Command::VisionImages { config, args } => vision_images::run(&config, &args),
        Command::Eval { config, args } => eval::run(&config, &args),
        Command::Train { config, args } => train::run(&config, &args),
        Command::Tune { config, args } => tune::run(&config, &args),
        Command::Compare { config, args } => compare::run(&config, &args),
        Command::Table1 { config, args } => table1::run(&config, &args),
        Command::Replay { config, args } => replay::run(&config, &args),
        Command::Drive { config, args } => drive::run(&config, &args),
        Command::SimRobot { config, args } => sim_robot::run(&config, &args),
        Command::Sweep { args } => sweep::run(&args),
        Command::SweepReport { args } => sweep::report(&args),
        Command::Bench {
            config,
            what,
            json,
            repeat,
        } => {
            if what != "train" && !json {
                bench::closed_loop_table(&config)?;
            }
            if what != "loop" {
                let b = bench_train::measure(&config, repeat)?;
                if json {
                    println!("{}", serde_json::to_string(&b)?);
                } else {
                    bench_train::print(&b);
                }
            }
            Ok(())
        }
        Command::BenchTorch { config, args } => bench_torch::run(&config, &args),
        Command::Config { config } => {
            print!("{}", config.to_toml());
            Ok(())
        }
    }
}

/// The exit code of an error ([`crate::error::exit`]): 130 after Ctrl-C, 2 for bad input
/// (config, path file, unknown name, bad model file), 1 otherwise.
pub fn exit_code(err: &anyhow::Error) -> i32 {
    use crate::error::{Interrupted, exit};
    if err.chain().any(|e| e.is::<Interrupted>()) {
        return exit::INTERRUPTED;
    }
    let input = err.chain().any(|e| {
        e.is::<crate::track::PathError>()
            || e.is::<crate::config::ConfigError>()
            || e.is::<crate::error::InputError>()
    });
    if input { exit::BAD_INPUT } else { exit::FAILED }
}
