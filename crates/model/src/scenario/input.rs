//! A segment's one input, typed: which of the input keys of a `[[segment]]` table it is, with
//! its value as written (and its span). The table is read by serde into [`SegmentFile`], one
//! optional field per key; [`Input::of`] turns those fields into one [`Input`], the only place
//! where a field is matched to its kind. Everything after it matches on the enum, and names a
//! kind in messages by [`InputKind::key`].
//!
//! It knows which keys are inputs and which modifiers (`gain`, `max_wheel_speed`, `duration`)
//! each takes; it must not check the values themselves (that is `segment`, `control`,
//! `reference` and `steering`) nor know the robot.

use std::ops::Range;

use super::error::{Located, ScenarioError};
use super::file::{GotoFile, ProfileFile, PursuitFile, ReferenceFile, S, SegmentFile};
use crate::kinematics::InputKind;

/// The input of one segment, as written.
#[derive(Clone, Copy, Debug)]
pub(super) enum Input<'a> {
    /// Values held over the segment.
    Open(OpenLoop<'a>),
    /// A controller's table (built in [`super::control`]).
    Closed(ClosedLoop<'a>),
}

/// The inputs held over the whole segment (checked in [`super::segment`] and
/// [`super::steering`]); each is a list of numbers.
#[derive(Clone, Copy, Debug)]
pub(super) enum OpenLoop<'a> {
    /// `wheel_speeds`: one speed (rad/s) per driven wheel.
    WheelSpeeds(&'a S<Vec<f64>>),
    /// `motor_rpm`: one motor speed (rpm) per driven wheel.
    MotorRpm(&'a S<Vec<f64>>),
    /// `body_velocity = [u, v, r]`.
    BodyVelocity(&'a S<Vec<f64>>),
    /// `unicycle = [v, omega]`.
    Unicycle(&'a S<Vec<f64>>),
    /// `pwm = [left, right]`, in percent, through the grey-box model.
    Pwm(&'a S<Vec<f64>>),
    /// `car = [v, steer_deg]`.
    Car(&'a S<Vec<f64>>),
    /// `synchro = [v, steer_deg]`.
    Synchro(&'a S<Vec<f64>>),
}

/// The inputs that a controller turns into wheel speeds, step by step; their `duration` is a
/// time limit (a profile's may be left out).
#[derive(Clone, Copy, Debug)]
pub(super) enum ClosedLoop<'a> {
    /// `reference`: a trajectory to track.
    Reference(&'a S<ReferenceFile>),
    /// `profile`: a trapezoidal motion profile.
    Profile(&'a S<ProfileFile>),
    /// `pursuit`: pure pursuit along waypoints.
    Pursuit(&'a S<PursuitFile>),
    /// `goto`: a path planned to a goal pose.
    GoTo(&'a S<GotoFile>),
}

impl<'a> OpenLoop<'a> {
    pub fn kind(&self) -> InputKind {
        match self {
            Self::WheelSpeeds(_) => InputKind::WheelSpeeds,
            Self::MotorRpm(_) => InputKind::MotorRpm,
            Self::BodyVelocity(_) => InputKind::BodyVelocity,
            Self::Unicycle(_) => InputKind::Unicycle,
            Self::Pwm(_) => InputKind::Pwm,
            Self::Car(_) => InputKind::Car,
            Self::Synchro(_) => InputKind::Synchro,
        }
    }

    /// The numbers as written.
    pub fn values(&self) -> &'a S<Vec<f64>> {
        match self {
            Self::WheelSpeeds(v)
            | Self::MotorRpm(v)
            | Self::BodyVelocity(v)
            | Self::Unicycle(v)
            | Self::Pwm(v)
            | Self::Car(v)
            | Self::Synchro(v) => v,
        }
    }
}

impl ClosedLoop<'_> {
    pub fn kind(&self) -> InputKind {
        match self {
            Self::Reference(_) => InputKind::Reference,
            Self::Profile(_) => InputKind::Profile,
            Self::Pursuit(_) => InputKind::Pursuit,
            Self::GoTo(_) => InputKind::GoTo,
        }
    }

    pub fn span(&self) -> Range<usize> {
        match self {
            Self::Reference(v) => v.span(),
            Self::Profile(v) => v.span(),
            Self::Pursuit(v) => v.span(),
            Self::GoTo(v) => v.span(),
        }
    }
}

impl<'a> Input<'a> {
    /// Every input key the table has, in the order of [`InputKind::ALL`] (the order in which
    /// "a segment takes one input" names two of them). The one mapping from fields to kinds.
    fn all_of(s: &'a SegmentFile) -> Vec<Self> {
        use ClosedLoop as C;
        use OpenLoop as O;
        [
            s.wheel_speeds
                .as_ref()
                .map(|v| Self::Open(O::WheelSpeeds(v))),
            s.motor_rpm.as_ref().map(|v| Self::Open(O::MotorRpm(v))),
            s.body_velocity
                .as_ref()
                .map(|v| Self::Open(O::BodyVelocity(v))),
            s.unicycle.as_ref().map(|v| Self::Open(O::Unicycle(v))),
            s.reference.as_ref().map(|v| Self::Closed(C::Reference(v))),
            s.profile.as_ref().map(|v| Self::Closed(C::Profile(v))),
            s.pursuit.as_ref().map(|v| Self::Closed(C::Pursuit(v))),
            s.goto.as_ref().map(|v| Self::Closed(C::GoTo(v))),
            s.pwm.as_ref().map(|v| Self::Open(O::Pwm(v))),
            s.car.as_ref().map(|v| Self::Open(O::Car(v))),
            s.synchro.as_ref().map(|v| Self::Open(O::Synchro(v))),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// The one input of segment `index` (from 0, as in sweep keys; `span` is its whole table). None: a segment
    /// without one, which only `steers_only` allows (it turns the wheels and nothing else).
    pub fn of(
        loc: &Located,
        s: &'a SegmentFile,
        index: usize,
        span: Range<usize>,
        steers_only: bool,
    ) -> Result<Option<Self>, ScenarioError> {
        match Self::all_of(s).as_slice() {
            [] if steers_only => Ok(None),
            [] => Err(loc.at(
                span,
                format!("segment[{index}]"),
                format!("needs one input: {}", one_of(&InputKind::ALL)),
            )),
            [one] => Ok(Some(*one)),
            [first, second, ..] => Err(loc.at(
                second.span(),
                format!("segment[{index}].{}", second.key()),
                format!(
                    "a segment takes one input, but it has both `{}` and `{}`",
                    first.key(),
                    second.key()
                ),
            )),
        }
    }

    pub fn kind(&self) -> InputKind {
        match self {
            Self::Open(o) => o.kind(),
            Self::Closed(c) => c.kind(),
        }
    }

    /// The scenario key, as messages name it.
    pub fn key(&self) -> &'static str {
        self.kind().key()
    }

    /// Where the input's value is written.
    pub fn span(&self) -> Range<usize> {
        match self {
            Self::Open(o) => o.values().span(),
            Self::Closed(c) => c.span(),
        }
    }

    pub fn is_closed_loop(&self) -> bool {
        matches!(self, Self::Closed(_))
    }

    /// Whether the segment may leave out `duration` (a profile then takes its own length).
    pub fn needs_duration(&self) -> bool {
        !matches!(self, Self::Closed(ClosedLoop::Profile(_)))
    }

    /// Whether `gain` (feedback gains) tunes it.
    pub fn takes_gain(&self) -> bool {
        matches!(self, Self::Closed(ClosedLoop::Reference(_)))
    }

    /// Whether `max_wheel_speed` limits it.
    pub fn takes_max_wheel_speed(&self) -> bool {
        matches!(
            self,
            Self::Closed(ClosedLoop::Reference(_) | ClosedLoop::Pursuit(_) | ClosedLoop::GoTo(_))
        )
    }
}

/// `a, b or c`: the keys of `kinds`, for a message.
pub(super) fn one_of(kinds: &[InputKind]) -> String {
    let keys: Vec<&str> = kinds.iter().map(InputKind::key).collect();
    match keys.split_last() {
        None => String::new(),
        Some((last, [])) => (*last).to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

#[cfg(test)]
mod tests;
