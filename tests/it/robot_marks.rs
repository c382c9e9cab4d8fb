//! The robot as a class reads it (issue 29): the heading mark points along psi at every angle
//! (its pixels in CPU- and GPU-rendered frames, a robot turning in place 15 degrees a frame);
//! the default body spans the robot's wheels for every preset and a custom robot with a
//! castor, and a given body that leaves a wheel far outside gets a warning on stderr naming
//! the file (`-q` silences it, as it does the slip warnings); runs drawn together stack in
//! MATLAB's `hold on` order (the last run's robot shows where robots overlap, both
//! renderers); the together path plot's legend names every marker it draws (Start, End).

use crate::common;
use crate::common::gpu_tests::GpuTest;

use std::time::Duration;

use common::{TestRenderer, wmr_within};
use wmr_app::color::darker;
use wmr_app::kinematics::wheel::{Wheel, WheelType};
use wmr_app::kinematics::{Integrator, Robot, Run};
use wmr_app::scenario::{Scenario, default_body};
use wmr_app::view::RobotShape;
use wmr_app::view::palette::opaque_rgb8;
use wmr_app::view::together::run_color;
use wmr_app::view::together_plots::together_plots;
use wmr_app::view::{RunToDraw, plan_together};

pub const GPU: &[GpuTest] = &[
    GpuTest::new("heading_mark_points_along_psi_on_the_gpu", |ctx| {
        heading_mark_points_along_psi_on(&TestRenderer::gpu(ctx))
    }),
    GpuTest::new("the_last_run_drawn_together_is_on_top_on_the_gpu", |ctx| {
        the_last_run_is_on_top_on(&TestRenderer::gpu(ctx))
    }),
];

/// The lecture's robot (a = 0.2 m, d = 0.5 m) turning in place at 15 degrees a second from
/// psi = 0, a frame a second, 400 x 400 px.
const SPIN: &str = r#"
name = "spin15"
[robot]
kind = "differential"
wheel_radius = 0.2
half_track = 0.5
[sim]
dt = 0.1
integrator = "exact"
[[segment]]
duration = 23.0
wheel_speeds = [-0.6544984694978735, 0.6544984694978735]   # r = a/(2d) (w2 - w1)
[render]
size = [400, 400]
axis = [-1.0, 1.0, -1.0, 1.0]
stride = 10
body = { length = 0.4, width = 1.0 }
"#;

#[test]
fn heading_mark_points_along_psi_in_cpu_frames() {
    heading_mark_points_along_psi_on(&TestRenderer::cpu());
}

fn heading_mark_points_along_psi_on(r: &TestRenderer) {
    let s = Scenario::parse(SPIN, "spin15.toml", "spin15").unwrap();
    let run = s.simulation.run().unwrap();
    let plan = wmr_app::view::FramePlan::new(&s.simulation, &run, &s.render);
    let frames = r.frames(&plan, &run.trajectory);
    assert_eq!(frames.len(), 24);
    let mark = opaque_rgb8(darker(s.render.body_color, 0.45)).unwrap();
    let near = |p: [u8; 3]| (0..3).all(|c| p[c].abs_diff(mark[c]) <= 3);
    for (k, img) in frames.iter().enumerate() {
        let psi = run.trajectory.pose[plan.rows[k]].psi;
        assert!((psi - (15.0 * k as f64).to_radians()).abs() < 1e-9);
        let centre = plan.axes.to_px(0.0, 0.0);
        let px_per_m = plan.axes.px_per_unit().0 as f32;
        // The heading in pixels (y down).
        let dir = [psi.cos() as f32, -psi.sin() as f32];
        let px: Vec<[f32; 2]> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| near([p.0[0], p.0[1], p.0[2]]))
            .map(|(x, y, _)| [x as f32 + 0.5 - centre[0], y as f32 + 0.5 - centre[1]])
            // On the body, away from the wheels (0.45 m out), where a black wheel edge over
            // the green body blends to the mark's colour.
            .filter(|p| p[0].hypot(p[1]) < 0.35 * px_per_m)
            .collect();
        let who = format!("{}: frame {k} (psi = {} deg)", r.name(), 15 * k);
        assert!(px.len() >= 60, "{who}: {} px of the mark", px.len());
        let along = |p: &[f32; 2]| p[0] * dir[0] + p[1] * dir[1];
        let across = |p: &[f32; 2]| -p[0] * dir[1] + p[1] * dir[0];
        let n = px.len() as f32;
        let centroid = [
            px.iter().map(|p| p[0]).sum::<f32>() / n,
            px.iter().map(|p| p[1]).sum::<f32>() / n,
        ];
        assert!(
            along(&centroid) > 1.0,
            "{who}: centroid {centroid:?} not ahead"
        );
        assert!(
            across(&centroid).abs() < 2.0,
            "{who}: centroid {centroid:?} off the axis"
        );
        let far = px
            .iter()
            .max_by(|a, b| a[0].hypot(a[1]).total_cmp(&b[0].hypot(b[1])))
            .unwrap();
        let off = across(far).atan2(along(far)).to_degrees();
        assert!(
            off.abs() < 10.0,
            "{who}: farthest pixel {far:?} is {off} deg off psi"
        );
        let span = |f: &dyn Fn(&[f32; 2]) -> f32| {
            let v: Vec<f32> = px.iter().map(f).collect();
            v.iter().copied().fold(f32::MIN, f32::max) - v.iter().copied().fold(f32::MAX, f32::min)
        };
        let (len, wid) = (span(&along), span(&across));
        assert!(
            len >= 2.0 * wid,
            "{who}: the mark is {len} px long, {wid} px wide"
        );
    }
}

/// The shape drawn for `robot` with a body `length` x `width`.
fn drawn(robot: &Robot, length: f64, width: f64) -> RobotShape {
    RobotShape::new(robot, length, width, [0.0, 1.0, 0.0, 1.0])
}

fn differential(half_track: f64) -> String {
    format!(
        "[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = {half_track}\n\
         [sim]\ndt = 0.1\n[[segment]]\nduration = 1.0\nwheel_speeds = [0.5, 0.2]\n"
    )
}

#[test]
fn the_default_body_puts_a_differential_drives_wheels_at_its_sides() {
    for d in [0.5, 0.15] {
        let s = Scenario::parse(&differential(d), "diff.toml", "diff").unwrap();
        let (l, w) = (s.render.body_length, s.render.body_width);
        assert!(!s.render.body_given);
        let shape = drawn(&s.simulation.robot, l, w);
        let body = &shape.parts[0].points;
        let half_w = body.iter().map(|p| p[1].abs()).fold(0.0, f64::max);
        let half_l = body.iter().map(|p| p[0].abs()).fold(0.0, f64::max);
        // The wheel bars: the parts after the heading mark (plain wheels, no rollers).
        let bars = &shape.parts[1 + wmr_app::view::robot_shape::HEADING_PARTS..];
        assert_eq!(bars.len(), 2, "half track {d}");
        for bar in bars {
            let ys: Vec<f64> = bar.points.iter().map(|p| p[1].abs()).collect();
            let (y0, y1) = (
                ys.iter().copied().fold(f64::MAX, f64::min),
                ys.iter().copied().fold(f64::MIN, f64::max),
            );
            let bar_width = y1 - y0;
            // The body's side edge lies within the wheel's width of the wheel: through it.
            assert!(
                y0 - bar_width <= half_w && half_w <= y1 + bar_width,
                "half track {d}: side edge at {half_w}, wheel from {y0} to {y1}"
            );
            assert!(
                y0 <= half_w && half_w <= y1,
                "half track {d}: the edge crosses the wheel"
            );
            // Along x the wheel (2 a long) fits the body.
            assert!(bar.points.iter().all(|p| p[0].abs() <= half_l + 1e-9));
        }
        assert!((w - 2.0 * d).abs() < 1e-12, "half track {d}: width {w}");
        assert!(
            (l - 0.4).abs() < 1e-12,
            "half track {d}: length {l} (the wheel's diameter)"
        );
    }
    // A body given is the body drawn.
    let given = format!(
        "{}[render]\nbody = {{ length = 0.7, width = 0.9 }}\n",
        differential(0.5)
    );
    let s = Scenario::parse(&given, "diff.toml", "diff").unwrap();
    assert_eq!((s.render.body_length, s.render.body_width), (0.7, 0.9));
    assert!(s.render.body_given);
    // No wheels: the lecture's 0.4 x 0.2 patch.
    let s = Scenario::from_path_or_builtin("lecture10-tracking").unwrap();
    assert_eq!((s.render.body_length, s.render.body_width), (0.4, 0.2));
}

#[test]
fn every_presets_default_body_holds_and_meets_its_wheels() {
    let castor = Robot::custom(vec![
        Wheel::new("left", 0.05, 0.05, 0.15, 0.0, 0.0),
        Wheel::new("right", 0.05, 0.05, -0.15, 0.0, 0.0),
        Wheel::new("castor", 0.025, -0.15, 0.0, 2.0, 0.0)
            .with_kind(WheelType::Castor { offset: 0.04 })
            .undriven(),
    ])
    .unwrap();
    let robots = [
        ("differential", Robot::differential(0.2, 0.5).unwrap()),
        ("mecanum", Robot::mecanum(0.05, 0.2, 0.15).unwrap()),
        ("omni3", Robot::omni(3, 0.03, 0.15, 0.0).unwrap()),
        ("omni4", Robot::omni(4, 0.05, 0.2, 0.785).unwrap()),
        ("bicycle", Robot::bicycle(0.3, 1.2).unwrap()),
        ("ackermann", Robot::ackermann(0.33, 2.5, 0.75).unwrap()),
        ("synchro", Robot::synchro(3, 0.05, 0.18).unwrap()),
        ("swerve", Robot::swerve(0.05, 0.25, 0.2).unwrap()),
        ("castor", castor),
    ];
    for (name, robot) in &robots {
        let (l, w) = default_body(robot);
        let (hl, hw) = (0.5 * l, 0.5 * w);
        assert!(l.min(w) >= 0.3 * l.max(w) - 1e-12, "{name}: {l} x {w}");
        let wheels = &robot.wheels.as_ref().unwrap().wheels;
        // Every wheel centre (a castor's axis) on or inside the body.
        for wh in wheels {
            assert!(
                wh.x.abs() <= hl + 1e-9 && wh.y.abs() <= hw + 1e-9,
                "{name}: wheel {} at ({}, {}) outside {l} x {w}",
                wh.name,
                wh.x,
                wh.y
            );
        }
        // Each side of the body meets a wheel (within its radius, a castor's with its trail),
        // unless the side is the minimum share of the other.
        let reach = |wh: &Wheel| {
            wh.radius
                + match wh.kind {
                    WheelType::Castor { offset } => offset,
                    _ => 0.0,
                }
        };
        let meets_x = wheels.iter().any(|wh| hl - wh.x.abs() <= reach(wh) + 1e-9);
        let meets_y = wheels.iter().any(|wh| hw - wh.y.abs() <= reach(wh) + 1e-9);
        assert!(
            meets_x || (l - 0.3 * w).abs() < 1e-9,
            "{name}: front/back far from the wheels"
        );
        assert!(
            meets_y || (w - 0.3 * l).abs() < 1e-9,
            "{name}: sides far from the wheels"
        );
    }
    // The bicycle's wheels on its axis: the width is the minimum share.
    let (l, w) = default_body(&robots[4].1);
    assert!(
        (l - 1.8).abs() < 1e-12 && (w - 0.54).abs() < 1e-12,
        "{l} x {w}"
    );
}

#[test]
fn no_built_in_scenario_is_warned_about_its_body() {
    for b in wmr_app::scenario::builtin::ALL {
        let s = Scenario::from_path_or_builtin(b.name).unwrap();
        let w = s.render.body_warning(&s.simulation.robot, &s.source);
        assert!(w.is_none(), "{}: {w:?}", b.name);
    }
}

#[test]
fn a_body_that_leaves_the_wheels_far_outside_is_warned_about_on_stderr() {
    let tmp = tempfile::tempdir().unwrap();
    let far = format!(
        "{}[render]\nbody = {{ length = 0.4, width = 0.2 }}\n",
        differential(0.5)
    );
    let fits = format!(
        "{}[render]\nbody = {{ length = 0.4, width = 1.0 }}\n",
        differential(0.5)
    );
    std::fs::write(tmp.path().join("far.toml"), far).unwrap();
    std::fs::write(tmp.path().join("fits.toml"), fits).unwrap();
    std::fs::write(tmp.path().join("none.toml"), differential(0.5)).unwrap();
    let run = |args: &[&str]| wmr_within(tmp.path(), args, Duration::from_secs(60));
    let o = run(&["run", "far.toml", "--no-render", "-o", "far"]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.starts_with("warning: far.toml: [render] body"))
        .unwrap_or_else(|| panic!("no body warning in {err:?}"));
    assert!(
        line.contains("wheel `left`") && line.contains("0.400 m outside"),
        "{line}"
    );
    assert!(line.contains("leave `body` out"), "{line}");
    assert_eq!(
        err.lines().filter(|l| l.contains("[render] body")).count(),
        1,
        "{err}"
    );
    // -q prints nothing, as with every warning of a run.
    let o = run(&["run", "far.toml", "--no-render", "-q", "-o", "far-q"]);
    assert!(o.status.success());
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for file in ["fits.toml", "none.toml"] {
        let o = run(&["run", file, "--no-render", "-o", &format!("out-{file}")]);
        assert!(o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("[render] body"), "{file}: {err}");
    }
    // Each run drawn together is checked.
    let o = run(&[
        "run",
        "fits.toml",
        "far.toml",
        "--together",
        "--no-render",
        "-o",
        "t",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning: far.toml: [render] body"), "{err}");
    assert!(!err.contains("fits.toml"), "{err}");
}

/// The lecture's spiral with each integrator, at 400 x 400 px, a frame every 5 s.
fn integrator_runs() -> Vec<(Scenario, Run)> {
    [Integrator::Euler, Integrator::Rk4, Integrator::Exact]
        .into_iter()
        .map(|i| {
            let mut s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
            s.simulation.integrator = i;
            s.simulation.name = format!("spiral ({i:?})");
            (s.render.width, s.render.height, s.render.stride) = (400, 400, 50);
            let run = s.simulation.run().unwrap();
            (s, run)
        })
        .collect()
}

fn draw_list(runs: &[(Scenario, Run)]) -> Vec<RunToDraw<'_>> {
    runs.iter()
        .map(|(s, r)| RunToDraw {
            name: &s.simulation.name,
            sim: &s.simulation,
            run: r,
            cfg: &s.render,
        })
        .collect()
}

#[test]
fn the_last_run_drawn_together_is_on_top_in_cpu_frames() {
    the_last_run_is_on_top_on(&TestRenderer::cpu());
}

fn the_last_run_is_on_top_on(r: &TestRenderer) {
    let runs = integrator_runs();
    let tp = plan_together(&draw_list(&runs));
    let frames = r.frames(&tp.plan, &tp.first.trajectory);
    // Frame 2: t = 10 s, the lecture's frame 20 (stride 5), where the three robots overlap.
    let img = &frames[2];
    let pose = runs[2].1.trajectory.pose[100];
    let first = runs[0].1.trajectory.pose[100];
    let c = tp.plan.axes.to_px(pose.x, pose.y);
    let c0 = tp.plan.axes.to_px(first.x, first.y);
    assert!(
        (c[0] - c0[0]).hypot(c[1] - c0[1]) < 10.0,
        "the robots overlap"
    );
    let radius = (0.2 * tp.plan.axes.px_per_unit().0) as f32;
    let count = |rgb: [u8; 3]| {
        img.enumerate_pixels()
            .filter(|(x, y, p)| {
                let (dx, dy) = (*x as f32 + 0.5 - c[0], *y as f32 + 0.5 - c[1]);
                dx.hypot(dy) <= radius && p.0[..3] == rgb
            })
            .count()
    };
    let last = count(opaque_rgb8(run_color(2)).unwrap());
    let middle = count(opaque_rgb8(run_color(1)).unwrap());
    let green = count(opaque_rgb8(runs[0].0.render.body_color).unwrap());
    assert!(
        last >= 200 && last > 4 * (middle + green),
        "{}: last run {last} px, second {middle}, first {green} about {c:?}",
        r.name()
    );
}

#[test]
fn the_together_path_legend_names_every_marker_drawn() {
    let runs = integrator_runs();
    let plots = together_plots(&draw_list(&runs), 400, 300);
    let path = plots.iter().find(|p| p.name == "path").unwrap();
    let series = &path.figure.axes[0].series;
    let labels: Vec<&str> = series.iter().filter_map(|s| s.label.as_deref()).collect();
    assert!(
        labels.contains(&"Start") && labels.contains(&"End"),
        "{labels:?}"
    );
    // Every marker drawn looks like a labelled entry: same marker, edge and fill.
    for s in series.iter().filter(|s| s.marker.is_some()) {
        assert!(
            series.iter().any(|l| l.label.is_some()
                && l.marker == s.marker
                && l.color == s.color
                && l.marker_fill == s.marker_fill),
            "a {:?} marker at ({:?}, {:?}) has no legend entry",
            s.marker,
            s.x,
            s.y
        );
    }
    assert_eq!(
        series.iter().filter(|s| s.marker.is_some()).count(),
        1 + runs.len()
    );
}
