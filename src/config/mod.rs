//! Run configuration: plain serde structs whose `Default`s hold the paper's values.
//!
//! Every field carries its unit and, where the value comes from the paper, the section.
//! `configs/default.toml` is these defaults written out; a user file only needs the keys it
//! changes (`#[serde(default)]`), and an unknown key is an error (`deny_unknown_fields`).
//! This module does not know about clap: `--set key=value` overrides arrive as strings.

mod layers;
mod learning;
mod run;
mod sections;
pub mod tuned;
mod vision;

pub use layers::{Change, Layer, Overrides, changes_policy_meaning, diff};
use layers::{apply_override, merge};
pub use learning::*;
pub use run::{Config, ConfigError};
pub use sections::*;
use std::path::Path;
pub use vision::*;

impl Config {
    /// Parse a TOML document; `origin` names it in errors (a file path or "--set").
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        Self::from_table(table, origin)
    }

    fn from_table(table: toml::Table, origin: &str) -> Result<Self, ConfigError> {
        let cfg: Config = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse {
                origin: origin.to_string(),
                message: e.to_string(),
            })?;
        cfg.validate().map_err(|message| ConfigError::Invalid {
            origin: origin.to_string(),
            message,
        })?;
        Ok(cfg)
    }

    /// Load `file` (or the built-in defaults) and apply `--set key=value` overrides in order.
    ///
    /// Values merge key by key onto the built-in defaults, so a file or `--set` that gives one
    /// key of a table (`control.fixed_main.kp`) keeps the table's other default values.
    pub fn load(file: Option<&Path>, overrides: &[String]) -> Result<Self, ConfigError> {
        Overrides {
            file: file.map(Path::to_path_buf),
            set: overrides.to_vec(),
        }
        .apply(&Config::default(), "built-in defaults")
    }

    /// `base`, then the TOML `layers` in order, then the `--set` items, merged key by key.
    /// `origin` names the base in errors.
    pub fn resolve(
        base: &Config,
        origin: &str,
        layers: &[Layer],
        set: &[String],
    ) -> Result<Self, ConfigError> {
        let mut table: toml::Table = toml::from_str(&base.to_toml()).expect("configs serialise");
        let mut origin = origin.to_string();
        for layer in layers {
            merge(&mut table, layer.table.clone());
            origin = format!("{origin} with {}", layer.origin);
        }
        for item in set {
            apply_override(&mut table, item)?;
        }
        if !set.is_empty() {
            origin = format!("{origin} with --set {}", set.join(" "));
        }
        Self::from_table(table, &origin)
    }

    /// The resolved config as TOML (saved next to every run, model and recording).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("config serialises")
    }

    /// Sanity checks that serde cannot express.
    pub fn validate(&self) -> Result<(), String> {
        let mut errs = Vec::new();
        self.check_positive(&mut errs);
        self.check_ranges(&mut errs);
        self.check_learning(&mut errs);
        if errs.is_empty() {
            Ok(())
        } else {
            Err(errs.join("; "))
        }
    }

    /// Every value that must be a finite number > 0.
    fn check_positive(&self, errs: &mut Vec<String>) {
        let mut pos = |name: &str, v: f64| {
            if !(v.is_finite() && v > 0.0) {
                errs.push(format!("{name} must be > 0 (got {v})"));
            }
        };
        pos("sim.control_period", self.sim.control_period);
        pos("sim.timeout", self.sim.timeout);
        pos("sim.off_line_distance", self.sim.off_line_distance);
        pos("robot.track", self.robot.track);
        pos("robot.max_wheel_speed", self.robot.max_wheel_speed);
        pos("robot.max_linear_accel", self.robot.max_linear_accel);
        pos("robot.max_angular_accel", self.robot.max_angular_accel);
        pos("camera.hfov_deg", self.camera.hfov_deg);
        pos("camera.mount_height", self.camera.mount_height);
        pos("camera.pitch_deg", self.camera.pitch_deg);
        if let Some(k) = &self.camera.intrinsics {
            pos("camera.intrinsics.fx", k.fx);
            pos("camera.intrinsics.fy", k.fy);
            pos("camera.intrinsics.width", k.width as f64);
            pos("camera.intrinsics.height", k.height as f64);
            pos("camera.intrinsics.cx (+1)", k.cx.abs() + 1.0);
            pos("camera.intrinsics.cy (+1)", k.cy.abs() + 1.0);
        }
        pos("vision.ec_scale", self.vision.ec_scale);
        pos("sac.lr", self.sac.lr);
    }

    /// Counts, sizes and ordered pairs of the simulator, camera and vision.
    fn check_ranges(&self, errs: &mut Vec<String>) {
        if self.train.keep_best && (self.train.eval_every == 0 || self.train.eval_episodes == 0) {
            errs.push(
                "train.keep_best selects among the periodic evaluations: it needs train.eval_every > 0 and train.eval_episodes > 0"
                    .to_string(),
            );
        }
        if self.train.eval_robot == EvalRobot::Randomized && !self.train.randomize.enabled {
            errs.push(
                "train.eval_robot = \"randomized\" draws the evaluation robots from train.randomize: it needs train.randomize.enabled = true"
                    .to_string(),
            );
        }
        if !self.train.eval_rungs.is_empty() && self.train.eval_robot != EvalRobot::Nominal {
            errs.push(
                "train.eval_rungs are changes to the configured robot: they need train.eval_robot = \"nominal\"".to_string(),
            );
        }
        for (i, r) in self.train.eval_rungs.iter().enumerate() {
            if r.b_x.is_some_and(|b| !(b > 0.0 && b.is_finite())) {
                errs.push(format!("train.eval_rungs[{i}].b_x must be a speed > 0 m/s"));
            }
        }
        if self.sim.substeps == 0 {
            errs.push("sim.substeps must be >= 1".into());
        }
        if self.camera.width < 16 || self.camera.height < 16 {
            errs.push("camera.width and camera.height must be >= 16 px".into());
        }
        if self.camera.supersample == 0 || self.camera.supersample > 8 {
            errs.push("camera.supersample must be in 1..=8".into());
        }
        if self.vision.tau1 > self.vision.tau2 {
            errs.push(format!(
                "vision.tau1 ({}) must not exceed vision.tau2 ({})",
                self.vision.tau1, self.vision.tau2
            ));
        }
        if self.vision.topview_near >= self.vision.topview_far {
            errs.push("vision.topview_near must be < vision.topview_far".into());
        }
        let tw = self.vision.track_weight;
        if !(tw.is_finite() && tw >= 0.0) {
            errs.push(format!(
                "vision.track_weight must be >= 0 deg/cm (got {tw})"
            ));
        }
        if self.vision.track_frames == 0 {
            errs.push("vision.track_frames must be >= 1 (the frames the line memory keeps)".into());
        }
    }

    /// The SAC network, buffer, gain box and training randomisation.
    fn check_learning(&self, errs: &mut Vec<String>) {
        if self.sac.batch_size == 0 || self.sac.hidden_units == 0 || self.sac.hidden_layers == 0 {
            errs.push("sac.batch_size, sac.hidden_units, sac.hidden_layers must be >= 1".into());
        }
        if self.sac.buffer_size < self.sac.batch_size {
            errs.push("sac.buffer_size must be >= sac.batch_size".into());
        }
        for (i, r) in self.sac.gain_ranges.iter().enumerate() {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                errs.push(format!(
                    "sac.gain_ranges[{i}] must be [min, max] with min < max"
                ));
            } else if self.sac.action_map == ActionMap::Anchored
                && !(r[0] <= self.sac.gain_anchor[i] && self.sac.gain_anchor[i] <= r[1])
            {
                errs.push(format!(
                    "sac.gain_anchor[{i}] = {} must lie inside sac.gain_ranges[{i}] = {r:?}",
                    self.sac.gain_anchor[i]
                ));
            }
        }
        if !(0.0..1.0).contains(&self.sac.noise_correlation) {
            errs.push("sac.noise_correlation must be in [0, 1)".into());
        }
        let rz = &self.train.randomize;
        let ordered = |r: [f64; 2], min: f64| r[0] >= min && r[0] <= r[1];
        if !ordered(rz.lag_scale, f64::MIN_POSITIVE)
            || !ordered(rz.icr_factor, 1.0)
            || !(0.0..=1.0).contains(&rz.mecanum_prob)
            || rz.b_x.is_some_and(|b| !ordered(b, f64::MIN_POSITIVE))
        {
            errs.push(
                "train.randomize: lag_scale needs 0 < min <= max, icr_factor 1 <= min <= max, \
                 mecanum_prob in [0, 1], b_x 0 < min <= max (m/s)"
                    .into(),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_default_toml_equals_builtin_defaults() {
        let text = include_str!("../../configs/default.toml");
        let cfg = Config::from_toml_str(text, "configs/default.toml").unwrap();
        assert_eq!(cfg, Config::default());
    }

    #[test]
    fn fast_toml_parses_and_shrinks_networks() {
        let text = include_str!("../../configs/fast.toml");
        let cfg = Config::from_toml_str(text, "configs/fast.toml").unwrap();
        assert!(cfg.sac.hidden_units < Config::default().sac.hidden_units);
    }

    #[test]
    fn unknown_key_is_rejected_with_its_name() {
        let err = Config::from_toml_str("[sim]\ncontrol_perid = 0.1\n", "x.toml").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("control_perid"), "{msg}");
        assert!(msg.contains("x.toml"), "{msg}");
    }

    #[test]
    fn set_override_changes_nested_value() {
        let cfg = Config::load(None, &["sim.control_period=0.05".into(), "seed=7".into()]).unwrap();
        assert_eq!(cfg.sim.control_period, 0.05);
        assert_eq!(cfg.seed, 7);
        let err = Config::load(None, &["sim.nope=1".into()]).unwrap_err();
        assert!(err.to_string().contains("nope"));
    }

    #[test]
    fn one_key_of_a_nested_table_keeps_the_other_defaults() {
        let cfg = Config::load(None, &["control.fixed_main.kp=5".into()]).unwrap();
        assert_eq!(cfg.control.fixed_main.kp, 5.0);
        assert_eq!(
            cfg.control.fixed_main.ki,
            Config::default().control.fixed_main.ki
        );
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("c.toml");
        std::fs::write(&f, "[control.fixed_main]\nkd = 0.5\n").unwrap();
        let cfg = Config::load(Some(&f), &[]).unwrap();
        assert_eq!(cfg.control.fixed_main.kd, 0.5);
        assert_eq!(
            cfg.control.fixed_main.kp,
            Config::default().control.fixed_main.kp
        );
    }

    #[test]
    fn unknown_key_in_a_file_names_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("c.toml");
        std::fs::write(&f, "seed = 2\n[camera]\npitch = 30\n").unwrap();
        let msg = Config::load(Some(&f), &[]).unwrap_err().to_string();
        assert!(msg.contains("line 3") && msg.contains("pitch"), "{msg}");
    }

    #[test]
    fn a_line_memory_of_no_frames_or_a_negative_weight_is_invalid() {
        for (text, key) in [
            ("[vision]\ntrack_frames = 0\n", "track_frames"),
            ("[vision]\ntrack_weight = -1.0\n", "track_weight"),
        ] {
            let err = Config::from_toml_str(text, "m.toml")
                .unwrap_err()
                .to_string();
            assert!(err.contains(key) && err.contains("m.toml"), "{err}");
        }
        let ok = "[vision]\ntrack_weight = 5.0\ntrack_frames = 1\n";
        assert_eq!(
            Config::from_toml_str(ok, "m.toml")
                .unwrap()
                .vision
                .track_frames,
            1
        );
    }

    #[test]
    fn randomized_evaluation_robots_need_the_randomisation_they_draw_from() {
        let text = "[train]\neval_robot = \"randomized\"\n";
        let err = Config::from_toml_str(text, "r.toml")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("eval_robot") && err.contains("r.toml"),
            "{err}"
        );
        let ok = format!("{text}[train.randomize]\nenabled = true\n");
        let cfg = Config::from_toml_str(&ok, "r.toml").unwrap();
        assert_eq!(cfg.train.eval_robot, EvalRobot::Randomized);
    }

    #[test]
    fn tau1_above_tau2_is_invalid() {
        let err = Config::from_toml_str("[vision]\ntau1 = 90\ntau2 = 80\n", "t").unwrap_err();
        assert!(err.to_string().contains("tau1"));
    }

    #[test]
    fn overrides_apply_onto_a_non_default_base_key_by_key() {
        let mut base = Config::default();
        base.sim.control_period = 0.05;
        base.robot.command_delay = 3;
        let o = Overrides {
            file: None,
            set: vec!["control.b_x=0.5".into()],
        };
        let cfg = o.apply(&base, "model").unwrap();
        assert_eq!(cfg.sim.control_period, 0.05, "the base survives");
        assert_eq!(cfg.control.b_x, 0.5, "the override lands");
        let changes = diff(&base, &cfg);
        assert_eq!(changes.len(), 1, "{changes:?}");
        assert_eq!(changes[0].to_string(), "control.b_x: 0.35 -> 0.5");
    }

    #[test]
    fn diff_of_equal_configs_is_empty() {
        assert!(diff(&Config::default(), &Config::default()).is_empty());
    }

    #[test]
    fn camera_layer_accepts_a_bare_table_or_a_camera_section() {
        let dir = tempfile::tempdir().unwrap();
        let bare = dir.path().join("bare.toml");
        std::fs::write(&bare, "pitch_deg = 30.0\n").unwrap();
        let sect = dir.path().join("sect.toml");
        std::fs::write(&sect, "[camera]\nhfov_deg = 60.0\n").unwrap();
        let layers = [
            Layer::camera_file(&bare).unwrap(),
            Layer::camera_file(&sect).unwrap(),
        ];
        let cfg = Config::resolve(
            &Config::default(),
            "defaults",
            &layers,
            &["camera.mount_height=0.2".into()],
        )
        .unwrap();
        assert_eq!(cfg.camera.pitch_deg, 30.0);
        assert_eq!(cfg.camera.hfov_deg, 60.0);
        assert_eq!(
            cfg.camera.mount_height, 0.2,
            "--set comes after the calibration"
        );
        let bad = dir.path().join("bad.toml");
        std::fs::write(&bad, "pitch = 30.0\n").unwrap();
        let msg = Layer::camera_file(&bad).unwrap_err().to_string();
        assert!(msg.contains("bad.toml") && msg.contains("pitch"), "{msg}");
    }

    #[test]
    fn policy_meaning_keys_are_the_sac_section_ec_scale_and_image_size() {
        assert!(changes_policy_meaning("sac.gain_ranges"));
        assert!(changes_policy_meaning("vision.ec_scale"));
        assert!(changes_policy_meaning("camera.width"));
        assert!(!changes_policy_meaning("control.b_x"));
        assert!(!changes_policy_meaning("robot.command_delay"));
    }

    #[test]
    fn resolved_config_round_trips_through_toml() {
        let cfg = Config::default();
        let back = Config::from_toml_str(&cfg.to_toml(), "roundtrip").unwrap();
        assert_eq!(cfg, back);
    }

    #[test]
    fn eval_rungs_need_the_nominal_robot_and_positive_speeds() {
        let text = "[train]\neval_rungs = [{}, { command_delay = 3 }, { b_x = 0.65 }]\n";
        let cfg = Config::from_toml_str(text, "r.toml").unwrap();
        assert_eq!(cfg.train.eval_rungs.len(), 3);
        assert_eq!(cfg.train.eval_rungs[1].command_delay, Some(3));
        let bad = "[train]\neval_rungs = [{ b_x = -0.2 }]\n";
        let err = format!("{:#}", Config::from_toml_str(bad, "r.toml").unwrap_err());
        assert!(
            err.contains("eval_rungs[0].b_x") && err.contains("r.toml"),
            "{err}"
        );
        let typo = "[train]\neval_rungs = [{ delay = 3 }]\n";
        let err = format!("{:#}", Config::from_toml_str(typo, "r.toml").unwrap_err());
        assert!(err.contains("delay") && err.contains("r.toml"), "{err}");
        let both = "[train]\neval_robot = \"randomized\"\neval_rungs = [{}]\n\n[train.randomize]\nenabled = true\n";
        let err = format!("{:#}", Config::from_toml_str(both, "r.toml").unwrap_err());
        assert!(err.contains("train.eval_rungs"), "{err}");
    }
}
