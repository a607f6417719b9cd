//! The safety rules between the controller and the robot, each a unit here: a ramp from
//! standstill, clamps to the robot's limits, a stop after too many frames without a line,
//! and never a non-finite command. The watchdog (no frame in time) and the stop on every exit
//! path live in the drive loop ([`super::drive`]).

/// Limits of what may be sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest |v|, m/s.
    pub max_v: f64,
    /// Largest |w|, rad/s.
    pub max_w: f64,
    /// Time to ramp from standstill to the full command, s (0: no ramp).
    pub ramp_s: f64,
    /// Stop after this many frames in a row without a line (0: never).
    pub lost_stop: u32,
}

/// What to send for one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// A command within the limits, m/s and rad/s.
    Drive { v: f64, w: f64 },
    /// A stop, and why.
    Stop(&'static str),
}

/// The guard's state: the lost-frame count and when the robot last left standstill.
#[derive(Debug, Clone)]
pub struct Guard {
    limits: Limits,
    lost: u32,
    /// Time (s) of the first command after standstill.
    moving_since: Option<f64>,
}

impl Guard {
    pub fn new(limits: Limits) -> Self {
        Self {
            limits,
            lost: 0,
            moving_since: None,
        }
    }

    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The robot was stopped (watchdog, an error): the next command ramps up again.
    pub fn standstill(&mut self) {
        self.moving_since = None;
    }

    /// Decide what to send at time `t` (s) for the controller's (v, w), given whether this
    /// frame showed the line.
    pub fn decide(&mut self, t: f64, line_seen: bool, v: f64, w: f64) -> Verdict {
        self.lost = if line_seen {
            0
        } else {
            self.lost.saturating_add(1)
        };
        let l = &self.limits;
        if l.lost_stop > 0 && self.lost >= l.lost_stop {
            self.moving_since = None;
            return Verdict::Stop("lost");
        }
        if !(v.is_finite() && w.is_finite()) {
            self.moving_since = None;
            return Verdict::Stop("bad-command");
        }
        let since = *self.moving_since.get_or_insert(t);
        let k = if l.ramp_s > 0.0 {
            ((t - since) / l.ramp_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let (max_v, max_w) = (l.max_v.abs(), l.max_w.abs());
        let v = (k * v).clamp(-max_v, max_v);
        let w = (k * w).clamp(-max_w, max_w);
        // k and the limits are finite, so are v and w; a NaN limit would make them NaN.
        if !(v.is_finite() && w.is_finite()) {
            return Verdict::Stop("bad-command");
        }
        Verdict::Drive { v, w }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn limits() -> Limits {
        Limits {
            max_v: 0.5,
            max_w: 1.5,
            ramp_s: 1.0,
            lost_stop: 5,
        }
    }

    #[test]
    fn the_first_second_ramps_from_standstill_and_a_stop_ramps_again() {
        let mut g = Guard::new(limits());
        assert_eq!(
            g.decide(10.0, true, 0.4, 1.0),
            Verdict::Drive { v: 0.0, w: 0.0 }
        );
        assert_eq!(
            g.decide(10.5, true, 0.4, 1.0),
            Verdict::Drive { v: 0.2, w: 0.5 }
        );
        assert_eq!(
            g.decide(11.0, true, 0.4, 1.0),
            Verdict::Drive { v: 0.4, w: 1.0 }
        );
        assert_eq!(
            g.decide(30.0, true, 0.4, 1.0),
            Verdict::Drive { v: 0.4, w: 1.0 }
        );
        g.standstill();
        assert_eq!(
            g.decide(31.0, true, 0.4, 1.0),
            Verdict::Drive { v: 0.0, w: 0.0 }
        );
    }

    #[test]
    fn commands_are_clamped_to_the_limits() {
        let mut g = Guard::new(Limits {
            ramp_s: 0.0,
            ..limits()
        });
        assert_eq!(
            g.decide(0.0, true, 3.0, -9.0),
            Verdict::Drive { v: 0.5, w: -1.5 }
        );
        assert_eq!(
            g.decide(0.1, true, -3.0, 9.0),
            Verdict::Drive { v: -0.5, w: 1.5 }
        );
    }

    #[test]
    fn the_line_lost_for_lost_stop_frames_in_a_row_stops() {
        let mut g = Guard::new(Limits {
            ramp_s: 0.0,
            ..limits()
        });
        for i in 0..4 {
            assert!(matches!(
                g.decide(i as f64, false, 0.1, 0.0),
                Verdict::Drive { .. }
            ));
        }
        assert_eq!(g.decide(4.0, false, 0.1, 0.0), Verdict::Stop("lost"));
        assert_eq!(g.decide(5.0, false, 0.1, 0.0), Verdict::Stop("lost"));
        // The line again: driving resumes (with ramp 0 at once).
        assert_eq!(
            g.decide(6.0, true, 0.1, 0.0),
            Verdict::Drive { v: 0.1, w: 0.0 }
        );
    }

    #[test]
    fn nothing_non_finite_or_out_of_range_is_ever_sent() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let weird = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e308,
            -1e308,
            0.0,
            -0.0,
        ];
        let mut g = Guard::new(limits());
        let mut t = 0.0;
        for i in 0..20_000 {
            let pick = |rng: &mut rand::rngs::StdRng| {
                if rng.random_bool(0.3) {
                    weird[rng.random_range(0..weird.len())]
                } else {
                    rng.random_range(-1e3..1e3)
                }
            };
            let (v, w) = (pick(&mut rng), pick(&mut rng));
            t += if rng.random_bool(0.05) { -1.0 } else { 0.1 }; // clocks can step back
            if i % 997 == 0 {
                g.standstill();
            }
            match g.decide(t, rng.random_bool(0.8), v, w) {
                Verdict::Drive { v, w } => {
                    assert!(v.is_finite() && w.is_finite());
                    assert!(v.abs() <= 0.5 && w.abs() <= 1.5, "{v} {w}");
                }
                Verdict::Stop(why) => assert!(["lost", "bad-command"].contains(&why)),
            }
        }
    }
}
