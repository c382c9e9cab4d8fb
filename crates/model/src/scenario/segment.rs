//! The `[[segment]]` list: each segment's one input (typed once by [`super::input`]), its
//! duration in whole steps of `dt`, and the open-loop inputs (wheel speeds, motor rpm, body
//! twist, unicycle, PWM). Closed-loop inputs are built in [`super::control`].
//!
//! It checks segments against a robot, a time step and a PWM model it is given; it must not
//! know how those tables are read, nor run anything.

use std::ops::Range;

use super::check::{all_finite, numbers, positive, round_sig};
use super::control;
use super::dynamics::PwmModel;
use super::error::{Located, ScenarioError};
use super::file::{S, SegmentFile};
use super::input::{ClosedLoop, Input, OpenLoop};
use super::steering;
use crate::dynamics::drive::PwmDrive;
use crate::kinematics::robot::Steering;
use crate::kinematics::{InputKind, Robot, RobotKind, SegmentInput, SegmentPlan, Twist};

type R<T> = Result<T, ScenarioError>;

/// Most steps a scenario may ask for, over all segments. At the default four wheels a step
/// costs about 90 bytes in memory and 150 in the CSV, so the limit keeps a typo in `dt` or
/// `duration` from filling memory or disk.
pub const MAX_STEPS: usize = 5_000_000;

/// The `[[segment]]` array as written.
pub(super) type SegmentList = S<Vec<S<SegmentFile>>>;

/// What every segment is checked against.
pub(super) struct SegmentContext<'a> {
    pub loc: &'a Located<'a>,
    pub robot: &'a Robot,
    /// The time step, in seconds; durations must be whole multiples of it.
    pub dt: f64,
    /// The `[dynamics.model]` that `pwm` segments need.
    pub model: Option<&'a PwmModel>,
}

/// The `[[segment]]` list, which must hold at least one table.
pub(super) fn require<'a>(loc: &Located, list: &'a Option<SegmentList>) -> R<&'a SegmentList> {
    match list {
        Some(s) if !s.get_ref().is_empty() => Ok(s),
        Some(s) => Err(loc.at(s.span(), "segment", "the scenario has no segments: add a [[segment]] table with a duration and an input")),
        None => Err(loc.error(None, Some("segment".into()), format!("missing segments: add at least one [[segment]] table with a `duration` and one input ({})", super::input::one_of(&InputKind::ALL)))),
    }
}

/// Every segment's plan, in order, with at most [`MAX_STEPS`] steps in all.
pub(super) fn resolve_all(cx: &SegmentContext, segs: &SegmentList) -> R<Vec<SegmentPlan>> {
    let dt = cx.dt;
    let mut segments = Vec::with_capacity(segs.get_ref().len());
    let mut total = 0usize;
    for (i, seg) in segs.get_ref().iter().enumerate() {
        let plan = resolve(
            cx,
            &Seg {
                index: i,
                file: seg.get_ref(),
                span: seg.span(),
            },
        )?;
        total = total.saturating_add(plan.steps);
        if total > MAX_STEPS {
            let asked: f64 = segs
                .get_ref()
                .iter()
                .map(|s| s.get_ref().duration.as_ref().map_or(0.0, |d| *d.get_ref()) / dt)
                .sum::<f64>()
                .max(total as f64);
            let span = seg.get_ref().duration.as_ref().map_or(seg.span(), S::span);
            return Err(cx.loc.at(span, format!("segment[{i}].duration"), format!(
                "the scenario asks for about {asked:.3e} steps in all (dt = {dt:?} s), over the limit of {MAX_STEPS}; raise dt or shorten the segments"
            )));
        }
        segments.push(plan);
    }
    Ok(segments)
}

/// One `[[segment]]` table under check.
struct Seg<'a> {
    /// Position in the list, from 0 as in sweep keys (`segment[0].duration` is the first).
    index: usize,
    file: &'a SegmentFile,
    /// The whole table.
    span: Range<usize>,
}

impl Seg<'_> {
    fn key(&self, f: &str) -> String {
        format!("segment[{}].{f}", self.index)
    }
}

fn resolve(cx: &SegmentContext, seg: &Seg) -> R<SegmentPlan> {
    let steers_only = cx.robot.steerable_count() > 0
        && (seg.file.steering_deg.is_some() || seg.file.steering_rate_deg_s.is_some());
    let input = Input::of(cx.loc, seg.file, seg.index, seg.span.clone(), steers_only)?;
    let steering_input = steering::steering(
        cx.loc,
        cx.robot,
        seg.file,
        &|f| seg.key(f),
        input.map(|i| i.kind()),
    )?;
    let Some(input) = input else {
        // Only turning the wheels: the driven wheels stand still.
        let steps = steps(cx, seg, None)?.ok_or_else(|| missing_duration(cx, seg, false))?;
        return Ok(SegmentPlan {
            label: seg.file.label.clone(),
            steps,
            input: SegmentInput::WheelSpeeds(vec![0.0; cx.robot.wheel_count()]),
            steering: steering_input,
        });
    };
    // Independently steered wheels turn to whatever twist a controller asks for; coupled
    // steering (a car, a synchro drive) takes its own inputs only.
    let controllable = cx.robot.steering == Steering::Independent && input.is_closed_loop();
    if cx.robot.steerable_count() > 0
        && !steering::STEERED_INPUTS.contains(&input.kind())
        && !controllable
    {
        let inputs: Vec<&str> = steering::STEERED_INPUTS.iter().map(|k| k.key()).collect();
        return Err(cx.loc.at(
            input.span(),
            seg.key(input.key()),
            format!(
                "robot kind `{}` steers its wheels: drive it with {}",
                cx.robot.kind.name(),
                inputs.join(", ")
            ),
        ));
    }
    refuse_extras(cx.loc, seg, &input)?;
    let steps = steps(cx, seg, Some(&input))?;
    let (steps, input) = match input {
        Input::Closed(c) => closed_loop(cx, seg, c, steps)?,
        Input::Open(o) => (
            steps.ok_or_else(|| missing_duration(cx, seg, false))?,
            open_loop(cx, seg, o)?,
        ),
    };
    Ok(SegmentPlan {
        label: seg.file.label.clone(),
        steps,
        input,
        steering: steering_input,
    })
}

/// Refuses `gain` and `max_wheel_speed` on inputs they do not tune.
fn refuse_extras(loc: &Located, seg: &Seg, input: &Input) -> R<()> {
    let s = seg.file;
    for (extra, sp, applies) in [
        ("gain", s.gain.as_ref().map(S::span), input.takes_gain()),
        (
            "max_wheel_speed",
            s.max_wheel_speed.as_ref().map(S::span),
            input.takes_max_wheel_speed(),
        ),
    ] {
        if let (Some(sp), false) = (sp, applies) {
            return Err(loc.at(
                sp,
                seg.key(extra),
                format!("does not apply to a `{}` segment", input.key()),
            ));
        }
    }
    Ok(())
}

/// The duration in whole steps of `dt`; `None` only where the input may leave it out (a
/// profile). `input` is None for a segment that only steers.
fn steps(cx: &SegmentContext, seg: &Seg, input: Option<&Input>) -> R<Option<usize>> {
    let dt = cx.dt;
    match &seg.file.duration {
        Some(d) => {
            let duration = positive(cx.loc, d, &seg.key("duration"), "s")?;
            let exact = duration / dt;
            if exact > MAX_STEPS as f64 {
                return Err(cx.loc.at(d.span(), seg.key("duration"), format!(
                    "{duration:?} s asks for about {exact:.3e} steps of dt = {dt:?} s, over the limit of {MAX_STEPS} for the whole run; raise dt or shorten the segment"
                )));
            }
            let steps = exact.round();
            if steps < 1.0 || (steps * dt - duration).abs() > 1e-9 * duration.max(1.0) {
                let nearest = round_sig(steps.max(1.0) * dt);
                return Err(cx.loc.at(d.span(), seg.key("duration"), format!(
                    "{duration} s is not a whole number of steps of dt = {dt} s; the nearest valid duration is {nearest} s"
                )));
            }
            Ok(Some(steps as usize))
        }
        None if input.is_some_and(|i| !i.needs_duration()) => Ok(None),
        None => Err(missing_duration(
            cx,
            seg,
            input.is_some_and(Input::is_closed_loop),
        )),
    }
}

/// The segment has no `duration`, and its input needs one.
fn missing_duration(cx: &SegmentContext, seg: &Seg, closed_loop: bool) -> ScenarioError {
    cx.loc.at(
        seg.span.clone(),
        seg.key("duration"),
        if closed_loop {
            "missing required key `duration` (for pursuit and goto: the time limit, in s)"
        } else {
            "missing required key `duration` (s)"
        },
    )
}

/// A reference, profile, pursuit or goto input, and the steps it runs: the given duration,
/// which must fit a profile, or else the profile's own length.
fn closed_loop(
    cx: &SegmentContext,
    seg: &Seg,
    input: ClosedLoop,
    steps: Option<usize>,
) -> R<(usize, SegmentInput)> {
    let (dt, s) = (cx.dt, seg.file);
    let (plan, needed) = control::resolve(cx.loc, cx.robot, dt, seg.index, s, input, steps)?;
    let steps = match (steps, needed) {
        (Some(given), Some(need)) if given < need => {
            let span = s.duration.as_ref().map_or(input.span(), S::span);
            return Err(cx.loc.at(span, seg.key("duration"), format!(
                "the profile takes {:.6} s ({need} steps), longer than the segment's {} s; leave `duration` out to fit it",
                need as f64 * dt, given as f64 * dt
            )));
        }
        (Some(given), _) => given,
        (None, Some(need)) => need,
        // Only a profile leaves out its duration, and it gives its own length.
        (None, None) => return Err(missing_duration(cx, seg, true)),
    };
    Ok((steps, plan))
}

/// PWM inputs [left, right] through the scenario's grey-box model.
fn pwm(cx: &SegmentContext, seg: &Seg, values: &S<Vec<f64>>) -> R<SegmentInput> {
    let (loc, span, key) = (cx.loc, values.span(), seg.key(InputKind::Pwm.key()));
    let Some(m) = cx.model else {
        return Err(loc.at(
            span,
            key,
            "PWM inputs need the grey-box model: add [dynamics.model] with p1..p6",
        ));
    };
    let pwm = numbers::<2>(loc, values, &key, "[left, right] in percent")?;
    if let Some(v) = pwm.iter().find(|v| v.abs() > 100.0) {
        return Err(loc.at(
            span,
            key,
            format!("PWM is a duty cycle in percent: each value must be -100 to 100 (got {v})"),
        ));
    }
    // The model's (v, w) drive the robot as a unicycle: it must turn and go forward.
    control::check_reach(loc, cx.robot, span, &key, Twist::new(1.0, 0.0, 1.0))?;
    let first = !m.first_seen.replace(true);
    let drive = PwmDrive::new(m.params, pwm, m.initial, first, m.state.clone());
    Ok(SegmentInput::Controlled(Box::new(drive)))
}

/// Wheel speeds, motor rpm, a body twist, unicycle (v, omega), PWM, or a car's or synchro
/// drive's speed and steering, held for the segment.
fn open_loop(cx: &SegmentContext, seg: &Seg, input: OpenLoop) -> R<SegmentInput> {
    let (loc, k) = (cx.loc, input.kind().key());
    let (span, key) = (input.values().span(), seg.key(k));
    match input {
        OpenLoop::WheelSpeeds(v) => Ok(SegmentInput::WheelSpeeds(wheel_list(
            cx, seg, v, k, "rad/s",
        )?)),
        OpenLoop::MotorRpm(v) => Ok(SegmentInput::MotorRpm(wheel_list(cx, seg, v, k, "rpm")?)),
        OpenLoop::Pwm(v) => pwm(cx, seg, v),
        OpenLoop::Car(v) | OpenLoop::Synchro(v) => {
            steering::motion(loc, cx.robot, v, &key, input.kind())
        }
        OpenLoop::BodyVelocity(v) => {
            let [u, v, r] = numbers(loc, v, &key, "[u, v, r]")?;
            let t = Twist::new(u, v, r);
            if cx.robot.steerable_count() > 0 {
                return steering::body(loc, cx.robot, t, span, &key);
            }
            check_twist(cx, seg, t, span, k)?;
            Ok(SegmentInput::BodyTwist(t))
        }
        OpenLoop::Unicycle(v) => {
            let [v, omega] = numbers(loc, v, &key, "[v, omega]")?;
            check_twist(cx, seg, Twist::new(v, 0.0, omega), span, k)?;
            Ok(SegmentInput::Unicycle { v, omega })
        }
    }
}

/// One finite value per driven wheel of the robot, spread to one per wheel (an undriven
/// wheel's entry is 0 and ignored: it rolls freely).
fn wheel_list(cx: &SegmentContext, seg: &Seg, v: &S<Vec<f64>>, k: &str, unit: &str) -> R<Vec<f64>> {
    let robot = cx.robot;
    let n = robot.driven_count();
    if n == 0 {
        return Err(cx.loc.at(
            v.span(),
            seg.key(k),
            format!(
                "robot kind `{}` has no wheels; drive it with {}",
                robot.kind.name(),
                if robot.kind == RobotKind::Unicycle {
                    "`unicycle = [v, omega]`"
                } else {
                    "`body_velocity = [u, v, r]`"
                }
            ),
        ));
    }
    if v.get_ref().len() != n {
        let driven = if n == robot.wheel_count() {
            ""
        } else {
            "driven "
        };
        return Err(cx.loc.at(
            v.span(),
            seg.key(k),
            format!(
                "robot kind `{}` has {n} {driven}wheels ({}), but {} {unit} values were given",
                robot.kind.name(),
                robot.driven_names().join(", "),
                v.get_ref().len()
            ),
        ));
    }
    all_finite(cx.loc, v.get_ref(), v.span(), &seg.key(k))?;
    let mut given = v.get_ref().iter();
    Ok(robot.wheels.as_ref().map_or_else(Vec::new, |m| {
        m.wheels
            .iter()
            .map(|w| {
                if w.driven {
                    // As many values as driven wheels: counted above.
                    given.next().copied().unwrap_or(0.0)
                } else {
                    0.0
                }
            })
            .collect()
    }))
}

/// The robot must be able to produce the whole twist.
fn check_twist(cx: &SegmentContext, seg: &Seg, twist: Twist, span: Range<usize>, k: &str) -> R<()> {
    let robot = cx.robot;
    let miss = robot.infeasible_part(twist);
    let scale = twist.to_vec().abs().max_element().max(1.0);
    if miss.to_vec().abs().max_element() > 1e-9 * scale {
        return Err(cx.loc.at(span, seg.key(k), format!(
            "robot kind `{}` cannot produce this twist (rank {}): the part (u, v, r) = ({:.6}, {:.6}, {:.6}) is out of its reach{}",
            robot.kind.name(), robot.rank(), miss.u + 0.0, miss.v + 0.0, miss.r + 0.0,
            if matches!(robot.kind, RobotKind::Differential | RobotKind::Unicycle) { "; it cannot move sideways, so v must be 0" } else { "" }
        )));
    }
    Ok(())
}
