//! What drives a segment, and the command it yields at each step.
//!
//! A segment input is evaluated once per step from the time within the segment and the current
//! pose (zero-order hold over the step, as the lecture's MATLAB loop does). It is either constant
//! (wheel speeds, motor speeds, a body twist, unicycle inputs) or a [`Controller`], evaluated at
//! every step. The controllers themselves (trackers, profiles, path followers, the PWM model)
//! live in `control` and `dynamics`; this module knows only the trait, so their errors reach it
//! boxed as a [`ControlError`].

use super::robot::{Robot, rpm_to_wheel_rad_s};
use super::{Pose, Twist};

/// Why a controller could not give a step: its own typed error, boxed (kinematics does not know
/// the controllers' error types). Its `Display` is the whole message shown to the user.
pub type ControlError = Box<dyn std::error::Error + Send + Sync>;

/// Which kind of input drives a segment: one per scenario key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InputKind {
    /// `wheel_speeds`: wheel angular speeds.
    WheelSpeeds,
    /// `motor_rpm`: motor speeds through the gear.
    MotorRpm,
    /// `body_velocity`: a body twist.
    BodyVelocity,
    /// `unicycle`: forward speed and yaw rate.
    Unicycle,
    /// `reference`: tracking a desired trajectory.
    Reference,
    /// `profile`: a trapezoidal motion profile.
    Profile,
    /// `pursuit`: pure pursuit along waypoints.
    Pursuit,
    /// `goto`: pure pursuit along a path planned to a goal pose.
    GoTo,
    /// `pwm`: PWM through the grey-box motor model.
    Pwm,
    /// `car`: a car-like robot's speed and steering angle.
    Car,
    /// `synchro`: a synchro drive's speed and steering angle.
    Synchro,
}

impl InputKind {
    /// Every kind, in the order a scenario's messages list them.
    pub const ALL: [Self; 11] = [
        Self::WheelSpeeds,
        Self::MotorRpm,
        Self::BodyVelocity,
        Self::Unicycle,
        Self::Reference,
        Self::Profile,
        Self::Pursuit,
        Self::GoTo,
        Self::Pwm,
        Self::Car,
        Self::Synchro,
    ];

    /// The scenario key of this kind, as written in `summary.json`.
    pub fn key(&self) -> &'static str {
        match self {
            Self::WheelSpeeds => "wheel_speeds",
            Self::MotorRpm => "motor_rpm",
            Self::BodyVelocity => "body_velocity",
            Self::Unicycle => "unicycle",
            Self::Reference => "reference",
            Self::Profile => "profile",
            Self::Pursuit => "pursuit",
            Self::GoTo => "goto",
            Self::Pwm => "pwm",
            Self::Car => "car",
            Self::Synchro => "synchro",
        }
    }
}

/// What a controller gives for one step.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ControlStep {
    pub command: Command,
    /// The desired pose at this step, for a controller that tracks one.
    pub reference: Option<Pose>,
    /// A point to mark in the frames (pure pursuit's lookahead point), with a circle radius.
    pub marker: Option<([f64; 2], f64)>,
    /// The controller has finished (reached its goal): the segment ends here.
    pub done: bool,
}

/// Numbers a controller reports for the summary: (key with unit, value), and notes in words.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ControlReport {
    pub values: Vec<(&'static str, f64)>,
    /// Yes-or-no facts (key, value), written as JSON booleans.
    pub flags: Vec<(&'static str, bool)>,
    pub notes: Vec<String>,
}

/// A closed-loop input: evaluated at every step from the time within the segment, the step and
/// the current pose. Implemented by the trackers, profiles and path followers in `control` and
/// the PWM model in `dynamics`.
pub trait Controller: std::fmt::Debug + Send {
    /// The command for the step starting at `t` (seconds since the segment began).
    fn step(
        &mut self,
        t: f64,
        dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError>;
    /// The command, desired pose and marker at the segment's end (`t`, the final pose) for the
    /// run's last row, which MATLAB's loop evaluates at t(end) too. Nothing is integrated over
    /// it: state that advances with time (a motor's speed, saturation time) must not advance,
    /// while statistics over the recorded rows (tracking errors) may count it. The default
    /// evaluates [`Controller::step`] on a copy, which leaves `self` as it was.
    fn final_row(
        &mut self,
        t: f64,
        dt: f64,
        pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        self.boxed_clone().step(t, dt, pose, robot)
    }
    /// The kind of input (scenario key) this controller came from.
    fn kind(&self) -> InputKind;
    /// What it did, once the segment is over.
    fn report(&self) -> ControlReport;
    /// Points to mark on every frame (a path follower's waypoints).
    fn waypoints(&self) -> Vec<[f64; 2]> {
        Vec::new()
    }
    fn boxed_clone(&self) -> Box<dyn Controller>;
}

impl Clone for Box<dyn Controller> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}

/// The input of one segment, in the units of the scenario file but already resolved to SI.
#[derive(Clone, Debug)]
pub enum SegmentInput {
    /// Wheel angular speeds in rad/s, in the robot's wheel order.
    WheelSpeeds(Vec<f64>),
    /// Motor speeds in rpm; wheel speed = motor speed / gear ratio.
    MotorRpm(Vec<f64>),
    /// Body twist (u, v, r) directly.
    BodyTwist(Twist),
    /// Unicycle inputs: forward speed v (m/s) and yaw rate omega (rad/s).
    Unicycle { v: f64, omega: f64 },
    /// A controller, evaluated every step.
    Controlled(Box<dyn Controller>),
    /// Speeds and steering angles together, by inverse kinematics (car, synchro, swerve).
    Steered(super::steer::SteeredMotion),
}

/// What is applied over one step: the body twist and the wheel speeds that produce it (empty
/// for wheel-less robots).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Command {
    pub twist: Twist,
    pub wheel_speeds: Vec<f64>,
    /// Steering angles (rad) of the steerable and castor wheels, in wheel order (empty for
    /// robots whose wheels do not turn).
    pub steering: Vec<f64>,
}

impl SegmentInput {
    /// The command of a constant input (None for a controller). Wheel speeds map through W;
    /// twists map back to wheel speeds through A (the scenario check has made sure the twist is
    /// feasible).
    pub fn constant(&self, robot: &Robot) -> Option<Command> {
        (!matches!(self, Self::Controlled(_) | Self::Steered(_))).then(|| self.command(robot))
    }

    fn command(&self, robot: &Robot) -> Command {
        let model = robot.wheels.as_ref();
        match self {
            Self::WheelSpeeds(w) => Command {
                twist: model.map_or_else(Twist::default, |m| m.twist_from_wheels(w)),
                wheel_speeds: w.clone(),
                steering: Vec::new(),
            },
            Self::MotorRpm(rpm) => {
                let w: Vec<f64> = rpm
                    .iter()
                    .map(|&n| rpm_to_wheel_rad_s(n, robot.gear_ratio))
                    .collect();
                Self::WheelSpeeds(w).command(robot)
            }
            Self::BodyTwist(t) => Self::twist_command(robot, *t),
            Self::Unicycle { v, omega } => Self::twist_command(robot, Twist::new(*v, 0.0, *omega)),
            Self::Controlled(_) | Self::Steered(_) => Command::default(),
        }
    }

    /// The command that produces `twist` on `robot`: wheel speeds from A.
    pub fn twist_command(robot: &Robot, twist: Twist) -> Command {
        Command {
            twist,
            wheel_speeds: robot
                .wheels
                .as_ref()
                .map_or_else(Vec::new, |m| m.wheels_from_twist(twist)),
            steering: Vec::new(),
        }
    }

    /// The kind of input (scenario key) this came from.
    pub fn kind(&self) -> InputKind {
        match self {
            Self::WheelSpeeds(_) => InputKind::WheelSpeeds,
            Self::MotorRpm(_) => InputKind::MotorRpm,
            Self::BodyTwist(_) => InputKind::BodyVelocity,
            Self::Unicycle { .. } => InputKind::Unicycle,
            Self::Controlled(c) => c.kind(),
            Self::Steered(super::steer::SteeredMotion::Car { .. }) => InputKind::Car,
            Self::Steered(super::steer::SteeredMotion::Synchro { .. }) => InputKind::Synchro,
            Self::Steered(super::steer::SteeredMotion::Body(_)) => InputKind::BodyVelocity,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_kinds_keep_their_scenario_keys() {
        let robot = Robot::differential(0.1, 0.25).unwrap();
        let inputs = [
            SegmentInput::WheelSpeeds(vec![1.0, 1.0]),
            SegmentInput::MotorRpm(vec![1.0, 1.0]),
            SegmentInput::BodyTwist(Twist::default()),
            SegmentInput::Unicycle { v: 0.0, omega: 0.0 },
        ];
        let keys: Vec<_> = inputs.iter().map(|i| i.kind().key()).collect();
        assert_eq!(
            keys,
            ["wheel_speeds", "motor_rpm", "body_velocity", "unicycle"]
        );
        assert!(inputs.iter().all(|i| i.constant(&robot).is_some()));
        let closed_loop = [
            (InputKind::Reference, "reference"),
            (InputKind::Profile, "profile"),
            (InputKind::Pursuit, "pursuit"),
            (InputKind::GoTo, "goto"),
            (InputKind::Pwm, "pwm"),
        ];
        for (kind, key) in closed_loop {
            assert_eq!(kind.key(), key);
        }
    }

    #[test]
    fn every_kind_is_listed_once_with_its_own_key() {
        let keys: Vec<_> = InputKind::ALL.iter().map(InputKind::key).collect();
        assert_eq!(
            keys,
            [
                "wheel_speeds",
                "motor_rpm",
                "body_velocity",
                "unicycle",
                "reference",
                "profile",
                "pursuit",
                "goto",
                "pwm",
                "car",
                "synchro"
            ]
        );
    }

    #[test]
    fn unicycle_input_on_a_differential_robot_gives_wheel_speeds() {
        // v = 0.3, omega = 0.6 with a = 0.1, d = 0.25: left = (v - d omega)/a = 1.5,
        // right = (v + d omega)/a = 4.5.
        let robot = Robot::differential(0.1, 0.25).unwrap();
        let c = SegmentInput::Unicycle { v: 0.3, omega: 0.6 }
            .constant(&robot)
            .unwrap();
        assert!((c.wheel_speeds[0] - 1.5).abs() < 1e-12);
        assert!((c.wheel_speeds[1] - 4.5).abs() < 1e-12);
        assert_eq!(c.twist, Twist::new(0.3, 0.0, 0.6));
    }

    #[test]
    fn motor_rpm_goes_through_the_gear() {
        let robot = Robot::differential(0.05, 0.1345)
            .unwrap()
            .with_gear_ratio(15.0);
        let c = SegmentInput::MotorRpm(vec![300.0, 300.0])
            .constant(&robot)
            .unwrap();
        // 300 rpm / 15 = 20 rpm at the wheel = 2.0944 rad/s; u = a * that = 0.10472 m/s.
        assert!((c.wheel_speeds[0] - 2.0943951023931953).abs() < 1e-12);
        assert!((c.twist.u - 0.10471975511965977).abs() < 1e-12);
        assert_eq!(c.twist.r, 0.0);
    }
}
