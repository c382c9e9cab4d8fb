//! The summary plots every run gets, as figures: states, path, twist, wheel speeds and, when the
//! run tracks a reference, the tracking error. Pure layout over a run; the renderer draws them.

use crate::kinematics::{InputKind, Pose, Robot, RobotKind, Run, Simulation, wrap_angle};
use crate::plot::figure::{COLOR_ORDER, letter};
use crate::plot::{Axes, Figure, Patch, Series};
use crate::scenario::RenderSettings;
use crate::view::RobotShape;

/// A named figure: `name` is the PNG's file stem in `plots/`.
pub struct SummaryPlot {
    pub name: &'static str,
    pub figure: Figure,
}

fn series(label: &str, x: &[f64], y: Vec<f64>, spec: &str) -> Series {
    Series::new(Some(label), x.to_vec(), y, spec).expect("built-in line specs are valid")
}

fn time_axes(title: String, ylabel: &str, series: Vec<Series>) -> Axes {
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
fn robot_patches(shape: &RobotShape, pose: Pose, label: Option<&str>) -> Vec<Patch> {
    let (s, c) = pose.psi.sin_cos();
    shape
        .parts
        .iter()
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

/// The figures for a finished run, `width` x `height` pixels each.
pub fn summary_plots(
    sim: &Simulation,
    run: &Run,
    cfg: &RenderSettings,
    width: u32,
    height: u32,
) -> Vec<SummaryPlot> {
    let traj = &run.trajectory;
    let t = &traj.t;
    let name = &sim.name;
    let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..traj.len()).map(f).collect() };
    let mut plots = Vec::new();

    plots.push(SummaryPlot {
        name: "states",
        figure: Figure::new(
            width,
            height,
            vec![time_axes(
                format!("{name}: states"),
                "η, [units]",
                vec![
                    series(
                        &format!("x, [{}]", cfg.length_unit),
                        t,
                        col(&|k| traj.pose[k].x),
                        "r-",
                    ),
                    series(
                        &format!("y, [{}]", cfg.length_unit),
                        t,
                        col(&|k| traj.pose[k].y),
                        "b--",
                    ),
                    series("ψ, [rad]", t, col(&|k| traj.pose[k].psi), "m-"),
                ],
            )],
        ),
    });

    let shape = RobotShape::new(&sim.robot, cfg.body_length, cfg.body_width, cfg.body_color);
    let (start, end) = (traj.pose[0], *traj.pose.last().expect("a run has rows"));
    let mut patches = robot_patches(&shape, start, Some("MR"));
    patches.extend(robot_patches(&shape, end, None));
    let mut path_series = Vec::new();
    if let Some(reference) = &run.reference {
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
    path_series.push(
        series(
            "Path",
            &col(&|k| traj.pose[k].x),
            col(&|k| traj.pose[k].y),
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
    plots.push(SummaryPlot {
        name: "path",
        figure: Figure::new(
            width,
            height,
            vec![Axes {
                title: Some(format!("{name}: path")),
                xlabel: format!("x, [{}]", cfg.length_unit),
                ylabel: format!("y, [{}]", cfg.length_unit),
                equal: true,
                grid: true,
                legend: true,
                patches,
                series: path_series,
                limits: None,
            }],
        ),
    });

    plots.push(SummaryPlot {
        name: "twist",
        figure: Figure::new(
            width,
            height,
            vec![time_axes(
                format!("{name}: body twist"),
                "ζ, [units]",
                vec![
                    series("u, [m/s]", t, col(&|k| traj.twist[k].u), "-")
                        .with_color(COLOR_ORDER[0]),
                    series("v, [m/s]", t, col(&|k| traj.twist[k].v), "--")
                        .with_color(COLOR_ORDER[1]),
                    series("r, [rad/s]", t, col(&|k| traj.twist[k].r), "-")
                        .with_color(COLOR_ORDER[2]),
                ],
            )],
        ),
    });

    if traj.wheel_count > 0 {
        let wheels = wheel_labels(&sim.robot)
            .iter()
            .enumerate()
            .map(|(i, label)| {
                let spec = if i % 2 == 0 { "-" } else { "--" };
                series(label, t, col(&|k| traj.wheel_speeds_at(k)[i]), spec)
                    .with_color(COLOR_ORDER[i % COLOR_ORDER.len()])
            })
            .collect();
        plots.push(SummaryPlot {
            name: "wheels",
            figure: Figure::new(
                width,
                height,
                vec![time_axes(
                    format!("{name}: wheel speeds"),
                    "ω, [rad/s]",
                    wheels,
                )],
            ),
        });
    }

    // Motion profiles: position and speed against time, as the assignment plots them.
    if let Some((i, seg)) = run
        .segments
        .iter()
        .enumerate()
        .find(|(_, s)| s.input == InputKind::Profile)
    {
        let rows = seg.first_row..=(seg.first_row + seg.steps).min(traj.len() - 1);
        let t0 = seg.start_time;
        let ts: Vec<f64> = rows.clone().map(|k| traj.t[k] - t0).collect();
        let rotation = traj.twist[seg.first_row].u == 0.0
            && traj.twist[rows.clone()].iter().any(|z| z.r != 0.0);
        let (pos, speed, unit, vunit): (Vec<f64>, Vec<f64>, &str, &str) = if rotation {
            let psi0 = traj.pose[seg.first_row].psi;
            (
                rows.clone().map(|k| traj.pose[k].psi - psi0).collect(),
                rows.clone().map(|k| traj.twist[k].r).collect(),
                "rotation, [rad]",
                "r, [rad/s]",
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
                "distance, [m]",
                "u, [m/s]",
            )
        };
        let label = seg
            .label
            .clone()
            .unwrap_or_else(|| format!("segment {}", i + 1));
        plots.push(SummaryPlot {
            name: "profile",
            figure: Figure::new(
                width,
                height,
                vec![
                    time_axes(
                        format!("{name}: motion profile ({label})"),
                        unit,
                        vec![series(unit, &ts, pos, "b-")],
                    ),
                    time_axes(String::new(), vunit, vec![series(vunit, &ts, speed, "r-")]),
                ],
            ),
        });
    }

    if let Some(reference) = &run.reference {
        let e = |f: &dyn Fn(Pose, Pose) -> f64| -> Vec<f64> {
            (0..traj.len())
                .map(|k| f(reference[k], traj.pose[k]))
                .collect()
        };
        plots.push(SummaryPlot {
            name: "error",
            figure: Figure::new(
                width,
                height,
                vec![time_axes(
                    format!("{name}: tracking error"),
                    "η_e, [units]",
                    vec![
                        series("x_e, [m]", t, e(&|d, p| d.x - p.x), "-").with_color(COLOR_ORDER[0]),
                        series("y_e, [m]", t, e(&|d, p| d.y - p.y), "-").with_color(COLOR_ORDER[1]),
                        series("ψ_e, [rad]", t, e(&|d, p| wrap_angle(d.psi - p.psi)), "-")
                            .with_color(COLOR_ORDER[2]),
                    ],
                )],
            ),
        });
    }
    plots
}
