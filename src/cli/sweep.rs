//! `sacpid sweep` arguments and their typed command.

use crate::commands::Command;
use crate::commands::sweep::{ReportArgs, SweepAction, SweepArgs};
use crate::error::InputError;
use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `sacpid sweep` arguments.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(super) struct SweepCli {
    #[command(subcommand)]
    report: Option<SweepSub>,
    /// The plan (TOML): base config, paths, a grid of --set overrides, seeds, [eval],
    /// [[baseline]], [slurm].
    #[arg(required = true)]
    plan: Option<PathBuf>,
    /// Run the unfinished tasks here, this many at a time (finished ones are skipped, an
    /// interrupted training resumes).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// List the tasks, their state and their commands; run nothing.
    #[arg(long, conflicts_with_all = ["emit", "task"])]
    dry_run: bool,
    /// Write a cluster job script instead of running: `slurm` (an sbatch array, one task per
    /// run, and a collect script beside it).
    #[arg(long, value_parser = ["slurm"])]
    emit: Option<String>,
    /// With --emit: the script's file.
    #[arg(short, long, requires = "emit", default_value = "job.sh")]
    output: PathBuf,
    /// Run one task of the plan (what each worker and each Slurm array task runs).
    #[arg(long, conflicts_with = "emit")]
    task: Option<usize>,
    /// The sweep's folder instead of the plan's `out` (e.g. the same plan run twice).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum SweepSub {
    /// Pool a sweep folder's finished runs: per evaluation path, success with its Wilson 95 %
    /// interval and mean |x4| with a bootstrap interval across seeds, per configuration.
    Report(ReportCli),
}

#[derive(Args, Debug)]
struct ReportCli {
    /// The sweep's folder (the plan's `out`, default sweeps/<name>).
    dir: PathBuf,
    /// Print one JSON object to stdout (the tables go to stderr).
    #[arg(long)]
    json: bool,
    /// Also write the tables (markdown) here; the PNG goes beside it.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub(super) fn sweep(a: SweepCli) -> Result<Command> {
    if let Some(SweepSub::Report(r)) = a.report {
        return Ok(Command::SweepReport {
            args: ReportArgs {
                dir: r.dir,
                json: r.json,
                output: r.output,
            },
        });
    }
    let plan = a.plan.expect("clap requires the plan");
    if a.jobs == 0 {
        return Err(InputError("--jobs must be at least 1".into()).into());
    }
    let action = match (a.task, a.emit, a.dry_run) {
        (Some(index), _, _) => SweepAction::Task { index },
        (None, Some(_), _) => SweepAction::EmitSlurm { output: a.output },
        (None, None, true) => SweepAction::DryRun,
        (None, None, false) => SweepAction::Local { jobs: a.jobs },
    };
    Ok(Command::Sweep {
        args: SweepArgs {
            plan,
            out: a.out,
            action,
        },
    })
}
