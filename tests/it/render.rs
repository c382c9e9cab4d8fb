//! Rendered frames read back pixel by pixel (lavapipe in CI, any adapter elsewhere).

use crate::common::gpu_tests::GpuTest;

use wmr_app::kinematics::{
    Integrator, Pose, Robot, Run, SegmentInput, SegmentPlan, Simulation, Twist,
};
use wmr_app::render::compute::{RunGeometry, path_vertices_cpu, read_buffer};
use wmr_app::render::frames::{Redraw, render_frames};
use wmr_app::render::{GpuContext, RenderError};
use wmr_app::renderer::PushFn;
use wmr_app::scenario::RenderSettings;
use wmr_app::scenario::Scenario;
use wmr_app::view::FramePlan;

const GREEN: [u8; 4] = [0, 255, 0, 255];
const BLUE: [u8; 4] = [0, 0, 255, 255];
const WHITE: [u8; 4] = [255, 255, 255, 255];

fn frames(ctx: &GpuContext, plan: &FramePlan, run: &Run) -> Vec<image::RgbaImage> {
    let mut out = Vec::new();
    let sink = PushFn::new(|i, img| {
        assert_eq!(i, out.len(), "frames arrive in order");
        out.push(img);
        Ok(())
    });
    render_frames(ctx, plan, &run.trajectory, Redraw::Changed, &sink)
        .unwrap_or_else(|e| panic!("render failed: {e}"));
    out
}

/// A body robot driving along +x at y = 0.5 for 2 s, then turning: known geometry.
fn straight_run(cfg: &RenderSettings) -> (Simulation, Run, FramePlan) {
    let sim = Simulation {
        name: "straight".into(),
        robot: Robot::body(),
        dt: 0.1,
        integrator: Integrator::Exact,
        initial_pose: Pose::new(0.0, 0.5, 0.0),
        segments: vec![SegmentPlan {
            label: None,
            steps: 20,
            input: SegmentInput::BodyTwist(Twist::new(1.0, 0.0, 0.0)),
            steering: Default::default(),
        }],
    };
    let run = sim.run().unwrap();
    let plan = FramePlan::new(&sim, &run, cfg);
    (sim, run, plan)
}

fn px(img: &image::RgbaImage, p: [f32; 2]) -> [u8; 4] {
    img.get_pixel(p[0].floor() as u32, p[1].floor() as u32).0
}

fn near_has(img: &image::RgbaImage, p: [f32; 2], color: [u8; 4]) -> bool {
    let (cx, cy) = (p[0].floor() as i64, p[1].floor() as i64);
    (-1..=1)
        .any(|dx| (-1..=1).any(|dy| img.get_pixel((cx + dx) as u32, (cy + dy) as u32).0 == color))
}

fn cfg() -> RenderSettings {
    RenderSettings {
        axis: Some([-0.5, 3.5, -1.5, 2.5]),
        stride: 5,
        ..RenderSettings::default()
    }
}

fn body_colour_path_colour_and_background(ctx: GpuContext) {
    let (_, run, plan) = straight_run(&cfg());
    let imgs = frames(&ctx, &plan, &run);
    assert_eq!(imgs.len(), 5, "rows 0, 5, 10, 15, 20");
    let last = imgs.last().unwrap();
    assert_eq!(last.dimensions(), (800, 800));
    // The body's fill at the robot's centre (x = 2, y = 0.5): MATLAB 'g', exactly.
    assert_eq!(px(last, plan.axes.to_px(2.0, 0.5)), GREEN);
    // The path behind the robot, along y = 0.5 from x = 0.05 to x = 1.7: MATLAB 'b'.
    for i in 0..30 {
        let x = 0.05 + 1.65 * i as f64 / 29.0;
        assert!(
            near_has(last, plan.axes.to_px(x, 0.5), BLUE),
            "no path pixel near x = {x}"
        );
    }
    // Nothing drawn: inside the axes away from data and grid lines, and in the figure margin.
    let (xt, yt) = (&plan.axes.xticks.values, &plan.axes.yticks.values);
    let between = |t: &[f64]| 0.5 * (t[0] + t[1]);
    assert_eq!(
        px(
            last,
            plan.axes.to_px(between(xt), between(&yt[yt.len() - 2..]))
        ),
        WHITE
    );
    assert_eq!(px(last, [3.0, 3.0]), WHITE);
    // The first frame has no path yet: where the path will be, there is no blue.
    assert!(!near_has(&imgs[0], plan.axes.to_px(1.0, 0.5), BLUE));
    assert!(near_has(&imgs[2], plan.axes.to_px(0.5, 0.5), BLUE));
}

fn small() -> RenderSettings {
    RenderSettings {
        width: 200,
        height: 160,
        ..cfg()
    }
}

fn frame_count_follows_the_stride(ctx: GpuContext) {
    // 21 rows (t = 0 .. 2 s): MATLAB's 1:stride:length(t).
    for (stride, expect) in [(1usize, 21usize), (3, 7), (7, 3), (50, 1)] {
        let (_, run, plan) = straight_run(&RenderSettings { stride, ..small() });
        assert_eq!(plan.rows.len(), expect, "stride {stride}");
        assert_eq!(frames(&ctx, &plan, &run).len(), expect);
    }
}

fn odd_sizes_read_back_without_padding_artifacts(ctx: GpuContext) {
    for (w, h) in [(801u32, 600u32), (333, 257)] {
        let (_, run, plan) = straight_run(&RenderSettings {
            width: w,
            height: h,
            ..cfg()
        });
        let imgs = frames(&ctx, &plan, &run);
        let last = imgs.last().unwrap();
        assert_eq!(last.dimensions(), (w, h));
        assert_eq!(px(last, plan.axes.to_px(2.0, 0.5)), GREEN, "{w} x {h}");
        // The right-most column and the bottom row are figure background, not padding garbage.
        for y in 0..h {
            assert_eq!(
                last.get_pixel(w - 1, y).0,
                WHITE,
                "{w} x {h} column {}, row {y}",
                w - 1
            );
        }
        for x in 0..w {
            assert_eq!(last.get_pixel(x, h - 1).0, WHITE);
        }
        // The box's left edge is black near its middle, on every row of the plot.
        let xl = plan.axes.plot.x0.round() as u32;
        let mid = ((plan.axes.plot.y0 + plan.axes.plot.y1) / 2.0) as u32;
        let dark = (xl.saturating_sub(1)..=xl + 1).any(|x| last.get_pixel(x, mid).0[0] < 80);
        assert!(dark, "{w} x {h}: no box edge at x = {xl}");
    }
}

fn the_robot_is_clipped_to_the_axes(ctx: GpuContext) {
    // Axis ending at y = 0.55: the body (0.2 m wide, centred at y = 0.5) pokes out above.
    let (_, run, plan) = straight_run(&RenderSettings {
        axis: Some([-0.5, 3.5, -2.0, 0.55]),
        ..cfg()
    });
    let last = frames(&ctx, &plan, &run).pop().unwrap();
    let inside = plan.axes.to_px(2.0, 0.5);
    assert_eq!(px(&last, inside), GREEN);
    let top = plan.axes.plot.y0;
    for dy in 2..12 {
        let p = [inside[0], top - dy as f32];
        assert_ne!(
            px(&last, p),
            GREEN,
            "robot drawn outside the axes {dy} px above the box"
        );
    }
}

fn same_scenario_same_adapter_gives_identical_pixels(ctx: GpuContext) {
    let s = Scenario::from_path_or_builtin("mecanum-square").unwrap();
    let run = s.simulation.run().unwrap();
    let cfg = RenderSettings {
        width: 320,
        height: 240,
        stride: 20,
        ..s.render.clone()
    };
    let plan = FramePlan::new(&s.simulation, &run, &cfg);
    let a = frames(&ctx, &plan, &run);
    let b = frames(&ctx, &plan, &run);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(x.as_raw() == y.as_raw(), "re-render differs");
    }
    // And a PNG of the same pixels is the same bytes.
    let enc = |img: &image::RgbaImage| {
        let mut v = Vec::new();
        wmr_app::output::png::encode(img, &mut v).unwrap();
        v
    };
    assert_eq!(enc(&a[3]), enc(&b[3]));
}

fn compute_pass_matches_the_cpu_geometry(ctx: GpuContext) {
    let s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let run = s.simulation.run().unwrap();
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    let geom = RunGeometry::new(&ctx, &plan, &mut enc);
    ctx.queue.submit([enc.finish()]);
    let vsize = std::mem::size_of::<wmr_app::draw::Vertex>() as u64;
    // The whole path, against the CPU twin of the shader.
    let last = plan.rows.len() - 1;
    let (path_px, _) = plan.dynamic_cpu(last);
    let cpu_path = path_vertices_cpu(
        &path_px,
        plan.path_width_px,
        plan.path_color,
        plan.axes.plot.as_array(),
    );
    let n = RunGeometry::path_vertices(&plan, last) as usize;
    assert_eq!(cpu_path.len(), n);
    let gpu_path: Vec<wmr_app::draw::Vertex> =
        bytemuck::pod_collect_to_vec(&read_buffer(&ctx, &geom.path, n as u64 * vsize).unwrap());
    for (g, c) in gpu_path.iter().zip(&cpu_path) {
        assert!(
            (g.pos[0] - c.pos[0]).abs() < 1e-3 && (g.pos[1] - c.pos[1]).abs() < 1e-3,
            "{g:?} vs {c:?}"
        );
    }
    // The robot at a few frames.
    for frame in [0, 57, last] {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        geom.encode_robot(&ctx.queue, &mut enc, frame);
        ctx.queue.submit([enc.finish()]);
        let gpu: Vec<wmr_app::draw::Vertex> = bytemuck::pod_collect_to_vec(
            &read_buffer(&ctx, &geom.robot, u64::from(geom.robot_vertices) * vsize).unwrap(),
        );
        let (_, cpu) = plan.dynamic_cpu(frame);
        assert_eq!(gpu.len(), cpu.len());
        for (g, c) in gpu.iter().zip(&cpu) {
            assert!(
                (g.pos[0] - c.pos[0]).abs() < 1e-3 && (g.pos[1] - c.pos[1]).abs() < 1e-3,
                "frame {frame}: {g:?} vs {c:?}"
            );
            assert_eq!(g.color, c.color);
        }
    }
}

/// Frames of built-in scenario `name` at `size` px, every `stride`-th step, drawn as `redraw`.
fn scenario_frames(
    ctx: &GpuContext,
    name: &str,
    size: u32,
    stride: usize,
    redraw: Redraw,
) -> Vec<image::RgbaImage> {
    let s = Scenario::from_path_or_builtin(name).unwrap();
    let run = s.simulation.run().unwrap();
    let cfg = RenderSettings {
        width: size,
        height: size,
        stride,
        ..s.render.clone()
    };
    let plan = FramePlan::new(&s.simulation, &run, &cfg);
    let mut out = Vec::new();
    let sink = PushFn::new(|_, img| {
        out.push(img);
        Ok(())
    });
    render_frames(ctx, &plan, &run.trajectory, redraw, &sink)
        .unwrap_or_else(|_| panic!("render {name}"));
    assert_eq!(out.len(), plan.rows.len());
    out
}

/// Asserts that redrawing only what changed gives the whole-frame render of each frame: at
/// most `max_pixels` pixels of a frame differ by more than `levels` in some channel, and none
/// by more than `max_diff`.
fn assert_changed_matches_whole(
    ctx: &GpuContext,
    (name, size, stride): (&str, u32, usize),
    (max_pixels, levels, max_diff): (usize, u8, u8),
) {
    let changed = scenario_frames(ctx, name, size, stride, Redraw::Changed);
    let whole = scenario_frames(ctx, name, size, stride, Redraw::Whole);
    for (i, (a, b)) in changed.iter().zip(&whole).enumerate() {
        let diff = |p: &image::Rgba<u8>, q: &image::Rgba<u8>| {
            p.0.iter().zip(&q.0).map(|(x, y)| x.abs_diff(*y)).max()
        };
        let differing: Vec<(u32, u32)> = a
            .enumerate_pixels()
            .zip(b.pixels())
            .filter(|((_, _, p), q)| diff(p, q) > Some(levels))
            .map(|((x, y, _), _)| (x, y))
            .collect();
        let max = a.pixels().zip(b.pixels()).filter_map(|(p, q)| diff(p, q));
        let max = max.max().unwrap_or(0);
        assert!(
            differing.len() <= max_pixels && max <= max_diff,
            "{name} on {:?}, frame {i}: {} pixels differ by more than {levels}, by up to {max}, \
             e.g. {:?}",
            ctx.info.backend,
            differing.len(),
            &differing[..differing.len().min(5)]
        );
    }
}

fn redrawing_only_what_changed_gives_the_whole_frame(ctx: GpuContext) {
    // A spiral with a title that changes every frame; small frames where the title box and the
    // robot's rectangle come close; a path follower with a moving lookahead circle.
    for case in [
        ("lecture10-spiral", 400u32, 25usize),
        ("lecture10-body-twist", 240, 5),
        ("diff-waypoints", 240, 4),
    ] {
        // Sub-rectangles rasterize the same triangles at an integer offset. The NDC round trip
        // at another target size can round a sample differently at an edge, so allow a handful
        // of edge pixels off by part of a sample; measured on lavapipe: at most one pixel in a
        // frame, by 35 levels.
        assert_changed_matches_whole(&ctx, case, (4, 0, 80));
    }
}

fn on_gl_redrawing_only_what_changed_gives_the_whole_frame(ctx: GpuContext) {
    assert_eq!(ctx.info.backend, wgpu::Backend::Gl);
    // The robot's and the title's rectangles share one pass in a stacked target (the title
    // changes every frame in both): GL once resolved only the last rectangle's rows of such a
    // pass, and the robot's came back blank. Same tolerance as on Vulkan.
    for case in [
        ("pucp-pursuit", 320u32, 40usize),
        ("lecture10-spiral", 320, 60),
    ] {
        assert_changed_matches_whole(&ctx, case, (4, 0, 80));
    }
}

fn a_reference_path_is_drawn_dashed_under_the_path(ctx: GpuContext) {
    let (sim, mut run, _) = straight_run(&cfg());
    // Desired: the line y = 1.0 (the robot drives y = 0.5).
    run.reference = Some(
        (0..=20)
            .map(|i| Pose::new(0.15 * i as f64, 1.0, 0.0))
            .collect(),
    );
    let plan = FramePlan::new(&sim, &run, &cfg());
    let last = frames(&ctx, &plan, &run).pop().unwrap();
    let red = [255, 0, 0, 255];
    let (mut on, mut off) = (0, 0);
    for i in 0..200 {
        let p = plan.axes.to_px(0.2 + 2.6 * i as f64 / 199.0, 1.0);
        if near_has(&last, p, red) {
            on += 1
        } else {
            off += 1
        }
    }
    // Dashes of 6 and gaps of 4 line widths: roughly 60 % on, and both present.
    assert!(on > 80 && off > 40, "{on} on, {off} off");
    // The legend names it.
    assert!(
        plan.legend_layer.iter().any(
            |p| matches!(p, wmr_app::draw::Primitive::Text { text, .. } if text == "Reference")
        )
    );
}

/// The tests above that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[
    GpuTest::new(
        "body_colour_path_colour_and_background",
        body_colour_path_colour_and_background,
    ),
    GpuTest::new(
        "frame_count_follows_the_stride",
        frame_count_follows_the_stride,
    ),
    GpuTest::new(
        "odd_sizes_read_back_without_padding_artifacts",
        odd_sizes_read_back_without_padding_artifacts,
    ),
    GpuTest::new(
        "the_robot_is_clipped_to_the_axes",
        the_robot_is_clipped_to_the_axes,
    ),
    GpuTest::new(
        "same_scenario_same_adapter_gives_identical_pixels",
        same_scenario_same_adapter_gives_identical_pixels,
    ),
    GpuTest::new(
        "compute_pass_matches_the_cpu_geometry",
        compute_pass_matches_the_cpu_geometry,
    ),
    GpuTest::new(
        "redrawing_only_what_changed_gives_the_whole_frame",
        redrawing_only_what_changed_gives_the_whole_frame,
    ),
    GpuTest::new(
        "a_reference_path_is_drawn_dashed_under_the_path",
        a_reference_path_is_drawn_dashed_under_the_path,
    ),
    GpuTest::gl(
        "on_gl_redrawing_only_what_changed_gives_the_whole_frame",
        on_gl_redrawing_only_what_changed_gives_the_whole_frame,
    ),
];

#[test]
fn missing_adapter_message_names_the_fix() {
    let msg = RenderError::NoAdapter("backends VULKAN offer none".into()).to_string();
    assert!(msg.contains("apt-get install mesa-vulkan-drivers"), "{msg}");
    assert!(msg.contains("--no-render"), "{msg}");
}
