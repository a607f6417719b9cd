//! Reports: PNG plots (plotters, with a bundled DejaVu Sans so text renders on any machine)
//! and tables. Plots are written atomically through [`crate::atomic`].

pub mod plot;
pub mod training;
pub mod vision_debug;

/// The progress bar of an evaluation-style command: `<verb> <msg> [=====>   ] 12/40 episodes`.
pub fn episode_bar(verb: &str, episodes: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(episodes);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} {verb} {{msg}} [{{bar:30}}] {{pos}}/{{len}} episodes ({{elapsed}})"
        ))
        .expect("static template")
        .progress_chars("=> "),
    );
    bar
}
