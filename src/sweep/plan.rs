//! A sweep plan (`PLAN.toml`): a base config, training paths, a grid of `--set` overrides and
//! seeds, the evaluation every trained model gets, fixed-gain baselines evaluated the same
//! way, and the Slurm resources of one task. [`Plan::points`] expands it into one task per
//! (grid point, seed) and one per baseline, each with its own folder under `out`.
//!
//! ```toml
//! name = "general-seeds"
//! config = "configs/general.toml"   # base config of every run
//! paths = "suite/train"             # training paths (--path)
//! seeds = [1, 2, 3, 4, 5]
//! episodes = 2000                   # optional: train.episodes
//! [grid]                            # optional: the cartesian product of these --set values
//! "sac.anchor_weight" = [10.0, 30.0]
//! [eval]
//! paths = "suite/heldout"
//! episodes = 50
//! seed = 1
//! [[baseline]]                      # optional: fixed PIDs evaluated on the same episodes
//! name = "pid-v3"
//! config = "configs/tuned/suite-train-v3.toml"
//! [slurm]
//! cpus_per_task = 2
//! time = "02:00:00"
//! mem = "4G"
//! ```

use crate::config::{Config, Overrides};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A plan file that cannot be used, with the file named.
#[derive(Debug, Error)]
pub enum PlanError {
    #[error("{file}: {msg}")]
    Bad { file: String, msg: String },
}

/// `[eval]`: what every trained model (and baseline) is evaluated on.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalSpec {
    /// `--path` of the evaluation (held-out paths are fine here: nothing is fitted to them).
    pub paths: String,
    /// Jittered episodes per path.
    pub episodes: usize,
    /// Seed of the evaluation episodes (the same for every run: a paired comparison).
    pub seed: u64,
}

impl Default for EvalSpec {
    fn default() -> Self {
        Self {
            paths: "suite/heldout".into(),
            episodes: 50,
            seed: 1,
        }
    }
}

/// `[[baseline]]`: a fixed PID evaluated like the models.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baseline {
    pub name: String,
    /// Its config (e.g. a tuned config from `configs/tuned/`).
    pub config: PathBuf,
}

/// `[slurm]`: resources of one array task.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlurmSpec {
    pub cpus_per_task: usize,
    /// Wall-time limit, Slurm syntax (`HH:MM:SS`, `D-HH:MM:SS`).
    pub time: String,
    /// Memory per task, Slurm syntax (`4G`).
    pub mem: String,
    /// Partition; empty: the cluster's default.
    pub partition: String,
}

impl Default for SlurmSpec {
    fn default() -> Self {
        Self {
            cpus_per_task: 2,
            time: "04:00:00".into(),
            mem: "4G".into(),
            partition: String::new(),
        }
    }
}

/// The plan file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    name: String,
    #[serde(default)]
    out: Option<PathBuf>,
    config: Option<PathBuf>,
    paths: String,
    seeds: Vec<u64>,
    #[serde(default)]
    episodes: Option<usize>,
    #[serde(default)]
    grid: BTreeMap<String, Vec<toml::Value>>,
    #[serde(default)]
    eval: EvalSpec,
    #[serde(default)]
    baseline: Vec<Baseline>,
    #[serde(default)]
    slurm: SlurmSpec,
}

/// One task of the sweep: a training run (grid point, seed) or a baseline's evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Folder name under the sweep's `out`, unique.
    pub name: String,
    /// The configuration this run belongs to (the grid point, without the seed): the rows of
    /// the report.
    pub label: String,
    /// `--set key=value` of the grid point.
    pub overrides: Vec<String>,
    /// Training seed; `None` for a baseline.
    pub seed: Option<u64>,
    /// A baseline's config (a fixed PID, evaluated only).
    pub baseline: Option<PathBuf>,
}

/// A loaded, validated plan. Relative paths in it are relative to the working directory
/// (run a plan from the repository root, as `sacpid` itself is).
#[derive(Debug, Clone)]
pub struct Plan {
    pub file: PathBuf,
    pub name: String,
    pub out: PathBuf,
    pub config: Option<PathBuf>,
    pub paths: String,
    pub episodes: Option<usize>,
    pub eval: EvalSpec,
    pub slurm: SlurmSpec,
    pub points: Vec<Point>,
}

fn bad(file: &Path, msg: impl Into<String>) -> PlanError {
    PlanError::Bad {
        file: file.display().to_string(),
        msg: msg.into(),
    }
}

/// `key-value` for a folder name: the key's last part, the value's text, both cut to
/// `[A-Za-z0-9._-]`.
fn slug(key: &str, v: &toml::Value) -> String {
    let short = key.rsplit('.').next().unwrap_or(key);
    let val = match v {
        toml::Value::String(s) => s.clone(),
        v => v.to_string(),
    };
    format!("{}-{}", clean(short), clean(&val))
}

/// `s` with every character outside `[A-Za-z0-9._-]` replaced by `_`.
fn clean(s: &str) -> String {
    let keep = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-');
    s.chars().map(|c| if keep(c) { c } else { '_' }).collect()
}

/// Every combination of the grid's values, in key order: (label, overrides).
fn grid_points(grid: &BTreeMap<String, Vec<toml::Value>>) -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(Vec<String>, Vec<String>)> = vec![(Vec::new(), Vec::new())];
    for (key, values) in grid {
        out = out
            .into_iter()
            .flat_map(|(labels, sets)| {
                values.iter().map(move |v| {
                    let mut l = labels.clone();
                    l.push(slug(key, v));
                    let mut s = sets.clone();
                    s.push(format!("{key}={v}"));
                    (l, s)
                })
            })
            .collect();
    }
    out.into_iter()
        .map(|(l, s)| {
            let label = if l.is_empty() {
                "base".into()
            } else {
                l.join("_")
            };
            (label, s)
        })
        .collect()
}

impl Plan {
    /// Read and check `file`: TOML and keys, seeds, a grid with values, every override a
    /// known config key (resolved onto the base config), baselines' configs readable.
    pub fn load(file: &Path) -> Result<Plan, PlanError> {
        let text = std::fs::read_to_string(file).map_err(|e| bad(file, e.to_string()))?;
        let p: PlanFile = toml::from_str(&text).map_err(|e| bad(file, e.to_string()))?;
        if p.seeds.is_empty() {
            return Err(bad(file, "seeds is empty: give at least one training seed"));
        }
        if let Some((k, _)) = p.grid.iter().find(|(_, v)| v.is_empty()) {
            return Err(bad(file, format!("grid.\"{k}\" has no values")));
        }
        if p.eval.episodes == 0 {
            return Err(bad(file, "eval.episodes must be at least 1"));
        }
        crate::track::load_many(&p.paths).map_err(|e| bad(file, format!("paths: {e}")))?;
        crate::track::load_many(&p.eval.paths)
            .map_err(|e| bad(file, format!("eval.paths: {e}")))?;
        let mut points = Vec::new();
        for (label, sets) in grid_points(&p.grid) {
            let o = Overrides {
                file: p.config.clone(),
                set: sets.clone(),
            };
            o.apply(&Config::default(), "the defaults")
                .map_err(|e| bad(file, format!("grid point {label}: {e}")))?;
            for &seed in &p.seeds {
                points.push(Point {
                    name: format!("{label}_seed-{seed}"),
                    label: label.clone(),
                    overrides: sets.clone(),
                    seed: Some(seed),
                    baseline: None,
                });
            }
        }
        for b in &p.baseline {
            let o = Overrides {
                file: Some(b.config.clone()),
                set: Vec::new(),
            };
            o.apply(&Config::default(), "the defaults")
                .map_err(|e| bad(file, format!("baseline {}: {e}", b.name)))?;
            points.push(Point {
                name: format!("baseline-{}", clean(&b.name)),
                label: b.name.clone(),
                overrides: Vec::new(),
                seed: None,
                baseline: Some(b.config.clone()),
            });
        }
        let out = p
            .out
            .unwrap_or_else(|| PathBuf::from("sweeps").join(&p.name));
        Ok(Plan {
            file: file.to_path_buf(),
            name: p.name,
            out,
            config: p.config,
            paths: p.paths,
            episodes: p.episodes,
            eval: p.eval,
            slurm: p.slurm,
            points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(text: &str) -> Result<Plan, PlanError> {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("plan.toml");
        std::fs::write(&f, text).unwrap();
        Plan::load(&f)
    }

    #[test]
    fn every_shipped_plan_loads_and_expands() {
        // Tests run in the package root, where plans' relative paths resolve.
        let mut n = 0;
        for e in std::fs::read_dir("configs/sweeps").unwrap() {
            let f = e.unwrap().path();
            let p = Plan::load(&f).unwrap_or_else(|e| panic!("{e}"));
            assert!(p.points.iter().any(|q| q.seed.is_some()), "{}", f.display());
            n += 1;
        }
        assert!(n >= 2, "configs/sweeps holds {n} plans");
    }

    #[test]
    fn a_grid_and_seeds_expand_to_one_point_each_then_the_baselines() {
        let p = plan(
            r#"name = "t"
paths = "path1"
seeds = [1, 2]
[grid]
"sac.anchor_weight" = [10.0, 30.0]
"vision.curvature_fit" = ["circle"]
[[baseline]]
name = "pid v3"
config = "configs/tuned/suite-train-v3.toml"
"#,
        )
        .unwrap();
        let names: Vec<&str> = p.points.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "anchor_weight-10.0_curvature_fit-circle_seed-1",
                "anchor_weight-10.0_curvature_fit-circle_seed-2",
                "anchor_weight-30.0_curvature_fit-circle_seed-1",
                "anchor_weight-30.0_curvature_fit-circle_seed-2",
                "baseline-pid_v3",
            ]
        );
        assert_eq!(
            p.points[0].overrides,
            ["sac.anchor_weight=10.0", "vision.curvature_fit=\"circle\""]
        );
        assert_eq!(p.out, PathBuf::from("sweeps/t"));
        assert_eq!(p.points[4].seed, None);
    }

    #[test]
    fn bad_plans_name_the_problem() {
        let e = |t: &str| plan(t).unwrap_err().to_string();
        assert!(e("name = \"t\"\npaths = \"path1\"\nseeds = []\n").contains("seeds is empty"));
        assert!(
            e("name = \"t\"\npaths = \"path1\"\nseeds = [1]\n[grid]\n\"sac.nope\" = [1]\n")
                .contains("grid point nope-1")
        );
        assert!(e("name = \"t\"\npaths = \"nowhere\"\nseeds = [1]\n").contains("paths:"));
        assert!(e("name = \"t\"\npaths = \"path1\"\nseeds = [1]\ncolour = 2\n").contains("colour"));
        let one = plan("name = \"t\"\npaths = \"path1\"\nseeds = [3]\n").unwrap();
        assert_eq!(one.points.len(), 1);
        assert_eq!(
            (one.points[0].name.as_str(), one.points[0].label.as_str()),
            ("base_seed-3", "base")
        );
    }
}
