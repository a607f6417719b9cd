//! Lower controllers: the dual incremental PID and the gain schedules that drive it.
//!
//! Every controller (fixed-gain PID, fuzzy PID, and SAC-PID in `sac`) implements
//! [`Controller`]: state in, command (v, w) out with the gains and the PID term breakdown.
//! Infallible: a lost line (`None`) holds the last w at the slowest speed.

pub mod fuzzy;
pub mod pid;

use crate::config::ControlConfig;
use crate::vision::State;
pub use pid::{DualPid, Gains, Output};

/// A line-following controller.
pub trait Controller {
    /// Short label for tables ("pid", "fuzzy", a model name).
    fn label(&self) -> String;
    /// Forget the episode's history.
    fn reset(&mut self);
    /// One control period.
    fn step(&mut self, state: Option<&State>) -> Output;
}

/// Fixed-gain dual PID (gains from `[control] fixed_main` / `fixed_aux`).
pub struct FixedPid {
    gains: Gains,
    pid: DualPid,
}

impl FixedPid {
    pub fn new(cfg: &ControlConfig) -> Self {
        let (m, a) = (cfg.fixed_main, cfg.fixed_aux);
        Self {
            gains: [m.kp, m.ki, m.kd, a.kp, a.ki, a.kd],
            pid: DualPid::new(cfg),
        }
    }

    /// Drive at cruise speed `b_x` (m/s) from now on instead of `control.b_x`.
    pub fn set_cruise_speed(&mut self, b_x: f64) {
        self.pid.set_cruise_speed(b_x);
    }
}

impl Controller for FixedPid {
    fn label(&self) -> String {
        "pid".into()
    }
    fn reset(&mut self) {
        self.pid.reset();
    }
    fn step(&mut self, state: Option<&State>) -> Output {
        match state {
            Some(s) => self.pid.step(s.x4(), s.ec(), &self.gains),
            None => self.pid.hold(&self.gains),
        }
    }
}

/// Fuzzy-scheduled dual PID (paper Appendix B).
pub struct FuzzyPid {
    ranges: [[f64; 2]; 6],
    pid: DualPid,
    prev: Option<(f64, f64)>,
    last: Gains,
}

impl FuzzyPid {
    pub fn new(cfg: &ControlConfig) -> Self {
        Self {
            ranges: cfg.fuzzy_ranges,
            pid: DualPid::new(cfg),
            prev: None,
            last: [0.0; 6],
        }
    }

    /// Gains for (x4, dx4) and (e_c, de_c).
    pub fn schedule(&self, x4: f64, dx4: f64, ec: f64, dec: f64) -> Gains {
        let m = fuzzy::infer(x4, dx4);
        let c = fuzzy::infer(ec, dec);
        let r = &self.ranges;
        [
            fuzzy::to_range(m[0], r[0]),
            fuzzy::to_range(m[1], r[1]),
            fuzzy::to_range(m[2], r[2]),
            fuzzy::to_range(c[0], r[3]),
            fuzzy::to_range(c[1], r[4]),
            fuzzy::to_range(c[2], r[5]),
        ]
    }
}

impl Controller for FuzzyPid {
    fn label(&self) -> String {
        "fuzzy".into()
    }
    fn reset(&mut self) {
        self.pid.reset();
        self.prev = None;
    }
    fn step(&mut self, state: Option<&State>) -> Output {
        let Some(s) = state else {
            return self.pid.hold(&self.last);
        };
        let (x4, ec) = (s.x4(), s.ec());
        let (px, pc) = self.prev.unwrap_or((x4, ec));
        self.prev = Some((x4, ec));
        self.last = self.schedule(
            x4,
            (x4 - px).clamp(-1.0, 1.0),
            ec,
            (ec - pc).clamp(-1.0, 1.0),
        );
        self.pid.step(x4, ec, &self.last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fuzzy_gains_stay_in_table_b_ranges() {
        let cfg = ControlConfig::default();
        let f = FuzzyPid::new(&cfg);
        for &x in &[-1.0, -0.4, 0.0, 0.2, 1.0] {
            for &d in &[-1.0, 0.0, 0.3, 1.0] {
                let g = f.schedule(x, d, -x, d);
                for (k, r) in g.iter().zip(cfg.fuzzy_ranges.iter()) {
                    assert!(*k >= r[0] - 1e-9 && *k <= r[1] + 1e-9, "{g:?}");
                }
            }
        }
    }
}
