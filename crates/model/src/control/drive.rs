//! The controllers that drive segments: trajectory tracking, a motion profile, pure pursuit
//! and go-to-pose, each a [`Controller`] the simulation steps like any other input. Their
//! errors are their own types ([`super::reference::ReferenceError`], [`super::goto::GoToError`]), boxed
//! into a [`ControlError`] for the simulation. No files, no drawing.

use glam::DVec3;

use super::profile::Profile;
use super::pure_pursuit::PurePursuit;
use super::reference::Reference;
use super::tracking::{self, Gains};
use crate::kinematics::input::{
    Command, ControlError, ControlReport, ControlStep, Controller, InputKind, SegmentInput,
};
use crate::kinematics::{Pose, Robot, Twist, pose_error};

/// Wheel speeds for `twist`, scaled down together when one exceeds `limit` (which keeps the
/// direction of motion); returns the command and how far over the limit it asked (1 = at it).
pub(super) fn limited(robot: &Robot, twist: Twist, limit: Option<f64>) -> (Command, f64) {
    let mut c = SegmentInput::twist_command(robot, twist);
    let Some(limit) = limit else { return (c, 0.0) };
    let peak = c.wheel_speeds.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    let over = peak / limit;
    if over > 1.0 {
        c.wheel_speeds.iter_mut().for_each(|w| *w /= over);
        let m = robot.wheels.as_ref().expect("a wheel limit needs wheels");
        c.twist = m.twist_from_wheels(&c.wheel_speeds);
    }
    (c, over)
}

/// Time and severity of wheel-speed saturation.
#[derive(Clone, Debug, Default)]
struct Saturation {
    steps: usize,
    dt: f64,
    worst: f64,
}

impl Saturation {
    fn record(&mut self, over: f64, dt: f64) {
        self.dt = dt;
        if over > 1.0 {
            self.steps += 1;
            self.worst = self.worst.max(over);
        }
    }

    fn report(&self, limit: Option<f64>, r: &mut ControlReport) {
        if let Some(limit) = limit {
            r.values.push(("wheel_speed_limit_rad_s", limit));
            r.values
                .push(("saturated_time_s", self.steps as f64 * self.dt));
            r.values
                .push(("saturation_peak_ratio", self.worst.max(1.0)));
            if self.steps > 0 {
                r.notes.push(format!(
                    "wheel speeds hit the {limit} rad/s limit for {:.3} s, asking up to {:.2} times it",
                    self.steps as f64 * self.dt,
                    self.worst
                ));
            }
        }
    }
}

/// Follows eta_d(t) by inverse kinematics with feedback (see [`tracking`]).
#[derive(Clone, Debug)]
pub struct Tracking {
    pub reference: Reference,
    pub gains: Gains,
    pub max_wheel_speed: Option<f64>,
    /// Time of the reference at the segment's start (a reference given in absolute time).
    pub t0: f64,
    saturation: Saturation,
    errors: (f64, f64, usize),
}

impl Tracking {
    pub fn new(reference: Reference, gains: Gains, max_wheel_speed: Option<f64>, t0: f64) -> Self {
        Self {
            reference,
            gains,
            max_wheel_speed,
            t0,
            saturation: Saturation::default(),
            errors: (0.0, 0.0, 0),
        }
    }
}

impl Tracking {
    /// The desired pose, the command and how far over the wheel limit it asks, at `t`.
    fn evaluate(
        &mut self,
        t: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<(Pose, Command, f64), ControlError> {
        let (desired, rate) = self.reference.eval(self.t0 + t)?;
        let twist = if robot.rank() == 3 {
            tracking::holonomic(pose, desired, rate, self.gains)
        } else {
            tracking::nonholonomic(pose, desired, rate, self.gains)
        };
        let (command, over) = limited(robot, twist, self.max_wheel_speed);
        Ok((desired, command, over))
    }

    /// Counts the row's position error in the statistics.
    fn record_error(&mut self, desired: Pose, pose: Pose) {
        let d = pose_error(desired, pose).truncate().length();
        self.errors = (
            self.errors.0.max(d),
            self.errors.1 + d * d,
            self.errors.2 + 1,
        );
    }
}

impl Controller for Tracking {
    fn step(
        &mut self,
        t: f64,
        dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        let (desired, command, over) = self.evaluate(t, pose, robot)?;
        self.saturation.record(over, dt);
        self.record_error(desired, pose);
        Ok(ControlStep {
            command,
            reference: Some(desired),
            marker: None,
            done: false,
        })
    }

    /// The last row's error counts in the statistics (it is in the record); its command is
    /// never applied, so it adds no saturation time.
    fn final_row(
        &mut self,
        t: f64,
        _dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        let (desired, command, _) = self.evaluate(t, pose, robot)?;
        self.record_error(desired, pose);
        Ok(ControlStep {
            command,
            reference: Some(desired),
            marker: None,
            done: false,
        })
    }

    fn kind(&self) -> InputKind {
        InputKind::Reference
    }

    fn report(&self) -> ControlReport {
        let mut r = ControlReport::default();
        r.values.push(("max_position_error_m", self.errors.0));
        r.values.push((
            "rms_position_error_m",
            (self.errors.1 / self.errors.2.max(1) as f64).sqrt(),
        ));
        r.notes.push(if self.gains == DVec3::ZERO {
            "open loop (K = 0): the lecture's inverse kinematics".into()
        } else {
            format!(
                "feedback gains K = ({}, {}, {})",
                self.gains.x, self.gains.y, self.gains.z
            )
        });
        self.saturation.report(self.max_wheel_speed, &mut r);
        r
    }

    fn boxed_clone(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

/// What a profile moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Forward along the heading (metres).
    Straight,
    /// In place (radians).
    Rotation,
}

/// Drives a segment at the speed of a trapezoidal profile. Each step applies the profile's
/// average speed over the step, so the segment ends exactly at the profiled distance whatever
/// the integrator.
#[derive(Clone, Debug)]
pub struct ProfileDrive {
    pub profile: Profile,
    pub motion: Motion,
}

impl Controller for ProfileDrive {
    fn step(
        &mut self,
        t: f64,
        dt: f64,
        _pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        let s = (self.profile.position(t + dt) - self.profile.position(t)) / dt;
        let twist = match self.motion {
            Motion::Straight => Twist::new(s, 0.0, 0.0),
            Motion::Rotation => Twist::new(0.0, 0.0, s),
        };
        Ok(ControlStep {
            command: SegmentInput::twist_command(robot, twist),
            reference: None,
            marker: None,
            done: false,
        })
    }

    fn kind(&self) -> InputKind {
        InputKind::Profile
    }

    fn report(&self) -> ControlReport {
        let p = &self.profile;
        let unit = if self.motion == Motion::Straight {
            "m"
        } else {
            "rad"
        };
        let mut r = ControlReport::default();
        r.values.push(("accelerate_s", p.t_accel));
        r.values.push(("cruise_s", p.t_cruise));
        r.values.push(("decelerate_s", p.t_decel));
        r.values.push(("total_s", p.total_time()));
        r.values.push(("peak_speed", p.peak_speed));
        r.flags.push(("triangular", p.triangular));
        r.notes.push(format!("{} ({unit})", p.describe()));
        r
    }

    fn boxed_clone(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

/// Pure pursuit along waypoints, optionally with its speed shaped by a profile over the path
/// length; stops at the goal radius.
#[derive(Clone, Debug)]
pub struct Pursuit {
    pub pursuit: PurePursuit,
    pub speed_profile: Option<Profile>,
    pub max_wheel_speed: Option<f64>,
    saturation: Saturation,
    stats: PursuitStats,
}

#[derive(Clone, Debug, Default)]
struct PursuitStats {
    max_cross_track: f64,
    sum_sq: f64,
    steps: usize,
    goal_time: Option<f64>,
    last_distance: f64,
}

impl Pursuit {
    pub fn new(
        pursuit: PurePursuit,
        speed_profile: Option<Profile>,
        max_wheel_speed: Option<f64>,
    ) -> Self {
        Self {
            pursuit,
            speed_profile,
            max_wheel_speed,
            saturation: Saturation::default(),
            stats: PursuitStats::default(),
        }
    }
}

impl Pursuit {
    /// One evaluation at `t` and `pose`, counted in the path statistics.
    fn evaluate(&mut self, t: f64, dt: f64, pose: Pose, robot: &Robot) -> (ControlStep, f64) {
        // A profiled speed never drops to zero before the goal (the robot would stall short).
        let speed = self
            .speed_profile
            .map(|p| p.speed(t + 0.5 * dt).max(0.05 * p.peak_speed));
        let c = self.pursuit.step(pose.x, pose.y, pose.psi, speed);
        let st = &mut self.stats;
        st.max_cross_track = st.max_cross_track.max(c.cross_track);
        st.sum_sq += c.cross_track * c.cross_track;
        st.steps += 1;
        st.last_distance = c.distance_to_goal;
        if c.at_goal {
            st.goal_time.get_or_insert(t);
        }
        let (command, over) = limited(robot, Twist::new(c.v, 0.0, c.omega), self.max_wheel_speed);
        let step = ControlStep {
            command,
            reference: None,
            marker: Some((
                [c.lookahead_point.x, c.lookahead_point.y],
                self.pursuit.lookahead,
            )),
            done: c.at_goal,
        };
        (step, over)
    }
}

impl Controller for Pursuit {
    fn step(
        &mut self,
        t: f64,
        dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        let (step, over) = self.evaluate(t, dt, pose, robot);
        self.saturation.record(over, dt);
        Ok(step)
    }

    /// The last row counts in the path statistics (its distance to the goal is the final one);
    /// its command is never applied, so it adds no saturation time.
    fn final_row(
        &mut self,
        t: f64,
        dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        Ok(self.evaluate(t, dt, pose, robot).0)
    }

    fn kind(&self) -> InputKind {
        InputKind::Pursuit
    }

    fn waypoints(&self) -> Vec<[f64; 2]> {
        self.pursuit.waypoints.iter().map(|p| [p.x, p.y]).collect()
    }

    fn report(&self) -> ControlReport {
        let st = &self.stats;
        let mut r = ControlReport::default();
        r.values.push(("path_length", self.pursuit.path_length()));
        r.values.push(("final_distance_to_goal", st.last_distance));
        r.values.push(("max_cross_track", st.max_cross_track));
        r.values.push((
            "rms_cross_track",
            (st.sum_sq / st.steps.max(1) as f64).sqrt(),
        ));
        match st.goal_time {
            Some(t) => {
                r.values.push(("time_to_goal_s", t));
                r.notes.push(format!(
                    "reached the goal (within {}) after {t:.3} s",
                    self.pursuit.goal_radius
                ));
            }
            None => r.notes.push(format!(
                "stopped at the time limit, {:.3} from the goal",
                st.last_distance
            )),
        }
        self.saturation.report(self.max_wheel_speed, &mut r);
        r
    }

    fn boxed_clone(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::goto::{GoToInput, GoToPose};
    use crate::control::reference::{Formula, ReferenceError, Shape};
    use crate::kinematics::simulate::RunError;
    use crate::kinematics::{Integrator, SegmentPlan, Simulation};

    fn run_one(controller: Box<dyn Controller>, steps: usize) -> Result<(), RunError> {
        Simulation {
            name: "t".into(),
            robot: Robot::differential(0.1, 0.2).unwrap(),
            dt: 0.5,
            integrator: Integrator::Euler,
            initial_pose: Pose::default(),
            segments: vec![SegmentPlan {
                label: None,
                steps,
                input: SegmentInput::Controlled(controller),
                steering: Default::default(),
            }],
        }
        .run()
        .map(|_| ())
    }

    #[test]
    fn a_formula_failing_mid_run_is_a_reference_error_with_its_segment_and_time() {
        let reference = Reference::new(Shape::Formula {
            x: Formula::parse("ln(5 - t)").unwrap(),
            y: Formula::parse("0").unwrap(),
            psi: Some(Formula::parse("0").unwrap()),
            rates: None,
        })
        .unwrap();
        let tracking = Tracking::new(reference, Gains::ZERO, None, 0.0);
        let Err(e) = run_one(Box::new(tracking), 20) else {
            panic!("ln(5 - t) is -inf at t = 5 s")
        };
        let message = e.to_string();
        assert!(message.starts_with("segment[0] at t = "), "{message}");
        assert!(
            message.contains(": formula `ln(5 - t)` gives "),
            "{message}"
        );
        let RunError::Control { error, .. } = e else {
            panic!("{message}")
        };
        assert!(
            error.downcast_ref::<ReferenceError>().is_some(),
            "{error:?}"
        );
        // The message is all in the run error: nothing more in the chain.
        assert!(
            std::error::Error::source(&RunError::Control {
                segment: 1,
                t: 0.0,
                error
            })
            .is_none()
        );
    }

    #[test]
    fn controllers_name_their_scenario_keys() {
        let goto = GoToPose::new(GoToInput {
            goal: Pose::new(1.0, 0.0, 0.0),
            lookahead: 0.5,
            accel: 0.3,
            decel: 0.3,
            speed: 0.5,
            max_angular_speed: 1.5,
            goal_radius: 0.1,
            max_wheel_speed: None,
        });
        assert_eq!(goto.kind(), InputKind::GoTo);
        assert_eq!(goto.kind().key(), "goto");
    }
}
