//! The summary plots every run gets, as figures: states, path, twist, wheel speeds and, when the
//! run has them, its first motion profile and the tracking error. Pure layout over a run; the
//! renderer draws them. It reads runs from `kinematics` and must not know `control` (the
//! tracking error is [`wmr_model::kinematics::pose_error`]'s), the GPU or files.

use crate::plot::figure::{COLOR_ORDER, letter};
use crate::plot::{Axes, Figure, Patch, Series, decimate};
use crate::view::RobotShape;
use wmr_model::kinematics::simulate::SegmentReport;
use wmr_model::kinematics::{
    InputKind, Pose, Robot, RobotKind, Run, Simulation, Trajectory, pose_error,
};
use wmr_model::scenario::RenderSettings;

/// A named figure: `name` is the PNG's file stem in `plots/`.
pub struct SummaryPlot {
    pub name: &'static str,
    pub figure: Figure,
}

/// A series of the run, thinned before layout when it is long (see [`decimate::thin`]), so the
/// figures of a five-million-step run hold tens of thousands of points.
pub(super) fn series(label: &str, x: &[f64], y: Vec<f64>, spec: &str) -> Series {
    let keep = decimate::thin(x, &y);
    let (x, y) = if keep.len() == x.len() && keep.len() == y.len() {
        (x.to_vec(), y)
    } else {
        (
            keep.iter().map(|&i| x[i]).collect(),
            keep.iter().map(|&i| y[i]).collect(),
        )
    };
    Series::new(Some(label), x, y, spec).expect("built-in line specs are valid")
}

pub(super) fn time_axes(title: String, ylabel: &str, series: Vec<Series>) -> Axes {
    Axes {
        title: (!title.is_empty()).then_some(title),
        xlabel: "t, [s]".into(),
        ylabel: ylabel.into(),
        grid: true,
        legend: true,
        series,
        ..Default::default()
    }
}

/// Legend names of the wheels: left/right for a differential drive, w1..wn otherwise (with the
/// preset's name where it has one, e.g. `w1 (front-left)`).
pub fn wheel_labels(robot: &Robot) -> Vec<String> {
    let names = robot.wheel_names();
    if robot.kind == RobotKind::Differential {
        return names;
    }
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let w = format!("w{}", i + 1);
            if *n == w { w } else { format!("{w} ({n})") }
        })
        .collect()
}

/// The robot's outline parts placed at `pose`, as patches in data coordinates.
/// Steered wheels are drawn at `angles` (the run's steering angles at that pose).
pub(super) fn robot_patches(
    shape: &RobotShape,
    pose: Pose,
    angles: &[f64],
    label: Option<&str>,
) -> Vec<Patch> {
    let (s, c) = pose.psi.sin_cos();
    shape
        .parts
        .iter()
        .chain(shape.steered_parts(angles).iter())
        .enumerate()
        .map(|(i, part)| Patch {
            label: if i == 0 {
                label.map(str::to_string)
            } else {
                None
            },
            points: part
                .points
                .iter()
                .map(|p| [pose.x + c * p[0] - s * p[1], pose.y + s * p[0] + c * p[1]])
                .collect(),
            fill: part.fill,
            edge: part.outline.map(|(e, _)| e),
        })
        .collect()
}

/// What every figure of one run is drawn from.
struct Ctx<'a> {
    sim: &'a Simulation,
    run: &'a Run,
    cfg: &'a RenderSettings,
    width: u32,
    height: u32,
}

impl Ctx<'_> {
    fn traj(&self) -> &Trajectory {
        &self.run.trajectory
    }

    /// Column `f(k)` over every row of the trajectory.
    fn col(&self, f: &dyn Fn(usize) -> f64) -> Vec<f64> {
        (0..self.traj().len()).map(f).collect()
    }

    fn plot(&self, name: &'static str, axes: Vec<Axes>) -> SummaryPlot {
        SummaryPlot {
            name,
            figure: Figure::new(self.width, self.height, axes)
                .with_font_scale(self.cfg.font_scale)
                .with_line_width(self.cfg.line_width),
        }
    }

    /// A figure of one time axes titled `<scenario>: <what>`.
    fn time_plot(
        &self,
        name: &'static str,
        what: &str,
        ylabel: &str,
        series: Vec<Series>,
    ) -> SummaryPlot {
        let title = format!("{}: {what}", crate::draw::tex::escape(&self.sim.name));
        self.plot(name, vec![time_axes(title, ylabel, series)])
    }
}

/// The figures for a finished run, `width` x `height` pixels each.
pub fn summary_plots(
    sim: &Simulation,
    run: &Run,
    cfg: &RenderSettings,
    width: u32,
    height: u32,
) -> Vec<SummaryPlot> {
    let cx = Ctx {
        sim,
        run,
        cfg,
        width,
        height,
    };
    let mut plots = vec![states_plot(&cx), path_plot(&cx), twist_plot(&cx)];
    plots.extend(wheels_plot(&cx));
    plots.extend(profile_plot(&cx));
    plots.extend(error_plot(&cx));
    plots
}

/// The pose against time.
fn states_plot(cx: &Ctx) -> SummaryPlot {
    let (traj, unit) = (cx.traj(), &cx.cfg.length_unit);
    let t = &traj.t;
    cx.time_plot(
        "states",
        "states",
        &format!("x, y [{unit}], ψ [rad]"),
        vec![
            series(
                &format!("x, [{unit}]"),
                t,
                cx.col(&|k| traj.pose[k].x),
                "r-",
            ),
            series(
                &format!("y, [{unit}]"),
                t,
                cx.col(&|k| traj.pose[k].y),
                "b--",
            ),
            series("ψ, [rad]", t, cx.col(&|k| traj.pose[k].psi), "m-"),
        ],
    )
}

/// The path followers' waypoint paths as a thin black line through squares, as the frames
/// draw them; one legend entry for all.
pub(super) fn waypoint_series(sim: &Simulation) -> Vec<Series> {
    sim.waypoint_lists()
        .into_iter()
        .enumerate()
        .map(|(i, w)| {
            let (x, y) = w.iter().map(|p| (p[0], p[1])).unzip();
            let mut s = Series::new((i == 0).then_some("Waypoints"), x, y, "k-s")
                .expect("a built-in line spec is valid");
            s.width = 0.5;
            s
        })
        .collect()
}

/// The path in the plane, with the robot drawn at its start and end, the reference, if any,
/// and the waypoints of path followers.
fn path_plot(cx: &Ctx) -> SummaryPlot {
    let (traj, cfg) = (cx.traj(), cx.cfg);
    let shape = RobotShape::new(
        &cx.sim.robot,
        cfg.body_length,
        cfg.body_width,
        cfg.body_color,
    );
    let (start, end) = (traj.pose[0], *traj.pose.last().expect("a run has rows"));
    let traj = cx.traj();
    let mut patches = robot_patches(&shape, start, traj.steering_at(0), Some("MR"));
    patches.extend(robot_patches(
        &shape,
        end,
        traj.steering_at(traj.len() - 1),
        None,
    ));
    let mut path_series = Vec::new();
    if let Some(reference) = &cx.run.reference {
        path_series.push(
            series(
                "Reference",
                &reference.iter().map(|p| p.x).collect::<Vec<_>>(),
                reference.iter().map(|p| p.y).collect(),
                "--",
            )
            .with_color(cfg.reference_color),
        );
    }
    path_series.extend(waypoint_series(cx.sim));
    path_series.push(
        series(
            "Path",
            &cx.col(&|k| traj.pose[k].x),
            cx.col(&|k| traj.pose[k].y),
            "-",
        )
        .with_color(cfg.path_color),
    );
    path_series.push(
        series("Start", &[start.x], vec![start.y], "o")
            .with_color(letter("k"))
            .filled(letter("w")),
    );
    path_series.push(
        series("End", &[end.x], vec![end.y], "s")
            .with_color(letter("k"))
            .filled(letter("k")),
    );
    cx.plot(
        "path",
        vec![path_axes(
            &crate::draw::tex::escape(&cx.sim.name),
            &cfg.length_unit,
            patches,
            path_series,
        )],
    )
}

/// The path plot's axes, titled `TITLE: path`: equal scales, grid and legend, no fixed limits
/// (a single run's and the runs drawn together's).
pub(super) fn path_axes(
    title: &str,
    length_unit: &str,
    patches: Vec<Patch>,
    series: Vec<Series>,
) -> Axes {
    Axes {
        title: Some(format!("{title}: path")),
        xlabel: format!("x, [{length_unit}]"),
        ylabel: format!("y, [{length_unit}]"),
        equal: true,
        grid: true,
        legend: true,
        patches,
        series,
        limits: None,
    }
}

/// The body twist against time.
fn twist_plot(cx: &Ctx) -> SummaryPlot {
    let (traj, unit) = (cx.traj(), &cx.cfg.length_unit);
    let t = &traj.t;
    let speed = format!("[{unit}/s]");
    cx.time_plot(
        "twist",
        "body twist",
        &format!("u, v {speed}, r [rad/s]"),
        vec![
            series(&format!("u, {speed}"), t, cx.col(&|k| traj.twist[k].u), "-")
                .with_color(COLOR_ORDER[0]),
            series(
                &format!("v, {speed}"),
                t,
                cx.col(&|k| traj.twist[k].v),
                "--",
            )
            .with_color(COLOR_ORDER[1]),
            series("r, [rad/s]", t, cx.col(&|k| traj.twist[k].r), "-").with_color(COLOR_ORDER[2]),
        ],
    )
}

/// The wheel speeds against time, for a robot with wheels.
fn wheels_plot(cx: &Ctx) -> Option<SummaryPlot> {
    let traj = cx.traj();
    if traj.wheel_count == 0 {
        return None;
    }
    let wheels = wheel_labels(&cx.sim.robot)
        .iter()
        .enumerate()
        .map(|(i, label)| {
            let spec = if i % 2 == 0 { "-" } else { "--" };
            series(
                &crate::draw::tex::escape(label),
                &traj.t,
                cx.col(&|k| traj.wheel_speeds_at(k)[i]),
                spec,
            )
            .with_color(COLOR_ORDER[i % COLOR_ORDER.len()])
        })
        .collect();
    if traj.steer_count == 0 {
        return Some(cx.time_plot("wheels", "wheel speeds", "ω, [rad/s]", wheels));
    }
    let title = format!(
        "{}: wheel speeds and steering angles",
        crate::draw::tex::escape(&cx.sim.name)
    );
    let angles = cx
        .sim
        .robot
        .steered_names()
        .iter()
        .enumerate()
        .map(|(i, name)| {
            series(
                &format!("β{} ({})", i + 1, crate::draw::tex::escape(name)),
                &traj.t,
                cx.col(&|k| traj.steering_at(k)[i].to_degrees()),
                if i % 2 == 0 { "-" } else { "--" },
            )
            .with_color(COLOR_ORDER[i % COLOR_ORDER.len()])
        })
        .collect();
    Some(cx.plot(
        "wheels",
        vec![
            time_axes(title, "ω, [rad/s]", wheels),
            time_axes(String::new(), "β, [deg]", angles),
        ],
    ))
}

/// Position and speed of a profiled move since its segment began: (position, speed, position
/// label, speed label), lengths in `unit`.
fn profile_curves(
    traj: &Trajectory,
    seg: &SegmentReport,
    unit: &str,
) -> (Vec<f64>, Vec<f64>, String, String) {
    let rows = seg.first_row..=(seg.first_row + seg.steps).min(traj.len() - 1);
    let rotation =
        traj.twist[seg.first_row].u == 0.0 && traj.twist[rows.clone()].iter().any(|z| z.r != 0.0);
    if rotation {
        let psi0 = traj.pose[seg.first_row].psi;
        (
            rows.clone().map(|k| traj.pose[k].psi - psi0).collect(),
            rows.clone().map(|k| traj.twist[k].r).collect(),
            "rotation, [rad]".into(),
            "r, [rad/s]".into(),
        )
    } else {
        let mut s = 0.0;
        let mut d = vec![0.0];
        for k in rows.clone().skip(1) {
            let (a, b) = (traj.pose[k - 1], traj.pose[k]);
            s += (b.x - a.x).hypot(b.y - a.y) * traj.twist[k - 1].u.signum();
            d.push(s);
        }
        (
            d,
            rows.clone().map(|k| traj.twist[k].u).collect(),
            format!("distance, [{unit}]"),
            format!("u, [{unit}/s]"),
        )
    }
}

/// Motion profiles: position and speed against time, as the assignment plots them (the run's
/// first profile segment).
fn profile_plot(cx: &Ctx) -> Option<SummaryPlot> {
    let traj = cx.traj();
    let (i, seg) = cx
        .run
        .segments
        .iter()
        .enumerate()
        .find(|(_, s)| s.input == InputKind::Profile)?;
    let rows = seg.first_row..=(seg.first_row + seg.steps).min(traj.len() - 1);
    let ts: Vec<f64> = rows.map(|k| traj.t[k] - seg.start_time).collect();
    let (pos, speed, unit, vunit) = profile_curves(traj, seg, &cx.cfg.length_unit);
    let label = seg.label.clone().unwrap_or_else(|| format!("segment[{i}]"));
    Some(cx.plot(
        "profile",
        vec![
            time_axes(
                format!(
                    "{}: motion profile ({label})",
                    crate::draw::tex::escape(&cx.sim.name)
                ),
                &unit,
                vec![series(&unit, &ts, pos, "b-")],
            ),
            time_axes(
                String::new(),
                &vunit,
                vec![series(&vunit, &ts, speed, "r-")],
            ),
        ],
    ))
}

/// The tracking error e = eta_d - eta against time, for a run that tracks a reference.
fn error_plot(cx: &Ctx) -> Option<SummaryPlot> {
    let (traj, reference) = (cx.traj(), cx.run.reference.as_ref()?);
    let (t, unit) = (&traj.t, &cx.cfg.length_unit);
    let e = |f: &dyn Fn(Pose, Pose) -> f64| -> Vec<f64> {
        (0..traj.len())
            .map(|k| f(reference[k], traj.pose[k]))
            .collect()
    };
    Some(cx.time_plot(
        "error",
        "tracking error",
        &format!("e_x, e_y [{unit}], e_ψ [rad]"),
        vec![
            series(&format!("e_x, [{unit}]"), t, e(&|d, p| pose_error(d, p).x), "-")
                .with_color(COLOR_ORDER[0]),
            series(&format!("e_y, [{unit}]"), t, e(&|d, p| pose_error(d, p).y), "-")
                .with_color(COLOR_ORDER[1]),
            series("e_ψ, [rad]", t, e(&|d, p| pose_error(d, p).z), "-")
                .with_color(COLOR_ORDER[2]),
        ],
    ))
}
