//! The summary plots of runs drawn together: every run's path in one plane, and the states and
//! the body twist against one shared time axis, one line per run and signal (the run's colour,
//! a line style per signal), the legend by run name. The same figure layout as one run's
//! plots ([`super::summary`]); pure layout over finished runs.

use super::summary::{SummaryPlot, robot_patches, series, time_axes, waypoint_series};
use super::together::{RunToDraw, run_color};
use crate::plot::figure::letter;
use crate::plot::{Axes, Figure, Series};
use crate::view::RobotShape;
use wmr_base::color::Rgba;

/// Run `index`'s colour in the plots: the first run's path colour, then MATLAB's `lines`.
fn color_of(runs: &[RunToDraw<'_>], index: usize) -> Rgba {
    match index {
        0 => runs[0].cfg.path_color,
        i => run_color(i),
    }
}

/// The figures of `runs` (at least one) drawn together, `width` x `height` pixels each, with
/// the first run's render settings.
pub fn together_plots(runs: &[RunToDraw<'_>], width: u32, height: u32) -> Vec<SummaryPlot> {
    let cfg = runs[0].cfg;
    let title = format!("{} runs", runs.len());
    let figure = |name: &'static str, axes: Axes| SummaryPlot {
        name,
        figure: Figure::new(width, height, vec![axes])
            .with_font_scale(cfg.font_scale)
            .with_line_width(cfg.line_width),
    };
    let unit = &cfg.length_unit;
    let speed = format!("[{unit}/s]");
    let states = per_signal(
        runs,
        &[
            (&format!("x, [{unit}]"), "-", &|r, k| r.trajectory.pose[k].x),
            (&format!("y, [{unit}]"), "--", &|r, k| {
                r.trajectory.pose[k].y
            }),
            ("ψ, [rad]", ":", &|r, k| r.trajectory.pose[k].psi),
        ],
    );
    let twist = per_signal(
        runs,
        &[
            (&format!("u, {speed}"), "-", &|r, k| r.trajectory.twist[k].u),
            (&format!("v, {speed}"), "--", &|r, k| {
                r.trajectory.twist[k].v
            }),
            ("r, [rad/s]", ":", &|r, k| r.trajectory.twist[k].r),
        ],
    );
    vec![
        figure(
            "states",
            time_axes(
                format!("{title}: states"),
                &format!("x, y [{unit}], ψ [rad]"),
                states,
            ),
        ),
        figure("path", path_axes(runs, &title)),
        figure(
            "twist",
            time_axes(
                format!("{title}: body twist"),
                &format!("u, v {speed}, r [rad/s]"),
                twist,
            ),
        ),
    ]
}

/// A signal of a run at row k.
type Signal<'s> = &'s dyn Fn(&wmr_model::kinematics::Run, usize) -> f64;

/// One series per run and signal: `name: signal`, in the run's colour and the signal's style.
fn per_signal(runs: &[RunToDraw<'_>], signals: &[(&str, &str, Signal<'_>)]) -> Vec<Series> {
    let mut out = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let t = &r.run.trajectory.t;
        for (label, spec, f) in signals {
            let y = (0..t.len()).map(|k| f(r.run, k)).collect();
            out.push(
                series(
                    &format!("{}: {label}", crate::draw::tex::escape(r.name)),
                    t,
                    y,
                    spec,
                )
                .with_color(color_of(runs, i)),
            );
        }
    }
    out
}

/// Every run's path in the plane, each robot drawn at its end (the first run's also at its
/// start), the first run's reference and waypoints, if any; the legend names every kind of
/// mark drawn (each run, Start, End).
fn path_axes(runs: &[RunToDraw<'_>], title: &str) -> Axes {
    let first = runs[0];
    let cfg = first.cfg;
    let mut patches = Vec::new();
    let mut paths = Vec::new();
    if let Some(reference) = &first.run.reference {
        let x: Vec<f64> = reference.iter().map(|p| p.x).collect();
        let y = reference.iter().map(|p| p.y).collect();
        paths.push(series("Reference", &x, y, "--").with_color(cfg.reference_color));
    }
    paths.extend(waypoint_series(first.sim));
    let mut ends = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let traj = &r.run.trajectory;
        let fill = if i == 0 { cfg.body_color } else { run_color(i) };
        let shape = RobotShape::new(&r.sim.robot, r.cfg.body_length, r.cfg.body_width, fill);
        let last = traj.len() - 1;
        if i == 0 {
            patches.extend(robot_patches(
                &shape,
                traj.pose[0],
                traj.steering_at(0),
                Some("MR"),
            ));
        }
        patches.extend(robot_patches(
            &shape,
            traj.pose[last],
            traj.steering_at(last),
            None,
        ));
        let x: Vec<f64> = traj.pose.iter().map(|p| p.x).collect();
        let y = traj.pose.iter().map(|p| p.y).collect();
        paths.push(
            series(&crate::draw::tex::escape(r.name), &x, y, "-").with_color(color_of(runs, i)),
        );
        // Every run's end as one run's path plot marks it, named once in the legend: the run's
        // own colour is its path's and its robot's there.
        let end = traj.pose[last];
        let label = (i == 0).then_some("End");
        let mark = Series::new(label, vec![end.x], vec![end.y], "s")
            .expect("a built-in line spec is valid")
            .with_color(letter("k"))
            .filled(letter("k"));
        ends.push(mark);
    }
    let start = first.run.trajectory.pose[0];
    paths.push(
        series("Start", &[start.x], vec![start.y], "o")
            .with_color(letter("k"))
            .filled(letter("w")),
    );
    paths.extend(ends);
    super::summary::path_axes(title, &cfg.length_unit, patches, paths)
}
