//! The one place where clap's parsed arguments become typed [`Command`]s (with their resolved
//! configs): one function per verb.

use super::args::*;
use super::common::{load_config, path_list};
use crate::commands::Command;
use crate::config::SacDevice;
use anyhow::Result;

/// `--episodes 0` is bad input, not one episode.
fn at_least_one_episode(episodes: usize) -> Result<()> {
    if episodes == 0 {
        return Err(
            crate::error::InputError("--episodes must be at least 1 (got 0)".into()).into(),
        );
    }
    Ok(())
}

pub(super) fn from_cli(cli: Cli) -> Result<Command> {
    match cli.cmd {
        Cmd::Paths => Ok(Command::Paths),
        Cmd::Show(a) => show(a),
        Cmd::Render(a) => super::vision::render(a),
        Cmd::Vision(a) => super::vision::vision(a),
        Cmd::VisionEval(a) => super::vision::vision_eval(a),
        Cmd::Train(a) => train(a),
        Cmd::Eval(a) => eval(a),
        Cmd::Compare(a) => compare(a),
        Cmd::Replay(a) => replay(a),
        Cmd::Drive(a) => super::deploy::drive(a),
        Cmd::SimRobot(a) => super::deploy::sim_robot(a),
        Cmd::Tune(a) => tune(a),
        Cmd::Sweep(a) => super::sweep::sweep(a),
        Cmd::Bench(a) => bench(a),
        Cmd::Config(a) => config(a),
    }
}

/// `sacpid show`.
fn show(ShowCli { path, output }: ShowCli) -> Result<Command> {
    Ok(Command::Show { path, output })
}

/// `sacpid train`.
fn train(
    TrainCli {
        path,
        allow_heldout,
        name,
        episodes,
        seed,
        resume,
        out,
        models_dir,
        device,
        cfg,
    }: TrainCli,
) -> Result<Command> {
    let mut config = load_config(&cfg)?;
    if let Some(s) = seed {
        config.seed = s;
    }
    if resume.is_some() && (!cfg.overrides().is_empty() || seed.is_some()) {
        return Err(crate::error::InputError(
            "--resume continues with the run's own saved config.toml (so that it repeats \
                     the uninterrupted run exactly): drop --config, --set and --seed \
                     (--episodes N extends the run)"
                .into(),
        )
        .into());
    }
    Ok(Command::Train {
        config,
        args: crate::commands::train::TrainArgs {
            path,
            name,
            out,
            resume,
            episodes,
            models_dir,
            allow_heldout,
            device: device.as_deref().and_then(SacDevice::parse),
        },
    })
}

/// `sacpid eval`.
fn eval(
    EvalCli {
        controller,
        model,
        path,
        all: _,
        episodes,
        seed,
        no_jitter,
        randomize,
        json,
        out,
        force,
        table1,
        record,
        cfg,
    }: EvalCli,
) -> Result<Command> {
    use crate::commands::eval::EvalArgs;
    use crate::evaluate::ControllerChoice;
    let config = load_config(&cfg)?;
    at_least_one_episode(episodes)?;
    if table1 {
        return Ok(Command::Table1 {
            args: crate::commands::table1::Table1Args {
                episodes,
                seed: seed.unwrap_or(config.seed),
                json,
                out,
                overrides: cfg.overrides(),
                force,
            },
            config,
        });
    }
    let controller = match (model, controller.as_str()) {
        (Some(m), _) => ControllerChoice::Model(m),
        (None, "pid") => ControllerChoice::Pid,
        (None, _) => ControllerChoice::Fuzzy,
    };
    Ok(Command::Eval {
        args: EvalArgs {
            controller,
            paths: path_list(path),
            episodes,
            seed: seed.unwrap_or(config.seed),
            overrides: cfg.overrides(),
            force,
            json,
            out,
            jitter: !no_jitter,
            randomize,
            record,
        },
        config,
    })
}

/// `sacpid compare`.
fn compare(
    CompareCli {
        fuzzy,
        pid: _,
        no_pid,
        pid_config,
        model,
        path,
        episodes,
        seed,
        json,
        out,
        force,
        record,
        cfg,
    }: CompareCli,
) -> Result<Command> {
    let config = load_config(&cfg)?;
    at_least_one_episode(episodes)?;
    Ok(Command::Compare {
        args: crate::commands::compare::CompareArgs {
            model,
            fuzzy,
            pid: !no_pid,
            pid_config,
            paths: path,
            episodes,
            seed: seed.unwrap_or(config.seed),
            json,
            out,
            overrides: cfg.overrides(),
            force,
            record,
        },
        config,
    })
}

/// `sacpid replay`.
fn replay(
    ReplayCli {
        file,
        model,
        controller,
        output,
        tolerance,
        allow_truncated,
        json,
        image_topic,
        velocity_topic,
        debug_frames,
        cfg,
    }: ReplayCli,
) -> Result<Command> {
    use crate::evaluate::ControllerChoice;
    if !(tolerance >= 0.0) {
        return Err(crate::error::InputError(format!(
            "--tolerance must be a number >= 0 (got {tolerance})"
        ))
        .into());
    }
    let controller = match (model, controller.as_deref()) {
        (Some(m), _) => Some(ControllerChoice::Model(m)),
        (None, Some("pid")) => Some(ControllerChoice::Pid),
        (None, Some(_)) => Some(ControllerChoice::Fuzzy),
        (None, None) => None,
    };
    Ok(Command::Replay {
        config: load_config(&cfg)?,
        args: crate::commands::replay::ReplayArgs {
            file,
            controller,
            json,
            out: output,
            tolerance,
            allow_truncated,
            overrides: cfg.overrides(),
            topics: crate::record::items::Topics {
                image: image_topic,
                velocity: velocity_topic,
            },
            debug_frames,
        },
    })
}

/// `sacpid tune`.
fn tune(
    TuneCli {
        path,
        budget,
        episodes,
        seed,
        json,
        out,
        output,
        allow_heldout,
        jobs,
        robots,
        cfg,
    }: TuneCli,
) -> Result<Command> {
    let config = load_config(&cfg)?;
    let robots = match robots.as_str() {
        "randomized" => crate::tune::TuneRobots::Randomized,
        _ => crate::tune::TuneRobots::Nominal,
    };
    Ok(Command::Tune {
        args: crate::commands::tune::TuneArgs {
            paths: path,
            budget,
            episodes,
            seed: seed.unwrap_or(config.seed),
            json,
            out,
            output,
            allow_heldout,
            jobs,
            robots,
        },
        config,
    })
}

/// `sacpid bench`.
fn bench(
    BenchCli {
        what,
        json,
        repeat,
        python,
        script,
        iters,
        threads,
        device,
        cfg,
    }: BenchCli,
) -> Result<Command> {
    if repeat == 0 || iters == 0 {
        return Err(
            crate::error::InputError("--repeat and --iters must be at least 1".into()).into(),
        );
    }
    if json && what == "loop" {
        return Err(crate::error::InputError(
            "--json is for `bench train` and `bench compare-torch` (the loop table is text)".into(),
        )
        .into());
    }
    let mut config = load_config(&cfg)?;
    if let Some(d) = device.as_deref().and_then(SacDevice::parse) {
        config.sac.device = d;
    }
    if what == "compare-torch" {
        return Ok(Command::BenchTorch {
            config,
            args: crate::commands::bench_torch::TorchArgs {
                python,
                script,
                repeat,
                iters,
                threads: threads
                    .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
                json,
            },
        });
    }
    Ok(Command::Bench {
        config,
        what,
        json,
        repeat,
    })
}

/// `sacpid config`.
fn config(ConfigCli { cfg }: ConfigCli) -> Result<Command> {
    Ok(Command::Config {
        config: load_config(&cfg)?,
    })
}
