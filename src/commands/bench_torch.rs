//! `sacpid bench compare-torch`: the PyTorch SAC v1 reference (`benches/sac_v1_torch.py`,
//! same algorithm and sizes) and sacpid's own update, interleaved round by round on the same
//! machine; prints both medians and the ratio. Needs `pip install torch numpy` for the Python
//! it runs; without torch it says so and exits 0 (it never fails CI).

use super::bench::{cpu_name, median};
use crate::config::Config;
use crate::error::InputError;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::Command;

/// Options of `bench compare-torch`.
#[derive(Debug, Clone)]
pub struct TorchArgs {
    /// The Python interpreter with torch.
    pub python: String,
    /// The reference script.
    pub script: PathBuf,
    /// Interleaved rounds.
    pub repeat: usize,
    /// Updates timed per round and side.
    pub iters: usize,
    /// Threads for PyTorch (sacpid uses its rayon pool: one per core).
    pub threads: usize,
    pub json: bool,
}

fn torch_round(a: &TorchArgs) -> Result<f64> {
    let out = Command::new(&a.python)
        .arg(&a.script)
        .args(["--hidden", "512", "--batch", "512"])
        .args([
            "--iters",
            &a.iters.to_string(),
            "--threads",
            &a.threads.to_string(),
        ])
        .output()
        .with_context(|| format!("running {} {}", a.python, a.script.display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("RESULT "))
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{} printed no RESULT line: {}",
                a.script.display(),
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            )
        })?;
    let v: serde_json::Value = serde_json::from_str(line)?;
    v["median_ms"].as_f64().context("RESULT without median_ms")
}

/// Whether `python` can import torch (and numpy); the reason if not.
fn torch_missing(python: &str) -> Option<String> {
    match Command::new(python)
        .args(["-c", "import torch, numpy"])
        .output()
    {
        Err(e) => Some(format!("cannot run {python}: {e}")),
        Ok(o) if !o.status.success() => Some(
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or("import failed")
                .to_string(),
        ),
        Ok(_) => None,
    }
}

pub fn run(cfg: &Config, a: &TorchArgs) -> Result<()> {
    if !a.script.is_file() {
        return Err(
            InputError(format!("reference script {} not found", a.script.display())).into(),
        );
    }
    if let Some(why) = torch_missing(&a.python) {
        eprintln!(
            "skipped: {} cannot import torch ({why}); `{} -m pip install torch numpy` (or pass \
             --python with a venv that has it)",
            a.python, a.python
        );
        return Ok(());
    }
    let (mut torch, mut ours) = (Vec::new(), Vec::new());
    for k in 0..a.repeat.max(1) {
        torch.push(torch_round(a)?);
        ours.push(super::bench_train::paper_update_ms(
            cfg.seed + k as u64,
            a.iters,
        ));
        eprintln!(
            "round {}: torch {:.2} ms, sacpid {:.2} ms",
            k + 1,
            torch[k],
            ours[k]
        );
    }
    let (mt, mo) = (median(&torch), median(&ours));
    let json = serde_json::json!({
        "cpu": cpu_name(), "rounds": a.repeat.max(1), "iters": a.iters, "torch_threads": a.threads,
        "torch_median_ms": mt, "sacpid_median_ms": mo, "ratio": mo / mt,
        "torch_rounds_ms": torch, "sacpid_rounds_ms": ours,
    });
    println!(
        "paper-size SAC v1 update (2x512, batch 512) on {}: PyTorch {mt:.2} ms, sacpid {mo:.2} ms, \
         ratio sacpid/PyTorch {:.2} (medians of {} interleaved rounds of {} updates)",
        cpu_name(),
        mo / mt,
        a.repeat.max(1),
        a.iters
    );
    if a.json {
        println!("{json}");
    }
    Ok(())
}
