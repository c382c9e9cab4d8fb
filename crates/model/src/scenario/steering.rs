//! Inputs of robots whose wheels steer: `steering_deg` and `steering_rate_deg_s` (one value
//! per steerable wheel, beside the driven wheels' speeds), `car = [v, steer_deg]` for
//! Ackermann and bicycle robots, `synchro = [v, steer_deg]` for synchro drives, and
//! `body_velocity` on a robot with steerable wheels (each wheel turned and driven by inverse
//! kinematics). Checked against the robot; nothing here steps or draws.

use std::ops::Range;

use super::check::{all_finite, numbers};
use super::error::{Located, ScenarioError};
use super::file::{S, SegmentFile};
use crate::kinematics::robot::Steering;
use crate::kinematics::steer::{SteeredMotion, SteeringInput};
use crate::kinematics::{InputKind, Robot, SegmentInput, Twist};

type R<T> = Result<T, ScenarioError>;

/// The inputs a segment of a robot with steerable wheels may have besides these modifiers.
pub(super) const STEERED_INPUTS: &[InputKind] = &[
    InputKind::WheelSpeeds,
    InputKind::MotorRpm,
    InputKind::BodyVelocity,
    InputKind::Car,
    InputKind::Synchro,
];

/// The inputs that set the steering angles themselves (by inverse kinematics), so they take no
/// `steering_deg` or `steering_rate_deg_s`.
fn sets_steering(kind: InputKind) -> bool {
    matches!(
        kind,
        InputKind::Car | InputKind::Synchro | InputKind::BodyVelocity
    )
}

/// `steering_deg` or `steering_rate_deg_s` of one segment (`key` names it in errors), for the
/// input `input` (None: the segment only steers).
pub(super) fn steering(
    loc: &Located,
    robot: &Robot,
    s: &SegmentFile,
    key: &dyn Fn(&str) -> String,
    input: Option<InputKind>,
) -> R<SteeringInput> {
    // `held`: angles held over the segment, else rates.
    let (values, name, unit, held) = match (&s.steering_deg, &s.steering_rate_deg_s) {
        (None, None) => return Ok(SteeringInput::Keep),
        (Some(_), Some(r)) => {
            return Err(loc.at(
                r.span(),
                key("steering_rate_deg_s"),
                "give either `steering_deg` (angles held) or `steering_rate_deg_s` (turning), not both",
            ));
        }
        (Some(v), None) => (v, "steering_deg", "deg", true),
        (None, Some(v)) => (v, "steering_rate_deg_s", "deg/s", false),
    };
    let n = robot.steerable_count();
    if n == 0 {
        return Err(loc.at(
            values.span(),
            key(name),
            format!(
                "robot kind `{}` has no steerable wheels to turn",
                robot.kind.name()
            ),
        ));
    }
    // Coupled steering turns its wheels together, by its own input: angles given wheel by
    // wheel would break the coupling (two front wheels of a car at angles Ackermann's
    // geometry does not give). A bicycle's single front wheel is its one steering input.
    if robot.steering != Steering::Independent && n > 1 {
        let own = if robot.steering == Steering::Synchro {
            "synchro = [v, steer_deg]"
        } else {
            "car = [v, steer_deg]"
        };
        return Err(loc.at(
            values.span(),
            key(name),
            format!(
                "robot kind `{}` steers its {n} steerable wheels together, so they take no angle or rate each: steer it with `{own}` (its inputs: {own}, or wheel_speeds or motor_rpm with the steering held)",
                robot.kind.name()
            ),
        ));
    }
    if let Some(k) = input.filter(|k| sets_steering(*k)) {
        return Err(loc.at(
            values.span(),
            key(name),
            format!(
                "`{}` sets the steering angles itself: drop `{name}`",
                k.key()
            ),
        ));
    }
    if values.get_ref().len() != n {
        return Err(loc.at(
            values.span(),
            key(name),
            format!(
                "one value ({unit}) per steerable wheel: robot kind `{}` has {n} ({}), but {} were given",
                robot.kind.name(),
                robot.steerable_names().join(", "),
                values.get_ref().len()
            ),
        ));
    }
    all_finite(loc, values.get_ref(), values.span(), &key(name))?;
    let radians: Vec<f64> = values.get_ref().iter().map(|v| v.to_radians()).collect();
    Ok(if held {
        SteeringInput::Hold(radians)
    } else {
        SteeringInput::Rate(radians)
    })
}

/// `car = [v, steer_deg]` (`kind` is [`InputKind::Car`]) or `synchro = [v, steer_deg]`
/// (any other `kind`).
pub(super) fn motion(
    loc: &Located,
    robot: &Robot,
    v: &S<Vec<f64>>,
    key: &str,
    kind: InputKind,
) -> R<SegmentInput> {
    let [speed, steer_deg] = numbers(loc, v, key, "[v (m/s), steering angle (deg)]")?;
    let steer = steer_deg.to_radians();
    let car = kind == InputKind::Car;
    let fits = match robot.steering {
        Steering::Ackermann { .. } => car,
        Steering::Synchro => !car,
        Steering::Independent => false,
    };
    if !fits {
        return Err(loc.at(
            v.span(),
            key,
            format!(
                "`{}` drives a {} robot, not robot kind `{}`",
                kind.key(),
                if car {
                    "car-like (`bicycle` or `ackermann`)"
                } else {
                    "`synchro`"
                },
                robot.kind.name()
            ),
        ));
    }
    if car && steer_deg.abs() >= 90.0 {
        return Err(loc.at(
            v.span(),
            key,
            format!("a car's steering angle must be between -90 and 90 degrees (got {steer_deg})"),
        ));
    }
    Ok(SegmentInput::Steered(if car {
        SteeredMotion::Car { v: speed, steer }
    } else {
        SteeredMotion::Synchro { v: speed, steer }
    }))
}

/// `body_velocity` on a robot with steerable wheels: the steerable wheels turn to it, and
/// the fixed ones must allow it.
pub(super) fn body(
    loc: &Located,
    robot: &Robot,
    twist: Twist,
    span: Range<usize>,
    key: &str,
) -> R<SegmentInput> {
    if !matches!(robot.steering, Steering::Independent) {
        return Err(loc.at(
            span,
            key,
            format!(
                "robot kind `{}` steers its wheels together: drive it with `{}`",
                robot.kind.name(),
                if robot.steering == Steering::Synchro {
                    "synchro = [v, steer_deg]"
                } else {
                    "car = [v, steer_deg]"
                }
            ),
        ));
    }
    let fixed = robot.wheels.as_ref().map_or(&[][..], |m| &m.wheels[..]);
    for w in fixed
        .iter()
        .filter(|w| w.kind.has_no_slip() && !w.kind.is_steered())
    {
        let n = w.no_slip_row_at(w.mount_angle);
        let sideways = n[0] * twist.u + n[1] * twist.v + n[2] * twist.r;
        if sideways.abs() > 1e-9 * twist.to_vec().abs().max_element().max(1.0) {
            return Err(loc.at(
                span,
                key,
                format!(
                    "the fixed wheel `{}` would slide sideways at {sideways:.6} m/s: this twist is out of the robot's reach",
                    w.name
                ),
            ));
        }
    }
    Ok(SegmentInput::Steered(SteeredMotion::Body(twist)))
}
