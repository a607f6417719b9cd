//! The rapier2d world: the robot as a kinematic velocity-based body on a top-down floor, plus
//! the ground-truth episode bookkeeping (progress along the main loop, off the line, goal,
//! timeout). Only this file touches rapier types; everything outside sees [`Pose`] and
//! [`Twist`].

use super::robot::{Drive, Twist};
use crate::config::{RobotConfig, SimConfig};
use crate::track::{Pose, Track};
use rapier2d::prelude::*;

/// Why an episode ended (or that it has not).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Running,
    /// One full lap of the main loop, back at the start.
    Goal,
    /// The robot left the tape (ground truth, or vision lost the line).
    OffLine,
    /// Time limit reached (a cut, not a failure of the controller's doing).
    Timeout,
}

/// Ground-truth bookkeeping after a control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    pub pose: Pose,
    pub twist: Twist,
    /// Arc length of the closest main-loop point, m.
    pub s: f64,
    /// Progress along the main loop since the start (unwrapped), m.
    pub progress: f64,
    /// Signed lateral offset from the main loop (> 0 left), m.
    pub offset: f64,
    /// Heading error to the loop tangent, rad.
    pub heading_err: f64,
    /// Odometric distance driven, m.
    pub distance: f64,
    /// Simulated time, s.
    pub time: f64,
    pub status: Status,
}

impl Truth {
    /// Average velocity so far: distance driven over simulated time, m/s (0 before any time).
    pub fn average_velocity(&self) -> f64 {
        if self.time > 0.0 {
            self.distance / self.time
        } else {
            0.0
        }
    }
}

/// Robot + physics + bookkeeping.
pub struct World {
    physics: PhysicsWorld,
    body: RigidBodyHandle,
    drive: Drive,
    sim: SimConfig,
    truth: Truth,
}

impl World {
    pub fn new(track: &Track, sim: &SimConfig, robot: &RobotConfig) -> Self {
        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..Default::default()
        };
        physics.integration_parameters.dt = (sim.control_period / sim.substeps as f64) as Real;
        let (body, _) = physics.insert(
            RigidBodyBuilder::kinematic_velocity_based(),
            ColliderBuilder::cuboid(robot.length as Real / 2.0, robot.width as Real / 2.0),
        );
        let mut w = Self {
            physics,
            body,
            drive: Drive::new(robot),
            sim: sim.clone(),
            truth: Truth {
                pose: track.start,
                twist: Twist::default(),
                s: 0.0,
                progress: 0.0,
                offset: 0.0,
                heading_err: 0.0,
                distance: 0.0,
                time: 0.0,
                status: Status::Running,
            },
        };
        w.reset(track, track.start);
        w
    }

    /// Put the robot at `pose`, at rest, and restart the bookkeeping.
    pub fn reset(&mut self, track: &Track, pose: Pose) {
        self.drive.reset();
        let b = &mut self.physics.bodies[self.body];
        b.set_position(
            Pose2::new(
                Vector::new(pose.x as Real, pose.y as Real),
                pose.theta as Real,
            ),
            true,
        );
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(0.0, true);
        let pr = track.main.project([pose.x, pose.y]);
        self.truth = Truth {
            pose,
            twist: Twist::default(),
            s: pr.s,
            progress: 0.0,
            offset: pr.offset,
            heading_err: crate::track::polyline::wrap_angle(
                pose.theta - track.main.heading_at(pr.s),
            ),
            distance: 0.0,
            time: 0.0,
            status: Status::Running,
        };
    }

    /// One control period with command (v m/s, w rad/s): delay, actuators, physics sub-steps,
    /// then the bookkeeping. Returns the new ground truth.
    pub fn step(&mut self, track: &Track, v: f64, w: f64) -> Truth {
        let target = self.drive.command(v, w);
        let dt = self.sim.control_period / self.sim.substeps as f64;
        let mut theta = self.truth.pose.theta;
        let mut dist = 0.0;
        for _ in 0..self.sim.substeps {
            let tw = self.drive.advance(target, dt);
            let (s, c) = theta.sin_cos();
            let vel = Vector::new(
                (c * tw.vx - s * tw.vy) as Real,
                (s * tw.vx + c * tw.vy) as Real,
            );
            let b = &mut self.physics.bodies[self.body];
            b.set_linvel(vel, true);
            b.set_angvel(tw.w as Real, true);
            self.physics.step();
            let b = &self.physics.bodies[self.body];
            theta = b.rotation().angle() as f64;
            dist += tw.vx.abs() * dt;
        }
        let b = &self.physics.bodies[self.body];
        let t = b.translation();
        let pose = Pose {
            x: t.x as f64,
            y: t.y as f64,
            theta,
        };
        self.bookkeep(track, pose, dist);
        self.truth
    }

    fn bookkeep(&mut self, track: &Track, pose: Pose, dist: f64) {
        let main = &track.main;
        let pr = main.project_near([pose.x, pose.y], self.truth.s, 0.5);
        let mut ds = pr.s - self.truth.s;
        if ds > main.length / 2.0 {
            ds -= main.length;
        } else if ds < -main.length / 2.0 {
            ds += main.length;
        }
        let tr = &mut self.truth;
        tr.pose = pose;
        tr.twist = self.drive.twist();
        tr.s = pr.s;
        tr.progress += ds;
        tr.offset = pr.offset;
        tr.heading_err = crate::track::polyline::wrap_angle(pose.theta - main.heading_at(pr.s));
        tr.distance += dist;
        tr.time += self.sim.control_period;
        tr.status = if tr.progress >= main.length - 0.02 {
            Status::Goal
        } else if pr.offset.abs() > self.sim.off_line_distance {
            Status::OffLine
        } else if tr.time >= self.sim.timeout - 1e-9 {
            Status::Timeout
        } else {
            Status::Running
        };
    }

    pub fn truth(&self) -> &Truth {
        &self.truth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_drive_integrates_speed_and_progress() {
        let track = Track::load("path1").unwrap();
        let sim = SimConfig::default();
        let mut w = World::new(&track, &sim, &RobotConfig::default());
        let mut last = *w.truth();
        for _ in 0..50 {
            last = w.step(&track, 0.3, 0.0);
        }
        // 5 s at up to 0.3 m/s on the first 6 m straight.
        assert!(
            last.progress > 1.0 && last.progress < 1.5,
            "{}",
            last.progress
        );
        assert!((last.distance - last.progress).abs() < 1e-3);
        assert!(last.offset.abs() < 1e-4 && last.status == Status::Running);
    }

    #[test]
    fn turning_away_goes_off_the_line() {
        let track = Track::load("path1").unwrap();
        let mut w = World::new(&track, &SimConfig::default(), &RobotConfig::default());
        let mut st = Status::Running;
        for _ in 0..200 {
            st = w.step(&track, 0.3, 0.8).status;
            if st != Status::Running {
                break;
            }
        }
        assert_eq!(st, Status::OffLine);
    }

    #[test]
    fn timeout_ends_a_standing_robot() {
        let track = Track::load("path1").unwrap();
        let sim = SimConfig {
            timeout: 1.0,
            ..Default::default()
        };
        let mut w = World::new(&track, &sim, &RobotConfig::default());
        let mut st = Status::Running;
        for _ in 0..10 {
            st = w.step(&track, 0.0, 0.0).status;
        }
        assert_eq!(st, Status::Timeout);
    }
}
