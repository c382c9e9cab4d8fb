//! Several runs in one picture (`wmr run A B --together`, `--integrator euler,rk4,exact`),
//! read back in pixels from both renderers (the GPU one in the `gpu` target, tests/gpu/):
//! each run's robot in its colour at its own pose, the position computed here from the run's
//! rows and the frame's time (the last row at or before it) and mapped through the plan's
//! axes; a legend entry per run; a run that ended early held at its end pose. Through the
//! binary: an integrator list gives the same final poses as single runs (to 1e-12), and bad
//! invocations exit 2 and write nothing.

use crate::common;
use crate::common::gpu_tests::GpuTest;

use std::time::Duration;

use common::{TestRenderer, wmr_within};
use wmr_app::draw::Rect;
use wmr_app::kinematics::Run;
use wmr_app::render::GpuContext;
use wmr_app::scenario::Scenario;
use wmr_app::view::palette::opaque_rgb8;
use wmr_app::view::together::{hold_until, rows_at, run_color};
use wmr_app::view::{RunToDraw, TogetherPlan, plan_together};

/// Built-in scenarios at `size` x `size` px, every `stride`th step a frame, simulated.
fn scenarios(names: &[&str], size: u32, stride: usize) -> Vec<(Scenario, Run)> {
    names
        .iter()
        .map(|n| {
            let mut s = Scenario::from_path_or_builtin(n).expect("built-in");
            (s.render.width, s.render.height, s.render.stride) = (size, size, stride);
            let run = s.simulation.run().expect("runs");
            (s, run)
        })
        .collect()
}

fn plan(runs: &[(Scenario, Run)]) -> TogetherPlan {
    let draw: Vec<RunToDraw<'_>> = runs
        .iter()
        .map(|(s, r)| RunToDraw {
            name: &s.simulation.name,
            sim: &s.simulation,
            run: r,
            cfg: &s.render,
        })
        .collect();
    plan_together(&draw)
}

/// Pixels of exactly `rgb` within `radius` px of `centre`.
fn count_near(img: &image::RgbaImage, centre: [f32; 2], radius: f32, rgb: [u8; 3]) -> usize {
    img.enumerate_pixels()
        .filter(|(x, y, p)| {
            let (dx, dy) = (*x as f32 + 0.5 - centre[0], *y as f32 + 0.5 - centre[1]);
            dx.hypot(dy) <= radius && p.0[..3] == rgb && p.0[3] == 255
        })
        .count()
}

/// Whether `p` is `rgb` over white with coverage of at least a half (a thin legend line is
/// anti-aliased): the least-squares coverage a of p = a rgb + (1 - a) white, and every channel
/// within 12 of that blend.
fn covered_by(p: [u8; 3], rgb: [u8; 3]) -> bool {
    let d: Vec<f64> = (0..3).map(|c| 255.0 - f64::from(rgb[c])).collect();
    let e: Vec<f64> = (0..3).map(|c| 255.0 - f64::from(p[c])).collect();
    let dd: f64 = d.iter().map(|v| v * v).sum();
    let a = d.iter().zip(&e).map(|(x, y)| x * y).sum::<f64>() / dd;
    a >= 0.5 && (0..3).all(|c| (e[c] - a * d[c]).abs() <= 12.0)
}

/// Pixels inside `r` that [`covered_by`] `rgb`.
fn count_in(img: &image::RgbaImage, r: Rect, rgb: [u8; 3]) -> usize {
    img.enumerate_pixels()
        .filter(|(x, y, p)| {
            r.contains([*x as f32 + 0.5, *y as f32 + 0.5])
                && covered_by([p.0[0], p.0[1], p.0[2]], rgb)
        })
        .count()
}

/// The row of `run` a frame at `t` shows, found by a plain scan: the last row at or before t.
fn row_at(run: &Run, t: f64) -> usize {
    let ts = &run.trajectory.t;
    (0..ts.len())
        .rev()
        .find(|&k| ts[k] <= t + 1e-9)
        .unwrap_or(0)
}

/// Where body fill pixels are looked for around a robot's centre: a disc of half the body's
/// length (the heading mark covers its middle).
fn body_radius_px(plan: &TogetherPlan, s: &Scenario) -> f32 {
    (s.render.body_width.max(s.render.body_length) / 2.0 * plan.plan.axes.px_per_unit().0) as f32
}

/// Checks that frame `k` of `frames` shows every run's robot in its colour at its own pose.
fn assert_robots_at_poses(
    who: &str,
    tp: &TogetherPlan,
    runs: &[(Scenario, Run)],
    frames: &[image::RgbaImage],
    k: usize,
) {
    let dt = runs[0].0.simulation.dt * runs[0].0.render.stride as f64;
    let t = k as f64 * dt;
    for (i, (s, run)) in runs.iter().enumerate() {
        let pose = run.trajectory.pose[row_at(run, t)];
        let centre = tp.plan.axes.to_px(pose.x, pose.y);
        let color = if i == 0 {
            s.render.body_color
        } else {
            run_color(i)
        };
        let rgb = opaque_rgb8(color).expect("opaque");
        let n = count_near(&frames[k], centre, body_radius_px(tp, s), rgb);
        assert!(
            n >= 6,
            "{who}: frame {k} (t = {t} s): run {i} ({}) shows {n} px of {rgb:?} about {centre:?}",
            s.simulation.name
        );
    }
}

#[test]
fn each_run_is_drawn_in_its_colour_at_its_pose_with_a_legend_entry() {
    each_run_is_drawn_in_its_colour_at_its_pose_with_a_legend_entry_on(&[TestRenderer::cpu()]);
}

fn each_run_is_drawn_in_its_colour_at_its_pose_with_a_legend_entry_on(renderers: &[TestRenderer]) {
    let runs = scenarios(
        &["lecture10-spiral", "lecture10-one-wheel", "mecanum-square"],
        320,
        30,
    );
    let tp = plan(&runs);
    assert_eq!(tp.plan.companions.len(), 2);
    for r in renderers {
        let frames = r.frames(&tp.plan, &tp.first.trajectory);
        assert_eq!(frames.len(), tp.plan.rows.len());
        // t = 18 s, 24 s: the three robots apart; the last frame too.
        for k in [6, 8, frames.len() - 1] {
            assert_robots_at_poses(r.name(), &tp, &runs, &frames, k);
        }
        // A legend entry per run: each run's path colour inside the legend box (the first
        // run's robot colour too).
        let legend = tp.plan.legend;
        let mut colors = vec![runs[0].0.render.path_color, runs[0].0.render.body_color];
        colors.extend((1..runs.len()).map(run_color));
        for c in colors {
            let rgb = opaque_rgb8(c).unwrap();
            let n = count_in(&frames[0], legend, rgb);
            assert!(n >= 10, "{}: {n} px of {rgb:?} in the legend", r.name());
        }
    }
}

#[test]
fn a_run_that_ends_early_stays_at_its_end_pose() {
    a_run_that_ends_early_stays_at_its_end_pose_on(&[TestRenderer::cpu()]);
}

fn a_run_that_ends_early_stays_at_its_end_pose_on(renderers: &[TestRenderer]) {
    // body-twist lasts 10 s, the spiral 100 s: first short, then long, and the other way.
    let runs = scenarios(&["lecture10-spiral", "lecture10-body-twist"], 400, 100);
    let tp = plan(&runs);
    let short = &runs[1].1;
    let end = *short.trajectory.pose.last().unwrap();
    let c = &tp.plan.companions[0];
    let t_end = *short.trajectory.t.last().unwrap();
    for (k, &row) in c.rows.iter().enumerate() {
        let t = k as f64 * 10.0;
        if t >= t_end {
            assert_eq!(row, short.trajectory.len() - 1, "frame {k}");
        }
    }
    let frames = TestRenderer::cpu().frames(&tp.plan, &tp.first.trajectory);
    let last = frames.last().unwrap();
    let rgb = opaque_rgb8(run_color(1)).unwrap();
    let n = count_near(
        last,
        tp.plan.axes.to_px(end.x, end.y),
        body_radius_px(&tp, &runs[1].0),
        rgb,
    );
    assert!(n >= 6, "{n} px of the ended run at its end pose");
    for r in renderers {
        let frames = r.frames(&tp.plan, &tp.first.trajectory);
        assert_robots_at_poses(r.name(), &tp, &runs, &frames, frames.len() - 1);
    }

    // The short run first: its frames go on to the long run's end, the robot held.
    let runs = scenarios(&["lecture10-body-twist", "lecture10-spiral"], 200, 100);
    let tp = plan(&runs);
    let long_t = *runs[1].1.trajectory.t.last().unwrap();
    assert_eq!(tp.plan.rows.len(), (long_t / 10.0).round() as usize + 1);
    let held = tp.first.trajectory.pose.last().unwrap();
    assert_eq!(*held, *runs[0].1.trajectory.pose.last().unwrap());
    let frames = TestRenderer::cpu().frames(&tp.plan, &tp.first.trajectory);
    assert_robots_at_poses("cpu", &tp, &runs, &frames, frames.len() - 1);
}

#[test]
fn rows_are_the_last_at_or_before_each_frame_time() {
    let t = [0.0, 0.1, 0.2, 0.30000000000000004, 0.4];
    assert_eq!(
        rows_at(&t, &[0.0, 0.15, 0.3, 0.35, 9.0]),
        vec![0, 1, 3, 3, 4]
    );
    let runs = scenarios(&["lecture10-body-twist"], 100, 7);
    let (s, run) = &runs[0];
    let held = hold_until(run, s.simulation.dt, 7, 12.0);
    let traj = &held.trajectory;
    // Rows up to a multiple of the stride at or past 12 s, the end pose repeated.
    assert_eq!((traj.len() - 1) % 7, 0);
    assert!(traj.t[traj.len() - 1] >= 12.0 - 1e-9);
    assert!(traj.t[traj.len() - 8] < 12.0);
    assert_eq!(traj.pose.last(), run.trajectory.pose.last());
}

fn summary(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn an_integrator_list_gives_the_single_runs_final_poses() {
    let tmp = tempfile::tempdir().unwrap();
    let limit = Duration::from_secs(120);
    let out = wmr_within(
        tmp.path(),
        &[
            "run",
            "lecture10-spiral",
            "--integrator",
            "euler,rk4,exact",
            "--no-render",
            "--quiet",
            "--out",
            "together",
        ],
        limit,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc = summary(&tmp.path().join("together"));
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (entry, integrator) in runs.iter().zip(["euler", "rk4", "exact"]) {
        assert_eq!(entry["name"], format!("lecture10-spiral ({integrator})"));
        assert_eq!(entry["sim"]["integrator"], integrator);
        let csv = tmp
            .path()
            .join("together")
            .join(entry["trajectory"].as_str().unwrap());
        assert!(csv.is_file(), "{}", csv.display());
        let single = tmp.path().join(integrator);
        let args = ["run", "lecture10-spiral", "--integrator", integrator];
        let out = wmr_within(
            tmp.path(),
            &[&args[..], &["--no-render", "--quiet", "--out", integrator]].concat(),
            limit,
        );
        assert!(out.status.success());
        let one = summary(&single);
        for key in ["x_m", "y_m", "psi_rad"] {
            let (a, b) = (
                entry["final_pose"][key].as_f64().unwrap(),
                one["final_pose"][key].as_f64().unwrap(),
            );
            assert!((a - b).abs() <= 1e-12, "{integrator} {key}: {a} vs {b}");
        }
        assert_eq!(entry["segments"], one["segments"]);
    }
    // Euler differs from the exact arcs: the runs are really three.
    let x = |i: usize| runs[i]["final_pose"]["x_m"].as_f64().unwrap();
    assert!((x(0) - x(2)).abs() > 1e-6);
}

#[test]
fn a_together_run_draws_frames_and_plots_once_for_all_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = wmr_within(
        tmp.path(),
        &[
            "run",
            "lecture10-body-twist",
            "lecture10-straight",
            "lecture10-body-twist",
            "--together",
            "--renderer",
            "cpu",
            "--quiet",
        ],
        Duration::from_secs(120),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = tmp.path().join("out/lecture10-body-twist-together");
    let doc = summary(&dir);
    let names: Vec<&str> = doc["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "lecture10-body-twist",
            "lecture10-straight",
            "lecture10-body-twist (2)"
        ]
    );
    for slug in [
        "lecture10-body-twist",
        "lecture10-straight",
        "lecture10-body-twist-2",
    ] {
        assert!(dir.join("runs").join(slug).join("trajectory.csv").is_file());
    }
    let frames = doc["render"]["frames"].as_u64().unwrap() as usize;
    assert!(frames > 1);
    assert_eq!(
        std::fs::read_dir(dir.join("frames")).unwrap().count(),
        frames
    );
    assert!(dir.join("plots/path.png").is_file());
    assert!(!dir.join("trajectory.csv").exists());
}

/// Runs the binary with `args` in a fresh folder; asserts exit 2, a message containing
/// `says`, and an empty folder.
fn refused(args: &[&str], files: &[(&str, &str)], says: &str) {
    let tmp = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(tmp.path().join(name), text).unwrap();
    }
    let out = wmr_within(tmp.path(), args, Duration::from_secs(60));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(says), "{args:?}: {stderr}");
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .filter(|n| !files.iter().any(|(f, _)| n == f))
        .collect();
    assert!(left.is_empty(), "{args:?} wrote {left:?}");
}

#[test]
fn bad_together_invocations_exit_2_and_write_nothing() {
    refused(
        &["run", "lecture10-spiral", "lecture10-spin", "--out", "o"],
        &[],
        "--together",
    );
    let many = [
        "lecture10-spiral",
        "lecture10-spin",
        "lecture10-straight",
        "lecture10-one-wheel",
        "lecture10-body-twist",
        "car-circle",
    ];
    let mut args = vec!["run", "--together", "--integrator", "euler,rk4,exact"];
    args.extend(many);
    args.extend(["--out", "o"]);
    refused(&args, &[], "at most 16");
    refused(
        &[
            "run",
            "lecture10-spiral",
            "broken.toml",
            "--together",
            "--out",
            "o",
        ],
        &[("broken.toml", "[sim]\ndt = -1\n")],
        "broken.toml",
    );
    refused(
        &["run", "lecture10-spiral", "no-such-scenario", "--together"],
        &[],
        "no-such-scenario",
    );
}

#[test]
fn together_frames_compose_as_drawn_whole_and_the_gpu_redraw_matches() {
    together_frames_compose_as_drawn_whole_and_the_gpu_redraw_matches_on(None);
}

/// The CPU's part, then the GPU's where `gpu` is a context.
fn together_frames_compose_as_drawn_whole_and_the_gpu_redraw_matches_on(gpu: Option<GpuContext>) {
    let runs = scenarios(
        &[
            "lecture10-body-twist",
            "lecture10-one-wheel",
            "castor-trailing",
        ],
        240,
        5,
    );
    let tp = plan(&runs);
    let traj = &tp.first.trajectory;
    let cpu = TestRenderer::cpu().frames(&tp.plan, traj);
    // The CPU's composed frames are the frames drawn layer by layer, to the byte.
    let n = cpu.len();
    for i in [0, n / 3, n / 2, n - 1] {
        let whole = wmr_app::raster::frames::render_frame_whole(&tp.plan, traj, i).unwrap();
        assert!(cpu[i] == whole, "frame {i}: composed and whole differ");
    }
    let Some(ctx) = gpu else { return };
    let render = |redraw| {
        let mut out = Vec::new();
        let sink = wmr_app::renderer::PushFn::new(|_, img| {
            out.push(img);
            Ok(())
        });
        wmr_app::render::frames::render_frames(&ctx, &tp.plan, traj, redraw, &sink)
            .expect("GPU render");
        out
    };
    let changed = render(wmr_app::render::frames::Redraw::Changed);
    let whole = render(wmr_app::render::frames::Redraw::Whole);
    let tol = wmr_app::compare::Tolerances {
        flip_always: true,
        ..Default::default()
    };
    for (i, ((a, b), c)) in changed.iter().zip(&whole).zip(&cpu).enumerate() {
        // Redrawing what changed: as in tests/it/render.rs, a handful of edge pixels off by part
        // of a sample at most (a companion left behind would differ by hundreds).
        let differing = a
            .pixels()
            .zip(b.pixels())
            .filter(|(p, q)| p.0.iter().zip(&q.0).any(|(x, y)| x.abs_diff(*y) > 80))
            .count();
        assert!(differing <= 4, "frame {i}: {differing} pixels left behind");
        // The two renderers agree within tests/it/renderer_parity.rs's bounds.
        let (r, _) = wmr_app::compare::compare_images("together", a, c, &tol);
        let flip = r.flip_mean.unwrap();
        assert!(
            flip <= 0.045 && r.diff_ratio <= 0.015,
            "frame {i}: FLIP mean {flip}, {} of pixels",
            r.diff_ratio
        );
    }
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[
    GpuTest::new(
        "each_run_is_drawn_in_its_colour_at_its_pose_with_a_legend_entry",
        |ctx| {
            each_run_is_drawn_in_its_colour_at_its_pose_with_a_legend_entry_on(&[
                TestRenderer::gpu(ctx),
            ])
        },
    ),
    GpuTest::new("a_run_that_ends_early_stays_at_its_end_pose", |ctx| {
        a_run_that_ends_early_stays_at_its_end_pose_on(&[TestRenderer::gpu(ctx)])
    }),
    GpuTest::new(
        "together_frames_compose_as_drawn_whole_and_the_gpu_redraw_matches",
        |ctx| together_frames_compose_as_drawn_whole_and_the_gpu_redraw_matches_on(Some(ctx)),
    ),
];
