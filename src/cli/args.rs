//! The clap structs of every verb: [`Cli`] and its [`Cmd`] (the deployment verbs' structs
//! are in `deploy.rs`).

use super::common::{ConfigArgs, PoseArgs};
use super::deploy;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "sacpid",
    version,
    about = "Self-adaptive SAC-PID line following: train, evaluate, deploy"
)]
pub(super) struct Cli {
    #[command(subcommand)]
    pub(super) cmd: Cmd,
}

#[derive(Subcommand, Debug)]
pub(super) enum Cmd {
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
    /// Run a plan of training runs (a grid of config overrides x seeds) with evaluation,
    /// locally N at a time or as a Slurm array (`--emit slurm`); `sweep report DIR` pools the
    /// results with intervals.
    Sweep(super::sweep::SweepCli),
    /// Print timing tables: `loop` (per-stage and closed-loop throughput), `train` (SAC
    /// gradient updates and policy inference), `all`, or `compare-torch` (the PyTorch SAC v1
    /// reference and sacpid's update, interleaved; needs torch in --python).
    Bench(BenchCli),
    /// Print the resolved configuration (defaults, --config file, --set overrides) as TOML.
    Config(ConfigCli),
}

/// `sacpid show` arguments.
#[derive(Args, Debug)]
pub(super) struct ShowCli {
    /// A path (name or TOML file), or several (folder, group, comma-separated list): then
    /// one PNG each, named <output stem>_<path name>.png.
    #[arg(long)]
    pub(super) path: String,
    /// Output PNG.
    #[arg(short, long, default_value = "path.png")]
    pub(super) output: PathBuf,
}

/// `sacpid render` arguments.
#[derive(Args, Debug)]
pub(super) struct RenderCli {
    #[arg(long)]
    pub(super) path: String,
    #[command(flatten)]
    pub(super) pose: PoseArgs,
    /// Apply the appearance randomisation of camera.randomize (seeded).
    #[arg(long)]
    pub(super) randomize: bool,
    /// Then pass the frame through this realism condition (e.g. vignette, low_res_80x48,
    /// mixed; see vision-eval --realism); --offset 50 renders a bare floor.
    #[arg(long)]
    pub(super) realism: Option<String>,
    /// Seed of the randomisation (default: the config seed).
    #[arg(long)]
    pub(super) seed: Option<u64>,
    #[arg(short, long, default_value = "frame.png")]
    pub(super) output: PathBuf,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid vision` arguments.
#[derive(Args, Debug)]
pub(super) struct VisionCli {
    /// Render the frame at a pose on this path (name or TOML file)...
    #[arg(long, conflicts_with = "image", required_unless_present = "image")]
    pub(super) path: Option<String>,
    #[command(flatten)]
    pub(super) pose: PoseArgs,
    /// Or: process this PNG/JPEG frame (e.g. from a real robot's camera).
    #[arg(long)]
    pub(super) image: Option<PathBuf>,
    /// Camera calibration TOML for --image (keys of the [camera] config section).
    #[arg(long, requires = "image")]
    pub(super) camera: Option<PathBuf>,
    /// Odometry forward speed given to the pipeline, m/s.
    #[arg(long, default_value_t = 0.3)]
    pub(super) v: f64,
    /// Odometry yaw rate given to the pipeline, rad/s.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(super) w: f64,
    /// Debug picture (frame, mask, boundaries, forks, points, top view).
    #[arg(short, long)]
    pub(super) output: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub(super) json: bool,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid vision-eval` arguments.
#[derive(Args, Debug)]
pub(super) struct VisionEvalCli {
    /// Paths: a name, a TOML file, a folder, a group (paper, suite, suite/train,
    /// suite/heldout) or a comma-separated list of these; the paper's paths when omitted.
    #[arg(long, conflicts_with = "all")]
    pub(super) path: Option<String>,
    /// The paper's shipped paths (the default).
    #[arg(long)]
    pub(super) all: bool,
    #[arg(long, default_value_t = 2000)]
    pub(super) samples: usize,
    #[arg(long)]
    pub(super) seed: Option<u64>,
    /// Turn on the camera appearance randomisation.
    #[arg(long)]
    pub(super) randomize: bool,
    /// Frames the pipeline sees on the way to each sample (the robot driving up to it at
    /// b_x, one control period apart), as on a robot; 0: a still frame, processed as its
    /// own previous frame.
    #[arg(long, default_value_t = 0, conflicts_with_all = ["realism", "images"])]
    pub(super) history: usize,
    /// Instead: the realism generator's conditions (vignetting, blur, low resolution, 4:3,
    /// dark and textured floors, glare, JPEG, shadows, noise, mixed), --samples tape frames
    /// and as many bare floors each: line-presence precision and recall, x4 error (paths
    /// default to suite/train).
    #[arg(long, conflicts_with = "randomize")]
    pub(super) realism: bool,
    /// With --realism: only these conditions (comma-separated names).
    #[arg(long, requires = "realism", value_delimiter = ',')]
    pub(super) condition: Vec<String>,
    /// With --realism: save the first 40 misses and false lines of each condition as PNGs
    /// under this folder, with an index.csv of the single conditions each frame was given
    /// (`sacpid vision --image F` shows why each went wrong).
    #[arg(long, requires = "realism")]
    pub(super) failures: Option<PathBuf>,
    /// With --realism: write every region the presence check judged on every frame to this
    /// CSV file: its measures, the verdict, and on a tape frame whether it lies on the line
    /// (what a `[vision.presence]` threshold would take, and cost, counted without a rerun).
    #[arg(long, requires = "realism")]
    pub(super) regions: Option<PathBuf>,
    /// With --realism: every frame from a camera of its own (mount height 0.08-0.4 m, pitch
    /// 20-60 degrees, field of view 50-100 degrees), read with the config's calibration, as
    /// on a robot whose camera nobody calibrated.
    #[arg(long, requires = "realism")]
    pub(super) other_cameras: bool,
    /// Instead: score the pipeline on the PNG/JPEG frames of this folder (e.g. a real
    /// robot's), padded to the pipeline's aspect, with a contact sheet of debug views.
    #[arg(long, conflicts_with_all = ["path", "all", "randomize"])]
    pub(super) images: Option<PathBuf>,
    /// Labels for --images (default DIR/labels.json): {"frames": {name: {"line": bool,
    /// "x4": [lo, hi] | null}}}.
    #[arg(long, requires = "images")]
    pub(super) labels: Option<PathBuf>,
    /// A development / check split for --images (TOML: `check = ["name.png", ...]`, the
    /// rest is development): the score is reported for each part.
    #[arg(long, requires = "images")]
    pub(super) split: Option<PathBuf>,
    /// Run folder for --images (default runs/vision-images-<time>).
    #[arg(long, requires = "images")]
    pub(super) out: Option<PathBuf>,
    #[arg(long)]
    pub(super) json: bool,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid train` arguments.
#[derive(Args, Debug)]
pub(super) struct TrainCli {
    /// Paths: a name, a TOML file, a folder, a group (e.g. suite/train) or a
    /// comma-separated list; with several, each episode draws one.
    #[arg(long)]
    pub(super) path: String,
    /// Allow training on held-out suite paths (suite/heldout is never trained on otherwise).
    #[arg(long)]
    pub(super) allow_heldout: bool,
    /// Model name: saved as models/<name>/ (default model-<path>).
    #[arg(long)]
    pub(super) name: Option<String>,
    /// Training episodes (overrides train.episodes; extends a resumed run).
    #[arg(long)]
    pub(super) episodes: Option<usize>,
    /// Master seed (overrides the config seed).
    #[arg(long)]
    pub(super) seed: Option<u64>,
    /// Continue the run in this run folder from its checkpoint.
    #[arg(long, value_name = "RUN")]
    pub(super) resume: Option<PathBuf>,
    /// Run folder (default runs/train-<path>-<time>).
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// Folder that holds models (default models).
    #[arg(long, default_value = "models")]
    pub(super) models_dir: PathBuf,
    /// Where the SAC updates run (overrides sac.device): cpu, or wgpu / cuda in a build
    /// with that cargo feature.
    #[arg(long, value_parser = ["cpu", "wgpu", "cuda"])]
    pub(super) device: Option<String>,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid eval` arguments.
#[derive(Args, Debug)]
pub(super) struct EvalCli {
    /// Baseline controller: fixed-gain pid or fuzzy pid (ignored with --model).
    #[arg(long, value_parser = ["pid", "fuzzy"], default_value = "fuzzy")]
    pub(super) controller: String,
    /// A trained SAC-PID model: a name under models/ or a model folder.
    #[arg(long)]
    pub(super) model: Option<String>,
    /// Paths: a name, a TOML file, a folder, a group (paper, suite, suite/train,
    /// suite/heldout) or a comma-separated list of these; the paper's paths when omitted.
    #[arg(long, conflicts_with = "all")]
    pub(super) path: Option<String>,
    /// The paper's shipped paths (the default).
    #[arg(long)]
    pub(super) all: bool,
    #[arg(long, default_value_t = 20)]
    pub(super) episodes: usize,
    #[arg(long)]
    pub(super) seed: Option<u64>,
    /// Start every episode exactly at the start pose (no seeded jitter).
    #[arg(long)]
    pub(super) no_jitter: bool,
    /// Camera appearance randomisation.
    #[arg(long)]
    pub(super) randomize: bool,
    /// Print one JSON object to stdout (the table goes to stderr).
    #[arg(long)]
    pub(super) json: bool,
    /// Run folder (default runs/eval-<controller>-<time>).
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// With --model: allow overrides that change what the policy's inputs or outputs
    /// mean (sac.*, vision.ec_scale, camera.width/height).
    #[arg(long)]
    pub(super) force: bool,
    /// The paper's Table 1 with the shipped models model1..model4, the tuned fixed PID and
    /// the fuzzy PID.
    #[arg(long, conflicts_with_all = ["model", "path", "all"])]
    pub(super) table1: bool,
    /// Record every episode to this MCAP file (camera frames, top view, pose, state,
    /// gains, PID terms, command, reward; opens in Foxglove; `sacpid replay` reads it).
    #[arg(long, value_name = "FILE.mcap")]
    #[arg(conflicts_with = "table1")]
    pub(super) record: Option<PathBuf>,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid compare` arguments.
#[derive(Args, Debug)]
pub(super) struct CompareCli {
    /// Include the fuzzy PID.
    #[arg(long)]
    pub(super) fuzzy: bool,
    /// Include the tuned fixed PID (the default).
    #[arg(long, overrides_with = "no_pid")]
    pub(super) pid: bool,
    /// Leave the tuned fixed PID out.
    #[arg(long)]
    pub(super) no_pid: bool,
    /// Config of the fixed-PID row (default: the shipped tuned config for the model's
    /// training paths, configs/tuned/).
    #[arg(long)]
    pub(super) pid_config: Option<PathBuf>,
    /// The SAC-PID model.
    #[arg(long, default_value = "model4")]
    pub(super) model: String,
    /// Paths: a name, file, folder, group or comma-separated list.
    #[arg(long, default_value = "path4")]
    pub(super) path: String,
    #[arg(long, default_value_t = 20)]
    pub(super) episodes: usize,
    #[arg(long)]
    pub(super) seed: Option<u64>,
    /// Print one JSON object to stdout (the table goes to stderr).
    #[arg(long)]
    pub(super) json: bool,
    /// Run folder (default runs/compare-<time>).
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// Allow overrides that change what the model's policy inputs or outputs mean.
    #[arg(long)]
    pub(super) force: bool,
    /// Record each row's episodes to <stem>-<row>.mcap (e.g. rec-sac-pid.mcap for
    /// --record rec.mcap).
    #[arg(long, value_name = "FILE.mcap")]
    pub(super) record: Option<PathBuf>,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid replay` arguments.
#[derive(Args, Debug)]
pub(super) struct ReplayCli {
    /// The MCAP file.
    pub(super) file: PathBuf,
    /// Controller: a trained model (name under models/ or folder)...
    #[arg(long, conflicts_with = "controller")]
    pub(super) model: Option<String>,
    /// ...or a baseline; default: the controller the recording names.
    #[arg(long, value_parser = ["pid", "fuzzy"])]
    pub(super) controller: Option<String>,
    /// Write the replayed steps (state, gains, PID terms, command) to this MCAP.
    #[arg(short, long)]
    pub(super) output: Option<PathBuf>,
    /// Largest absolute difference per field that passes.
    #[arg(long, default_value_t = 1e-4)]
    pub(super) tolerance: f64,
    /// Replay the complete episodes of a truncated file (a run killed mid-recording).
    #[arg(long)]
    pub(super) allow_truncated: bool,
    /// Print one JSON object to stdout (the table goes to stderr).
    #[arg(long)]
    pub(super) json: bool,
    /// The topic of the frames (default: /camera/image, or the one image topic of the file:
    /// foxglove.CompressedImage, sensor_msgs/msg/CompressedImage or Image).
    #[arg(long)]
    pub(super) image_topic: Option<String>,
    /// The topic of the measured velocity (default: /robot/velocity, or the one velocity
    /// topic: nav_msgs/msg/Odometry or geometry_msgs/msg/TwistStamped).
    #[arg(long)]
    pub(super) velocity_topic: Option<String>,
    /// Write each frame's vision debug picture into this folder, as the pipeline saw it in
    /// sequence (with the heading rule's and line memory's state from the frames before)
    #[arg(long, value_name = "DIR")]
    pub(super) debug_frames: Option<PathBuf>,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid tune` arguments.
#[derive(Args, Debug)]
pub(super) struct TuneCli {
    /// Paths to tune on: a name, file, folder, group or comma-separated list.
    #[arg(long)]
    pub(super) path: String,
    /// Candidates to evaluate (a third explore the box sac.gain_ranges, the rest refine
    /// the best so far).
    #[arg(long, default_value_t = 160)]
    pub(super) budget: usize,
    /// Jittered episodes per path per candidate.
    #[arg(long, default_value_t = 10)]
    pub(super) episodes: usize,
    #[arg(long)]
    pub(super) seed: Option<u64>,
    /// Print one JSON object to stdout (the table goes to stderr).
    #[arg(long)]
    pub(super) json: bool,
    /// Run folder (default runs/tune-<time>).
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// Also write the tuned config to this file.
    #[arg(short, long)]
    pub(super) output: Option<PathBuf>,
    /// Allow tuning on held-out suite paths (suite/heldout is never tuned on otherwise).
    #[arg(long)]
    pub(super) allow_heldout: bool,
    /// Worker threads (default: one per core; the result does not depend on it).
    #[arg(long, default_value_t = 0)]
    pub(super) jobs: usize,
    /// The robots every candidate drives: the configured one, or one per episode drawn from
    /// train.randomize (delay, lags, ICR, mecanum, b_x; needs train.randomize.enabled).
    #[arg(long, value_parser = ["nominal", "randomized"], default_value = "nominal")]
    pub(super) robots: String,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid bench` arguments.
#[derive(Args, Debug)]
pub(super) struct BenchCli {
    #[arg(value_parser = ["loop", "train", "all", "compare-torch"], default_value = "all")]
    pub(super) what: String,
    /// `train`: one JSON object with every row instead of the table.
    #[arg(long)]
    pub(super) json: bool,
    /// Measure N interleaved rounds and report the median of their medians.
    #[arg(long, default_value_t = 1)]
    pub(super) repeat: usize,
    /// compare-torch: the Python interpreter that has torch and numpy.
    #[arg(long, default_value = "python3")]
    pub(super) python: String,
    /// compare-torch: the reference script.
    #[arg(long, default_value = "benches/sac_v1_torch.py")]
    pub(super) script: PathBuf,
    /// compare-torch: updates timed per round and side.
    #[arg(long, default_value_t = 100)]
    pub(super) iters: usize,
    /// compare-torch: PyTorch threads (default: one per core, as sacpid's pool).
    #[arg(long)]
    pub(super) threads: Option<usize>,
    /// `train`: where the SAC updates run (overrides sac.device): cpu, wgpu, cuda.
    #[arg(long, value_parser = ["cpu", "wgpu", "cuda"])]
    pub(super) device: Option<String>,
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}

/// `sacpid config` arguments.
#[derive(Args, Debug)]
pub(super) struct ConfigCli {
    #[command(flatten)]
    pub(super) cfg: ConfigArgs,
}
