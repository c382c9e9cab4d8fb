//! Checks and builds the closed-loop segment inputs: `reference`, `profile`, `pursuit`, `goto`.
//!
//! Given a segment's table, the robot and `dt`; it must not know the other inputs, the segment
//! list or how the controllers run.

use std::ops::Range;

use glam::{DVec2, DVec3};

use super::check::not_negative;
use super::error::{Located, ScenarioError};
use super::file::{GotoFile, ProfileFile, PursuitFile, ReferenceFile, S, SegmentFile};
use crate::control::drive::{GoToInput, GoToPose, Motion, ProfileDrive, Pursuit, Tracking};
use crate::control::profile::Trapezoid;
use crate::control::pure_pursuit::{PurePursuit, PursuitError};
use crate::control::reference::{Formula, Reference, ReferenceError, Shape};
use crate::kinematics::{Pose, Robot, SegmentInput, Twist};

type R<T> = Result<T, ScenarioError>;

/// [`super::check::positive`], for quantities whose unit the key's documentation gives.
fn positive(loc: &Located, v: &S<f64>, key: &str) -> R<f64> {
    super::check::positive(loc, v, key, "")
}

fn need<'a, T>(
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

fn formula(loc: &Located, v: &S<String>, key: &str) -> R<Formula> {
    Formula::parse(v.get_ref()).map_err(|e| loc.at(v.span(), key, e.to_string()))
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

fn wheel_limit(loc: &Located, robot: &Robot, s: &SegmentFile, key: &str) -> R<Option<f64>> {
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

/// A reference given as formulas x(t), y(t) and optionally psi(t) and all three rates.
fn formula_shape(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<Shape> {
    let k = |f: &str| format!("{key}.{f}");
    let x = formula(
        loc,
        need(
            loc,
            &r.x,
            span.clone(),
            &k("x"),
            "a formula in t, or give `shape`",
        )?,
        &k("x"),
    )?;
    let y = formula(
        loc,
        need(loc, &r.y, span.clone(), &k("y"), "a formula in t")?,
        &k("y"),
    )?;
    let psi = r
        .psi
        .as_ref()
        .map(|p| formula(loc, p, &k("psi")))
        .transpose()?;
    let rates = match (&r.x_dot, &r.y_dot, &r.psi_dot) {
            (None, None, None) => None,
            (Some(a), Some(b), Some(c)) if psi.is_some() => Some([formula(loc, a, &k("x_dot"))?, formula(loc, b, &k("y_dot"))?, formula(loc, c, &k("psi_dot"))?]),
            _ => return Err(loc.at(span, key, "give all of psi, x_dot, y_dot and psi_dot, or no rates (they are then taken numerically)")),
        };
    Ok(Shape::Formula { x, y, psi, rates })
}

/// A closed shape's `period`, seconds per lap.
fn period(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<f64> {
    let k = format!("{key}.period");
    positive(loc, need(loc, &r.period, span, &k, "seconds per lap")?, &k)
}

fn circle_shape(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<Shape> {
    let k = |f: &str| format!("{key}.{f}");
    let radius = positive(
        loc,
        need(loc, &r.radius, span.clone(), &k("radius"), "m")?,
        &k("radius"),
    )?;
    let sign = if r.clockwise.unwrap_or(false) {
        -1.0
    } else {
        1.0
    };
    Ok(Shape::Circle {
        center: DVec2::from(r.center.unwrap_or([0.0, 0.0])),
        radius,
        omega: sign * std::f64::consts::TAU / period(loc, r, span, key)?,
        phase: r.start_angle_deg.unwrap_or(0.0).to_radians(),
    })
}

fn figure8_shape(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<Shape> {
    let k = |f: &str| format!("{key}.{f}");
    let size = positive(
        loc,
        need(loc, &r.size, span.clone(), &k("size"), "half-width in m")?,
        &k("size"),
    )?;
    Ok(Shape::FigureEight {
        center: DVec2::from(r.center.unwrap_or([0.0, 0.0])),
        size,
        omega: std::f64::consts::TAU / period(loc, r, span, key)?,
    })
}

fn polyline_shape(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<Shape> {
    let k = |f: &str| format!("{key}.{f}");
    let pts = need(loc, &r.points, span.clone(), &k("points"), "[[x, y], ...]")?;
    if pts.get_ref().len() < 2 {
        return Err(loc.at(
            pts.span(),
            k("points"),
            format!(
                "a polyline needs at least two points, got {}",
                pts.get_ref().len()
            ),
        ));
    }
    let speed = positive(
        loc,
        need(loc, &r.speed, span, &k("speed"), "m/s")?,
        &k("speed"),
    )?;
    Ok(Shape::Polyline {
        points: pts.get_ref().iter().map(|p| DVec2::from(*p)).collect(),
        speed,
    })
}

fn shape(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<Shape> {
    let k = |f: &str| format!("{key}.{f}");
    let Some(name) = &r.shape else {
        return formula_shape(loc, r, span, key);
    };
    match name.get_ref().as_str() {
        "circle" => circle_shape(loc, r, span, key),
        "line" => Ok(Shape::Line {
            start: DVec2::from(r.start.unwrap_or([0.0, 0.0])),
            velocity: DVec2::from(*need(
                loc,
                &r.velocity,
                span,
                &k("velocity"),
                "[vx, vy] in m/s",
            )?),
        }),
        "figure8" => figure8_shape(loc, r, span, key),
        "polyline" => polyline_shape(loc, r, span, key),
        other => {
            let valid: Vec<String> = ["circle", "line", "figure8", "polyline"]
                .iter()
                .map(|s| s.to_string())
                .collect();
            let hint = super::error::closest(other, &valid)
                .map_or(String::new(), |b| format!("; did you mean `{b}`?"));
            Err(loc.at(name.span(), k("shape"), format!("unknown shape `{other}`{hint} (circle, line, figure8, polyline, or formulas x, y, psi)")))
        }
    }
}

fn profile(
    loc: &Located,
    p: &ProfileFile,
    span: Range<usize>,
    key: &str,
) -> R<(Trapezoid, Motion)> {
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
    let t = Trapezoid {
        distance: *distance.get_ref() * scale,
        accel: positive(loc, &p.accel, &k("accel"))? * scale,
        decel: positive(loc, &p.decel, &k("decel"))?.abs() * scale,
        max_speed: positive(loc, &p.max_speed, &k("max_speed"))? * scale,
    };
    t.plan()
        .map_err(|e| loc.at(distance.span(), key, format!("unreachable profile: {e}")))?;
    Ok((t, motion))
}

fn pursuit_error(loc: &Located, e: PursuitError, span: Range<usize>, key: &str) -> ScenarioError {
    loc.at(span, key, e.to_string())
}

/// The input of a closed-loop segment and, for a profile, the steps it needs.
pub fn resolve(
    loc: &Located,
    robot: &Robot,
    dt: f64,
    index: usize,
    s: &SegmentFile,
    steps: Option<usize>,
) -> R<(SegmentInput, Option<usize>)> {
    let key = |f: &str| format!("segment[{index}].{f}");
    if let Some(r) = &s.reference {
        let input = reference_input(loc, robot, dt, s, r, steps, &key)?;
        return Ok((input, None));
    }
    if let Some(p) = &s.profile {
        return profile_input(loc, robot, dt, p, &key);
    }
    if let Some(p) = &s.pursuit {
        return Ok((pursuit_input(loc, robot, s, p, &key)?, None));
    }
    let g = s.goto.as_ref().expect("one closed-loop input is present");
    Ok((goto_input(loc, robot, s, g, &key)?, None))
}

/// A reference to track, evaluated over the whole segment up front.
fn reference_input(
    loc: &Located,
    robot: &Robot,
    dt: f64,
    s: &SegmentFile,
    r: &S<ReferenceFile>,
    steps: Option<usize>,
    key: &dyn Fn(&str) -> String,
) -> R<SegmentInput> {
    let sh = shape(loc, r.get_ref(), r.span(), &key("reference"))?;
    let gains = match &s.gain {
        None => DVec3::ZERO,
        Some(g) => {
            let v = DVec3::from(*g.get_ref());
            if !v.is_finite() || v.min_element() < 0.0 {
                return Err(loc.at(
                    g.span(),
                    key("gain"),
                    "gains must be finite and not negative",
                ));
            }
            v
        }
    };
    let limit = wheel_limit(loc, robot, s, &key("max_wheel_speed"))?;
    let mut reference =
        Reference::new(sh).map_err(|e| loc.at(r.span(), key("reference"), e.to_string()))?;
    // Evaluate the whole segment now: a formula that gives NaN is bad input, not a crash later.
    let n = steps.unwrap_or(0);
    let stride = (n / 20_000).max(1);
    for k in (0..=n).step_by(stride) {
        if let Err(e) = reference.eval(k as f64 * dt) {
            let r_file = r.get_ref();
            let span = match &e {
                ReferenceError::NotFinite { formula, .. }
                | ReferenceError::Eval { formula, .. } => [
                    &r_file.x,
                    &r_file.y,
                    &r_file.psi,
                    &r_file.x_dot,
                    &r_file.y_dot,
                    &r_file.psi_dot,
                ]
                .into_iter()
                .flatten()
                .find(|f| f.get_ref() == formula)
                .map_or(r.span(), S::span),
                _ => r.span(),
            };
            return Err(loc.at(span, key("reference"), e.to_string()));
        }
    }
    let tracking = Tracking::new(
        Reference::new(reference.shape.clone()).expect("checked above"),
        gains,
        limit,
        0.0,
    );
    Ok(SegmentInput::Controlled(Box::new(tracking)))
}

/// A trapezoidal profile, straight or in place, and the steps it takes.
fn profile_input(
    loc: &Located,
    robot: &Robot,
    dt: f64,
    p: &S<ProfileFile>,
    key: &dyn Fn(&str) -> String,
) -> R<(SegmentInput, Option<usize>)> {
    let (t, motion) = profile(loc, p.get_ref(), p.span(), &key("profile"))?;
    let twist = if motion == Motion::Straight {
        Twist::new(1.0, 0.0, 0.0)
    } else {
        Twist::new(0.0, 0.0, 1.0)
    };
    check_reach(loc, robot, p.span(), &key("profile"), twist)?;
    let planned = t.plan().expect("checked above");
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
    let wps: Vec<DVec2> = f
        .waypoints
        .get_ref()
        .iter()
        .map(|w| DVec2::from(*w))
        .collect();
    let goal_radius = f.goal_radius.as_ref().map_or(0.0, |g| *g.get_ref());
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
    if ![f.x, f.y, f.psi_deg].iter().all(|v| v.is_finite()) {
        return Err(loc.at(g.span(), key("goto"), "the goal pose must be finite"));
    }
    let goal_radius = match &f.goal_radius {
        Some(r) => not_negative(loc, r, &k("goal_radius"))?,
        None => 0.0,
    };
    // Fields are checked in this order, so the first bad one is the one reported.
    let goto = GoToPose::new(GoToInput {
        goal: Pose::new(f.x, f.y, f.psi_deg.to_radians()),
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
