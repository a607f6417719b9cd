//! The config sections: one plain serde struct per TOML table, with the paper's values as
//! hand-written `Default`s (unit and paper section on every field).

use serde::{Deserialize, Serialize};

/// Simulator timing and episode bookkeeping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Control period, s (one camera frame and one controller step per period; 10 Hz as in the
    /// paper's Gazebo setup).
    pub control_period: f64,
    /// Physics sub-steps per control period.
    pub substeps: u32,
    /// Episode time limit, s (a cut here is a time-limit, not a failure of the line).
    pub timeout: f64,
    /// Ground-truth "off the line" distance: |lateral offset| of the robot centre from the main
    /// loop beyond which the camera can no longer see the tape, m.
    pub off_line_distance: f64,
    /// Seeded jitter of the start pose (off by default).
    pub start_jitter: StartJitter,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            control_period: 0.1,
            substeps: 2,
            timeout: 240.0,
            off_line_distance: 0.25,
            start_jitter: StartJitter::default(),
        }
    }
}

/// Random perturbation of the start pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StartJitter {
    pub enabled: bool,
    /// Max lateral offset, m (uniform in [-x, x]).
    pub lateral: f64,
    /// Max heading error, degrees (uniform in [-x, x]).
    pub heading_deg: f64,
}

impl Default for StartJitter {
    fn default() -> Self {
        Self {
            enabled: false,
            lateral: 0.03,
            heading_deg: 5.0,
        }
    }
}

/// Which kinematic model drives the rapier body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotModel {
    /// Pioneer 3-AT: skid steer, wheel-speed limits with an effective (slipping) track.
    Pioneer3at,
    /// Mecanum base: holonomic body, commanded with v_x and w only.
    Mecanum,
}

/// Robot body, limits and actuator dynamics (Pioneer 3-AT data sheet values by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    pub model: RobotModel,
    /// Footprint length (x, forward), m (P3-AT: 0.508).
    pub length: f64,
    /// Footprint width (y), m (P3-AT: 0.497).
    pub width: f64,
    /// Wheel track (left-right wheel distance), m (P3-AT: 0.381).
    pub track: f64,
    /// Skid-steer ICR factor: effective track = track * factor (1 = no slip; 1.5 typical on floor).
    pub icr_factor: f64,
    /// Max wheel rim speed, m/s (P3-AT: 0.7).
    pub max_wheel_speed: f64,
    /// Max linear speed, m/s.
    pub max_linear_speed: f64,
    /// Max angular speed, rad/s (P3-AT: 140 deg/s).
    pub max_angular_speed: f64,
    /// Max linear acceleration, m/s^2 (P3-AT firmware default 0.3).
    pub max_linear_accel: f64,
    /// Max angular acceleration, rad/s^2 (P3-AT firmware default 100 deg/s^2).
    pub max_angular_accel: f64,
    /// First-order actuator lag time constant for v, s.
    pub lag_linear: f64,
    /// First-order actuator lag time constant for w, s.
    pub lag_angular: f64,
    /// Command delay, control periods (communication lag of the paper's section 3.2).
    pub command_delay: u32,
    /// Mecanum only: half wheelbase + half track (lx + ly), m.
    pub mecanum_lxly: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            model: RobotModel::Pioneer3at,
            length: 0.508,
            width: 0.497,
            track: 0.381,
            icr_factor: 1.5,
            max_wheel_speed: 0.7,
            max_linear_speed: 0.7,
            max_angular_speed: 2.44,
            max_linear_accel: 0.3,
            max_angular_accel: 1.75,
            lag_linear: 0.1,
            lag_angular: 0.08,
            command_delay: 1,
            mecanum_lxly: 0.4,
        }
    }
}

/// Front camera: pinhole, tilted down, rigidly mounted on the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Image width, px (paper section 3.1: 128).
    pub width: u32,
    /// Image height, px (paper section 3.1: 72).
    pub height: u32,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f64,
    /// Mount height above the floor, m.
    pub mount_height: f64,
    /// Mount position ahead of the robot centre, m.
    pub mount_forward: f64,
    /// Mount position to the left of the robot centre, m.
    pub mount_left: f64,
    /// Downward pitch of the optical axis, degrees.
    pub pitch_deg: f64,
    /// Supersampling factor per axis (n x n samples per pixel).
    pub supersample: u32,
    /// Floor reflectance, 0..1 (white floor).
    pub floor_albedo: f64,
    /// Tape reflectance, 0..1 (black tape).
    pub tape_albedo: f64,
    /// Appearance randomisation (all off by default).
    pub randomize: Randomize,
    /// A real camera's calibrated intrinsics (`[camera.intrinsics]`); without them the
    /// pinhole is ideal: fx = fy from `hfov_deg`, principal point at the image centre.
    pub intrinsics: Option<Intrinsics>,
}

/// Pinhole intrinsics from a calibration (OpenCV's camera matrix K), in pixels of the
/// calibration images; frames of that size are padded to width:height and scaled to the
/// pipeline's size as `vision --image` does, and these are mapped the same way.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// Focal lengths, px.
    pub fx: f64,
    pub fy: f64,
    /// Principal point, px.
    pub cx: f64,
    pub cy: f64,
    /// Size of the calibration images, px.
    pub width: u32,
    pub height: u32,
}

impl Intrinsics {
    /// (fx, fy, cx, cy) in the pipeline's `w` x `h` frame: frames narrower than w:h are padded
    /// left and right equally, wider ones at the top (see `camera::frame::pad_to_aspect`),
    /// then scaled.
    pub fn in_frame(&self, w: u32, h: u32) -> (f64, f64, f64, f64) {
        let (w0, h0) = (self.width as f64, self.height as f64);
        let aspect = w as f64 / h as f64;
        let (pw, ph) = if w0 / h0 < aspect - 1e-9 {
            ((h0 * aspect).round(), h0)
        } else if w0 / h0 > aspect + 1e-9 {
            (w0, (w0 / aspect).round())
        } else {
            (w0, h0)
        };
        let (ox, oy) = (((pw - w0) / 2.0).floor(), ph - h0);
        let (sx, sy) = (w as f64 / pw, h as f64 / ph);
        (
            self.fx * sx,
            self.fy * sy,
            (self.cx + ox) * sx,
            (self.cy + oy) * sy,
        )
    }
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            width: 128,
            height: 72,
            hfov_deg: 70.0,
            mount_height: 0.30,
            mount_forward: 0.22,
            mount_left: 0.0,
            pitch_deg: 35.0,
            supersample: 2,
            floor_albedo: 0.85,
            tape_albedo: 0.08,
            randomize: Randomize::default(),
            intrinsics: None,
        }
    }
}

/// Seeded appearance randomisation of the rendered frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Randomize {
    pub enabled: bool,
    /// Global brightness factor range: uniform in [1 - x, 1 + x].
    pub brightness: f64,
    /// Linear lighting gradient across the image: up to +-x of the brightness.
    pub gradient: f64,
    /// Gaussian sensor noise, std in 0..255 grey levels.
    pub noise_std: f64,
    /// Probability of a 3x3 box blur on a frame.
    pub blur_prob: f64,
    /// Floor texture (speckle) amplitude, reflectance units.
    pub floor_texture: f64,
    /// Probability per frame of passing it through one condition of the realism generator
    /// (`camera::realism`: vignetting, blur, a low-resolution or 4:3 camera, dark or
    /// textured floor, glare, JPEG, shadow, noise, or several at once), drawn uniformly;
    /// the result is padded and scaled back to the render's size. 0: off.
    pub realism: f64,
}

impl Default for Randomize {
    fn default() -> Self {
        Self {
            enabled: false,
            brightness: 0.3,
            gradient: 0.25,
            noise_std: 6.0,
            blur_prob: 0.3,
            floor_texture: 0.08,
            realism: 0.0,
        }
    }
}

/// Gains of one incremental PID.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

impl Default for PidGains {
    fn default() -> Self {
        Self {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
        }
    }
}

/// Lower controller (paper section 3.2) and baselines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlConfig {
    /// Weight of the auxiliary (curvature) PID, eta (paper Appendix A: 0.5).
    pub eta: f64,
    /// Speed slope a_x, m/s per unit |x4| (paper section 4.1: 0.25).
    pub a_x: f64,
    /// Speed offset b_x, m/s (paper section 4.1: 0.35).
    pub b_x: f64,
    /// Output limit |w|, rad/s (also the anti-windup clamp of the incremental sum).
    pub w_max: f64,
    /// Frames the line may be lost (vision) before the episode counts as off the line.
    pub lost_frames: u32,
    /// Fixed-gain baseline: main PID on x4.
    pub fixed_main: PidGains,
    /// Fixed-gain baseline: auxiliary PID on e_c.
    pub fixed_aux: PidGains,
    /// Fuzzy PID output ranges [kmp, kmi, kmd, kcp, kci, kcd]; the crisp output maps linearly
    /// onto them (paper Appendix B; see the note on Table B in the default).
    pub fuzzy_ranges: [GainRange; 6],
}

impl Default for ControlConfig {
    fn default() -> Self {
        Self {
            eta: 0.5,
            a_x: 0.25,
            b_x: 0.35,
            w_max: 2.0,
            lost_frames: 3,
            // Tuned on the shipped paths (a grid over kp, ki, kd; 20 jittered episodes each).
            fixed_main: PidGains {
                kp: 2.5,
                ki: 0.3,
                kd: 0.7,
            },
            fixed_aux: PidGains {
                kp: 0.05,
                ki: 0.02,
                kd: 0.0,
            },
            // Table B's ranges are in the paper's Gazebo gain scale: k_mp in [-20, 20] diverges
            // here (any k_mp > ~5 oscillates off the line, see README). These ranges keep the
            // table's shape but centre each on the fixed-gain baseline (ZO -> fixed gains) with
            // +-100 %: the classic "base gain + fuzzy increment" form. configs/fuzzy-tableb.toml
            // restores Table B verbatim.
            fuzzy_ranges: [
                [0.0, 5.0],
                [0.0, 0.6],
                [0.0, 1.4],
                [0.0, 0.1],
                [0.0, 0.04],
                [0.0, 0.02],
            ],
        }
    }
}

/// Reward r(t) of paper section 3.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// Weights of |x4| at t, t-1, t-2 (paper section 4.1: 0.7, 0.2, 0.1).
    pub beta: [f64; 3],
    /// Weight of the stability term (paper: 0.5).
    pub zeta_r: f64,
    /// Weight of the episode distance s(w), per m (paper: 0.3).
    pub zeta_s: f64,
    /// Weight of the episode average velocity v(w), per m/s (paper: 0.2).
    pub zeta_v: f64,
    /// Goal bonus / off-line penalty g (paper: 20).
    pub g: f64,
    /// Not in the paper (off by default): scale the per-step stability term by the distance
    /// driven in that step over the nominal b_x * period. With the paper's reward every extra
    /// step earns up to zeta_r, so at gamma = 0.99 (a 48-point stream against g = 20) driving
    /// slower, i.e. tracking worse, pays; this makes the stream a reward per metre instead.
    pub per_metre: bool,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            beta: [0.7, 0.2, 0.1],
            zeta_r: 0.5,
            zeta_s: 0.3,
            zeta_v: 0.2,
            g: 20.0,
            per_metre: false,
        }
    }
}

/// Range [min, max] of one gain.
pub type GainRange = [f64; 2];
