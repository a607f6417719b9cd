//! The wire format between `sacpid drive` and a robot (stdout, UDP, serial): JSON lines, one
//! message per line (one UDP datagram per message). A microcontroller can implement it with a
//! line reader and a JSON number parser (`examples/receiver.c`).
//!
//! - command, drive -> robot: `{"seq": N, "t": S, "v": M_PER_S, "w": RAD_PER_S, "frame": F}`
//! - stop, drive -> robot: `{"seq": N, "t": S, "stop": true, "why": "..."}`
//! - odometry, robot -> drive: `{"t": S, "v": M_PER_S, "w": RAD_PER_S}`
//!
//! `t` is seconds since drive started (the robot's own clock for odometry), `seq` counts the
//! messages drive sent, from 0. `frame` (the camera frame a command answers, from 0) and `why`
//! are extra fields a receiver may ignore; `sacpid sim-robot --lockstep` uses `frame` to pair
//! each command with its frame.

use serde::{Deserialize, Serialize};

/// A message from drive to the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ToRobot {
    /// Stop now (v = w = 0); the last message drive sends, on every exit path.
    Stop {
        seq: u64,
        /// s since drive started.
        t: f64,
        stop: bool,
        /// Why: `lost`, `watchdog`, `end`, `interrupt`, `error`, `bad-command`, `dry-run`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        why: Option<String>,
        /// The frame this stop answers (none for a watchdog stop).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frame: Option<u64>,
    },
    /// Drive at `v` m/s forward, turning at `w` rad/s (> 0 left).
    Command {
        seq: u64,
        /// s since drive started.
        t: f64,
        /// m/s
        v: f64,
        /// rad/s
        w: f64,
        /// The frame this command answers, from 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frame: Option<u64>,
    },
}

impl ToRobot {
    /// The velocity this message asks for: (v, w), zero for a stop.
    pub fn velocity(&self) -> (f64, f64) {
        match self {
            ToRobot::Stop { .. } => (0.0, 0.0),
            ToRobot::Command { v, w, .. } => (*v, *w),
        }
    }

    /// The frame it answers, if any.
    pub fn frame(&self) -> Option<u64> {
        match self {
            ToRobot::Stop { frame, .. } | ToRobot::Command { frame, .. } => *frame,
        }
    }

    pub fn is_stop(&self) -> bool {
        matches!(self, ToRobot::Stop { .. })
    }

    /// One JSON line, without the newline.
    pub fn to_line(&self) -> String {
        serde_json::to_string(self).expect("plain numbers and strings encode")
    }
}

/// Odometry from the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// s, the robot's clock.
    pub t: f64,
    /// Measured forward speed, m/s.
    pub v: f64,
    /// Measured yaw rate, rad/s.
    pub w: f64,
}

/// A line that is not a message of the wire format.
#[derive(Debug, thiserror::Error)]
#[error("not a wire message ({line:.60}): {message}")]
pub struct WireError {
    pub line: String,
    pub message: String,
}

/// Parse one line from the robot (odometry). Non-finite numbers are refused.
pub fn parse_odometry(line: &str) -> Result<Odometry, WireError> {
    let err = |message: String| WireError {
        line: line.to_string(),
        message,
    };
    let o: Odometry = serde_json::from_str(line.trim()).map_err(|e| err(e.to_string()))?;
    if !(o.t.is_finite() && o.v.is_finite() && o.w.is_finite()) {
        return Err(err("non-finite number".into()));
    }
    Ok(o)
}

/// Parse one line to the robot (for `sim-robot` and tests).
pub fn parse_to_robot(line: &str) -> Result<ToRobot, WireError> {
    let m: ToRobot = serde_json::from_str(line.trim()).map_err(|e| WireError {
        line: line.to_string(),
        message: e.to_string(),
    })?;
    let (v, w) = m.velocity();
    if !(v.is_finite() && w.is_finite()) {
        return Err(WireError {
            line: line.to_string(),
            message: "non-finite velocity".into(),
        });
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_have_the_documented_names_and_round_trip_exactly() {
        let c = ToRobot::Command {
            seq: 3,
            t: 0.3,
            v: 0.1 + 0.2,
            w: -1.0 / 3.0,
            frame: Some(3),
        };
        let line = c.to_line();
        assert_eq!(
            line,
            r#"{"seq":3,"t":0.3,"v":0.30000000000000004,"w":-0.3333333333333333,"frame":3}"#
        );
        assert_eq!(parse_to_robot(&line).unwrap(), c);
        let s = ToRobot::Stop {
            seq: 4,
            t: 0.4,
            stop: true,
            why: Some("end".into()),
            frame: None,
        };
        assert_eq!(s.to_line(), r#"{"seq":4,"t":0.4,"stop":true,"why":"end"}"#);
        assert!(parse_to_robot(&s.to_line()).unwrap().is_stop());
        // A minimal stop, as a microcontroller would log it.
        assert!(
            parse_to_robot(r#"{"seq":0,"t":0,"stop":true}"#)
                .unwrap()
                .is_stop()
        );
        let o = parse_odometry(r#"{"t": 1.5, "v": 0.3, "w": -0.2}"#).unwrap();
        assert_eq!((o.t, o.v, o.w), (1.5, 0.3, -0.2));
    }

    #[test]
    fn bad_lines_are_errors_not_commands() {
        assert!(parse_odometry("garbage").is_err());
        assert!(parse_odometry(r#"{"t": 1, "v": 1e999, "w": 0}"#).is_err());
        assert!(parse_odometry(r#"{"t": 1, "v": 0.3}"#).is_err());
        assert!(parse_to_robot(r#"{"seq":1,"t":0,"v":"x","w":0}"#).is_err());
    }
}
