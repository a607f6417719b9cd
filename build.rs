//! Embeds the shipped tuned configs: every `configs/tuned/*.toml` (the index among them)
//! becomes a (file name, text) entry of `$OUT_DIR/tuned_files.rs`, so adding a tuned file
//! needs no code change and the binary carries its baselines wherever it runs.

use std::fmt::Write as _;

fn main() {
    let dir = std::path::Path::new("configs/tuned");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("configs/tuned exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    let mut out = String::from("pub const TUNED_FILES: &[(&str, &str)] = &[\n");
    for n in &names {
        println!("cargo:rerun-if-changed={}/{n}", dir.display());
        let abs = std::fs::canonicalize(dir.join(n)).expect("readable file");
        let _ = writeln!(
            out,
            "    ({n:?}, include_str!({:?})),",
            abs.display().to_string()
        );
    }
    out.push_str("];\n");
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"))
        .join("tuned_files.rs");
    std::fs::write(dest, out).expect("writing tuned_files.rs");
}
