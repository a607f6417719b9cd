//! `sacpid render`: the camera frame at a point of the main loop.

use crate::config::Config;
use crate::error::InputError;
use crate::sim::Renderer;
use crate::track::Track;
use anyhow::Result;
use rand::SeedableRng;
use std::path::Path;

#[allow(clippy::too_many_arguments)]
pub fn render(
    cfg: &Config,
    path: &str,
    at: f64,
    offset: f64,
    heading_deg: f64,
    randomize: bool,
    seed: u64,
    output: &Path,
) -> Result<()> {
    let track = Track::load(path)?;
    if !at.is_finite() || !offset.is_finite() || !heading_deg.is_finite() {
        return Err(
            InputError("--at, --offset and --heading must be finite numbers".into()).into(),
        );
    }
    let mut cam = cfg.camera.clone();
    cam.randomize.enabled |= randomize;
    let r = Renderer::new(&track, &cam);
    let pose = track.pose_at(at, offset, heading_deg.to_radians());
    let mut img = r.blank();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    r.render_random(&pose, &mut img, &mut rng);
    crate::atomic::write_png(output, &img)?;
    eprintln!(
        "wrote {} ({}x{}) at s={at} m of {} (pose x={:.3} y={:.3} heading={:.1} deg)",
        output.display(),
        img.width(),
        img.height(),
        track.name,
        pose.x,
        pose.y,
        pose.theta.to_degrees()
    );
    Ok(())
}
