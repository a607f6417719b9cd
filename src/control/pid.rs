//! Incremental PID (paper Eq. 1) and the dual lower controller of section 3.2.
//!
//! du(t) = kp [e(t) - e(t-1)] + ki e(t) + kd [e(t) - 2 e(t-1) + e(t-2)].
//! Main PID on e_m = -x4, auxiliary PID on e_aux = -e_c (signs chosen so positive gains turn
//! the robot towards the line: x4 > 0 is a line right of the image centre, which needs a
//! negative, clockwise w). w_t = w_{t-1} + dw_m + eta dw_c, clamped to [-w_max, w_max]; the
//! clamp is applied to the stored w_{t-1} too, so the incremental sum cannot wind up beyond
//! the limit. Linear speed v_x = -a_x |x4| + b_x (paper Eq. 11).

use crate::config::ControlConfig;

/// Contributions of one incremental PID step (rad/s), P, I and D.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PidTerms {
    pub p: f64,
    pub i: f64,
    pub d: f64,
}

impl PidTerms {
    pub fn sum(&self) -> f64 {
        self.p + self.i + self.d
    }
}

/// One incremental PID's error history.
#[derive(Debug, Clone, Copy, Default)]
pub struct IncrementalPid {
    e1: f64,
    e2: f64,
    started: bool,
}

impl IncrementalPid {
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Increment du for error `e` with gains (kp, ki, kd). On the first step the history is
    /// initialised to `e`, so a start away from zero does not kick the P and D terms.
    #[inline]
    pub fn step(&mut self, e: f64, kp: f64, ki: f64, kd: f64) -> PidTerms {
        if !self.started {
            self.e1 = e;
            self.e2 = e;
            self.started = true;
        }
        let t = PidTerms {
            p: kp * (e - self.e1),
            i: ki * e,
            d: kd * (e - 2.0 * self.e1 + self.e2),
        };
        self.e2 = self.e1;
        self.e1 = e;
        t
    }
}

/// Gains K_t = [k_mp, k_mi, k_md, k_cp, k_ci, k_cd].
pub type Gains = [f64; 6];

/// The command and its breakdown.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Output {
    /// Forward speed command, m/s.
    pub v: f64,
    /// Yaw-rate command, rad/s.
    pub w: f64,
    pub gains: Gains,
    /// Main PID increments (on -x4), rad/s.
    pub main: PidTerms,
    /// Auxiliary PID increments (on -e_c) before the eta weight, rad/s.
    pub aux: PidTerms,
}

/// Main + auxiliary incremental PIDs sharing one output w.
#[derive(Debug, Clone)]
pub struct DualPid {
    main: IncrementalPid,
    aux: IncrementalPid,
    w: f64,
    eta: f64,
    w_max: f64,
    a_x: f64,
    b_x: f64,
}

impl DualPid {
    pub fn new(cfg: &ControlConfig) -> Self {
        Self {
            main: IncrementalPid::default(),
            aux: IncrementalPid::default(),
            w: 0.0,
            eta: cfg.eta,
            w_max: cfg.w_max,
            a_x: cfg.a_x,
            b_x: cfg.b_x,
        }
    }

    pub fn reset(&mut self) {
        self.main.reset();
        self.aux.reset();
        self.w = 0.0;
    }

    /// Drive at cruise speed `b_x` (m/s) from now on instead of `control.b_x`.
    pub fn set_cruise_speed(&mut self, b_x: f64) {
        self.b_x = b_x;
    }

    /// One step from x4 and e_c (state units) with gains `k`.
    #[inline]
    pub fn step(&mut self, x4: f64, ec: f64, k: &Gains) -> Output {
        let main = self.main.step(-x4, k[0], k[1], k[2]);
        let aux = self.aux.step(-ec, k[3], k[4], k[5]);
        self.w = (self.w + main.sum() + self.eta * aux.sum()).clamp(-self.w_max, self.w_max);
        Output {
            v: (-self.a_x * x4.abs() + self.b_x).max(0.0),
            w: self.w,
            gains: *k,
            main,
            aux,
        }
    }

    /// Hold the last w (line lost this frame) at the slowest speed.
    pub fn hold(&self, k: &Gains) -> Output {
        Output {
            v: (self.b_x - self.a_x).max(0.0),
            w: self.w,
            gains: *k,
            ..Default::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incremental_pid_matches_a_hand_computed_sequence() {
        let mut pid = IncrementalPid::default();
        let (kp, ki, kd) = (2.0, 0.5, 0.1);
        // e: 1.0, 0.5, 0.25 (first step initialises the history to e(0)).
        let t0 = pid.step(1.0, kp, ki, kd);
        assert_eq!((t0.p, t0.i, t0.d), (0.0, 0.5, 0.0));
        let t1 = pid.step(0.5, kp, ki, kd);
        // p = 2 (0.5 - 1) = -1; i = 0.25; d = 0.1 (0.5 - 2 + 1) = -0.05
        assert!(
            (t1.p + 1.0).abs() < 1e-12
                && (t1.i - 0.25).abs() < 1e-12
                && (t1.d + 0.05).abs() < 1e-12
        );
        let t2 = pid.step(0.25, kp, ki, kd);
        // p = 2 (0.25 - 0.5) = -0.5; i = 0.125; d = 0.1 (0.25 - 1 + 1) = 0.025
        assert!(
            (t2.p + 0.5).abs() < 1e-12
                && (t2.i - 0.125).abs() < 1e-12
                && (t2.d - 0.025).abs() < 1e-12
        );
    }

    #[test]
    fn dual_pid_sums_increments_with_eta_and_sets_speed_from_x4() {
        let cfg = ControlConfig::default();
        let mut d = DualPid::new(&cfg);
        let k = [0.0, 0.4, 0.0, 0.0, 0.2, 0.0];
        let o1 = d.step(0.2, -0.5, &k);
        // dw_m = 0.4 * -0.2 = -0.08, dw_c = 0.2 * 0.5 = 0.1, w = -0.08 + 0.5 * 0.1
        assert!((o1.w - (-0.08 + 0.05)).abs() < 1e-12, "{}", o1.w);
        assert!((o1.v - (0.35 - 0.25 * 0.2)).abs() < 1e-12);
        let o2 = d.step(0.2, -0.5, &k);
        assert!((o2.w - 2.0 * o1.w).abs() < 1e-12, "w accumulates");
    }

    #[test]
    fn output_clamp_prevents_windup() {
        let cfg = ControlConfig::default();
        let mut d = DualPid::new(&cfg);
        let k = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        for _ in 0..100 {
            d.step(-1.0, 0.0, &k);
        }
        assert_eq!(d.step(-1.0, 0.0, &k).w, cfg.w_max);
        // One step of opposite error already leaves the limit: no stored excess.
        let o = d.step(0.5, 0.0, &k);
        assert!((o.w - (cfg.w_max - 0.5)).abs() < 1e-12);
    }
}
