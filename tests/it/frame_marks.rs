//! What frames mark besides the robot and its path, read back in pixels from both renderers
//! (the GPU one in the `gpu` target, tests/gpu/): pure pursuit's lookahead circle about
//! the robot, the desired pose on the reference, Swedish wheels' rollers and wheels drawn over
//! the body's outline. Every frame is checked, so a mark left behind by a renderer that
//! redraws only what changed shows as well.

use crate::common;
use crate::common::gpu_tests::GpuTest;

use common::TestRenderer;
use wmr_app::draw::Rect;
use wmr_app::kinematics::Run;
use wmr_app::scenario::Scenario;
use wmr_app::view::FramePlan;

/// A built-in scenario at `size` x `size` pixels, every `stride`th step a frame.
fn plan_for(name: &str, size: u32, stride: usize) -> (Run, FramePlan) {
    let mut s = Scenario::from_path_or_builtin(name).expect("built-in");
    (s.render.width, s.render.height, s.render.stride) = (size, size, stride);
    let run = s.simulation.run().expect("runs");
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    (run, plan)
}

/// Pixel centres of `img` inside `within` and outside `except` whose colour passes `pick`.
fn pixels(
    img: &image::RgbaImage,
    within: Rect,
    except: Rect,
    pick: impl Fn([u8; 4]) -> bool,
) -> Vec<[f64; 2]> {
    img.enumerate_pixels()
        .map(|(x, y, p)| ([x as f32 + 0.5, y as f32 + 0.5], p.0))
        .filter(|(c, p)| within.contains(*c) && !except.contains(*c) && pick(*p))
        .map(|(c, _)| [f64::from(c[0]), f64::from(c[1])])
        .collect()
}

/// The least-squares circle through `pts` (Kasa's algebraic fit: x^2 + y^2 + D x + E y + F
/// = 0, solved by Cramer's rule): centre and radius.
fn fit_circle(pts: &[[f64; 2]]) -> ([f64; 2], f64) {
    // Normal equations of [x y 1] [D E F]^T = -(x^2 + y^2).
    let mut m = [[0.0f64; 3]; 3];
    let mut v = [0.0f64; 3];
    for p in pts {
        let row = [p[0], p[1], 1.0];
        let rhs = -(p[0] * p[0] + p[1] * p[1]);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += row[i] * row[j];
            }
            v[i] += row[i] * rhs;
        }
    }
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let solve = |k: usize| {
        let mut a = m;
        for (row, value) in a.iter_mut().zip(v) {
            row[k] = value;
        }
        det(a) / d
    };
    let (dd, ee, ff) = (solve(0), solve(1), solve(2));
    let c = [-0.5 * dd, -0.5 * ee];
    (c, (c[0] * c[0] + c[1] * c[1] - ff).sqrt())
}

fn reddish(p: [u8; 4]) -> bool {
    p[0] > 170 && p[1] < 110 && p[2] < 110 && p[0] - p[1].max(p[2]) > 110
}

#[test]
fn the_lookahead_circle_is_centred_on_the_robot_in_every_frame() {
    the_lookahead_circle_is_centred_on_the_robot_in_every_frame_on(&[TestRenderer::cpu()]);
}

fn the_lookahead_circle_is_centred_on_the_robot_in_every_frame_on(renderers: &[TestRenderer]) {
    let (run, plan) = plan_for("diff-waypoints", 400, 40);
    let markers = plan
        .markers
        .clone()
        .expect("a pursuit run has lookahead points");
    let px_per_m = plan.axes.px_per_unit().0;
    let plot = plan.axes.plot;
    let legend = plan.legend.grown(2.0);
    for renderer in renderers {
        let frames = renderer.frames(&plan, &run.trajectory);
        let mut checked = 0;
        for (f, img) in frames.iter().enumerate() {
            let ([mx, my], radius) = markers[f];
            if !(mx.is_finite() && my.is_finite()) {
                continue;
            }
            let [x, y, _] = plan.frame_poses[f];
            let robot = plan.map.apply([x, y]).map(f64::from);
            let point = plan.axes.to_px(mx, my).map(f64::from);
            let r_want = radius * px_per_m;
            let red = pixels(img, plot, legend, reddish);
            // A circle whose quarter or more shows (the rest may be clipped or under the legend).
            if red.len() < (0.25 * std::f64::consts::TAU * r_want) as usize {
                continue;
            }
            let (c, r) = fit_circle(&red);
            let name = renderer.name();
            let off = (c[0] - robot[0]).hypot(c[1] - robot[1]);
            assert!(
                off < 0.75,
                "{name} frame {f}: circle centre {c:?}, robot at {robot:?} ({off:.2} px off)"
            );
            assert!(
                (r - r_want).abs() < 0.75,
                "{name} frame {f}: radius {r}, {r_want} wanted"
            );
            // Every red pixel is on this frame's circle: none is left of an earlier one.
            let worst = red
                .iter()
                .map(|q| ((q[0] - c[0]).hypot(q[1] - c[1]) - r).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1.5,
                "{name} frame {f}: a red pixel {worst:.2} px off the circle"
            );
            // The lookahead point is not the centre (it was, drawn wrong): it lies on the
            // circle or, by the goal, inside it.
            let d = (point[0] - robot[0]).hypot(point[1] - robot[1]);
            assert!(
                d <= r_want + 0.5,
                "{name} frame {f}: point {d} px from the robot"
            );
            checked += 1;
        }
        assert!(
            checked >= 10,
            "{}: only {checked} frames had a circle",
            renderer.name()
        );
    }
}

#[test]
fn tracking_frames_mark_the_desired_pose_on_the_reference() {
    tracking_frames_mark_the_desired_pose_on_the_reference_on(&[TestRenderer::cpu()]);
}

fn tracking_frames_mark_the_desired_pose_on_the_reference_on(renderers: &[TestRenderer]) {
    let (run, plan) = plan_for("lecture10-tracking", 800, 100);
    let desired = plan
        .desired
        .clone()
        .expect("a tracking run has a reference");
    let reference = run.reference.as_ref().unwrap();
    let unit = plan.axes.style.unit;
    // The mark's edge: the reference colour darkened, drawn by nothing else in the frame.
    let edge = |p: [u8; 4]| p[0] > 80 && p[0] < 220 && p[1] < 40 && p[2] < 40;
    let legend = plan.legend.grown(2.0);
    for renderer in renderers {
        let frames = renderer.frames(&plan, &run.trajectory);
        for (f, img) in frames.iter().enumerate() {
            let row = plan.rows[f];
            let [x, y, psi] = desired[f];
            assert_eq!(
                [x, y, psi],
                [reference[row].x, reference[row].y, reference[row].psi]
            );
            let c = plan.axes.to_px(x, y).map(f64::from);
            let dark = pixels(img, plan.axes.plot, legend, edge);
            assert!(
                dark.len() > 15,
                "{} frame {f}: {} edge pixels",
                renderer.name(),
                dark.len()
            );
            // All of them about the desired point, the farthest near the tip, ahead along psi_d
            // (pixel y points down).
            let size = f64::from(20.0 * unit);
            // The dart's tip, ahead of its middle (the desired point).
            let ahead = f64::from(wmr_app::plot::marker::DART[0][0]);
            let far = dark
                .iter()
                .max_by(|a, b| {
                    let d = |q: &[f64; 2]| (q[0] - c[0]).hypot(q[1] - c[1]);
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            let reach = (far[0] - c[0]).hypot(far[1] - c[1]);
            assert!(
                reach < ahead * size + 2.0,
                "{} frame {f}: {reach}",
                renderer.name()
            );
            let tip = [
                c[0] + ahead * size * psi.cos(),
                c[1] - ahead * size * psi.sin(),
            ];
            // (3 px: the dart's tip is sharp, and its last pixel fades.)
            assert!(
                (far[0] - tip[0]).hypot(far[1] - tip[1]) < 3.0,
                "{} frame {f}: tip at {far:?}, {tip:?} wanted",
                renderer.name()
            );
        }
    }
}

/// The wheel colour and the rollers' (see `view::robot_shape`), to a rounding.
const WHEEL: u8 = 51;
const ROLLER: u8 = 184;

fn grey(p: [u8; 4], level: u8) -> bool {
    p[..3].iter().all(|&c| c.abs_diff(level) <= 1)
}

#[test]
fn mecanum_wheels_show_their_rollers_and_plain_wheels_do_not() {
    mecanum_wheels_show_their_rollers_and_plain_wheels_do_not_on(&[TestRenderer::cpu()]);
}

fn mecanum_wheels_show_their_rollers_and_plain_wheels_do_not_on(renderers: &[TestRenderer]) {
    for (name, rollers) in [("mecanum-square", true), ("lecture10-spiral", false)] {
        let (run, plan) = plan_for(name, 800, 100_000);
        let s = Scenario::from_path_or_builtin(name).unwrap();
        let wheels = s.simulation.robot.wheels.as_ref().unwrap();
        let [x, y, psi] = plan.frame_poses[0];
        for renderer in renderers {
            let img = &renderer.frames(&plan, &run.trajectory)[0];
            for w in &wheels.wheels {
                // Pixels within the wheel's radius of its centre.
                let (sn, cs) = psi.sin_cos();
                let (wx, wy) = (w.x as f32, w.y as f32);
                let centre = plan
                    .map
                    .apply([x + cs * wx - sn * wy, y + sn * wx + cs * wy]);
                let r = (w.radius * plan.axes.px_per_unit().0) as f32;
                let around = Rect::around(centre, r);
                let count = |level: u8| {
                    pixels(img, around, Rect::new(0.0, 0.0, 0.0, 0.0), |p| {
                        grey(p, level)
                    })
                    .len()
                };
                let (dark, light) = (count(WHEEL), count(ROLLER));
                assert!(dark > 20, "{name} {}: {dark} wheel pixels", w.name);
                if rollers {
                    assert!(light > 15, "{name} {}: {light} roller pixels", w.name);
                } else {
                    assert_eq!(light, 0, "{name} {}", w.name);
                }
            }
        }
    }
}

#[test]
fn a_wheel_on_the_body_edge_is_drawn_whole_over_the_outline() {
    a_wheel_on_the_body_edge_is_drawn_whole_over_the_outline_on(&[TestRenderer::cpu()]);
}

fn a_wheel_on_the_body_edge_is_drawn_whole_over_the_outline_on(renderers: &[TestRenderer]) {
    // The lecture's robot: wheels centred on the body's long edges. Across each wheel, from
    // inside the body to outside it, every pixel is the wheel's (its outline aside).
    let (run, plan) = plan_for("lecture10-spiral", 800, 100_000);
    let s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let wheels = s.simulation.robot.wheels.as_ref().unwrap();
    let [x, y, psi] = plan.frame_poses[0];
    let px_per_m = plan.axes.px_per_unit().0 as f32;
    for renderer in renderers {
        let img = &renderer.frames(&plan, &run.trajectory)[0];
        for w in &wheels.wheels {
            let half_wid = 0.25 * w.radius as f32;
            assert!(half_wid * px_per_m > 6.0, "a visible bar");
            let (sn, cs) = psi.sin_cos();
            // Across the wheel is the body's y axis for a differential drive.
            for k in -4..=4 {
                let across = k as f32 / 4.0 * (half_wid - 2.5 / px_per_m);
                let (lx, ly) = (w.x as f32, w.y as f32 + across);
                let p = plan
                    .map
                    .apply([x + cs * lx - sn * ly, y + sn * lx + cs * ly]);
                let got = img.get_pixel(p[0] as u32, p[1] as u32).0;
                assert!(
                    grey(got, WHEEL),
                    "{} {} at {across} m across: {got:?}",
                    renderer.name(),
                    w.name
                );
            }
        }
    }
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[
    GpuTest::new(
        "the_lookahead_circle_is_centred_on_the_robot_in_every_frame",
        |ctx| {
            the_lookahead_circle_is_centred_on_the_robot_in_every_frame_on(&[TestRenderer::gpu(
                ctx,
            )])
        },
    ),
    GpuTest::new(
        "tracking_frames_mark_the_desired_pose_on_the_reference",
        |ctx| tracking_frames_mark_the_desired_pose_on_the_reference_on(&[TestRenderer::gpu(ctx)]),
    ),
    GpuTest::new(
        "mecanum_wheels_show_their_rollers_and_plain_wheels_do_not",
        |ctx| {
            mecanum_wheels_show_their_rollers_and_plain_wheels_do_not_on(&[TestRenderer::gpu(ctx)])
        },
    ),
    GpuTest::new(
        "a_wheel_on_the_body_edge_is_drawn_whole_over_the_outline",
        |ctx| {
            a_wheel_on_the_body_edge_is_drawn_whole_over_the_outline_on(&[TestRenderer::gpu(ctx)])
        },
    ),
];
