//! Scenario files: TOML in, a validated [`Simulation`] out.
//!
//! Parsing happens once, here; everything downstream works on the checked model and never sees
//! TOML. Every refusal is a [`ScenarioError`] naming the file, line, column and key. This module
//! does no simulation and writes no files.

pub mod builtin;
mod control;
pub mod error;
pub mod file;

use std::path::Path;

pub use error::ScenarioError;

use crate::view::{FrameConfig, MAX_SIDE};
use crate::kinematics::{
    Pose, Robot, RobotKind, SegmentInput, SegmentPlan, Simulation, Twist, Wheel,
};
use crate::draw::color::matlab_color;
use error::Located;
use file::{RobotFile, S, ScenarioFile, SegmentFile};

/// Most steps a scenario may ask for, over all segments. At the default four wheels a step
/// costs about 90 bytes in memory and 150 in the CSV, so the limit keeps a typo in `dt` or
/// `duration` from filling memory or disk.
pub const MAX_STEPS: usize = 5_000_000;

/// A scenario ready to run: the simulation and where it came from.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The file path or `builtin:NAME`, as shown in messages.
    pub source: String,
    pub description: Option<String>,
    pub simulation: Simulation,
    /// How frames are drawn (`[render]`; defaults when absent).
    pub render: FrameConfig,
    /// Motor sizing from `[dynamics]`, when it gives the sizing keys.
    pub sizing: Option<crate::dynamics::sizing::Sizing>,
}

/// The grey-box model a scenario's PWM segments run through.
pub(crate) struct PwmModel {
    params: crate::dynamics::Params,
    initial: (f64, f64),
    state: crate::dynamics::drive::SharedState,
    first_seen: std::cell::Cell<bool>,
}

impl Scenario {
    /// Reads a scenario from a file.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let label = path.display().to_string();
        let src = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: label.clone(),
            line: None,
            column: None,
            key: None,
            message: format!("cannot read the scenario file: {e}"),
            source_line: None,
        })?;
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario");
        Self::parse(&src, &label, stem)
    }

    /// A scenario given by file path, or else by the name of a built-in one.
    pub fn from_path_or_builtin(arg: &str) -> Result<Self, ScenarioError> {
        let path = Path::new(arg);
        if path.exists() {
            return Self::from_path(path);
        }
        if let Some(b) = builtin::find(arg) {
            return Self::parse(b.source, &format!("builtin:{}", b.name), b.name);
        }
        let mut message = "no such file, and no built-in scenario of that name".to_string();
        let names: Vec<String> = builtin::ALL.iter().map(|b| b.name.to_string()).collect();
        if let Some(best) = error::closest(arg, &names) {
            message.push_str(&format!("; did you mean `{best}`?"));
        }
        message.push_str(" (`wmr list` names the built-in scenarios)");
        Err(ScenarioError {
            file: arg.to_string(),
            line: None,
            column: None,
            key: None,
            message,
            source_line: None,
        })
    }

    /// Parses and checks scenario text. `file` names it in errors; `default_name` is used when
    /// the file has no `name` key.
    pub fn parse(src: &str, file: &str, default_name: &str) -> Result<Self, ScenarioError> {
        let loc = Located { file, src };
        let raw: ScenarioFile = toml::from_str(src).map_err(|e| loc.from_toml(&e))?;
        resolve(&loc, raw, default_name)
    }
}

fn resolve(
    loc: &Located,
    raw: ScenarioFile,
    default_name: &str,
) -> Result<Scenario, ScenarioError> {
    let name = match &raw.name {
        Some(n) => {
            let v = n.get_ref();
            if v.is_empty()
                || v.contains(['/', '\\'])
                || v == "."
                || v == ".."
                || v.starts_with('.')
            {
                return Err(loc.at(n.span(), "name", format!(
                    "`{v}` cannot name the output folder: use letters, digits, '-' and '_' (no '/', no leading '.')"
                )));
            }
            v.clone()
        }
        None => default_name.to_string(),
    };
    let robot = resolve_robot(loc, &raw.robot)?;

    let sim = raw.sim.get_ref();
    let dt = positive(loc, &sim.dt, "sim.dt", "s")?;
    let initial_pose = sim.initial_pose.as_ref().map_or(Pose::default(), |p| {
        let p = p.get_ref();
        Pose::new(p.x, p.y, p.psi_deg.to_radians())
    });
    if !initial_pose.is_finite() {
        let span = sim.initial_pose.as_ref().map(|p| p.span());
        return Err(loc.error(
            span,
            Some("sim.initial_pose".into()),
            "the initial pose must be finite",
        ));
    }

    let segs = match &raw.segment {
        Some(s) if !s.get_ref().is_empty() => s,
        Some(s) => return Err(loc.at(s.span(), "segment", "the scenario has no segments: add a [[segment]] table with a duration and an input")),
        None => return Err(loc.error(None, Some("segment".into()), "missing segments: add at least one [[segment]] table with a `duration` and one input (wheel_speeds, motor_rpm, body_velocity or unicycle)")),
    };
    let (sizing, model) = match &raw.dynamics {
        Some(d) => resolve_dynamics(loc, d, &robot)?,
        None => (None, None),
    };
    let mut segments = Vec::with_capacity(segs.get_ref().len());
    let mut total = 0usize;
    for (i, seg) in segs.get_ref().iter().enumerate() {
        let plan = resolve_segment(loc, &robot, dt, i + 1, seg, model.as_ref())?;
        total = total.saturating_add(plan.steps);
        if total > MAX_STEPS {
            let asked: f64 = segs
                .get_ref()
                .iter()
                .map(|s| s.get_ref().duration.as_ref().map_or(0.0, |d| *d.get_ref()) / dt)
                .sum::<f64>()
                .max(total as f64);
            let span = seg.get_ref().duration.as_ref().map_or(seg.span(), S::span);
            return Err(loc.at(span, format!("segment[{}].duration", i + 1), format!(
                "the scenario asks for about {asked:.3e} steps in all (dt = {dt:?} s), over the limit of {MAX_STEPS}; raise dt or shorten the segments"
            )));
        }
        segments.push(plan);
    }
    let render = match &raw.render {
        Some(r) => resolve_render(loc, r.get_ref())?,
        None => FrameConfig::default(),
    };
    Ok(Scenario {
        source: loc.file.to_string(),
        description: raw.description,
        render,
        sizing,
        simulation: Simulation {
            name,
            robot,
            dt,
            integrator: sim.integrator,
            initial_pose,
            segments,
        },
    })
}

type Dynamics = (Option<crate::dynamics::sizing::Sizing>, Option<PwmModel>);

fn resolve_dynamics(
    loc: &Located,
    d: &S<file::DynamicsFile>,
    robot: &Robot,
) -> Result<Dynamics, ScenarioError> {
    let f = d.get_ref();
    let sizing_keys = [
        &f.body_mass,
        &f.wheel_mass,
        &f.rolling_coefficient,
        &f.speed_to_reach,
        &f.time_to_reach,
    ];
    let sizing = if sizing_keys.iter().any(|k| k.is_some()) || f.wheel_radius.is_some() {
        let need = |v: &Option<S<f64>>, key: &str, unit: &str| -> Result<f64, ScenarioError> {
            match v {
                Some(v) => positive(loc, v, &format!("dynamics.{key}"), unit),
                None => Err(loc.at(
                    d.span(),
                    format!("dynamics.{key}"),
                    format!("motor sizing needs `{key}` ({unit})"),
                )),
            }
        };
        let radius = match (
            &f.wheel_radius,
            robot.wheels.as_ref().map(|m| m.wheels[0].radius),
        ) {
            (Some(r), _) => positive(loc, r, "dynamics.wheel_radius", "m")?,
            (None, Some(r)) => r,
            (None, None) => {
                return Err(loc.at(
                    d.span(),
                    "dynamics.wheel_radius",
                    "this robot has no wheels: give `wheel_radius` (m)",
                ));
            }
        };
        let rolling = match &f.rolling_coefficient {
            Some(c) if c.get_ref().is_finite() && *c.get_ref() >= 0.0 => *c.get_ref(),
            Some(c) => {
                return Err(loc.at(
                    c.span(),
                    "dynamics.rolling_coefficient",
                    "must be finite and not negative",
                ));
            }
            None => {
                return Err(loc.at(
                    d.span(),
                    "dynamics.rolling_coefficient",
                    "motor sizing needs `rolling_coefficient` (C_r)",
                ));
            }
        };
        Some(
            crate::dynamics::sizing::SizingInput {
                body_mass_kg: need(&f.body_mass, "body_mass", "kg")?,
                wheel_mass_kg: need(&f.wheel_mass, "wheel_mass", "kg")?,
                wheel_radius_m: radius,
                rolling_coefficient: rolling,
                speed_to_reach_rad_s: need(
                    &f.speed_to_reach,
                    "speed_to_reach",
                    "rad/s at the motor",
                )?,
                time_to_reach_s: need(&f.time_to_reach, "time_to_reach", "s")?,
                gear_ratio: robot.gear_ratio,
            }
            .size(),
        )
    } else {
        None
    };
    let model = match &f.model {
        Some(m) => {
            let v = m.get_ref();
            let p = [v.p1, v.p2, v.p3, v.p4, v.p5, v.p6];
            if !p.iter().chain([&v.v0, &v.w0]).all(|x| x.is_finite()) {
                return Err(loc.at(
                    m.span(),
                    "dynamics.model",
                    "p1..p6, v0 and w0 must be finite",
                ));
            }
            Some(PwmModel {
                params: crate::dynamics::Params(p),
                initial: (v.v0, v.w0),
                state: std::sync::Arc::new(std::sync::Mutex::new((v.v0, v.w0))),
                first_seen: std::cell::Cell::new(false),
            })
        }
        None => None,
    };
    Ok((sizing, model))
}

fn resolve_render(loc: &Located, r: &file::RenderFile) -> Result<FrameConfig, ScenarioError> {
    let mut cfg = FrameConfig::default();
    let size = |v: &Option<S<[u32; 2]>>, key: &str| -> Result<Option<(u32, u32)>, ScenarioError> {
        let Some(size) = v else { return Ok(None) };
        let [w, h] = *size.get_ref();
        if !(16..=MAX_SIDE).contains(&w) || !(16..=MAX_SIDE).contains(&h) {
            return Err(loc.at(
                size.span(),
                key,
                format!("{w} x {h} px is out of range: each side must be 16 to {MAX_SIDE} px"),
            ));
        }
        Ok(Some((w, h)))
    };
    if let Some(s) = size(&r.size, "render.size")? {
        (cfg.width, cfg.height) = s;
    }
    if let Some(s) = size(&r.plot_size, "render.plot_size")? {
        (cfg.plot_width, cfg.plot_height) = s;
    }
    if let Some(a) = &r.axis {
        let [x0, x1, y0, y1] = *a.get_ref();
        if ![x0, x1, y0, y1].iter().all(|v| v.is_finite()) || x1 <= x0 || y1 <= y0 {
            return Err(loc.at(a.span(), "render.axis", format!(
                "[xmin, xmax, ymin, ymax] must be finite with xmin < xmax and ymin < ymax (got [{x0}, {x1}, {y0}, {y1}])"
            )));
        }
        cfg.axis = Some([x0, x1, y0, y1]);
    }
    if let Some(st) = &r.stride {
        let v = *st.get_ref();
        if v < 1 {
            return Err(loc.at(
                st.span(),
                "render.stride",
                format!("must be a whole number of steps, at least 1 (got {v})"),
            ));
        }
        cfg.stride = v as usize;
    }
    if let Some(b) = &r.body {
        let b = b.get_ref();
        cfg.body_length = positive(loc, &b.length, "render.body.length", "m")?;
        cfg.body_width = positive(loc, &b.width, "render.body.width", "m")?;
    }
    if let Some(t) = &r.title {
        cfg.title = Some(t.get_ref().clone());
    }
    if let Some(u) = &r.length_unit {
        let v = u.get_ref().trim();
        if v.is_empty() || v.len() > 16 {
            return Err(loc.at(
                u.span(),
                "render.length_unit",
                "a short unit name, e.g. \"m\" or \"units\"",
            ));
        }
        cfg.length_unit = v.to_string();
    }
    let color = |c: &Option<S<String>>, key: &str, default| -> Result<_, ScenarioError> {
        match c {
            None => Ok(default),
            Some(c) => matlab_color(c.get_ref()).ok_or_else(|| loc.at(c.span(), key, format!(
                "`{}` is not a MATLAB colour: use r, g, b, c, m, y, k, w or red, green, blue, cyan, magenta, yellow, black, white",
                c.get_ref()
            ))),
        }
    };
    cfg.body_color = color(&r.body_color, "render.body_color", cfg.body_color)?;
    cfg.path_color = color(&r.path_color, "render.path_color", cfg.path_color)?;
    cfg.reference_color = color(
        &r.reference_color,
        "render.reference_color",
        cfg.reference_color,
    )?;
    Ok(cfg)
}

fn positive(loc: &Located, v: &S<f64>, key: &str, unit: &str) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(loc.at(
            v.span(),
            key,
            if unit.is_empty() {
                format!("must be positive and finite (got {x})")
            } else {
                format!("must be a positive, finite number of {unit} (got {x})")
            },
        ))
    }
}

fn finite(loc: &Located, v: &S<f64>, key: &str) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(loc.at(v.span(), key, format!("must be finite (got {x})")))
    }
}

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
        RobotKind::Unicycle | RobotKind::Body => &[],
    }
}

fn resolve_robot(loc: &Located, spanned: &S<RobotFile>) -> Result<Robot, ScenarioError> {
    let r = spanned.get_ref();
    let kind = *r.kind.get_ref();
    let allowed = keys_for(kind);
    let present: [(&str, Option<std::ops::Range<usize>>); 9] = [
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
    let robot_span = spanned.span();
    let need = |v: &Option<S<f64>>, key: &str, unit: &str| -> Result<f64, ScenarioError> {
        match v {
            Some(v) => positive(loc, v, &format!("robot.{key}"), unit),
            None => Err(loc.at(
                robot_span.clone(),
                format!("robot.{key}"),
                format!("robot kind `{}` needs `{key}` ({unit})", kind.name()),
            )),
        }
    };
    // Exactly one of a half length and its full length.
    let half_or_full = |half: &Option<S<f64>>,
                        full: &Option<S<f64>>,
                        hk: &str,
                        fk: &str|
     -> Result<f64, ScenarioError> {
        match (half, full) {
            (Some(h), None) => positive(loc, h, &format!("robot.{hk}"), "m"),
            (None, Some(f)) => Ok(positive(loc, f, &format!("robot.{fk}"), "m")? / 2.0),
            (Some(_), Some(f)) => Err(loc.at(
                f.span(),
                format!("robot.{fk}"),
                format!("give either `{hk}` or `{fk}`, not both"),
            )),
            (None, None) => Err(loc.at(
                robot_span.clone(),
                format!("robot.{hk}"),
                format!(
                    "robot kind `{}` needs `{hk}` (m) or `{fk}` (m, twice as long)",
                    kind.name()
                ),
            )),
        }
    };
    let wheel_err = |e: crate::kinematics::wheel::WheelModelError| {
        loc.at(robot_span.clone(), "robot", e.to_string())
    };
    let robot = match kind {
        RobotKind::Differential => {
            let a = need(&r.wheel_radius, "wheel_radius", "m")?;
            let d = half_or_full(&r.half_track, &r.track_width, "half_track", "track_width")?;
            Robot::differential(a, d).map_err(wheel_err)?
        }
        RobotKind::Mecanum => {
            let a = need(&r.wheel_radius, "wheel_radius", "m")?;
            let ly = half_or_full(&r.half_track, &r.track_width, "half_track", "track_width")?;
            let lx = half_or_full(
                &r.half_wheelbase,
                &r.wheelbase,
                "half_wheelbase",
                "wheelbase",
            )?;
            Robot::mecanum(a, lx, ly).map_err(wheel_err)?
        }
        RobotKind::Omni3 | RobotKind::Omni4 => {
            let a = need(&r.wheel_radius, "wheel_radius", "m")?;
            let l = need(&r.center_distance, "center_distance", "m")?;
            let first = match &r.first_wheel_angle_deg {
                Some(v) => finite(loc, v, "robot.first_wheel_angle_deg")?.to_radians(),
                None => 0.0,
            };
            let count = if kind == RobotKind::Omni3 { 3 } else { 4 };
            Robot::omni(count, a, l, first).map_err(wheel_err)?
        }
        RobotKind::Custom => {
            let list = match &r.wheel {
                Some(w) if !w.get_ref().is_empty() => w.get_ref(),
                Some(w) => return Err(loc.at(w.span(), "robot.wheel", "the wheel table is empty, so A has rank 0: list at least one [[robot.wheel]]")),
                None => return Err(loc.at(robot_span.clone(), "robot.wheel", "a `custom` robot lists its wheels as [[robot.wheel]] tables (radius, x, y, mount_angle_deg, roller_angle_deg); with none, A has rank 0")),
            };
            let mut wheels = Vec::with_capacity(list.len());
            for (i, w) in list.iter().enumerate() {
                let k = |f: &str| format!("robot.wheel[{}].{f}", i + 1);
                let w = w.get_ref();
                let deg = |v: &Option<S<f64>>, f: &str| -> Result<f64, ScenarioError> {
                    v.as_ref()
                        .map_or(Ok(0.0), |v| Ok(finite(loc, v, &k(f))?.to_radians()))
                };
                let roller = deg(&w.roller_angle_deg, "roller_angle_deg")?;
                if let Some(v) = &w.roller_angle_deg
                    && roller.cos().abs() < 1e-9
                {
                    return Err(loc.at(v.span(), k("roller_angle_deg"), "a roller at +-90 degrees to the wheel's rolling direction makes tan(phi) infinite: such a wheel constrains nothing"));
                }
                wheels.push(Wheel {
                    name: w.name.clone().unwrap_or_else(|| format!("w{}", i + 1)),
                    radius: positive(loc, &w.radius, &k("radius"), "m")?,
                    x: finite(loc, &w.x, &k("x"))?,
                    y: finite(loc, &w.y, &k("y"))?,
                    mount_angle: deg(&w.mount_angle_deg, "mount_angle_deg")?,
                    roller_angle: roller,
                });
            }
            Robot::custom(wheels).map_err(wheel_err)?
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

fn resolve_segment(
    loc: &Located,
    robot: &Robot,
    dt: f64,
    index: usize,
    spanned: &S<SegmentFile>,
    model: Option<&PwmModel>,
) -> Result<SegmentPlan, ScenarioError> {
    let s = spanned.get_ref();
    let key = |f: &str| format!("segment[{index}].{f}");
    let inputs: Vec<(&str, std::ops::Range<usize>)> = [
        ("wheel_speeds", s.wheel_speeds.as_ref().map(S::span)),
        ("motor_rpm", s.motor_rpm.as_ref().map(S::span)),
        ("body_velocity", s.body_velocity.as_ref().map(S::span)),
        ("unicycle", s.unicycle.as_ref().map(S::span)),
        ("reference", s.reference.as_ref().map(S::span)),
        ("profile", s.profile.as_ref().map(S::span)),
        ("pursuit", s.pursuit.as_ref().map(S::span)),
        ("goto", s.goto.as_ref().map(S::span)),
        ("pwm", s.pwm.as_ref().map(S::span)),
    ]
    .into_iter()
    .filter_map(|(k, sp)| sp.map(|sp| (k, sp)))
    .collect();
    let seg_span = spanned.span();
    match inputs.len() {
        0 => {
            return Err(loc.at(
                seg_span,
                format!("segment[{index}]"),
                "needs one input: wheel_speeds, motor_rpm, body_velocity, unicycle, reference, profile, pursuit, goto or pwm",
            ));
        }
        1 => {}
        _ => {
            return Err(loc.at(
                inputs[1].1.clone(),
                key(inputs[1].0),
                format!(
                    "a segment takes one input, but it has both `{}` and `{}`",
                    inputs[0].0, inputs[1].0
                ),
            ));
        }
    }
    let (k, span) = inputs[0].clone();
    let controlled = matches!(k, "reference" | "profile" | "pursuit" | "goto");
    for (extra, sp, applies) in [
        ("gain", s.gain.as_ref().map(S::span), k == "reference"),
        (
            "max_wheel_speed",
            s.max_wheel_speed.as_ref().map(S::span),
            matches!(k, "reference" | "pursuit" | "goto"),
        ),
    ] {
        if let (Some(sp), false) = (sp, applies) {
            return Err(loc.at(sp, key(extra), format!("does not apply to a `{k}` segment")));
        }
    }
    let steps = match &s.duration {
        Some(d) => {
            let duration = positive(loc, d, &key("duration"), "s")?;
            let exact = duration / dt;
            let steps = exact.round();
            if steps < 1.0 || (steps * dt - duration).abs() > 1e-9 * duration.max(1.0) {
                let nearest = round_sig(steps.max(1.0) * dt);
                return Err(loc.at(d.span(), key("duration"), format!(
                    "{duration} s is not a whole number of steps of dt = {dt} s; the nearest valid duration is {nearest} s"
                )));
            }
            Some(steps as usize)
        }
        None if k == "profile" => None,
        None => {
            return Err(loc.at(
                seg_span,
                key("duration"),
                if controlled {
                    "missing required key `duration` (for pursuit and goto: the time limit, in s)"
                } else {
                    "missing required key `duration` (s)"
                },
            ));
        }
    };
    if controlled {
        let (input, needed) = control::resolve(loc, robot, dt, index, s, steps)?;
        let steps = match (steps, needed) {
            (Some(given), Some(need)) if given < need => {
                return Err(loc.at(s.duration.as_ref().map_or(span.clone(), S::span), key("duration"), format!(
                    "the profile takes {:.6} s ({need} steps), longer than the segment's {} s; leave `duration` out to fit it",
                    need as f64 * dt, given as f64 * dt
                )));
            }
            (Some(given), _) => given,
            (None, Some(need)) => need,
            (None, None) => unreachable!("only a profile may leave out its duration"),
        };
        return Ok(SegmentPlan {
            label: s.label.clone(),
            steps,
            input,
        });
    }
    let steps = steps.expect("constant inputs have a duration");
    if k == "pwm" {
        let Some(m) = model else {
            return Err(loc.at(
                span,
                key("pwm"),
                "PWM inputs need the grey-box model: add [dynamics.model] with p1..p6",
            ));
        };
        let pwm = *s.pwm.as_ref().expect("present").get_ref();
        if !pwm.iter().all(|v| v.is_finite()) {
            return Err(loc.at(span, key("pwm"), "values must be finite"));
        }
        // The model's (v, w) drive the robot as a unicycle: it must turn and go forward.
        control::check_reach(
            loc,
            robot,
            span.clone(),
            &key("pwm"),
            Twist::new(1.0, 0.0, 1.0),
        )?;
        let first = !m.first_seen.replace(true);
        let drive =
            crate::dynamics::drive::PwmDrive::new(m.params, pwm, m.initial, first, m.state.clone());
        return Ok(SegmentPlan {
            label: s.label.clone(),
            steps,
            input: SegmentInput::Controlled(Box::new(drive)),
        });
    }
    let check_finite =
        |vals: &[f64], span: std::ops::Range<usize>, k: &str| -> Result<(), ScenarioError> {
            match vals.iter().find(|v| !v.is_finite()) {
                Some(v) => Err(loc.at(span, key(k), format!("values must be finite (got {v})"))),
                None => Ok(()),
            }
        };
    let wheel_list = |v: &S<Vec<f64>>, k: &str, unit: &str| -> Result<Vec<f64>, ScenarioError> {
        let n = robot.wheel_count();
        if n == 0 {
            return Err(loc.at(
                v.span(),
                key(k),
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
            return Err(loc.at(
                v.span(),
                key(k),
                format!(
                    "robot kind `{}` has {n} wheels ({}), but {} {unit} values were given",
                    robot.kind.name(),
                    robot.wheel_names().join(", "),
                    v.get_ref().len()
                ),
            ));
        }
        check_finite(v.get_ref(), v.span(), k)?;
        Ok(v.get_ref().clone())
    };
    let (input, twist) = match k {
        "wheel_speeds" => (
            SegmentInput::WheelSpeeds(wheel_list(s.wheel_speeds.as_ref().unwrap(), k, "rad/s")?),
            None,
        ),
        "motor_rpm" => (
            SegmentInput::MotorRpm(wheel_list(s.motor_rpm.as_ref().unwrap(), k, "rpm")?),
            None,
        ),
        "body_velocity" => {
            let [u, v, r] = *s.body_velocity.as_ref().unwrap().get_ref();
            check_finite(&[u, v, r], span.clone(), k)?;
            let t = Twist::new(u, v, r);
            (SegmentInput::BodyTwist(t), Some(t))
        }
        _ => {
            let [v, omega] = *s.unicycle.as_ref().unwrap().get_ref();
            check_finite(&[v, omega], span.clone(), k)?;
            (
                SegmentInput::Unicycle { v, omega },
                Some(Twist::new(v, 0.0, omega)),
            )
        }
    };
    if let Some(twist) = twist {
        let miss = robot.infeasible_part(twist);
        let scale = twist.to_vec().abs().max_element().max(1.0);
        if miss.to_vec().abs().max_element() > 1e-9 * scale {
            return Err(loc.at(span, key(k), format!(
                "robot kind `{}` cannot produce this twist (rank {}): the part (u, v, r) = ({:.6}, {:.6}, {:.6}) is out of its reach{}",
                robot.kind.name(), robot.rank(), miss.u + 0.0, miss.v + 0.0, miss.r + 0.0,
                if matches!(robot.kind, RobotKind::Differential | RobotKind::Unicycle) { "; it cannot move sideways, so v must be 0" } else { "" }
            )));
        }
    }
    Ok(SegmentPlan {
        label: s.label.clone(),
        steps,
        input,
    })
}

/// Trims the round-off of `k * dt` for display (0.30000000000000004 -> 0.3).
fn round_sig(x: f64) -> f64 {
    let p = 10f64.powi(12 - x.abs().log10().ceil() as i32);
    (x * p).round() / p
}
