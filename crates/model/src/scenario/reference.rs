//! The `reference` input of a segment: a built-in shape (circle, line, figure eight, polyline)
//! or formulas in t, checked key by key and evaluated over the whole segment before it runs.
//!
//! Given a segment's table, the robot and `dt`; it must not know the other inputs, the segment
//! list or how the tracking controller runs.

use std::ops::Range;

use glam::{DVec2, DVec3};

use super::check::{finite, numbers};
use super::control::{need, positive, wheel_limit};
use super::error::{Located, ScenarioError};
use super::file::{ReferenceFile, S, SegmentFile};
use crate::control::drive::Tracking;
use crate::control::reference::{Formula, Reference, ReferenceError, Shape};
use crate::kinematics::{Robot, SegmentInput};

type R<T> = Result<T, ScenarioError>;

/// The longest formula accepted, in characters. evalexpr parses and evaluates recursively, so
/// a formula of tens of thousands of terms would overflow the stack; real ones are a line long.
pub const MAX_FORMULA_CHARS: usize = 4096;

/// The deepest nesting of parentheses accepted in a formula.
pub const MAX_FORMULA_DEPTH: usize = 64;

/// The keys each shape takes (`None`: formulas), in the order the messages list them.
fn keys_for(shape: Option<&str>) -> &'static [&'static str] {
    match shape {
        Some("circle") => &["center", "radius", "period", "start_angle_deg", "clockwise"],
        Some("line") => &["start", "velocity"],
        Some("figure8") => &["center", "size", "period"],
        Some("polyline") => &["points", "speed"],
        _ => &["x", "y", "psi", "x_dot", "y_dot", "psi_dot"],
    }
}

/// A formula within [`MAX_FORMULA_CHARS`] and [`MAX_FORMULA_DEPTH`], then parsed by evalexpr.
fn formula(loc: &Located, v: &S<String>, key: &str) -> R<Formula> {
    let src = v.get_ref();
    let len = src.chars().count();
    if len > MAX_FORMULA_CHARS {
        return Err(loc.at(
            v.span(),
            key,
            format!("the formula is {len} characters long; a formula may have at most {MAX_FORMULA_CHARS}"),
        ));
    }
    let (mut depth, mut deepest) = (0usize, 0usize);
    for c in src.chars() {
        match c {
            '(' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            ')' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    if deepest > MAX_FORMULA_DEPTH {
        return Err(loc.at(
            v.span(),
            key,
            format!("the formula nests parentheses {deepest} deep; a formula may nest at most {MAX_FORMULA_DEPTH}"),
        ));
    }
    Formula::parse(src).map_err(|e| loc.at(v.span(), key, e.to_string()))
}

/// Refuses a key that the reference's shape (or its formulas) does not take.
fn refuse_other_keys(loc: &Located, r: &ReferenceFile, key: &str) -> R<()> {
    let shape = r.shape.as_ref().map(|s| s.get_ref().as_str());
    let allowed = keys_for(shape);
    let f = |v: &Option<S<String>>| v.as_ref().map(S::span);
    let present: [(&str, Option<Range<usize>>); 16] = [
        ("center", r.center.as_ref().map(S::span)),
        ("radius", r.radius.as_ref().map(S::span)),
        ("period", r.period.as_ref().map(S::span)),
        ("start_angle_deg", r.start_angle_deg.as_ref().map(S::span)),
        ("clockwise", r.clockwise.as_ref().map(S::span)),
        ("size", r.size.as_ref().map(S::span)),
        ("start", r.start.as_ref().map(S::span)),
        ("velocity", r.velocity.as_ref().map(S::span)),
        ("points", r.points.as_ref().map(S::span)),
        ("speed", r.speed.as_ref().map(S::span)),
        ("x", f(&r.x)),
        ("y", f(&r.y)),
        ("psi", f(&r.psi)),
        ("x_dot", f(&r.x_dot)),
        ("y_dot", f(&r.y_dot)),
        ("psi_dot", f(&r.psi_dot)),
    ];
    for (k, span) in present {
        if let Some(span) = span
            && !allowed.contains(&k)
        {
            let message = match shape {
                Some(s) => format!(
                    "does not apply to shape `{s}` (it takes: {})",
                    allowed.join(", ")
                ),
                None => format!(
                    "applies only with a `shape` (circle, line, figure8, polyline); a reference without one is formulas (it takes: {})",
                    allowed.join(", ")
                ),
            };
            return Err(loc.at(span, format!("{key}.{k}"), message));
        }
    }
    Ok(())
}

/// A reference given as formulas x(t), y(t) and optionally psi(t) and all three rates.
fn formula_shape(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<Shape> {
    let k = |f: &str| format!("{key}.{f}");
    let x = need(
        loc,
        &r.x,
        span.clone(),
        &k("x"),
        "a formula in t, or give `shape`",
    )?;
    let x = formula(loc, x, &k("x"))?;
    let y = need(loc, &r.y, span.clone(), &k("y"), "a formula in t")?;
    let y = formula(loc, y, &k("y"))?;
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

/// `[x, y]` in metres (or m/s), finite; `default` when absent.
fn point(loc: &Located, v: &Option<S<Vec<f64>>>, key: &str, default: [f64; 2]) -> R<DVec2> {
    match v {
        Some(v) => Ok(DVec2::from(numbers::<2>(loc, v, key, "[x, y]")?)),
        None => Ok(DVec2::from(default)),
    }
}

fn shape(loc: &Located, r: &ReferenceFile, span: Range<usize>, key: &str) -> R<Shape> {
    let k = |f: &str| format!("{key}.{f}");
    let Some(name) = &r.shape else {
        refuse_other_keys(loc, r, key)?;
        return formula_shape(loc, r, span, key);
    };
    let valid = ["circle", "line", "figure8", "polyline"];
    let name_str = name.get_ref().as_str();
    if !valid.contains(&name_str) {
        let valid: Vec<String> = valid.iter().map(|s| s.to_string()).collect();
        let hint = super::error::closest(name_str, &valid)
            .map_or(String::new(), |b| format!("; did you mean `{b}`?"));
        return Err(loc.at(
            name.span(),
            k("shape"),
            format!(
                "unknown shape `{}`{hint} (circle, line, figure8, polyline, or formulas x, y, psi)",
                name_str.escape_debug()
            ),
        ));
    }
    refuse_other_keys(loc, r, key)?;
    let required = |v: &Option<S<f64>>, f: &str, what: &str| -> R<f64> {
        positive(loc, need(loc, v, span.clone(), &k(f), what)?, &k(f))
    };
    let center = point(loc, &r.center, &k("center"), [0.0, 0.0])?;
    Ok(match name_str {
        "circle" => {
            let radius = required(&r.radius, "radius", "m")?;
            let period = required(&r.period, "period", "seconds per lap")?;
            let sign = match &r.clockwise {
                Some(c) if *c.get_ref() => -1.0,
                _ => 1.0,
            };
            let phase = match &r.start_angle_deg {
                Some(a) => finite(loc, a, &k("start_angle_deg"))?.to_radians(),
                None => 0.0,
            };
            Shape::Circle {
                center,
                radius,
                omega: sign * std::f64::consts::TAU / period,
                phase,
            }
        }
        "line" => {
            let start = point(loc, &r.start, &k("start"), [0.0, 0.0])?;
            let v = need(
                loc,
                &r.velocity,
                span.clone(),
                &k("velocity"),
                "[vx, vy] in m/s",
            )?;
            let velocity = DVec2::from(numbers::<2>(loc, v, &k("velocity"), "[vx, vy]")?);
            Shape::Line { start, velocity }
        }
        "figure8" => Shape::FigureEight {
            center,
            size: required(&r.size, "size", "half-width in m")?,
            omega: std::f64::consts::TAU / required(&r.period, "period", "seconds per lap")?,
        },
        _ => {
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
            let points = points(loc, pts, &k("points"))?;
            let speed = required(&r.speed, "speed", "m/s")?;
            Shape::Polyline { points, speed }
        }
    })
}

/// A list of `[x, y]` points, each exactly two finite numbers (`key[i]`, from 0 as in sweep
/// keys).
pub(super) fn points(loc: &Located, pts: &S<Vec<S<Vec<f64>>>>, key: &str) -> R<Vec<DVec2>> {
    pts.get_ref()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Ok(DVec2::from(numbers::<2>(
                loc,
                p,
                &format!("{key}[{i}]"),
                "[x, y]",
            )?))
        })
        .collect()
}

/// The span of the formula a reference error names, or the whole reference.
fn formula_span(r: &S<ReferenceFile>, e: &ReferenceError) -> Range<usize> {
    let f = r.get_ref();
    match e {
        ReferenceError::NotFinite { formula, .. } | ReferenceError::Eval { formula, .. } => {
            [&f.x, &f.y, &f.psi, &f.x_dot, &f.y_dot, &f.psi_dot]
                .into_iter()
                .flatten()
                .find(|v| v.get_ref() == formula)
                .map_or(r.span(), S::span)
        }
        _ => r.span(),
    }
}

/// A reference to track, evaluated over the whole segment up front.
pub(super) fn input(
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
            let v = DVec3::from(numbers::<3>(loc, g, &key("gain"), "[k_x, k_y, k_psi]")?);
            if v.min_element() < 0.0 {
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
    let new =
        |sh| Reference::new(sh).map_err(|e| loc.at(r.span(), key("reference"), e.to_string()));
    // One to evaluate now, and a fresh one for the run.
    let tracked = new(sh.clone())?;
    let mut reference = new(sh)?;
    // Evaluate the whole segment now: a formula that gives NaN is bad input, not a crash later.
    let n = steps.unwrap_or(0);
    let stride = (n / 20_000).max(1);
    for k in (0..=n).step_by(stride) {
        let t = k as f64 * dt;
        match reference.eval(t) {
            Err(e) => return Err(loc.at(formula_span(r, &e), key("reference"), e.to_string())),
            Ok((pose, rate)) if !(pose.is_finite() && rate.is_finite()) => {
                return Err(loc.at(
                    r.span(),
                    key("reference"),
                    format!("the reference's pose or its rate is not finite at t = {t} s (its numbers are too large)"),
                ));
            }
            Ok(_) => {}
        }
    }
    let tracking = Tracking::new(tracked, gains, limit, 0.0);
    Ok(SegmentInput::Controlled(Box::new(tracking)))
}
