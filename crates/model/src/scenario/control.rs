//! Checks and builds the closed-loop segment inputs: `profile`, `pursuit`, `goto`, and
//! `reference` through [`super::reference`].
//!
//! Given a segment's table, the robot and `dt`; it must not know the other inputs, the segment
//! list or how the controllers run.

use std::ops::Range;

use super::check::{finite, not_negative};
use super::error::{Located, ScenarioError};
use super::file::{GotoFile, ProfileFile, PursuitFile, S, SegmentFile};
use super::input::ClosedLoop;
use crate::control::drive::{Motion, ProfileDrive, Pursuit};
use crate::control::goto::{GoToInput, GoToPose};
use crate::control::profile::{Profile, Trapezoid};
use crate::control::pure_pursuit::{PurePursuit, PursuitError};
use crate::kinematics::{Pose, Robot, SegmentInput, Twist};

type R<T> = Result<T, ScenarioError>;

/// [`super::check::positive`], for quantities whose unit the key's documentation gives.
pub(super) fn positive(loc: &Located, v: &S<f64>, key: &str) -> R<f64> {
    super::check::positive(loc, v, key, "")
}

/// A key the input requires; `what` says what it holds.
pub(super) fn need<'a, T>(
    loc: &Located,
    v: &'a Option<T>,
    span: Range<usize>,
    key: &str,
    what: &str,
) -> R<&'a T> {
    v.as_ref().ok_or_else(|| {
        loc.at(
            span,
            key,
            format!(
                "missing `{}` ({what})",
                key.rsplit('.').next().unwrap_or(key)
            ),
        )
    })
}

/// The robot must be able to turn and drive forward (every kind can; a rank-1 custom robot may not).
pub(super) fn check_reach(
    loc: &Located,
    robot: &Robot,
    span: Range<usize>,
    key: &str,
    twist: Twist,
) -> R<()> {
    let miss = robot.infeasible_part(twist);
    if miss.to_vec().length() > 1e-9 {
        return Err(loc.at(
            span,
            key,
            format!(
                "robot kind `{}` cannot produce the motion this needs (rank {})",
                robot.kind.name(),
                robot.rank()
            ),
        ));
    }
    Ok(())
}

/// The optional `max_wheel_speed`, positive, on a robot with wheels.
pub(super) fn wheel_limit(
    loc: &Located,
    robot: &Robot,
    s: &SegmentFile,
    key: &str,
) -> R<Option<f64>> {
    match &s.max_wheel_speed {
        None => Ok(None),
        Some(v) if robot.wheel_count() == 0 => Err(loc.at(
            v.span(),
            key,
            format!("robot kind `{}` has no wheels to limit", robot.kind.name()),
        )),
        Some(v) => positive(loc, v, key).map(Some),
    }
}

fn profile(loc: &Located, p: &ProfileFile, span: Range<usize>, key: &str) -> R<(Profile, Motion)> {
    let k = |f: &str| format!("{key}.{f}");
    let (distance, motion, scale) = match (&p.distance, &p.rotation_deg, &p.rotation_rad) {
        (Some(d), None, None) => (d, Motion::Straight, 1.0),
        (None, Some(d), None) => (d, Motion::Rotation, std::f64::consts::PI / 180.0),
        (None, None, Some(d)) => (d, Motion::Rotation, 1.0),
        _ => {
            return Err(loc.at(
                span,
                key,
                "give one of `distance` (m), `rotation_deg` or `rotation_rad`",
            ));
        }
    };
    let which = if p.distance.is_some() {
        "distance"
    } else if p.rotation_deg.is_some() {
        "rotation_deg"
    } else {
        "rotation_rad"
    };
    let t = Trapezoid {
        distance: finite(loc, distance, &k(which))? * scale,
        accel: positive(loc, &p.accel, &k("accel"))? * scale,
        decel: positive(loc, &p.decel, &k("decel"))?.abs() * scale,
        max_speed: positive(loc, &p.max_speed, &k("max_speed"))? * scale,
    };
    let planned = t
        .plan()
        .map_err(|e| loc.at(distance.span(), key, format!("unreachable profile: {e}")))?;
    Ok((planned, motion))
}

fn pursuit_error(loc: &Located, e: PursuitError, span: Range<usize>, key: &str) -> ScenarioError {
    loc.at(span, key, e.to_string())
}

/// The closed-loop input `input` of segment `index` (whose table is `s`) and, for a profile,
/// the steps it needs.
pub(super) fn resolve(
    loc: &Located,
    robot: &Robot,
    dt: f64,
    index: usize,
    s: &SegmentFile,
    input: ClosedLoop,
    steps: Option<usize>,
) -> R<(SegmentInput, Option<usize>)> {
    let key = |f: &str| format!("segment[{index}].{f}");
    match input {
        ClosedLoop::Reference(r) => Ok((
            super::reference::input(loc, robot, dt, s, r, steps, &key)?,
            None,
        )),
        ClosedLoop::Profile(p) => profile_input(loc, robot, dt, p, &key),
        ClosedLoop::Pursuit(p) => Ok((pursuit_input(loc, robot, s, p, &key)?, None)),
        ClosedLoop::GoTo(g) => Ok((goto_input(loc, robot, s, g, &key)?, None)),
    }
}

/// A trapezoidal profile, straight or in place, and the steps it takes.
fn profile_input(
    loc: &Located,
    robot: &Robot,
    dt: f64,
    p: &S<ProfileFile>,
    key: &dyn Fn(&str) -> String,
) -> R<(SegmentInput, Option<usize>)> {
    let (planned, motion) = profile(loc, p.get_ref(), p.span(), &key("profile"))?;
    let twist = if motion == Motion::Straight {
        Twist::new(1.0, 0.0, 0.0)
    } else {
        Twist::new(0.0, 0.0, 1.0)
    };
    check_reach(loc, robot, p.span(), &key("profile"), twist)?;
    let need = (planned.total_time() / dt - 1e-9).ceil().max(1.0) as usize;
    Ok((
        SegmentInput::Controlled(Box::new(ProfileDrive {
            profile: planned,
            motion,
        })),
        Some(need),
    ))
}

/// Pure pursuit along waypoints, with an optional trapezoidal speed profile.
fn pursuit_input(
    loc: &Located,
    robot: &Robot,
    s: &SegmentFile,
    p: &S<PursuitFile>,
    key: &dyn Fn(&str) -> String,
) -> R<SegmentInput> {
    let f = p.get_ref();
    let k = |x: &str| key(&format!("pursuit.{x}"));
    check_reach(
        loc,
        robot,
        p.span(),
        &key("pursuit"),
        Twist::new(1.0, 0.0, 1.0),
    )?;
    let wps = super::reference::points(loc, &f.waypoints, &k("waypoints"))?;
    let goal_radius = match &f.goal_radius {
        Some(r) => not_negative(loc, r, &k("goal_radius"))?,
        None => 0.0,
    };
    let pp = PurePursuit::new(
        wps,
        *f.lookahead.get_ref(),
        *f.speed.get_ref(),
        *f.max_angular_speed.get_ref(),
        goal_radius,
    )
    .map_err(|e| {
        let (span, which) = match e {
            PursuitError::TooFewWaypoints(_)
            | PursuitError::NonFiniteWaypoint { .. }
            | PursuitError::ZeroLengthPath => (f.waypoints.span(), "waypoints"),
            PursuitError::InvalidLookahead(_) => (f.lookahead.span(), "lookahead"),
            PursuitError::InvalidDesiredSpeed(_) => (f.speed.span(), "speed"),
            PursuitError::InvalidMaxAngularSpeed(_) => {
                (f.max_angular_speed.span(), "max_angular_speed")
            }
            PursuitError::InvalidGoalRadius(_) => (
                f.goal_radius.as_ref().map_or(p.span(), S::span),
                "goal_radius",
            ),
        };
        pursuit_error(loc, e, span, &k(which))
    })?;
    let speed_profile = match (&f.accel, &f.decel) {
        (None, None) => None,
        (Some(a), Some(d)) => {
            let t = Trapezoid {
                distance: pp.path_length(),
                accel: positive(loc, a, &k("accel"))?,
                decel: positive(loc, d, &k("decel"))?,
                max_speed: pp.desired_speed,
            };
            Some(t.plan().map_err(|e| {
                loc.at(
                    a.span(),
                    k("accel"),
                    format!("unreachable speed profile: {e}"),
                )
            })?)
        }
        _ => {
            return Err(loc.at(
                p.span(),
                key("pursuit"),
                "give both `accel` and `decel` to profile the speed, or neither",
            ));
        }
    };
    let limit = wheel_limit(loc, robot, s, &key("max_wheel_speed"))?;
    Ok(SegmentInput::Controlled(Box::new(Pursuit::new(
        pp,
        speed_profile,
        limit,
    ))))
}

/// Go to a pose: pursuit of the goal with a speed profile.
fn goto_input(
    loc: &Located,
    robot: &Robot,
    s: &SegmentFile,
    g: &S<GotoFile>,
    key: &dyn Fn(&str) -> String,
) -> R<SegmentInput> {
    let f = g.get_ref();
    let k = |x: &str| key(&format!("goto.{x}"));
    check_reach(
        loc,
        robot,
        g.span(),
        &key("goto"),
        Twist::new(1.0, 0.0, 1.0),
    )?;
    let goal_radius = match &f.goal_radius {
        Some(r) => not_negative(loc, r, &k("goal_radius"))?,
        None => 0.0,
    };
    // Fields are checked in this order, so the first bad one is the one reported.
    let goto = GoToPose::new(GoToInput {
        goal: Pose::new(
            finite(loc, &f.x, &k("x"))?,
            finite(loc, &f.y, &k("y"))?,
            finite(loc, &f.psi_deg, &k("psi_deg"))?.to_radians(),
        ),
        lookahead: positive(loc, &f.lookahead, &k("lookahead"))?,
        accel: positive(loc, &f.accel, &k("accel"))?,
        decel: positive(loc, &f.decel, &k("decel"))?,
        speed: positive(loc, &f.speed, &k("speed"))?,
        max_angular_speed: positive(loc, &f.max_angular_speed, &k("max_angular_speed"))?,
        goal_radius,
        max_wheel_speed: wheel_limit(loc, robot, s, &key("max_wheel_speed"))?,
    });
    Ok(SegmentInput::Controlled(Box::new(goto)))
}
