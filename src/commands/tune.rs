//! `sacpid tune`: the best fixed gains for a set of paths (the strongest non-learning
//! baseline). The search is [`crate::tune`]; this command checks the paths, creates the run
//! folder, shows progress, prints what it tried and writes a config that
//! `sacpid eval --controller pid --config F` uses.

use crate::config::Config;
use crate::error::InputError;
use crate::report::Progress;
use crate::track::{Track, load_many};
use crate::tune::{self, Candidate, TuneSpec};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

/// Options of `sacpid tune`.
#[derive(Debug, Clone)]
pub struct TuneArgs {
    /// `--path` (see [`crate::track::load_many`]).
    pub paths: String,
    pub budget: usize,
    pub episodes: usize,
    pub seed: u64,
    pub json: bool,
    /// Run folder (default runs/tune-<time>).
    pub out: Option<PathBuf>,
    /// Also write the tuned config here.
    pub output: Option<PathBuf>,
    /// Allow tuning on held-out suite paths.
    pub allow_heldout: bool,
    /// Worker threads (0 = one per core).
    pub jobs: usize,
    /// The robots the candidates drive (randomized: drawn from `train.randomize`).
    pub robots: tune::TuneRobots,
}

fn table(all: &[Candidate], names: &[String]) -> String {
    let mut sorted: Vec<&Candidate> = all.iter().collect();
    sorted.sort_by(|a, b| b.score.total_cmp(&a.score).then(a.index.cmp(&b.index)));
    let mut t = format!(
        "tuned on {} ({} candidates), best first:\n{:>4} {:>4} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>7}\n",
        names.join(", "),
        all.len(),
        "rank",
        "#",
        "k_mp",
        "k_mi",
        "k_md",
        "k_cp",
        "k_ci",
        "k_cd",
        "success",
        "worst",
        "|x4|",
        "score"
    );
    for (rank, c) in sorted.iter().enumerate() {
        let g = c.gains;
        let _ = writeln!(
            t,
            "{:>4} {:>4} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.1}% {:>7.1}% {:>8.4} {:>7.4}",
            rank + 1,
            c.index,
            g[0],
            g[1],
            g[2],
            g[3],
            g[4],
            g[5],
            100.0 * c.success_rate,
            100.0 * c.worst_path_success,
            c.x4_abs_mean,
            c.score
        );
    }
    t
}

/// The options' own errors, before anything is loaded or written.
fn check(cfg: &Config, args: &TuneArgs) -> Result<()> {
    if args.budget == 0 || args.episodes == 0 {
        return Err(InputError("--budget and --episodes must be at least 1".into()).into());
    }
    if args.robots == tune::TuneRobots::Randomized && !cfg.train.randomize.enabled {
        return Err(InputError(
            "--robots randomized draws the robots from train.randomize: it needs train.randomize.enabled = true (e.g. --config configs/robot.toml)".into(),
        )
        .into());
    }
    Ok(())
}

pub fn run(cfg: &Config, args: &TuneArgs) -> Result<()> {
    check(cfg, args)?;
    let tracks = load_many(&args.paths)?;
    crate::track::refuse_heldout(&tracks, args.allow_heldout, "tune")?;
    let names: Vec<String> = tracks.iter().map(|t| t.name.clone()).collect();
    let tracks: Vec<Arc<Track>> = tracks.into_iter().map(Arc::new).collect();
    let dir = crate::rundir::create(args.out.as_deref(), "tune", cfg)?;
    let spec = TuneSpec {
        budget: args.budget,
        episodes: args.episodes,
        seed: args.seed,
        generation: 8,
        threads: args.jobs,
        robots: args.robots,
    };
    let bar = Progress::stderr("tune", "candidates", args.budget as u64);
    let mut seen = 0;
    let all = tune::search(cfg, &tracks, &spec, |done, best| {
        bar.set_message(format!(
            "best: success {:.1}%, |x4| {:.4}",
            100.0 * best.success_rate,
            best.x4_abs_mean
        ));
        for _ in seen..done {
            bar.item_done(None);
        }
        seen = done;
    });
    bar.finish();
    let best = tune::best(&all).expect("budget >= 1").clone();
    let tuned = tune::with_fixed_gains(cfg, &best.gains);
    let text = tuned_text(&best, &names, &tuned, args.robots);
    let file = dir.join("tuned.toml");
    crate::atomic::write(&file, text.as_bytes())?;
    if let Some(o) = &args.output {
        crate::atomic::write(o, text.as_bytes())?;
        register(o, &names, args.robots)?;
    }
    let shown = args.output.clone().unwrap_or(file);
    let rows = table(&all, &names);
    crate::atomic::write(&dir.join("candidates.txt"), rows.as_bytes())?;
    crate::atomic::write(
        &dir.join("candidates.json"),
        serde_json::to_string_pretty(&all)?.as_bytes(),
    )?;
    // Every path ran the same episodes: the mean rate is k of n episodes in all.
    let n = names.len() * args.episodes;
    let k = (best.success_rate * n as f64).round() as usize;
    let ci = crate::stats::wilson(k, n);
    let json = serde_json::json!({
        "gains": best.gains,
        "success_rate": best.success_rate,
        "success_ci": [ci.0, ci.1],
        "episodes": n,
        "worst_path_success": best.worst_path_success,
        "x4_abs_mean": best.x4_abs_mean,
        "config": shown,
        "paths": names,
        "robots": args.robots,
        "run_dir": dir,
    });
    if args.json {
        eprint!("{rows}");
        println!("{json}");
    } else {
        print!("{rows}");
        println!(
            "best: gains {:?}, success {} of {n} episodes, |x4| {:.4}\nconfig: {} (sacpid eval --controller pid --config {})",
            best.gains.map(|v| (v * 1e4).round() / 1e4),
            crate::stats::rate_with_interval(k, n),
            best.x4_abs_mean,
            shown.display(),
            shown.display()
        );
    }
    eprintln!("run folder: {}", dir.display());
    Ok(())
}

/// The tuned config's text: a header (the command, what it was tuned on, the result, the
/// gains), then the full config.
fn tuned_text(
    best: &Candidate,
    names: &[String],
    tuned: &Config,
    robots: tune::TuneRobots,
) -> String {
    let g = best.gains;
    let on = match robots {
        tune::TuneRobots::Nominal => String::new(),
        tune::TuneRobots::Randomized => robots_line(&tuned.train.randomize),
    };
    format!(
        "# Fixed gains tuned by `{}`\n{on}\
         # on {}: success {:.1}% (worst path {:.1}%), mean |x4| {:.4}.\n\
         # main (k_mp, k_mi, k_md) = ({:.4}, {:.4}, {:.4}); aux (k_cp, k_ci, k_cd) = ({:.4}, {:.4}, {:.4}).\n\
         # Use: sacpid eval --controller pid --config <this file>\n{}",
        command_line(),
        names.join(", "),
        100.0 * best.success_rate,
        100.0 * best.worst_path_success,
        best.x4_abs_mean,
        g[0],
        g[1],
        g[2],
        g[3],
        g[4],
        g[5],
        tuned.to_toml()
    )
}

/// The header line of a tune on randomised robots: what the robots were drawn from.
fn robots_line(rz: &crate::config::DynamicsRandomize) -> String {
    let b_x = rz.b_x.map_or(String::from("control.b_x"), |[lo, hi]| {
        format!("b_x {lo}-{hi} m/s")
    });
    format!(
        "# every episode on its own robot from train.randomize: command delay 0-{} periods, lag x{}-{}, ICR factor {}-{}, mecanum p = {}, {b_x}\n",
        rz.command_delay_max,
        rz.lag_scale[0],
        rz.lag_scale[1],
        rz.icr_factor[0],
        rz.icr_factor[1],
        rz.mecanum_prob
    )
}

/// This process's command line as typed (`sacpid tune ...`, config overrides included), for
/// the tuned file's header; arguments with spaces or quotes are single-quoted.
fn command_line() -> String {
    let mut parts = vec!["sacpid".to_string()];
    for a in std::env::args().skip(1) {
        if a.is_empty() || a.contains(|c: char| c.is_whitespace() || c == '\'' || c == '"') {
            parts.push(format!("'{}'", a.replace('\'', "'\\''")));
        } else {
            parts.push(a);
        }
    }
    parts.join(" ")
}

/// With `-o DIR/F.toml` where DIR holds a tuned-config index (`configs/tuned/index.toml`),
/// record there what F was tuned on, so `compare` finds it as the baseline for those paths.
fn register(output: &std::path::Path, paths: &[String], robots: tune::TuneRobots) -> Result<()> {
    use crate::config::tuned::{Entry, INDEX, Index};
    let (Some(dir), Some(file)) = (output.parent(), output.file_name()) else {
        return Ok(());
    };
    let index_path = dir.join(INDEX);
    if !index_path.is_file() {
        return Ok(());
    }
    let text = std::fs::read_to_string(&index_path)
        .map_err(|e| InputError(format!("cannot read {}: {e}", index_path.display())))?;
    let origin = index_path.display().to_string();
    let mut index = Index::parse(&text, &origin)?;
    index.upsert(Entry {
        file: file.to_string_lossy().into_owned(),
        paths: paths.to_vec(),
        robots,
    });
    let header: String = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let body = toml::to_string(&index).map_err(|e| anyhow::anyhow!("writing {origin}: {e}"))?;
    crate::atomic::write(&index_path, format!("{header}\n{body}").as_bytes())?;
    eprintln!(
        "registered {} in {origin} (tuned on {})",
        file.to_string_lossy(),
        paths.join(", ")
    );
    Ok(())
}
