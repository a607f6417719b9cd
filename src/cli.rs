//! Command-line interface (clap). The only module that knows clap: [`parse`] turns the
//! arguments into a typed [`Command`] with its resolved [`Config`].

use crate::config::{Config, Layer, Overrides};
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "sacpid",
    version,
    about = "Self-adaptive SAC-PID line following: train, evaluate, deploy"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// Options every run-like command takes.
#[derive(Args, Debug, Clone)]
struct ConfigArgs {
    /// Config file (TOML); the built-in defaults (configs/default.toml) otherwise.
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// Override one config value, e.g. --set sim.control_period=0.05 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", global = true)]
    set: Vec<String>,
}

/// A pose relative to the main loop.
#[derive(Args, Debug, Clone)]
struct PoseArgs {
    /// Arc length along the main loop, m.
    #[arg(long, default_value_t = 0.0)]
    at: f64,
    /// Lateral offset from the line (> 0 left), m.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    offset: f64,
    /// Heading error from the line tangent (> 0 left), degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    heading: f64,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// List the shipped paths with length, minimum turn radius and branch count.
    Paths,
    /// Draw the top view of a path (loop, branches, start arrow) to a PNG.
    Show {
        /// Shipped path name (path1..path4, test) or a path to a TOML file.
        #[arg(long)]
        path: String,
        /// Output PNG.
        #[arg(short, long, default_value = "path.png")]
        output: PathBuf,
    },
    /// Render the camera frame the robot sees at a point of the main loop.
    Render {
        #[arg(long)]
        path: String,
        #[command(flatten)]
        pose: PoseArgs,
        /// Apply the appearance randomisation of camera.randomize (seeded).
        #[arg(long)]
        randomize: bool,
        /// Seed of the randomisation (default: the config seed).
        #[arg(long)]
        seed: Option<u64>,
        #[arg(short, long, default_value = "frame.png")]
        output: PathBuf,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Run the vision pipeline on one frame: print the state, write a debug picture.
    Vision {
        /// Render the frame at a pose on this path (name or TOML file)...
        #[arg(long, conflicts_with = "image", required_unless_present = "image")]
        path: Option<String>,
        #[command(flatten)]
        pose: PoseArgs,
        /// Or: process this PNG/JPEG frame (e.g. from a real robot's camera).
        #[arg(long)]
        image: Option<PathBuf>,
        /// Camera calibration TOML for --image (keys of the [camera] config section).
        #[arg(long, requires = "image")]
        camera: Option<PathBuf>,
        /// Odometry forward speed given to the pipeline, m/s.
        #[arg(long, default_value_t = 0.3)]
        v: f64,
        /// Odometry yaw rate given to the pipeline, rad/s.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        w: f64,
        /// Debug picture (frame, mask, boundaries, forks, points, top view).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Judge the vision pipeline against ground truth on sampled poses, per path.
    VisionEval {
        /// Paths: a name, a TOML file, a folder, a group (paper, suite, suite/train,
        /// suite/heldout) or a comma-separated list of these; the paper's paths when omitted.
        #[arg(long, conflicts_with = "all")]
        path: Option<String>,
        /// The paper's shipped paths (the default).
        #[arg(long)]
        all: bool,
        #[arg(long, default_value_t = 2000)]
        samples: usize,
        #[arg(long)]
        seed: Option<u64>,
        /// Turn on the camera appearance randomisation.
        #[arg(long)]
        randomize: bool,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Train a SAC-PID model on one or several paths.
    Train {
        /// Paths: a name, a TOML file, a folder, a group (e.g. suite/train) or a
        /// comma-separated list; with several, each episode draws one.
        #[arg(long)]
        path: String,
        /// Allow training on held-out suite paths (suite/heldout is never trained on otherwise).
        #[arg(long)]
        allow_heldout: bool,
        /// Model name: saved as models/<name>/ (default model-<path>).
        #[arg(long)]
        name: Option<String>,
        /// Training episodes (overrides train.episodes; extends a resumed run).
        #[arg(long)]
        episodes: Option<usize>,
        /// Master seed (overrides the config seed).
        #[arg(long)]
        seed: Option<u64>,
        /// Continue the run in this run folder from its checkpoint.
        #[arg(long, value_name = "RUN")]
        resume: Option<PathBuf>,
        /// Run folder (default runs/train-<path>-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folder that holds models (default models).
        #[arg(long, default_value = "models")]
        models_dir: PathBuf,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Evaluate a controller: seeded episodes per path, the paper's Table 1, plots.
    #[command(alias = "test")]
    Eval {
        /// Baseline controller: fixed-gain pid or fuzzy pid (ignored with --model).
        #[arg(long, value_parser = ["pid", "fuzzy"], default_value = "fuzzy")]
        controller: String,
        /// A trained SAC-PID model: a name under models/ or a model folder.
        #[arg(long)]
        model: Option<String>,
        /// Paths: a name, a TOML file, a folder, a group (paper, suite, suite/train,
        /// suite/heldout) or a comma-separated list of these; the paper's paths when omitted.
        #[arg(long, conflicts_with = "all")]
        path: Option<String>,
        /// The paper's shipped paths (the default).
        #[arg(long)]
        all: bool,
        #[arg(long, default_value_t = 20)]
        episodes: usize,
        #[arg(long)]
        seed: Option<u64>,
        /// Start every episode exactly at the start pose (no seeded jitter).
        #[arg(long)]
        no_jitter: bool,
        /// Camera appearance randomisation.
        #[arg(long)]
        randomize: bool,
        /// Print one JSON object to stdout (the table goes to stderr).
        #[arg(long)]
        json: bool,
        /// Run folder (default runs/eval-<controller>-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// With --model: allow overrides that change what the policy's inputs or outputs
        /// mean (sac.*, vision.ec_scale, camera.width/height).
        #[arg(long)]
        force: bool,
        /// The paper's Table 1 with the shipped models model1..model4, the tuned fixed PID and
        /// the fuzzy PID.
        #[arg(long, conflicts_with_all = ["model", "path", "all"])]
        table1: bool,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// The paper's Table 2: SAC-PID against the fuzzy PID and the fixed PID tuned on the
    /// model's training paths, on the same seeded episodes, with overlay plots.
    Compare {
        /// Include the fuzzy PID.
        #[arg(long)]
        fuzzy: bool,
        /// Include the tuned fixed PID (the default).
        #[arg(long, overrides_with = "no_pid")]
        pid: bool,
        /// Leave the tuned fixed PID out.
        #[arg(long)]
        no_pid: bool,
        /// Config of the fixed-PID row (default: the shipped tuned config for the model's
        /// training paths, configs/tuned/).
        #[arg(long)]
        pid_config: Option<PathBuf>,
        /// The SAC-PID model.
        #[arg(long, default_value = "model4")]
        model: String,
        /// Paths: a name, file, folder, group or comma-separated list.
        #[arg(long, default_value = "path4")]
        path: String,
        #[arg(long, default_value_t = 20)]
        episodes: usize,
        #[arg(long)]
        seed: Option<u64>,
        /// Print one JSON object to stdout (the table goes to stderr).
        #[arg(long)]
        json: bool,
        /// Run folder (default runs/compare-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Allow overrides that change what the model's policy inputs or outputs mean.
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Find the best fixed gains for paths (the strongest non-learning baseline) and write a
    /// config that `eval --controller pid --config F` uses.
    Tune {
        /// Paths to tune on: a name, file, folder, group or comma-separated list.
        #[arg(long)]
        path: String,
        /// Candidates to evaluate (a third explore the box sac.gain_ranges, the rest refine
        /// the best so far).
        #[arg(long, default_value_t = 160)]
        budget: usize,
        /// Jittered episodes per path per candidate.
        #[arg(long, default_value_t = 10)]
        episodes: usize,
        #[arg(long)]
        seed: Option<u64>,
        /// Print one JSON object to stdout (the table goes to stderr).
        #[arg(long)]
        json: bool,
        /// Run folder (default runs/tune-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also write the tuned config to this file.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Allow tuning on held-out suite paths (suite/heldout is never tuned on otherwise).
        #[arg(long)]
        allow_heldout: bool,
        /// Worker threads (default: one per core; the result does not depend on it).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Print timing tables: `loop` (per-stage and closed-loop throughput), `train` (SAC
    /// gradient updates and policy inference), or `all`.
    Bench {
        #[arg(value_parser = ["loop", "train", "all"], default_value = "all")]
        what: String,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Print the resolved configuration (defaults, --config file, --set overrides) as TOML.
    Config {
        #[command(flatten)]
        cfg: ConfigArgs,
    },
}

/// A parsed, typed command.
#[derive(Debug, Clone)]
pub enum Command {
    Paths,
    Show {
        path: String,
        output: PathBuf,
    },
    Render {
        config: Config,
        path: String,
        at: f64,
        offset: f64,
        heading_deg: f64,
        randomize: bool,
        seed: u64,
        output: PathBuf,
    },
    Config {
        config: Config,
    },
    Vision {
        config: Config,
        args: crate::commands::vision::VisionArgs,
    },
    Eval {
        config: Config,
        args: crate::commands::eval::EvalArgs,
    },
    Train {
        config: Config,
        args: crate::commands::train::TrainArgs,
    },
    Bench {
        config: Config,
        what: String,
    },
    Tune {
        config: Config,
        args: crate::commands::tune::TuneArgs,
    },
    Compare {
        config: Config,
        args: crate::commands::compare::CompareArgs,
    },
    Table1 {
        config: Config,
        args: crate::commands::table1::Table1Args,
    },
    VisionEval {
        config: Config,
        args: crate::commands::vision_eval::VisionEvalArgs,
    },
}

/// `--path P` or, without it, the paper's shipped paths.
fn path_list(path: Option<String>) -> String {
    path.unwrap_or_else(|| "paper".into())
}

impl ConfigArgs {
    fn overrides(&self) -> Overrides {
        Overrides {
            file: self.config.clone(),
            set: self.set.clone(),
        }
    }
}

/// The built-in defaults with `--config` and `--set` applied.
fn load_config(a: &ConfigArgs) -> Result<Config> {
    Config::load(a.config.as_deref(), &a.set).context("loading the configuration")
}

/// Parse `std::env::args` into a typed command (exits with clap's message on bad syntax).
pub fn parse() -> Result<Command> {
    from_cli(Cli::parse())
}

fn from_cli(cli: Cli) -> Result<Command> {
    Ok(match cli.cmd {
        Cmd::Paths => Command::Paths,
        Cmd::Show { path, output } => Command::Show { path, output },
        Cmd::Render {
            path,
            pose:
                PoseArgs {
                    at,
                    offset,
                    heading,
                },
            randomize,
            seed,
            output,
            cfg,
        } => {
            let config = load_config(&cfg)?;
            Command::Render {
                seed: seed.unwrap_or(config.seed),
                config,
                path,
                at,
                offset,
                heading_deg: heading,
                randomize,
                output,
            }
        }
        Cmd::Vision {
            path,
            pose:
                PoseArgs {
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
        } => {
            use crate::commands::vision::{Source, VisionArgs};
            // defaults, then --config, then the camera calibration, then --set.
            let mut layers = Vec::new();
            if let Some(f) = &cfg.config {
                layers.push(Layer::config_file(f)?);
            }
            if let Some(c) = &camera {
                layers.push(Layer::camera_file(c)?);
            }
            let config =
                Config::resolve(&Config::default(), "built-in defaults", &layers, &cfg.set)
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
            Command::Vision {
                config,
                args: VisionArgs {
                    source,
                    v,
                    w,
                    output,
                    json,
                },
            }
        }
        Cmd::VisionEval {
            path,
            all: _,
            samples,
            seed,
            randomize,
            json,
            cfg,
        } => {
            let config = load_config(&cfg)?;
            Command::VisionEval {
                args: crate::commands::vision_eval::VisionEvalArgs {
                    paths: path_list(path),
                    samples,
                    seed: seed.unwrap_or(config.seed),
                    randomize,
                    json,
                },
                config,
            }
        }
        Cmd::Train {
            path,
            allow_heldout,
            name,
            episodes,
            seed,
            resume,
            out,
            models_dir,
            cfg,
        } => {
            let mut config = load_config(&cfg)?;
            if let Some(s) = seed {
                config.seed = s;
            }
            if resume.is_some() && (!cfg.overrides().is_empty() || seed.is_some()) {
                return Err(crate::error::InputError(
                    "--resume continues with the run's own saved config.toml (so that it repeats \
                     the uninterrupted run exactly): drop --config, --set and --seed \
                     (--episodes N extends the run)"
                        .into(),
                )
                .into());
            }
            Command::Train {
                config,
                args: crate::commands::train::TrainArgs {
                    path,
                    name,
                    out,
                    resume,
                    episodes,
                    models_dir,
                    allow_heldout,
                },
            }
        }
        Cmd::Eval {
            controller,
            model,
            path,
            all: _,
            episodes,
            seed,
            no_jitter,
            randomize,
            json,
            out,
            force,
            table1,
            cfg,
        } => {
            use crate::commands::eval::{ControllerChoice, EvalArgs};
            let config = load_config(&cfg)?;
            if episodes == 0 {
                return Err(crate::error::InputError(
                    "--episodes must be at least 1 (got 0)".into(),
                )
                .into());
            }
            if table1 {
                return Ok(Command::Table1 {
                    args: crate::commands::table1::Table1Args {
                        episodes,
                        seed: seed.unwrap_or(config.seed),
                        json,
                        out,
                        overrides: cfg.overrides(),
                        force,
                    },
                    config,
                });
            }
            let controller = match (model, controller.as_str()) {
                (Some(m), _) => ControllerChoice::Model(m),
                (None, "pid") => ControllerChoice::Pid,
                (None, _) => ControllerChoice::Fuzzy,
            };
            Command::Eval {
                args: EvalArgs {
                    controller,
                    paths: path_list(path),
                    episodes,
                    seed: seed.unwrap_or(config.seed),
                    overrides: cfg.overrides(),
                    force,
                    json,
                    out,
                    jitter: !no_jitter,
                    randomize,
                },
                config,
            }
        }
        Cmd::Compare {
            fuzzy,
            pid: _,
            no_pid,
            pid_config,
            model,
            path,
            episodes,
            seed,
            json,
            out,
            force,
            cfg,
        } => {
            let config = load_config(&cfg)?;
            if episodes == 0 {
                return Err(crate::error::InputError(
                    "--episodes must be at least 1 (got 0)".into(),
                )
                .into());
            }
            Command::Compare {
                args: crate::commands::compare::CompareArgs {
                    model,
                    fuzzy,
                    pid: !no_pid,
                    pid_config,
                    paths: path,
                    episodes,
                    seed: seed.unwrap_or(config.seed),
                    json,
                    out,
                    overrides: cfg.overrides(),
                    force,
                },
                config,
            }
        }
        Cmd::Tune {
            path,
            budget,
            episodes,
            seed,
            json,
            out,
            output,
            allow_heldout,
            jobs,
            cfg,
        } => {
            let config = load_config(&cfg)?;
            Command::Tune {
                args: crate::commands::tune::TuneArgs {
                    paths: path,
                    budget,
                    episodes,
                    seed: seed.unwrap_or(config.seed),
                    json,
                    out,
                    output,
                    allow_heldout,
                    jobs,
                },
                config,
            }
        }
        Cmd::Bench { what, cfg } => Command::Bench {
            config: load_config(&cfg)?,
            what,
        },
        Cmd::Config { cfg } => Command::Config {
            config: load_config(&cfg)?,
        },
    })
}
