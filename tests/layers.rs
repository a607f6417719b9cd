//! The house rules on imports, checked on the source: layers only point down (a module never
//! names one above it in [`LAYERS`]), and no two source files import each other (a child
//! naming its parent `mod.rs` while the parent names the child counts). `vision` imports
//! nothing from `sim`: a real robot has no simulator.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Top-level modules from the bottom up; a module may name those on lower rows only.
const LAYERS: &[&[&str]] = &[
    &["error", "atomic", "interrupt", "seed", "stats"],
    &["config"],
    &["track"],
    &["camera"],
    &["sim", "vision"],
    &["control"],
    &["sac"],
    &["env"],
    &["episode"],
    &["record", "report", "rundir"],
    &["tune", "train", "evaluate", "sweep"],
    &["deploy"],
    &["commands"],
    &["cli"],
];

fn rank(m: &str) -> Option<usize> {
    LAYERS.iter().position(|row| row.contains(&m))
}

fn sources() -> BTreeMap<PathBuf, String> {
    fn walk(dir: &Path, out: &mut BTreeMap<PathBuf, String>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).unwrap();
                // Comments and doc comments name modules freely.
                let code: String = text
                    .lines()
                    .map(|l| l.split("//").next().unwrap_or(""))
                    .collect::<Vec<_>>()
                    .join("\n");
                out.insert(
                    p.strip_prefix(env!("CARGO_MANIFEST_DIR")).unwrap().into(),
                    code,
                );
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), &mut out);
    out
}

/// Module path of a source file: `src/vision/region.rs` -> [vision, region].
fn module_of(file: &Path) -> Vec<String> {
    let mut parts: Vec<String> = file
        .strip_prefix("src")
        .unwrap()
        .with_extension("")
        .iter()
        .map(|s| s.to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The file that defines the longest prefix of `module`.
fn file_of(module: &[String], files: &BTreeMap<PathBuf, String>) -> Option<PathBuf> {
    (1..=module.len()).rev().find_map(|k| {
        let base = PathBuf::from("src").join(module[..k].join("/"));
        [base.with_extension("rs"), base.join("mod.rs")]
            .into_iter()
            .find(|c| files.contains_key(c))
    })
}

/// Leading identifier of `s` and the rest.
fn ident(s: &str) -> (&str, &str) {
    let n = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    (&s[..n], &s[n..])
}

/// The module paths a `use` tree names from `rest` on: `a::b::C` -> [[a, b, C]],
/// `a::{b, c::D}` -> [[a, b], [a, c, D]], `*` -> [[]] (the module itself).
fn tree(rest: &str) -> Vec<Vec<String>> {
    if rest.starts_with('*') {
        return vec![Vec::new()];
    }
    if let Some(group) = rest.strip_prefix('{') {
        // Top-level items up to the matching brace.
        let (mut depth, mut start, mut out) = (0usize, 0usize, Vec::new());
        for (k, c) in group.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => {
                    out.extend(tree(group[start..k].trim_start()));
                    return out;
                }
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    out.extend(tree(group[start..k].trim_start()));
                    start = k + 1;
                }
                _ => {}
            }
        }
        return out;
    }
    let (id, after) = ident(rest);
    if id.is_empty() {
        return Vec::new();
    }
    match after.strip_prefix("::") {
        Some(more) => {
            let subs = tree(more);
            if subs.is_empty() {
                vec![vec![id.to_string()]]
            } else {
                subs.into_iter()
                    .map(|t| std::iter::once(id.to_string()).chain(t).collect())
                    .collect()
            }
        }
        None => vec![vec![id.to_string()]],
    }
}

/// The module paths named after each match of `prefix` (`crate::`, `super::`).
fn paths_after<'a>(code: &'a str, prefix: &'a str) -> impl Iterator<Item = Vec<String>> + 'a {
    code.match_indices(prefix).flat_map(move |(i, _)| {
        let before = code[..i].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            return Vec::new();
        }
        tree(&code[i + prefix.len()..])
    })
}

/// Code before an inline `mod tests` (where `super::` means the file itself).
fn without_inline_tests(code: &str) -> &str {
    code.find("#[cfg(test)]\nmod tests")
        .map_or(code, |i| &code[..i])
}

fn import_graph(files: &BTreeMap<PathBuf, String>) -> BTreeSet<(PathBuf, PathBuf)> {
    let mut edges = BTreeSet::new();
    for (file, code) in files {
        if file.ends_with("main.rs") || file.ends_with("lib.rs") {
            continue;
        }
        let module = module_of(file);
        let is_mod = file.ends_with("mod.rs");
        let mut add = |target: Vec<String>| {
            if let Some(t) = file_of(&target, files).filter(|t| t != file) {
                edges.insert((file.clone(), t));
            }
        };
        for segs in paths_after(code, "crate::") {
            add(segs);
        }
        let parent: Vec<String> = if is_mod {
            module[..module.len().saturating_sub(1)].to_vec()
        } else {
            module[..module.len() - 1].to_vec()
        };
        for segs in paths_after(without_inline_tests(code), "super::") {
            add(parent.iter().cloned().chain(segs).collect());
        }
        if is_mod {
            // A parent naming its child: `child::item`.
            for line in code.lines() {
                let l = line.trim();
                let Some(child) = l
                    .strip_prefix("pub mod ")
                    .or_else(|| l.strip_prefix("mod "))
                    .and_then(|r| r.strip_suffix(';'))
                else {
                    continue;
                };
                if paths_after(code, &format!("{child}::")).next().is_some() {
                    add(module.iter().cloned().chain([child.to_string()]).collect());
                }
            }
        }
    }
    edges
}

#[test]
fn layers_only_point_down() {
    let files = sources();
    let mut upward = Vec::new();
    for (file, code) in &files {
        if file.ends_with("main.rs") || file.ends_with("lib.rs") {
            continue;
        }
        let own = &module_of(file)[0];
        let own_rank = rank(own).unwrap_or_else(|| panic!("{own} is not in LAYERS"));
        for segs in paths_after(code, "crate::") {
            let m = &segs[0];
            if m != own && rank(m).is_some_and(|r| r >= own_rank) {
                upward.push(format!("{} names crate::{m}", file.display()));
            }
        }
    }
    upward.sort();
    upward.dedup();
    assert!(
        upward.is_empty(),
        "imports against the flow:\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_two_files_import_each_other() {
    let files = sources();
    let edges = import_graph(&files);
    assert!(
        edges.len() > 100,
        "the scan found only {} imports",
        edges.len()
    );
    let mutual: Vec<String> = edges
        .iter()
        .filter(|(a, b)| a < b && edges.contains(&(b.clone(), a.clone())))
        .map(|(a, b)| format!("{} <-> {}", a.display(), b.display()))
        .collect();
    assert!(
        mutual.is_empty(),
        "files that import each other:\n{}",
        mutual.join("\n")
    );
}

#[test]
fn vision_and_control_never_see_the_simulator() {
    let files = sources();
    for (file, code) in &files {
        let top = &module_of(file)[0];
        if ["vision", "control", "camera"].contains(&top.as_str()) {
            assert!(
                !code.contains("crate::sim"),
                "{} imports the simulator",
                file.display()
            );
        }
    }
}
