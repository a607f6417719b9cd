//! Command-line interface (clap). The only module that knows clap: [`parse`] turns the
//! arguments into a typed [`Command`] with its resolved [`crate::config::Config`] (the
//! conversion is `command.rs`).

use anyhow::Result;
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
    Show(ShowCli),
    /// Render the camera frame the robot sees at a point of the main loop.
    Render(RenderCli),
    /// Run the vision pipeline on one frame: print the state, write a debug picture.
    Vision(VisionCli),
    /// Judge the vision pipeline against ground truth on sampled poses, per path.
    VisionEval(VisionEvalCli),
    /// Train a SAC-PID model on one or several paths.
    Train(TrainCli),
    /// Evaluate a controller: seeded episodes per path, the paper's Table 1, plots.
    #[command(alias = "test")]
    Eval(EvalCli),
    /// The paper's Table 2: SAC-PID against the fuzzy PID and the fixed PID tuned on the
    /// model's training paths, on the same seeded episodes, with overlay plots.
    Compare(CompareCli),
    /// Run vision and a controller open-loop on a recording's frames and compare state and
    /// command with what was recorded (exit 1 beyond the tolerance, 2 on a bad file); on a
    /// frames-only MCAP (a real robot's camera log) write the commands it would have sent.
    Replay(ReplayCli),
    /// Drive a robot: frames from a camera, the vision pipeline and a controller, (v, w)
    /// commands to the robot in JSON lines, behind ramp, clamps, lost-line stop and watchdog.
    Drive(deploy::DriveCli),
    /// The simulator as a robot process: camera frames out, commands in, odometry back, and
    /// the episode's result at the end (stands in for a robot under `sacpid drive`).
    SimRobot(deploy::SimRobotCli),
    /// Find the best fixed gains for paths (the strongest non-learning baseline) and write a
    /// config that `eval --controller pid --config F` uses.
    Tune(TuneCli),
    /// Print timing tables: `loop` (per-stage and closed-loop throughput), `train` (SAC
    /// gradient updates and policy inference), `all`, or `compare-torch` (the PyTorch SAC v1
    /// reference and sacpid's update, interleaved; needs torch in --python).
    Bench(BenchCli),
    /// Print the resolved configuration (defaults, --config file, --set overrides) as TOML.
    Config(ConfigCli),
}

/// `sacpid show` arguments.
#[derive(Args, Debug)]
struct ShowCli {
    /// A path (name or TOML file), or several (folder, group, comma-separated list): then
    /// one PNG each, named <output stem>_<path name>.png.
    #[arg(long)]
    path: String,
    /// Output PNG.
    #[arg(short, long, default_value = "path.png")]
    output: PathBuf,
}

/// `sacpid render` arguments.
#[derive(Args, Debug)]
struct RenderCli {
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
}

/// `sacpid vision` arguments.
#[derive(Args, Debug)]
struct VisionCli {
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
}

/// `sacpid vision-eval` arguments.
#[derive(Args, Debug)]
struct VisionEvalCli {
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
    /// Instead: score the pipeline on the PNG/JPEG frames of this folder (e.g. a real
    /// robot's), padded to the pipeline's aspect, with a contact sheet of debug views.
    #[arg(long, conflicts_with_all = ["path", "all", "randomize"])]
    images: Option<PathBuf>,
    /// Labels for --images (default DIR/labels.json): {"frames": {name: {"line": bool,
    /// "x4": [lo, hi] | null}}}.
    #[arg(long, requires = "images")]
    labels: Option<PathBuf>,
    /// Run folder for --images (default runs/vision-images-<time>).
    #[arg(long, requires = "images")]
    out: Option<PathBuf>,
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    cfg: ConfigArgs,
}

/// `sacpid train` arguments.
#[derive(Args, Debug)]
struct TrainCli {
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
}

/// `sacpid eval` arguments.
#[derive(Args, Debug)]
struct EvalCli {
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
    /// Record every episode to this MCAP file (camera frames, top view, pose, state,
    /// gains, PID terms, command, reward; opens in Foxglove; `sacpid replay` reads it).
    #[arg(long, value_name = "FILE.mcap")]
    #[arg(conflicts_with = "table1")]
    record: Option<PathBuf>,
    #[command(flatten)]
    cfg: ConfigArgs,
}

/// `sacpid compare` arguments.
#[derive(Args, Debug)]
struct CompareCli {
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
    /// Record each row's episodes to <stem>-<row>.mcap (e.g. rec-sac-pid.mcap for
    /// --record rec.mcap).
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    #[command(flatten)]
    cfg: ConfigArgs,
}

/// `sacpid replay` arguments.
#[derive(Args, Debug)]
struct ReplayCli {
    /// The MCAP file.
    file: PathBuf,
    /// Controller: a trained model (name under models/ or folder)...
    #[arg(long, conflicts_with = "controller")]
    model: Option<String>,
    /// ...or a baseline; default: the controller the recording names.
    #[arg(long, value_parser = ["pid", "fuzzy"])]
    controller: Option<String>,
    /// Write the replayed steps (state, gains, PID terms, command) to this MCAP.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Largest absolute difference per field that passes.
    #[arg(long, default_value_t = 1e-4)]
    tolerance: f64,
    /// Replay the complete episodes of a truncated file (a run killed mid-recording).
    #[arg(long)]
    allow_truncated: bool,
    /// Print one JSON object to stdout (the table goes to stderr).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    cfg: ConfigArgs,
}

/// `sacpid tune` arguments.
#[derive(Args, Debug)]
struct TuneCli {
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
}

/// `sacpid bench` arguments.
#[derive(Args, Debug)]
struct BenchCli {
    #[arg(value_parser = ["loop", "train", "all", "compare-torch"], default_value = "all")]
    what: String,
    /// `train`: one JSON object with every row instead of the table.
    #[arg(long)]
    json: bool,
    /// Measure N interleaved rounds and report the median of their medians.
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// compare-torch: the Python interpreter that has torch and numpy.
    #[arg(long, default_value = "python3")]
    python: String,
    /// compare-torch: the reference script.
    #[arg(long, default_value = "benches/sac_v1_torch.py")]
    script: PathBuf,
    /// compare-torch: updates timed per round and side.
    #[arg(long, default_value_t = 100)]
    iters: usize,
    /// compare-torch: PyTorch threads (default: one per core, as sacpid's pool).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    cfg: ConfigArgs,
}

/// `sacpid config` arguments.
#[derive(Args, Debug)]
struct ConfigCli {
    #[command(flatten)]
    cfg: ConfigArgs,
}

mod command;
mod deploy;
use crate::commands::Command;
use command::from_cli;

/// Parse `std::env::args` into a typed command (exits with clap's message on bad syntax).
pub fn parse() -> Result<Command> {
    from_cli(Cli::parse())
}
