//! The camera and vision commands' arguments turned into typed run configs: `render`,
//! `vision`, `vision-eval` (and its `--realism` conditions).

use super::args::*;
use super::common::{PoseArgs, load_config, path_list};
use crate::commands::Command;
use crate::config::{Config, Layer};
use anyhow::{Context, Result};

/// `sacpid render`.
pub(super) fn render(
    RenderCli {
        path,
        pose: PoseArgs {
            at,
            offset,
            heading,
        },
        randomize,
        realism,
        seed,
        output,
        cfg,
    }: RenderCli,
) -> Result<Command> {
    let config = load_config(&cfg)?;
    let realism = match realism {
        Some(n) => Some(realism_conditions(&[n])?[0]),
        None => None,
    };
    Ok(Command::Render {
        args: crate::commands::render::RenderArgs {
            seed: seed.unwrap_or(config.seed),
            path,
            at,
            offset,
            heading_deg: heading,
            randomize,
            realism,
            output,
        },
        config,
    })
}

/// `sacpid vision`.
pub(super) fn vision(
    VisionCli {
        path,
        pose: PoseArgs {
            at,
            offset,
            heading,
        },
        image,
        camera,
        v,
        w,
        output,
        json,
        cfg,
    }: VisionCli,
) -> Result<Command> {
    use crate::commands::vision::{Source, VisionArgs};
    // defaults, then --config, then the camera calibration, then --set.
    let mut layers = Vec::new();
    if let Some(f) = &cfg.config {
        layers.push(Layer::config_file(f)?);
    }
    if let Some(c) = &camera {
        layers.push(Layer::camera_file(c)?);
    }
    let config = Config::resolve(&Config::default(), "built-in defaults", &layers, &cfg.set)
        .context("loading the configuration")?;
    let source = match (path, image) {
        (Some(path), _) => Source::Track {
            path,
            at,
            offset,
            heading_deg: heading,
        },
        (None, Some(file)) => Source::Image { file },
        (None, None) => unreachable!("clap requires --path or --image"),
    };
    Ok(Command::Vision {
        config,
        args: VisionArgs {
            source,
            v,
            w,
            output,
            json,
        },
    })
}

/// `sacpid vision-eval`.
pub(super) fn vision_eval(
    VisionEvalCli {
        path,
        all: _,
        samples,
        seed,
        randomize,
        history,
        realism,
        condition,
        failures,
        regions,
        other_cameras,
        images,
        labels,
        split,
        out,
        json,
        cfg,
    }: VisionEvalCli,
) -> Result<Command> {
    let config = load_config(&cfg)?;
    if realism {
        let conditions = realism_conditions(&condition)?;
        return Ok(Command::VisionRealism {
            args: crate::commands::vision_eval::RealismArgs {
                paths: path.unwrap_or_else(|| "suite/train".into()),
                conditions,
                samples,
                seed: seed.unwrap_or(config.seed),
                json,
                failures,
                regions,
                other_cameras,
            },
            config,
        });
    }
    if let Some(dir) = images {
        return Ok(Command::VisionImages {
            config,
            args: crate::commands::vision_images::ImagesArgs {
                dir,
                labels,
                split,
                json,
                out,
            },
        });
    }
    Ok(Command::VisionEval {
        args: crate::commands::vision_eval::VisionEvalArgs {
            paths: path_list(path),
            samples,
            seed: seed.unwrap_or(config.seed),
            randomize,
            history,
            json,
        },
        config,
    })
}

/// `--condition a,b`: the realism conditions by name (all of them when empty).
fn realism_conditions(names: &[String]) -> Result<Vec<crate::camera::realism::Condition>> {
    use crate::camera::realism::Condition;
    if names.is_empty() {
        return Ok(Condition::ALL.to_vec());
    }
    names
        .iter()
        .map(|n| {
            Condition::parse(n).ok_or_else(|| {
                let all: Vec<&str> = Condition::ALL.iter().map(|c| c.name()).collect();
                crate::error::InputError(format!(
                    "unknown realism condition '{n}' (one of: {})",
                    all.join(", ")
                ))
                .into()
            })
        })
        .collect()
}
