//! `sacpid sweep PLAN.toml [--jobs N] [--dry-run] [--emit slurm -o job.sh] [--task I]` and
//! `sacpid sweep report DIR [--json] [-o report.md]`: parse, call the library
//! ([`crate::sweep`]), report.

use crate::error::InputError;
use crate::sweep::{Plan, report, run, slurm};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// What `sacpid sweep PLAN` does.
#[derive(Debug, Clone)]
pub enum SweepAction {
    /// Run the unfinished tasks here, N at a time.
    Local { jobs: usize },
    /// List the tasks, their state and commands; run nothing.
    DryRun,
    /// Write the sbatch array script (and its collect script beside it).
    EmitSlurm { output: PathBuf },
    /// Run one task (what each local worker and Slurm array task runs).
    Task { index: usize },
}

#[derive(Debug, Clone)]
pub struct SweepArgs {
    pub plan: PathBuf,
    /// Overrides the plan's `out`.
    pub out: Option<PathBuf>,
    pub action: SweepAction,
}

#[derive(Debug, Clone)]
pub struct ReportArgs {
    pub dir: PathBuf,
    pub json: bool,
    pub output: Option<PathBuf>,
}

fn load(plan: &Path) -> Result<Plan> {
    Plan::load(plan).map_err(|e| InputError(e.to_string()).into())
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let mut plan = load(&args.plan)?;
    if let Some(o) = &args.out {
        plan.out = o.clone();
    }
    let exe = std::env::current_exe().context("locating the sacpid binary")?;
    match &args.action {
        SweepAction::Task { index } => {
            let st = run::run_task(&plan, *index, &exe)?;
            eprintln!(
                "task {index} ({}): was {st:?}, now done",
                plan.points[*index].name
            );
            Ok(())
        }
        SweepAction::DryRun => {
            for (i, p) in plan.points.iter().enumerate() {
                let st = run::status(&plan, p);
                println!("{i:>3} {:<40} {st:?}", p.name);
                if p.baseline.is_none() && !matches!(st, run::Status::Done | run::Status::EvalOnly)
                {
                    println!("      sacpid {}", run::train_args(&plan, p, st).join(" "));
                }
                println!("      sacpid {}", run::eval_args(&plan, p).join(" "));
            }
            println!(
                "{} tasks, {} done; folder {}",
                plan.points.len(),
                slurm::done_count(&plan),
                plan.out.display()
            );
            Ok(())
        }
        SweepAction::EmitSlurm { output } => emit(&plan, &args.plan, &exe, output),
        SweepAction::Local { jobs } => local(&plan, *jobs, &exe),
    }
}

fn emit(plan: &Plan, plan_file: &Path, exe: &Path, output: &Path) -> Result<()> {
    let cwd = std::env::current_dir()?;
    let abs_plan = std::fs::canonicalize(plan_file)
        .with_context(|| format!("resolving {}", plan_file.display()))?;
    let script = slurm::array_script(plan, exe, &abs_plan, &cwd);
    // Slurm opens each task's log before the script runs: the folder must exist.
    let logs = cwd.join(&plan.out).join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    crate::atomic::write(output, script.as_bytes())?;
    let collect = output.with_file_name(format!(
        "{}-collect.sh",
        output.file_stem().and_then(|s| s.to_str()).unwrap_or("job")
    ));
    crate::atomic::write(&collect, slurm::collect_script(plan, exe, &cwd).as_bytes())?;
    println!(
        "wrote {} ({} array tasks) and {}\nsubmit: jid=$(sbatch --parsable {}) && sbatch --dependency=afterany:$jid {}",
        output.display(),
        plan.points.len(),
        collect.display(),
        output.display(),
        collect.display()
    );
    Ok(())
}

fn local(plan: &Plan, jobs: usize, exe: &Path) -> Result<()> {
    crate::interrupt::install();
    let t0 = std::time::Instant::now();
    let total = plan.points.len();
    let done0 = slurm::done_count(plan);
    eprintln!(
        "sweep {}: {total} tasks, {done0} already done, {jobs} at a time, folder {}",
        plan.name,
        plan.out.display()
    );
    let mut n = done0;
    let failed = run::run_local(plan, jobs, exe, |i, p, ok| {
        n += 1;
        eprintln!(
            "sweep {n}/{total}: task {i} {} {} ({:.0} s)",
            p.name,
            if ok {
                "done"
            } else {
                "FAILED (see its task.log)"
            },
            t0.elapsed().as_secs_f64()
        );
    })?;
    if crate::interrupt::requested() {
        return Err(crate::error::Interrupted(format!(
            "no new task started; the finished ones and the interrupted runs' checkpoints are in \
             {}: the same command resumes",
            plan.out.display()
        ))
        .into());
    }
    if !failed.is_empty() {
        anyhow::bail!("{} of {total} tasks failed: {failed:?}", failed.len());
    }
    eprintln!(
        "sweep done in {:.0} s: sacpid sweep report {}",
        t0.elapsed().as_secs_f64(),
        plan.out.display()
    );
    Ok(())
}

pub fn report(args: &ReportArgs) -> Result<()> {
    if !args.dir.is_dir() {
        return Err(InputError(format!("{}: no such sweep folder", args.dir.display())).into());
    }
    let rows = report::collect(&args.dir)?;
    let md = report::markdown(&rows);
    let png = match &args.output {
        Some(o) => o.with_extension("png"),
        None => args.dir.join("report.png"),
    };
    if !rows.is_empty() {
        crate::sweep::report_png(&rows, &png)?;
    }
    if let Some(o) = &args.output {
        crate::atomic::write(o, md.as_bytes())?;
    }
    if args.json {
        println!("{}", serde_json::json!({ "rows": rows, "png": png }));
        eprint!("{md}");
    } else {
        print!("{md}");
        println!("\nplot: {}", png.display());
    }
    Ok(())
}
