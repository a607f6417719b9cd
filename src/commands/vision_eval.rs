//! `sacpid vision-eval`: the vision pipeline against ground truth on sampled poses, one row
//! per path ([`crate::evaluate::vision`] has the sampling and the measures).

use crate::config::Config;
use crate::evaluate::vision::eval_path;
use anyhow::Result;

/// Options of `sacpid vision-eval`.
#[derive(Debug, Clone)]
pub struct VisionEvalArgs {
    /// `--path` (see [`crate::track::load_many`]).
    pub paths: String,
    pub samples: usize,
    pub seed: u64,
    pub randomize: bool,
    /// Frames driven up to each sample (0: still frames).
    pub history: usize,
    pub json: bool,
}

pub fn run(cfg: &Config, args: &VisionEvalArgs) -> Result<()> {
    let tracks = crate::track::load_many(&args.paths)?;
    let mut rows = Vec::new();
    let bar = crate::report::Progress::stderr("vision-eval", "paths", tracks.len() as u64);
    for (k, track) in tracks.iter().enumerate() {
        bar.set_message(format!("{} ({} samples each)", track.name, args.samples));
        rows.push(eval_path(
            cfg,
            track,
            args.samples,
            args.seed.wrapping_add(k as u64),
            args.randomize,
            args.history,
        )?);
        bar.item_done(None);
    }
    bar.finish();
    if args.json {
        println!("{}", serde_json::json!({ "paths": rows }));
        return Ok(());
    }
    let pw = rows.iter().map(|r| r.path.len()).max().unwrap_or(0).max(7);
    println!(
        "{:<pw$} {:>7} {:>8} {:>8} {:>6} {:>9} {:>8} {:>6} {:>8} {:>7} {:>7} {:>5}",
        "path",
        "samples",
        "x4_mean",
        "x4_p95",
        "forks",
        "fork_p95",
        "capture",
        "curves",
        "ec_sign",
        "cl_err",
        "cl_str",
        "lost"
    );
    for r in &rows {
        println!(
            "{:<pw$} {:>7} {:>8.4} {:>8.4} {:>6} {:>9.4} {:>7.1}% {:>6} {:>7.1}% {:>7.3} {:>7.3} {:>5}",
            r.path,
            r.samples,
            r.x4_err_mean,
            r.x4_err_p95,
            r.fork_samples,
            r.fork_x4_err_p95,
            100.0 * r.fork_capture_rate,
            r.curve_samples,
            100.0 * r.ec_sign_agreement,
            r.c_line_err_median,
            r.c_line_straight_median,
            r.line_lost_false
        );
    }
    Ok(())
}

/// Options of `sacpid vision-eval --realism`.
#[derive(Debug, Clone)]
pub struct RealismArgs {
    pub paths: String,
    pub conditions: Vec<crate::camera::realism::Condition>,
    /// Tape frames, and as many bare floors, per condition.
    pub samples: usize,
    pub seed: u64,
    pub json: bool,
    /// Save the first frames each condition got wrong here, as `<condition>/miss_<i>.png`
    /// and `<condition>/false_<i>.png` (`sacpid vision --image` shows why).
    pub failures: Option<std::path::PathBuf>,
    /// Write every region judged on every frame here, one CSV row each
    /// ([`crate::evaluate::realism_regions`]).
    pub regions: Option<std::path::PathBuf>,
    /// Every frame from a camera of its own, read with the config's calibration
    /// ([`crate::evaluate::realism::OTHER_MOUNT_HEIGHT`] and the rest).
    pub other_cameras: bool,
}

/// Frames of each kind `--failures` saves per condition.
const FAILURES_KEPT: usize = 40;

pub fn realism(cfg: &Config, args: &RealismArgs) -> Result<()> {
    let tracks = crate::track::load_many(&args.paths)?;
    let bar = crate::report::Progress::stderr(
        "vision-eval --realism",
        "conditions",
        args.conditions.len() as u64,
    );
    let rows = crate::evaluate::realism::eval_realism(
        cfg,
        &tracks,
        &args.conditions,
        args.samples,
        args.seed,
        crate::evaluate::realism::Keep {
            failures: if args.failures.is_some() {
                FAILURES_KEPT
            } else {
                0
            },
            regions: args.regions.is_some(),
        },
        args.other_cameras,
        |r| {
            bar.set_message(format!("{}: recall {:.1}%", r.condition, 100.0 * r.recall));
            bar.item_done(None);
        },
    );
    bar.finish();
    if let Some(dir) = &args.failures {
        save_failures(dir, &rows)?;
    }
    if let Some(file) = &args.regions {
        save_regions(file, &rows)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::json!({ "paths": args.paths, "conditions": rows })
        );
    } else {
        print_realism(&rows);
    }
    Ok(())
}

/// The realism table: one row per condition, then each combination by its parts.
fn print_realism(rows: &[crate::evaluate::realism::RealismRow]) {
    println!(
        "{:<16} {:>6} {:>8} {:>6} {:>9} {:>9} {:>9} {:>8} {:>8} {:>6}  {:<16} {:<16}",
        "condition",
        "tape",
        "recall",
        "bare",
        "false",
        "false_%",
        "precision",
        "x4_med",
        "x4_p95",
        "wrong",
        "tape_rej s/c/e/w/r/n",
        "bare_rej s/c/e/w/r/n"
    );
    for r in rows {
        let rej = |r: &[usize; 6]| {
            let s: Vec<String> = r.iter().map(|n| n.to_string()).collect();
            s.join("/")
        };
        println!(
            "{:<16} {:>6} {:>7.1}% {:>6} {:>9} {:>8.2}% {:>8.2}% {:>8.4} {:>8.4} {:>6}  {:<16} {:<16}",
            r.condition,
            r.tape_frames,
            100.0 * r.recall,
            r.bare_frames,
            r.false_lines,
            100.0 * r.false_line_rate,
            100.0 * r.precision,
            r.x4_err_median,
            r.x4_err_p95,
            r.wrong_place,
            rej(&r.tape_rejected),
            rej(&r.bare_rejected)
        );
    }
    for r in rows.iter().filter(|r| !r.components.is_empty()) {
        print_components(r);
    }
}

/// A combination's frames by the single conditions drawn into them.
fn print_components(r: &crate::evaluate::realism::RealismRow) {
    println!(
        "\n{}, by the single conditions drawn into its frames:",
        r.condition
    );
    println!(
        "  {:<16} {:>6} {:>8} {:>6} {:>6} {:>8}",
        "with", "tape", "recall", "bare", "false", "false_%"
    );
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    for c in &r.components {
        println!(
            "  {:<16} {:>6} {:>7.1}% {:>6} {:>6} {:>7.2}%",
            c.condition,
            c.tape_frames,
            pct(c.found, c.tape_frames),
            c.bare_frames,
            c.false_lines,
            pct(c.false_lines, c.bare_frames)
        );
    }
}

fn save_failures(
    dir: &std::path::Path,
    rows: &[crate::evaluate::realism::RealismRow],
) -> Result<()> {
    use anyhow::Context;
    for r in rows {
        let sub = dir.join(&r.condition);
        std::fs::create_dir_all(&sub).with_context(|| format!("creating {}", sub.display()))?;
        let mut index = String::from("file,applied\n");
        for f in &r.failures {
            let name = format!("{}_{:04}.png", f.kind, f.sample);
            crate::atomic::write_png(&sub.join(&name), &f.frame)?;
            index.push_str(&format!("{name},{}\n", f.applied.join("+")));
        }
        crate::atomic::write(&sub.join("index.csv"), index.as_bytes())?;
    }
    eprintln!("failures saved under {}", dir.display());
    Ok(())
}

fn save_regions(
    file: &std::path::Path,
    rows: &[crate::evaluate::realism::RealismRow],
) -> Result<()> {
    use crate::evaluate::realism_regions::CSV_HEADER;
    let regions: Vec<_> = rows.iter().flat_map(|r| &r.regions).collect();
    let csv: String = std::iter::once(CSV_HEADER.to_string())
        .chain(regions.iter().map(|r| r.csv()))
        .collect();
    crate::atomic::write(file, csv.as_bytes())?;
    let n = regions.len();
    eprintln!("{n} regions judged written to {}", file.display());
    Ok(())
}
