//! Robot drive models: command delay, first-order actuator lag, acceleration and wheel limits.
//!
//! Input: a command (v_x m/s, w rad/s) per control period. Output: the body velocity (v_x, v_y
//! in the robot frame, w) that the rapier world integrates. Pure data, no physics engine here.

use crate::config::{RobotConfig, RobotModel};
use std::collections::VecDeque;

/// Body velocity in the robot frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// Forward speed, m/s.
    pub vx: f64,
    /// Lateral speed (left), m/s.
    pub vy: f64,
    /// Yaw rate (counter-clockwise), rad/s.
    pub w: f64,
}

/// Actuator state of one robot.
#[derive(Debug, Clone)]
pub struct Drive {
    cfg: RobotConfig,
    queue: VecDeque<(f64, f64)>,
    twist: Twist,
}

impl Drive {
    pub fn new(cfg: &RobotConfig) -> Self {
        let mut d = Self {
            cfg: cfg.clone(),
            queue: VecDeque::new(),
            twist: Twist::default(),
        };
        d.reset();
        d
    }

    /// Stop and clear the command pipeline.
    pub fn reset(&mut self) {
        self.queue.clear();
        for _ in 0..self.cfg.command_delay {
            self.queue.push_back((0.0, 0.0));
        }
        self.twist = Twist::default();
    }

    /// Push the command of this control period; returns the command that takes effect now
    /// (delayed by `command_delay` periods).
    pub fn command(&mut self, v: f64, w: f64) -> (f64, f64) {
        self.queue.push_back((v, w));
        self.queue
            .pop_front()
            .expect("queue holds at least the new command")
    }

    /// Clamp a command to what the wheels can do.
    pub fn saturate(&self, v: f64, w: f64) -> (f64, f64) {
        let c = &self.cfg;
        let v = v.clamp(-c.max_linear_speed, c.max_linear_speed);
        let w = w.clamp(-c.max_angular_speed, c.max_angular_speed);
        let half = match c.model {
            RobotModel::Pioneer3at => c.track * c.icr_factor / 2.0,
            RobotModel::Mecanum => c.mecanum_lxly,
        };
        // Scale both down together when a wheel would exceed its rim speed.
        let wheel = v.abs() + w.abs() * half;
        if wheel > c.max_wheel_speed {
            let k = c.max_wheel_speed / wheel;
            (v * k, w * k)
        } else {
            (v, w)
        }
    }

    /// Advance the actuators by `dt` seconds towards the effective command.
    pub fn advance(&mut self, target: (f64, f64), dt: f64) -> Twist {
        let c = &self.cfg;
        let (tv, tw) = self.saturate(target.0, target.1);
        let lag = |x: f64, t: f64, tau: f64, amax: f64| {
            let a = if tau > 0.0 {
                1.0 - (-dt / tau).exp()
            } else {
                1.0
            };
            let dx = ((t - x) * a).clamp(-amax * dt, amax * dt);
            x + dx
        };
        self.twist.vx = lag(self.twist.vx, tv, c.lag_linear, c.max_linear_accel);
        self.twist.w = lag(self.twist.w, tw, c.lag_angular, c.max_angular_accel);
        self.twist.vy = 0.0;
        self.twist
    }

    pub fn twist(&self) -> Twist {
        self.twist
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_takes_effect_after_the_delay() {
        let mut d = Drive::new(&RobotConfig {
            command_delay: 2,
            ..Default::default()
        });
        assert_eq!(d.command(0.3, 0.1), (0.0, 0.0));
        assert_eq!(d.command(0.4, 0.2), (0.0, 0.0));
        assert_eq!(d.command(0.5, 0.3), (0.3, 0.1));
    }

    #[test]
    fn lag_and_acceleration_limit_the_speed_rise() {
        let cfg = RobotConfig::default();
        let mut d = Drive::new(&cfg);
        let t = d.advance((0.35, 0.0), 0.05);
        assert!(
            t.vx > 0.0 && t.vx <= cfg.max_linear_accel * 0.05 + 1e-12,
            "{t:?}"
        );
        for _ in 0..200 {
            d.advance((0.35, 0.0), 0.05);
        }
        assert!((d.twist().vx - 0.35).abs() < 1e-6);
    }

    #[test]
    fn mecanum_limit_uses_its_own_wheel_geometry() {
        let cfg = RobotConfig {
            model: RobotModel::Mecanum,
            ..Default::default()
        };
        let (v, w) = Drive::new(&cfg).saturate(0.5, 1.0);
        assert!((v.abs() + w.abs() * cfg.mecanum_lxly - cfg.max_wheel_speed).abs() < 1e-9);
        assert!((v / w - 0.5).abs() < 1e-9);
    }

    #[test]
    fn skid_steer_wheel_limit_scales_turning_commands() {
        let d = Drive::new(&RobotConfig::default());
        let (v, w) = d.saturate(0.6, 2.0);
        let half = 0.381 * 1.5 / 2.0;
        assert!(v.abs() + w.abs() * half <= 0.7 + 1e-9);
        assert!((v / w - 0.3).abs() < 1e-9, "ratio kept");
    }
}
