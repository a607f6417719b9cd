//! `sacpid replay rec.mcap`: run vision and a controller open-loop on recorded frames.
//!
//! On a sacpid recording, each step's frame goes through the vision pipeline with the
//! recorded odometry, and the controller (the recorded one, or `--model`/`--controller`)
//! answers it; state, gains and command are compared with what was recorded, field by
//! field (max and mean absolute difference). Exit 1 beyond `--tolerance`, 2 on a bad file.
//!
//! On a frames-only file (`/camera/image`, optionally `/robot/velocity`: a real robot's
//! log) the controller runs on every frame and `-o` writes the commands it would have sent.
//! Without `/robot/velocity`, the odometry fed to vision is the previous command (as if the
//! robot tracked it exactly), which only affects e_c through c_robot = w / v.

use crate::config::Config;
use crate::evaluate::replay::{self, Report};
use anyhow::{Context, Result};

pub use crate::evaluate::replay::ReplayArgs;

pub fn run(cli_cfg: &Config, args: &ReplayArgs) -> Result<()> {
    let report = replay::run(cli_cfg, args)?;
    print_report(&report, args.json, args.out.is_some());
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&report).context("encoding the report")?
        );
    }
    if !report.pass {
        let worst = report
            .fields
            .iter()
            .max_by(|a, b| a.1.max.total_cmp(&b.1.max))
            .cloned()
            .unwrap_or_default();
        return Err(crate::error::CheckFailed(format!(
            "replay of {} differs from the recording: {} max |diff| {:.3e} > tolerance {:.1e}, {} \
             steps where only one side lost the line",
            args.file.display(),
            worst.0,
            worst.1.max,
            args.tolerance,
            report.lost_mismatches
        ))
        .into());
    }
    Ok(())
}

fn print_report(r: &Report, to_stderr: bool, written: bool) {
    let compared = r.compared;
    let mut t = format!(
        "{}: {} episode(s), {} steps replayed with {}{}\n",
        r.file.display(),
        r.episodes,
        r.steps,
        r.controller,
        r.truncated
            .as_ref()
            .map_or(String::new(), |w| format!(" (truncated: {w})"))
    );
    if compared {
        t.push_str(&format!(
            "{:<8} {:>12} {:>12}\n",
            "field", "max |diff|", "mean |diff|"
        ));
        for (n, d) in &r.fields {
            t.push_str(&format!("{n:<8} {:>12.3e} {:>12.3e}\n", d.max, d.mean));
        }
        t.push_str(&format!(
            "line lost on one side only: {} steps; tolerance {:.1e}: {}\n",
            r.lost_mismatches,
            r.tolerance,
            if r.pass { "pass" } else { "FAIL" }
        ));
    } else {
        t.push_str(if written {
            "frames-only recording: nothing to compare; the commands are in the -o file\n"
        } else {
            "frames-only recording: nothing to compare (use -o to keep the commands)\n"
        });
    }
    if to_stderr {
        eprint!("{t}");
    } else {
        print!("{t}");
    }
}
