//! The shipped paths (compiled into the binary), their groups (`paper`, `suite/train`,
//! `suite/heldout`), and how a `--path` argument resolves: a name, a group, a TOML file, a
//! folder or a comma-separated list of these. Held-out paths are refused for training and
//! tuning here, in one place.

use super::build;
use super::model::Track;
use super::spec::{self, PathError};
use std::path::Path;

/// The paths shipped with sacpid, compiled into the binary: (name, group, TOML text).
/// Groups: `paper` (the paper's four paths and the held-out `test`), `suite/train` and
/// `suite/heldout` (the hard path suite; the held-out part is never trained or tuned on).
pub const SHIPPED: &[(&str, &str, &str)] = &[
    ("path1", "paper", include_str!("../../paths/path1.toml")),
    ("path2", "paper", include_str!("../../paths/path2.toml")),
    ("path3", "paper", include_str!("../../paths/path3.toml")),
    ("path4", "paper", include_str!("../../paths/path4.toml")),
    ("test", "paper", include_str!("../../paths/test.toml")),
    (
        "chicane_oval",
        "suite/train",
        include_str!("../../paths/suite/train/chicane_oval.toml"),
    ),
    (
        "eight_crossings",
        "suite/train",
        include_str!("../../paths/suite/train/eight_crossings.toml"),
    ),
    (
        "figure_eight",
        "suite/train",
        include_str!("../../paths/suite/train/figure_eight.toml"),
    ),
    (
        "fork_curve_in",
        "suite/train",
        include_str!("../../paths/suite/train/fork_curve_in.toml"),
    ),
    (
        "fork_curve_out",
        "suite/train",
        include_str!("../../paths/suite/train/fork_curve_out.toml"),
    ),
    (
        "fork_curve_out_shallow",
        "suite/train",
        include_str!("../../paths/suite/train/fork_curve_out_shallow.toml"),
    ),
    (
        "fork_straights_tight",
        "suite/train",
        include_str!("../../paths/suite/train/fork_straights_tight.toml"),
    ),
    (
        "fork_tight_bends",
        "suite/train",
        include_str!("../../paths/suite/train/fork_tight_bends.toml"),
    ),
    (
        "hairpin_oval",
        "suite/train",
        include_str!("../../paths/suite/train/hairpin_oval.toml"),
    ),
    (
        "hairpin_tight",
        "suite/train",
        include_str!("../../paths/suite/train/hairpin_tight.toml"),
    ),
    (
        "long_straight_tight",
        "suite/train",
        include_str!("../../paths/suite/train/long_straight_tight.toml"),
    ),
    (
        "serpentine",
        "suite/train",
        include_str!("../../paths/suite/train/serpentine.toml"),
    ),
    (
        "shallow_crossings",
        "suite/train",
        include_str!("../../paths/suite/train/shallow_crossings.toml"),
    ),
    (
        "wide_tape_fork",
        "suite/train",
        include_str!("../../paths/suite/train/wide_tape_fork.toml"),
    ),
    (
        "wide_tape_shallow_forks",
        "suite/train",
        include_str!("../../paths/suite/train/wide_tape_shallow_forks.toml"),
    ),
    (
        "chicane_rect",
        "suite/heldout",
        include_str!("../../paths/suite/heldout/chicane_rect.toml"),
    ),
    (
        "eight_shallow",
        "suite/heldout",
        include_str!("../../paths/suite/heldout/eight_shallow.toml"),
    ),
    (
        "fork_bends_out",
        "suite/heldout",
        include_str!("../../paths/suite/heldout/fork_bends_out.toml"),
    ),
    (
        "fork_curves_mixed",
        "suite/heldout",
        include_str!("../../paths/suite/heldout/fork_curves_mixed.toml"),
    ),
    (
        "hairpin_s",
        "suite/heldout",
        include_str!("../../paths/suite/heldout/hairpin_s.toml"),
    ),
    (
        "tightening_fork",
        "suite/heldout",
        include_str!("../../paths/suite/heldout/tightening_fork.toml"),
    ),
    (
        "wide_hairpins",
        "suite/heldout",
        include_str!("../../paths/suite/heldout/wide_hairpins.toml"),
    ),
];

/// The shipped groups `--path` accepts; `suite` is both suite groups.
pub const GROUPS: &[&str] = &["paper", "suite", "suite/train", "suite/heldout"];

/// Names of the paper's shipped paths (the default of `eval` and `vision-eval`).
pub fn shipped_names() -> Vec<&'static str> {
    group_names("paper")
}

/// Names of the shipped paths in `group` (`suite` is `suite/train` then `suite/heldout`).
pub fn group_names(group: &str) -> Vec<&'static str> {
    SHIPPED
        .iter()
        .filter(|(_, g, _)| *g == group || (group == "suite" && g.starts_with("suite/")))
        .map(|(n, _, _)| *n)
        .collect()
}

/// The shipped group of a path name (`None` for a user's own file).
pub fn group_of(name: &str) -> Option<&'static str> {
    SHIPPED
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, g, _)| *g)
}

/// Whether `name` is a held-out suite path (never trained or tuned on).
pub fn is_heldout(name: &str) -> bool {
    group_of(name) == Some("suite/heldout")
}

/// `--path` semantics for commands that take several paths: a comma-separated list of items,
/// each a shipped name, a shipped group (`paper`, `suite`, `suite/train`, `suite/heldout`), a
/// TOML file, or a folder (its `*.toml` files, sorted by name). Returns the tracks in order.
pub fn load_many(arg: &str) -> Result<Vec<Track>, PathError> {
    let mut out = Vec::new();
    for item in arg.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let item = item.trim_end_matches('/');
        if GROUPS.contains(&item) {
            for n in group_names(item) {
                out.push(Track::load(n)?);
            }
            continue;
        }
        let p = Path::new(item);
        if p.is_dir() {
            let mut files: Vec<_> = std::fs::read_dir(p)
                .map_err(|error| PathError::Io {
                    file: item.to_string(),
                    error,
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "toml"))
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(PathError::Syntax {
                    file: item.to_string(),
                    message: "the folder holds no .toml path files".into(),
                });
            }
            for f in files {
                out.push(Track::load(&f.to_string_lossy())?);
            }
            continue;
        }
        out.push(Track::load(item)?);
    }
    if out.is_empty() {
        return Err(PathError::UnknownName {
            name: arg.to_string(),
            known: known_list(),
        });
    }
    Ok(out)
}

fn known_list() -> String {
    format!(
        "{} (groups: {})",
        SHIPPED
            .iter()
            .map(|(n, _, _)| *n)
            .collect::<Vec<_>>()
            .join(", "),
        GROUPS.join(", ")
    )
}

impl Track {
    /// Parse and build a track from TOML text.
    pub fn from_toml(text: &str, file: &str, fallback_name: &str) -> Result<Self, PathError> {
        let spec = spec::PathSpec::parse(text, file)?;
        build::build(&spec, file, fallback_name)
    }

    /// `--path` semantics: a shipped name (`path4`) or a path to a TOML file.
    pub fn load(name_or_file: &str) -> Result<Self, PathError> {
        if let Some((name, group, text)) = SHIPPED.iter().find(|(n, _, _)| *n == name_or_file) {
            let file = match *group {
                "paper" => format!("paths/{name}.toml"),
                g => format!("paths/{g}/{name}.toml"),
            };
            return Self::from_toml(text, &file, name);
        }
        let p = Path::new(name_or_file);
        let looks_like_file = name_or_file.ends_with(".toml") || name_or_file.contains('/');
        if !looks_like_file && !p.is_file() {
            return Err(PathError::UnknownName {
                name: name_or_file.to_string(),
                known: known_list(),
            });
        }
        let text = std::fs::read_to_string(p).map_err(|error| PathError::Io {
            file: name_or_file.to_string(),
            error,
        })?;
        let stem = p
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("custom")
            .to_string();
        Self::from_toml(&text, name_or_file, &stem)
    }
}

/// Refuse held-out suite paths for training and tuning unless the user insists.
pub fn refuse_heldout(
    tracks: &[Track],
    allow: bool,
    verb: &str,
) -> Result<(), crate::error::InputError> {
    let held: Vec<&str> = tracks
        .iter()
        .map(|t| t.name.as_str())
        .filter(|n| is_heldout(n))
        .collect();
    if held.is_empty() || allow {
        return Ok(());
    }
    Err(crate::error::InputError(format!(
        "refusing to {verb} on held-out path(s) {}: suite/heldout is never trained or tuned on, \
         so that it measures generalisation; pass --allow-heldout to do it anyway",
        held.join(", ")
    )))
}
