//! `sacpid render`: the camera frame at a point of the main loop.

use crate::camera::realism::Condition;
use crate::config::Config;
use crate::error::InputError;
use crate::sim::Renderer;
use crate::track::Track;
use anyhow::Result;
use rand::SeedableRng;
use std::path::PathBuf;

/// Options of `sacpid render`.
#[derive(Debug, Clone)]
pub struct RenderArgs {
    pub path: String,
    /// Arc length along the main loop, m.
    pub at: f64,
    /// Lateral offset from the line, m (far off the loop: a bare floor).
    pub offset: f64,
    pub heading_deg: f64,
    pub randomize: bool,
    /// A realism condition applied after rendering (the frame then has that camera's size).
    pub realism: Option<Condition>,
    pub seed: u64,
    pub output: PathBuf,
}

pub fn render(cfg: &Config, args: &RenderArgs) -> Result<()> {
    let RenderArgs {
        path,
        at,
        offset,
        heading_deg,
        randomize,
        realism,
        seed,
        output,
    } = args.clone();
    let track = Track::load(&path)?;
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
    if let Some(c) = realism {
        img = crate::camera::realism::apply(&img, c, &mut rng);
    }
    crate::atomic::write_png(&output, &img)?;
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
