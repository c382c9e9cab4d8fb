//! Go-to-pose: from wherever a segment starts, a cubic Hermite path to the goal that leaves
//! along the start heading and arrives along the goal heading, followed by pure pursuit with a
//! trapezoidal speed profile over its length; or, when the goal position is the start position,
//! a profiled turn in place to the goal heading. Math over poses; no files, no drawing.

use glam::DVec2;

use super::drive::{Pursuit, limited};
use super::profile::{Profile, ProfileError, Trapezoid};
use super::pure_pursuit::{PurePursuit, PursuitError};
use crate::kinematics::input::{
    ControlError, ControlReport, ControlStep, Controller, InputKind, SegmentInput,
};
use crate::kinematics::{Pose, Robot, Twist, wrap_angle};

/// A path from `start` to `goal` that leaves along the start heading and arrives along the
/// goal heading: a cubic Hermite curve with tangents as long as the distance, sampled at
/// `samples` points.
pub fn plan_path(start: Pose, goal: Pose, samples: usize) -> Vec<DVec2> {
    let (p0, p1) = (DVec2::new(start.x, start.y), DVec2::new(goal.x, goal.y));
    let d = (p1 - p0).length();
    let (m0, m1) = (
        d * DVec2::new(start.psi.cos(), start.psi.sin()),
        d * DVec2::new(goal.psi.cos(), goal.psi.sin()),
    );
    (0..samples)
        .map(|i| {
            let s = i as f64 / (samples - 1) as f64;
            let (s2, s3) = (s * s, s * s * s);
            p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
                + m0 * (s3 - 2.0 * s2 + s)
                + p1 * (-2.0 * s3 + 3.0 * s2)
                + m1 * (s3 - s2)
        })
        .collect()
}

/// What a go-to-pose segment is asked for; its path is planned once its start pose is known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoToInput {
    pub goal: Pose,
    /// Pure pursuit's lookahead distance (m).
    pub lookahead: f64,
    /// The speed profile's acceleration and deceleration (m/s^2) and cruise speed (m/s).
    pub accel: f64,
    pub decel: f64,
    pub speed: f64,
    /// Pure pursuit's yaw-rate limit (rad/s).
    pub max_angular_speed: f64,
    /// The segment ends within this distance of the goal (m).
    pub goal_radius: f64,
    pub max_wheel_speed: Option<f64>,
}

/// Why a go-to-pose segment could not plan its path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GoToError {
    /// The planned path is not one pure pursuit can follow.
    #[error(transparent)]
    Path(#[from] PursuitError),
    /// No speed profile fits over the planned path.
    #[error("the speed profile over the planned path: {0}")]
    SpeedProfile(ProfileError),
}

/// A go-to-pose segment: pure pursuit along [`plan_path`] from wherever the segment starts,
/// with a trapezoidal speed profile over the path's length.
#[derive(Clone, Debug)]
pub struct GoToPose {
    pub input: GoToInput,
    inner: Option<Stage>,
}

/// What a go-to-pose does once its start pose is known.
#[derive(Clone, Debug)]
enum Stage {
    /// Follow the planned path with pure pursuit.
    Follow(Pursuit),
    /// The goal is where the robot already is: turn in place to the goal heading.
    Turn(Turn),
}

impl GoToPose {
    pub fn new(input: GoToInput) -> Self {
        Self { input, inner: None }
    }

    /// What to do from `start`: follow a planned path, or turn in place when the goal position
    /// is the start position (within the goal radius).
    fn plan(&self, start: Pose) -> Result<Stage, GoToError> {
        let g = &self.input;
        let offset = (g.goal.x - start.x).hypot(g.goal.y - start.y);
        if offset <= g.goal_radius.max(1e-9) {
            return Ok(Stage::Turn(Turn::new(
                g,
                wrap_angle(g.goal.psi - start.psi),
            )?));
        }
        let path = plan_path(start, g.goal, 64);
        let pp = PurePursuit::new(
            path,
            g.lookahead,
            g.speed,
            g.max_angular_speed,
            g.goal_radius,
        )?;
        let profile = Trapezoid {
            distance: pp.path_length(),
            accel: g.accel,
            decel: g.decel,
            max_speed: g.speed,
        }
        .plan()
        .map_err(GoToError::SpeedProfile)?;
        Ok(Stage::Follow(Pursuit::new(
            pp,
            Some(profile),
            g.max_wheel_speed,
        )))
    }
}

impl Controller for GoToPose {
    fn step(
        &mut self,
        t: f64,
        dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        if self.inner.is_none() {
            self.inner = Some(self.plan(pose)?);
        }
        match self.inner.as_mut().expect("planned above") {
            Stage::Follow(p) => p.step(t, dt, pose, robot),
            Stage::Turn(turn) => Ok(turn.step(t, dt, robot)),
        }
    }

    fn final_row(
        &mut self,
        t: f64,
        dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        match &mut self.inner {
            Some(Stage::Follow(p)) => p.final_row(t, dt, pose, robot),
            Some(Stage::Turn(turn)) => Ok(turn.step(t, dt, robot)),
            // Never stepped (a segment of no steps): plan on a copy.
            None => self.boxed_clone().step(t, dt, pose, robot),
        }
    }

    fn kind(&self) -> InputKind {
        InputKind::GoTo
    }

    fn report(&self) -> ControlReport {
        match &self.inner {
            None => ControlReport::default(),
            Some(Stage::Follow(p)) => {
                let mut r = p.report();
                if let Some(profile) = p.speed_profile {
                    r.notes
                        .push(format!("speed profile: {}", profile.describe()));
                }
                r
            }
            Some(Stage::Turn(turn)) => turn.report(),
        }
    }

    fn boxed_clone(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

/// A turn in place by `angle` (rad): a trapezoidal profile of the heading whose top rate is
/// the go-to's `max_angular_speed`, reached in the time the linear speed profile would take to
/// reach its `speed` (angular acceleration = max_angular_speed * accel / speed).
#[derive(Clone, Debug)]
struct Turn {
    angle: f64,
    profile: Option<Profile>,
    max_wheel_speed: Option<f64>,
}

impl Turn {
    fn new(g: &GoToInput, angle: f64) -> Result<Self, GoToError> {
        let profile = if angle.abs() < 1e-12 {
            None
        } else {
            let rate = g.max_angular_speed / g.speed;
            let p = Trapezoid {
                distance: angle.abs(),
                accel: g.accel * rate,
                decel: g.decel * rate,
                max_speed: g.max_angular_speed,
            }
            .plan()
            .map_err(GoToError::SpeedProfile)?;
            Some(p)
        };
        Ok(Self {
            angle,
            profile,
            max_wheel_speed: g.max_wheel_speed,
        })
    }

    fn step(&self, t: f64, dt: f64, robot: &Robot) -> ControlStep {
        let Some(p) = &self.profile else {
            return ControlStep {
                done: true,
                ..Default::default()
            };
        };
        // Done once the profile is over (to a hundredth of a step, against rounding of t).
        if t >= p.total_time() - 0.01 * dt {
            return ControlStep {
                command: SegmentInput::twist_command(robot, Twist::default()),
                done: true,
                ..Default::default()
            };
        }
        let rate = (p.position(t + dt) - p.position(t)) / dt * self.angle.signum();
        let (command, _) = limited(robot, Twist::new(0.0, 0.0, rate), self.max_wheel_speed);
        ControlStep {
            command,
            ..Default::default()
        }
    }

    fn report(&self) -> ControlReport {
        let mut r = ControlReport::default();
        r.values.push(("turn_in_place_rad", self.angle));
        r.notes.push(match &self.profile {
            Some(p) => format!(
                "the goal is the start position: turned in place by {:.2} deg in {:.3} s",
                self.angle.to_degrees(),
                p.total_time()
            ),
            None => "already at the goal pose: nothing to do".to_string(),
        });
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{Integrator, SegmentPlan, Simulation};

    fn goto(goal: Pose) -> GoToPose {
        GoToPose::new(GoToInput {
            goal,
            lookahead: 0.5,
            accel: 0.3,
            decel: 0.3,
            speed: 0.5,
            max_angular_speed: 1.5,
            goal_radius: 0.1,
            max_wheel_speed: None,
        })
    }

    fn run(start: Pose, g: GoToPose, steps: usize) -> crate::kinematics::Run {
        Simulation {
            name: "t".into(),
            robot: Robot::differential(0.1, 0.2).unwrap(),
            dt: 0.01,
            integrator: Integrator::Euler,
            initial_pose: start,
            segments: vec![SegmentPlan {
                label: None,
                steps,
                input: SegmentInput::Controlled(Box::new(g)),
                steering: Default::default(),
            }],
        }
        .run()
        .unwrap()
    }

    #[test]
    fn a_goal_at_the_start_position_turns_in_place() {
        let start = Pose::new(1.0, 2.0, 0.3);
        let r = run(start, goto(Pose::new(1.0, 2.0, 0.3 - 2.0)), 5000);
        let end = *r.trajectory.pose.last().unwrap();
        // In place (exactly: no forward speed), to the goal heading within 1e-9 rad (the
        // profile's steps sum to its distance).
        assert_eq!((end.x, end.y), (1.0, 2.0));
        assert!((end.psi - (0.3 - 2.0)).abs() < 1e-9, "{}", end.psi);
        assert!(r.trajectory.twist.iter().all(|z| z.u == 0.0 && z.v == 0.0));
        // Clockwise, the shorter way; it ended early, when the turn was done.
        assert!(r.trajectory.twist[1].r < 0.0);
        let seg = &r.segments[0];
        assert!(seg.steps < 5000, "the segment ended at the end of the turn");
        // Angular accel = 1.5 * 0.3 / 0.5 = 0.9 rad/s^2: 1.5 / 0.9 s to top rate and back,
        // 2 - 1.5^2 / 0.9 = -0.5 rad left: a triangular profile, 2 sqrt(2 / 0.9) s in all.
        let expected = 2.0 * (2.0_f64 / 0.9).sqrt();
        assert!(
            (seg.steps as f64 * 0.01 - expected).abs() <= 0.011,
            "{}",
            seg.steps
        );
    }

    #[test]
    fn a_goal_at_the_start_pose_ends_at_once() {
        let r = run(Pose::default(), goto(Pose::default()), 100);
        assert_eq!(r.segments[0].steps, 0);
        let note = &r.segments[0].control.as_ref().unwrap().notes[0];
        assert!(note.contains("already at the goal"), "{note}");
    }

    #[test]
    fn the_speed_profile_error_names_the_planned_path() {
        let e = GoToError::SpeedProfile(ProfileError::ZeroDistance { value: 0.0 });
        assert_eq!(
            e.to_string(),
            "the speed profile over the planned path: distance is 0: nothing to move"
        );
    }
}
