//! The `[robot]` table: which keys each robot kind takes, and the checked [`Robot`] built from
//! them (wheel geometry, `[[robot.wheel]]` lists, gear ratio).
//!
//! It must not know the simulation step, the segments or how the robot is drawn.

use std::ops::Range;

use super::check::{finite, positive};
use super::error::{Located, ScenarioError};
use super::file::{RobotFile, S, WheelFile, WheelTypeName};
use crate::kinematics::wheel::{WheelModelError, WheelType};
use crate::kinematics::{Robot, RobotKind, Wheel};

type R<T> = Result<T, ScenarioError>;

/// The most wheels a `custom` robot may list: every step stores a speed per wheel, so this
/// keeps the memory and CSV cost of [`super::MAX_STEPS`] steps bounded.
pub const MAX_WHEELS: usize = 16;

/// How far from the body's centre a wheel may sit (m): far enough for any robot, near enough
/// that A's rows stay well within f64.
const MAX_WHEEL_REACH: f64 = 1000.0;

/// The longest wheel name accepted, in characters (names label plots and the summary).
const MAX_WHEEL_NAME: usize = 32;

/// The keys each robot kind takes, besides `kind`.
fn keys_for(kind: RobotKind) -> &'static [&'static str] {
    match kind {
        RobotKind::Differential => &["wheel_radius", "half_track", "track_width", "gear_ratio"],
        RobotKind::Mecanum => &[
            "wheel_radius",
            "half_track",
            "track_width",
            "half_wheelbase",
            "wheelbase",
            "gear_ratio",
        ],
        RobotKind::Omni3 | RobotKind::Omni4 => &[
            "wheel_radius",
            "center_distance",
            "first_wheel_angle_deg",
            "gear_ratio",
        ],
        RobotKind::Custom => &["wheel", "gear_ratio"],
        RobotKind::Bicycle => &["wheel_radius", "wheelbase", "gear_ratio"],
        RobotKind::Ackermann => &[
            "wheel_radius",
            "wheelbase",
            "half_track",
            "track_width",
            "gear_ratio",
        ],
        RobotKind::Synchro => &["wheel_radius", "wheels", "center_distance", "gear_ratio"],
        RobotKind::Swerve => &[
            "wheel_radius",
            "half_track",
            "track_width",
            "half_wheelbase",
            "wheelbase",
            "gear_ratio",
        ],
        RobotKind::Unicycle | RobotKind::Body => &[],
    }
}

/// Checks `[robot]` and builds the robot it describes.
pub(super) fn resolve(loc: &Located, spanned: &S<RobotFile>) -> R<Robot> {
    let r = spanned.get_ref();
    let kind = *r.kind.get_ref();
    refuse_other_keys(loc, r, kind)?;
    let t = RobotTable {
        loc,
        kind,
        span: spanned.span(),
    };
    let wheel_err = |e: WheelModelError| loc.at(t.span.clone(), "robot", e.to_string());
    let robot = match kind {
        RobotKind::Differential => {
            let a = t.need(&r.wheel_radius, "wheel_radius", "m")?;
            let d = t.half_or_full(&r.half_track, &r.track_width, "half_track", "track_width")?;
            Robot::differential(a, d).map_err(wheel_err)?
        }
        RobotKind::Mecanum => {
            let a = t.need(&r.wheel_radius, "wheel_radius", "m")?;
            let (lx, ly) = t.corners(r)?;
            Robot::mecanum(a, lx, ly).map_err(wheel_err)?
        }
        RobotKind::Omni3 | RobotKind::Omni4 => {
            let a = t.need(&r.wheel_radius, "wheel_radius", "m")?;
            let l = t.need(&r.center_distance, "center_distance", "m")?;
            let first = match &r.first_wheel_angle_deg {
                Some(v) => finite(loc, v, "robot.first_wheel_angle_deg")?.to_radians(),
                None => 0.0,
            };
            let count = if kind == RobotKind::Omni3 { 3 } else { 4 };
            Robot::omni(count, a, l, first).map_err(wheel_err)?
        }
        RobotKind::Custom => {
            Robot::custom(custom_wheels(loc, r, t.span.clone())?).map_err(wheel_err)?
        }
        RobotKind::Bicycle => {
            let a = t.need(&r.wheel_radius, "wheel_radius", "m")?;
            let l = t.need(&r.wheelbase, "wheelbase", "m")?;
            Robot::bicycle(a, l).map_err(wheel_err)?
        }
        RobotKind::Ackermann => {
            let a = t.need(&r.wheel_radius, "wheel_radius", "m")?;
            let l = t.need(&r.wheelbase, "wheelbase", "m")?;
            let d = t.half_or_full(&r.half_track, &r.track_width, "half_track", "track_width")?;
            Robot::ackermann(a, l, d).map_err(wheel_err)?
        }
        RobotKind::Synchro => {
            let a = t.need(&r.wheel_radius, "wheel_radius", "m")?;
            let l = t.need(&r.center_distance, "center_distance", "m")?;
            let n = t.count(&r.wheels, "wheels", 2..=MAX_WHEELS)?;
            Robot::synchro(n, a, l).map_err(wheel_err)?
        }
        RobotKind::Swerve => {
            let a = t.need(&r.wheel_radius, "wheel_radius", "m")?;
            let (lx, ly) = t.corners(r)?;
            Robot::swerve(a, lx, ly).map_err(wheel_err)?
        }
        RobotKind::Unicycle => Robot::unicycle(),
        RobotKind::Body => Robot::body(),
    };
    let gear = match &r.gear_ratio {
        Some(g) => positive(loc, g, "robot.gear_ratio", "motor turns per wheel turn")?,
        None => 1.0,
    };
    Ok(robot.with_gear_ratio(gear))
}

/// Refuses a key that this robot kind does not take, naming the ones it does.
fn refuse_other_keys(loc: &Located, r: &RobotFile, kind: RobotKind) -> R<()> {
    let allowed = keys_for(kind);
    let present: [(&str, Option<Range<usize>>); 10] = [
        ("wheels", r.wheels.as_ref().map(S::span)),
        ("wheel_radius", r.wheel_radius.as_ref().map(S::span)),
        ("half_track", r.half_track.as_ref().map(S::span)),
        ("track_width", r.track_width.as_ref().map(S::span)),
        ("half_wheelbase", r.half_wheelbase.as_ref().map(S::span)),
        ("wheelbase", r.wheelbase.as_ref().map(S::span)),
        ("center_distance", r.center_distance.as_ref().map(S::span)),
        (
            "first_wheel_angle_deg",
            r.first_wheel_angle_deg.as_ref().map(S::span),
        ),
        ("gear_ratio", r.gear_ratio.as_ref().map(S::span)),
        ("wheel", r.wheel.as_ref().map(S::span)),
    ];
    for (key, span) in &present {
        if let Some(span) = span
            && !allowed.contains(key)
        {
            let takes = if allowed.is_empty() {
                "no other keys".to_string()
            } else {
                allowed.join(", ")
            };
            return Err(loc.at(
                span.clone(),
                format!("robot.{key}"),
                format!(
                    "does not apply to robot kind `{}` (it takes: {takes})",
                    kind.name()
                ),
            ));
        }
    }
    Ok(())
}

/// The `[robot]` table under check, for the lengths its kind requires.
struct RobotTable<'a> {
    loc: &'a Located<'a>,
    kind: RobotKind,
    span: Range<usize>,
}

impl RobotTable<'_> {
    /// A required positive length or quantity.
    fn need(&self, v: &Option<S<f64>>, key: &str, unit: &str) -> R<f64> {
        match v {
            Some(v) => positive(self.loc, v, &format!("robot.{key}"), unit),
            None => Err(self.loc.at(
                self.span.clone(),
                format!("robot.{key}"),
                format!("robot kind `{}` needs `{key}` ({unit})", self.kind.name()),
            )),
        }
    }

    /// Where a four-cornered robot's wheels sit: (half wheelbase, half track), each given as
    /// a half or a full length.
    fn corners(&self, r: &RobotFile) -> R<(f64, f64)> {
        let ly = self.half_or_full(&r.half_track, &r.track_width, "half_track", "track_width")?;
        let lx = self.half_or_full(
            &r.half_wheelbase,
            &r.wheelbase,
            "half_wheelbase",
            "wheelbase",
        )?;
        Ok((lx, ly))
    }

    /// A required whole number within `range`.
    fn count(
        &self,
        v: &Option<S<i64>>,
        key: &str,
        range: std::ops::RangeInclusive<usize>,
    ) -> R<usize> {
        let (lo, hi) = (*range.start(), *range.end());
        match v {
            Some(v) if (lo as i64..=hi as i64).contains(v.get_ref()) => Ok(*v.get_ref() as usize),
            Some(v) => Err(self.loc.at(
                v.span(),
                format!("robot.{key}"),
                format!(
                    "must be a whole number from {lo} to {hi} (got {})",
                    v.get_ref()
                ),
            )),
            None => Err(self.loc.at(
                self.span.clone(),
                format!("robot.{key}"),
                format!(
                    "robot kind `{}` needs `{key}` (a whole number from {lo} to {hi})",
                    self.kind.name()
                ),
            )),
        }
    }

    /// Exactly one of a half length and its full length; the half length in metres.
    fn half_or_full(
        &self,
        half: &Option<S<f64>>,
        full: &Option<S<f64>>,
        hk: &str,
        fk: &str,
    ) -> R<f64> {
        let loc = self.loc;
        match (half, full) {
            (Some(h), None) => positive(loc, h, &format!("robot.{hk}"), "m"),
            (None, Some(f)) => Ok(positive(loc, f, &format!("robot.{fk}"), "m")? / 2.0),
            (Some(_), Some(f)) => Err(loc.at(
                f.span(),
                format!("robot.{fk}"),
                format!("give either `{hk}` or `{fk}`, not both"),
            )),
            (None, None) => Err(loc.at(
                self.span.clone(),
                format!("robot.{hk}"),
                format!(
                    "robot kind `{}` needs `{hk}` (m) or `{fk}` (m, twice as long)",
                    self.kind.name()
                ),
            )),
        }
    }
}

/// The `[[robot.wheel]]` list of a `custom` robot: at least one wheel.
fn custom_wheels(loc: &Located, r: &RobotFile, robot_span: Range<usize>) -> R<Vec<Wheel>> {
    let list = match &r.wheel {
        Some(w) if !w.get_ref().is_empty() => w.get_ref(),
        Some(w) => return Err(loc.at(w.span(), "robot.wheel", "the wheel table is empty, so A has rank 0: list at least one [[robot.wheel]]")),
        None => return Err(loc.at(robot_span, "robot.wheel", "a `custom` robot lists its wheels as [[robot.wheel]] tables (radius, x, y, mount_angle_deg, roller_angle_deg); with none, A has rank 0")),
    };
    if list.len() > MAX_WHEELS {
        return Err(loc.at(
            r.wheel.as_ref().map_or(robot_span, S::span),
            "robot.wheel",
            format!(
                "a custom robot may have at most {MAX_WHEELS} wheels, but {} are listed",
                list.len()
            ),
        ));
    }
    list.iter()
        .enumerate()
        .map(|(i, w)| custom_wheel(loc, i, w.get_ref()))
        .collect()
}

/// One `[[robot.wheel]]` table (`index` from 0, as in the key `robot.wheel[0].radius`; its
/// default name `w1` counts from 1).
fn custom_wheel(loc: &Located, index: usize, w: &WheelFile) -> R<Wheel> {
    let k = |f: &str| format!("robot.wheel[{index}].{f}");
    let deg = |v: &Option<S<f64>>, f: &str| -> R<f64> {
        v.as_ref()
            .map_or(Ok(0.0), |v| Ok(finite(loc, v, &k(f))?.to_radians()))
    };
    let roller = deg(&w.roller_angle_deg, "roller_angle_deg")?;
    if let Some(v) = &w.roller_angle_deg
        && roller.cos().abs() < 1e-9
    {
        return Err(loc.at(v.span(), k("roller_angle_deg"), "a roller at +-90 degrees to the wheel's rolling direction makes tan(phi) infinite: such a wheel constrains nothing"));
    }
    let name = match &w.name {
        None => format!("w{}", index + 1),
        Some(n) => {
            let v = n.get_ref();
            let len = v.chars().count();
            if !(1..=MAX_WHEEL_NAME).contains(&len) || v.chars().any(char::is_control) {
                return Err(loc.at(
                    n.span(),
                    k("name"),
                    format!("a wheel name is 1 to {MAX_WHEEL_NAME} characters, without control characters such as newlines"),
                ));
            }
            v.clone()
        }
    };
    for (v, f) in [(&w.x, "x"), (&w.y, "y")] {
        if finite(loc, v, &k(f))?.abs() > MAX_WHEEL_REACH {
            return Err(loc.at(
                v.span(),
                k(f),
                format!("a wheel sits within {MAX_WHEEL_REACH} m of the body's centre"),
            ));
        }
    }
    let kind = wheel_type(loc, &k, w, roller)?;
    let driven = w.driven.as_ref().is_none_or(|d| *d.get_ref());
    let mut wheel = Wheel::new(
        name,
        positive(loc, &w.radius, &k("radius"), "m")?,
        finite(loc, &w.x, &k("x"))?,
        finite(loc, &w.y, &k("y"))?,
        deg(&w.mount_angle_deg, "mount_angle_deg")?,
        roller,
    )
    .with_kind(kind);
    wheel.driven = driven;
    Ok(wheel)
}

/// A wheel's `type` (Swedish when it has rollers, fixed otherwise) and the keys that go with
/// it: rollers only on a Swedish wheel, an offset exactly on a castor.
fn wheel_type(
    loc: &Located,
    k: &dyn Fn(&str) -> String,
    w: &WheelFile,
    roller: f64,
) -> R<WheelType> {
    let name = match &w.kind {
        Some(t) => *t.get_ref(),
        None if roller != 0.0 => WheelTypeName::Swedish,
        None => WheelTypeName::Fixed,
    };
    if let Some(v) = &w.roller_angle_deg
        && name != WheelTypeName::Swedish
        && roller != 0.0
    {
        return Err(loc.at(
            v.span(),
            k("roller_angle_deg"),
            "only a swedish wheel has rollers: drop roller_angle_deg or make the wheel type = \"swedish\"",
        ));
    }
    match (name, &w.offset) {
        (WheelTypeName::Castor, Some(o)) => Ok(WheelType::Castor {
            offset: positive(loc, o, &k("offset"), "m")?,
        }),
        (WheelTypeName::Castor, None) => Err(loc.at(
            w.kind.as_ref().map_or(w.radius.span(), S::span),
            k("offset"),
            "a castor needs `offset` (m): the distance from its steering axis to its contact point",
        )),
        (_, Some(o)) => Err(loc.at(
            o.span(),
            k("offset"),
            "only a castor has an offset (type = \"castor\")",
        )),
        (WheelTypeName::Fixed, None) => Ok(WheelType::Fixed),
        (WheelTypeName::Steerable, None) => Ok(WheelType::Steerable),
        (WheelTypeName::Swedish, None) => Ok(WheelType::Swedish),
    }
}
