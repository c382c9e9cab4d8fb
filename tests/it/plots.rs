//! Summary plots: laid out, rendered and read back.

use crate::common;
use crate::common::gpu_tests::GpuTest;

use wmr_app::draw::Rect;
use wmr_app::plot::figure::COLOR_ORDER;
use wmr_app::scenario::RenderSettings;
use wmr_app::scenario::Scenario;
use wmr_app::view::summary::{summary_plots, wheel_labels};

fn rgb8(c: [f32; 4]) -> [u8; 4] {
    [
        (c[0] * 255.0).round() as u8,
        (c[1] * 255.0).round() as u8,
        (c[2] * 255.0).round() as u8,
        255,
    ]
}

fn near_has(img: &image::RgbaImage, p: [f32; 2], color: [u8; 4]) -> bool {
    let (cx, cy) = (p[0].floor() as i64, p[1].floor() as i64);
    (-1..=1)
        .any(|dx| (-1..=1).any(|dy| img.get_pixel((cx + dx) as u32, (cy + dy) as u32).0 == color))
}

#[test]
fn every_run_gets_its_plots_and_wheel_names() {
    let s = Scenario::from_path_or_builtin("mecanum-square").unwrap();
    let run = s.simulation.run().unwrap();
    let names: Vec<&str> = summary_plots(&s.simulation, &run, &s.render, 800, 600)
        .iter()
        .map(|p| p.name)
        .collect();
    assert_eq!(names, ["states", "path", "twist", "wheels"]);
    assert_eq!(wheel_labels(&s.simulation.robot)[0], "w1 (front-left)");
    let d = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    assert_eq!(wheel_labels(&d.simulation.robot), ["left", "right"]);
    // A body-twist robot has no wheels to plot; a tracking run adds the error plot.
    let b = Scenario::from_path_or_builtin("lecture10-body-twist").unwrap();
    let mut brun = b.simulation.run().unwrap();
    assert!(
        !summary_plots(&b.simulation, &brun, &b.render, 800, 600)
            .iter()
            .any(|p| p.name == "wheels")
    );
    brun.reference = Some(brun.trajectory.pose.clone());
    assert!(
        summary_plots(&b.simulation, &brun, &b.render, 800, 600)
            .iter()
            .any(|p| p.name == "error")
    );
}

#[test]
fn rendered_plots_show_their_curves_inside_the_axes_only() {
    plots_show_their_curves_inside_the_axes_only(&common::TestRenderer::cpu());
}

fn plots_show_their_curves_inside_the_axes_only(renderer: &common::TestRenderer) {
    let s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let run = s.simulation.run().unwrap();
    let traj = &run.trajectory;
    for (w, h) in [(800u32, 600u32), (1600, 1200)] {
        let plots = summary_plots(&s.simulation, &run, &RenderSettings::default(), w, h);
        let style = wmr_app::plot::Style::for_size(w, h);
        for p in &plots {
            let img = renderer.scene(&p.figure.scene(), style.title_px);
            assert_eq!(img.dimensions(), (w, h));
            let layout = &p.figure.layouts()[0];
            let plot = layout.plot;
            // Series colours never appear outside the plot box (curves are clipped; the
            // legend is inside the box).
            // (Black and white are also the frame's and the figure's.)
            let series_colours: Vec<[u8; 4]> = p.figure.axes[0]
                .series
                .iter()
                .filter_map(|s| s.color)
                .map(rgb8)
                .filter(|c| *c != [0, 0, 0, 255] && *c != [255, 255, 255, 255])
                .collect();
            for (x, y, px) in img.enumerate_pixels() {
                let inside = (x as f32) >= plot.x0 - 1.0
                    && (x as f32) <= plot.x1 + 1.0
                    && (y as f32) >= plot.y0 - 1.0
                    && (y as f32) <= plot.y1 + 1.0;
                if !inside {
                    assert!(
                        !series_colours.contains(&px.0),
                        "{} at {w}x{h}: series colour outside the axes at ({x}, {y})",
                        p.name
                    );
                }
            }
            if p.name == "states" {
                // x(t) in MATLAB's 'r', psi(t) in 'm', where the curves are apart.
                for k in [100, 450, 900] {
                    let (t, p) = (traj.t[k], traj.pose[k]);
                    assert!(
                        near_has(&img, layout.to_px(t, p.x), [255, 0, 0, 255]),
                        "x({t}) not drawn at {w}x{h}"
                    );
                    assert!(
                        near_has(&img, layout.to_px(t, p.psi), [255, 0, 255, 255]),
                        "psi({t}) not drawn at {w}x{h}"
                    );
                }
            }
            if p.name == "twist" {
                // u = 0.07 m/s and r = -0.06 rad/s constant: visible lines, not lost on the box.
                assert!(
                    layout.ylim.0 < -0.06 && layout.ylim.1 > 0.07,
                    "{:?}",
                    layout.ylim
                );
                assert!(near_has(
                    &img,
                    layout.to_px(30.0, 0.07),
                    rgb8(COLOR_ORDER[0])
                ));
                assert!(near_has(
                    &img,
                    layout.to_px(30.0, -0.06),
                    rgb8(COLOR_ORDER[2])
                ));
            }
            if p.name == "path" {
                // The robot at the start, filled with its body colour 'g' (about its heading
                // mark, which covers its middle).
                let c = layout.to_px(0.5, 0.5);
                let green = (-12i32..=12).any(|dx| {
                    (-12i32..=12).any(|dy| {
                        img.get_pixel((c[0] as i32 + dx) as u32, (c[1] as i32 + dy) as u32)
                            .0
                            == [0, 255, 0, 255]
                    })
                });
                assert!(green, "no robot at the start at {w}x{h}");
            }
        }
    }
}

/// The wheel-speed plot of `lecture10-spiral` with `speeds` instead of its `[0.5, 0.2]`.
fn spiral_wheels_plot(speeds: &str, (w, h): (u32, u32)) -> wmr_app::plot::Figure {
    let b = wmr_app::scenario::builtin::ALL
        .iter()
        .find(|b| b.name == "lecture10-spiral")
        .unwrap();
    assert!(b.source.contains("wheel_speeds = [0.5, 0.2]"));
    let text = b.source.replace(
        "wheel_speeds = [0.5, 0.2]",
        &format!("wheel_speeds = {speeds}"),
    );
    let s = Scenario::parse(&text, "lecture10-spiral.toml", "lecture10-spiral").unwrap();
    let run = s.simulation.run().unwrap();
    let plots = summary_plots(&s.simulation, &run, &s.render, w, h);
    plots
        .into_iter()
        .find(|p| p.name == "wheels")
        .unwrap()
        .figure
}

#[test]
fn the_wheels_legend_covers_no_line_when_a_wheel_speed_changes_by_one_percent() {
    // At the default plot size the 0.5 rad/s line lies on the northeast box's lower edge:
    // 1 % up or down slid it under or out of the box. Now the legend takes a free place
    // (which one may change with the axes' limits), and hides neither line.
    for size in [(800, 600), (1600, 1200)] {
        for speeds in [
            "[0.5, 0.2]",
            "[0.505, 0.2]",
            "[0.495, 0.2]",
            "[0.5, 0.202]",
            "[0.5, 0.198]",
        ] {
            let wheels = spiral_wheels_plot(speeds, size);
            assert!(!legend_covers_a_line(&wheels), "{speeds} at {size:?}");
        }
    }
}

/// The pixels of every series of `figure`'s first axes, a point every pixel along each line.
fn series_pixels(figure: &wmr_app::plot::Figure) -> Vec<[f32; 2]> {
    let layout = &figure.layouts()[0];
    let mut out = Vec::new();
    for s in &figure.axes[0].series {
        let px: Vec<[f32; 2]> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| layout.to_px(x, y))
                .collect();
        out.extend(&px);
        for w in px.windows(2) {
            let n = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]).ceil() as usize;
            out.extend((1..n).map(|i| {
                let t = i as f32 / n as f32;
                [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                ]
            }));
        }
    }
    out
}

/// Whether `figure`'s legend box holds a pixel of one of its lines.
fn legend_covers_a_line(figure: &wmr_app::plot::Figure) -> bool {
    let (_, rect) = figure.legends()[0].expect("a legend");
    series_pixels(figure).iter().any(|&q| rect.contains(q))
}

#[test]
fn the_wheels_legend_leaves_a_line_that_runs_under_it() {
    // 6 % faster, the left wheel's line runs right through the northeast box.
    let wheels = spiral_wheels_plot("[0.53, 0.2]", (800, 600));
    assert!(!legend_covers_a_line(&wheels));
    assert_ne!(
        wheels.legend_places()[0],
        Some(wmr_app::plot::legend::LegendPlace::NorthEast)
    );
}

#[test]
fn the_omni4_wheels_legend_covers_no_wheel() {
    // Four omni wheels (the built-in three-wheel scenario with a fourth): w1 and w3 run along
    // the top of the plot after 5 s, the lower lines along the bottom; a corner or an edge's
    // middle is free, and the legend goes there.
    let b = wmr_app::scenario::builtin::ALL
        .iter()
        .find(|b| b.name == "omni3-drift")
        .unwrap();
    let text = b
        .source
        .replace("kind = \"omni3\"", "kind = \"omni4\"")
        .replace("[0.0, -5.0, 5.0]", "[0.0, -5.0, 0.0, 5.0]");
    assert_ne!(text, b.source);
    let s = Scenario::parse(&text, "omni4.toml", "omni4").unwrap();
    assert_eq!(s.simulation.robot.wheel_names().len(), 4);
    let run = s.simulation.run().unwrap();
    for (w, h) in [(800, 600), (800, 800), (1600, 1200)] {
        for p in summary_plots(&s.simulation, &run, &s.render, w, h) {
            if p.name != "path" {
                assert!(!legend_covers_a_line(&p.figure), "{} at {w}x{h}", p.name);
            }
        }
    }
}

#[test]
fn a_line_in_the_northeast_corner_sends_the_legend_to_a_free_corner() {
    use wmr_app::plot::legend::LegendPlace;
    use wmr_app::plot::{Axes, Figure, Series};
    // A line rising into the top right corner, and a flat one along the bottom: the
    // northeast corner is taken, northwest free.
    let x: Vec<f64> = (0..=100).map(f64::from).collect();
    let rising: Vec<f64> = x
        .iter()
        .map(|&t| (28.0 * (t - 50.0) / 30.0).clamp(0.0, 28.0))
        .collect();
    let figure = Figure::new(
        800,
        600,
        vec![Axes {
            xlabel: "t".into(),
            ylabel: "y".into(),
            limits: Some([0.0, 100.0, 0.0, 30.0]),
            legend: true,
            series: vec![
                Series::new(Some("rising"), x.clone(), rising, "-").unwrap(),
                Series::new(Some("flat"), x.clone(), vec![0.0; x.len()], "--").unwrap(),
            ],
            ..Default::default()
        }],
    );
    let (place, rect) = figure.legends()[0].unwrap();
    assert_eq!(place, LegendPlace::NorthWest);
    // The northeast box would have hidden the line.
    let layout = &figure.layouts()[0];
    let inset = rect.x0 - layout.plot.x0;
    let ne_x1 = layout.plot.x1 - inset;
    let ne = Rect::new(ne_x1 - rect.width(), rect.y0, ne_x1, rect.y1);
    assert!(series_pixels(&figure).iter().any(|&q| ne.contains(q)));
    assert!(!legend_covers_a_line(&figure));
}

#[test]
fn axis_labels_name_what_they_show() {
    // As the README names the quantities, each with its unit.
    let s = Scenario::from_path_or_builtin("lecture10-tracking").unwrap();
    let run = s.simulation.run().unwrap();
    let plots = summary_plots(&s.simulation, &run, &s.render, 800, 600);
    let label = |name: &str| {
        let p = plots.iter().find(|p| p.name == name).unwrap();
        let ax = &p.figure.axes[0];
        let series: Vec<String> = ax.series.iter().filter_map(|s| s.label.clone()).collect();
        (ax.ylabel.clone(), series)
    };
    assert_eq!(
        label("states"),
        (
            "x, y [m], ψ [rad]".into(),
            vec!["x, [m]".into(), "y, [m]".into(), "ψ, [rad]".into()]
        )
    );
    assert_eq!(
        label("twist"),
        (
            "u, v [m/s], r [rad/s]".into(),
            vec!["u, [m/s]".into(), "v, [m/s]".into(), "r, [rad/s]".into()]
        )
    );
    assert_eq!(
        label("error"),
        (
            "e_x, e_y [m], e_ψ [rad]".into(),
            vec!["e_x, [m]".into(), "e_y, [m]".into(), "e_ψ, [rad]".into()]
        )
    );
    // In the scenario's own length unit where it has one.
    let p = Scenario::from_path_or_builtin("pucp-pursuit").unwrap();
    let prun = p.simulation.run().unwrap();
    let plots = summary_plots(&p.simulation, &prun, &p.render, 800, 600);
    let twist = plots.iter().find(|p| p.name == "twist").unwrap();
    assert_eq!(twist.figure.axes[0].ylabel, "u, v [units/s], r [rad/s]");
}

#[test]
fn pursuit_path_plots_draw_the_waypoint_path() {
    pursuit_path_plots_draw_the_waypoint_path_on(&[common::TestRenderer::cpu()]);
}

fn pursuit_path_plots_draw_the_waypoint_path_on(renderers: &[common::TestRenderer]) {
    for renderer in renderers {
        let s = Scenario::from_path_or_builtin("diff-waypoints").unwrap();
        let run = s.simulation.run().unwrap();
        let plots = summary_plots(&s.simulation, &run, &s.render, 800, 600);
        let path = plots.iter().find(|p| p.name == "path").unwrap();
        let ax = &path.figure.axes[0];
        let waypoints = ax
            .series
            .iter()
            .find(|s| s.label.as_deref() == Some("Waypoints"))
            .expect("a waypoint series");
        let want = [[0.0, 0.0], [3.0, 0.0], [4.0, 2.0], [2.0, 3.5], [0.0, 2.0]];
        let got: Vec<[f64; 2]> = waypoints
            .x
            .iter()
            .zip(&waypoints.y)
            .map(|(&x, &y)| [x, y])
            .collect();
        assert_eq!(got, want);
        let img = renderer.scene(
            &path.figure.scene(),
            wmr_app::plot::Style::for_size(800, 600).title_px,
        );
        let layout = &path.figure.layouts()[0];
        let dark = |x: f32, y: f32| {
            let p = img.get_pixel(x as u32, y as u32).0;
            // Black, or a thin black line's anti-aliased grey.
            p[..3].iter().all(|&c| c < 170) && p[0].abs_diff(p[1]) < 12 && p[1].abs_diff(p[2]) < 12
        };
        // (3, 0) is under the path.
        for w in want.iter().skip(2) {
            // The square's edge, 3 px to the left of the waypoint at this size.
            let c = layout.to_px(w[0], w[1]);
            assert!(
                (-6..=-1).any(|dx| dark(c[0] + dx as f32, c[1])),
                "{}: no square at {w:?}",
                renderer.name()
            );
        }
        // The line between two waypoints the path cuts inside: (3, 0) to (4, 2) at its middle.
        let mid = layout.to_px(3.5, 1.0);
        assert!(
            (-2..=2).any(|dx| dark(mid[0] + dx as f32, mid[1])),
            "{}: no waypoint line at (3.5, 1)",
            renderer.name()
        );
    }
}

/// Sizes of the text primitives of `prims`, in order.
/// The distinct sizes of the text primitives of `prims`, ascending (bigger text leaves room
/// for fewer ticks, so the counts differ).
fn text_sizes(prims: &[wmr_app::draw::Primitive]) -> Vec<f32> {
    let mut sizes: Vec<f32> = prims
        .iter()
        .filter_map(|p| match p {
            wmr_app::draw::Primitive::Text { size_px, .. } => Some(*size_px),
            _ => None,
        })
        .collect();
    sizes.sort_by(f32::total_cmp);
    sizes.dedup();
    sizes
}

#[test]
fn font_scale_scales_every_text_of_plots_and_frames_and_is_bounded() {
    let src = |scale: &str| {
        let s = wmr_app::scenario::builtin::find("lecture10-spiral")
            .unwrap()
            .source;
        format!("{s}{scale}\n")
    };
    let parse = |text: &str| Scenario::parse(text, "f.toml", "f").unwrap();
    let plain = parse(&src(""));
    let big = parse(&src("font_scale = 2.0"));
    assert_eq!(big.render.font_scale, 2.0);
    let run = plain.simulation.run().unwrap();
    let sizes = |s: &Scenario| {
        let plots = summary_plots(&s.simulation, &run, &s.render, 800, 600);
        let twist = plots.iter().find(|p| p.name == "twist").unwrap();
        text_sizes(&twist.figure.scene().items)
    };
    let (a, b) = (sizes(&plain), sizes(&big));
    assert!(!a.is_empty() && a.len() == b.len(), "{a:?} {b:?}");
    for (x, y) in a.iter().zip(&b) {
        assert!((y - 2.0 * x).abs() < 1e-4, "{x} -> {y}");
    }
    // The frames' axes labels, ticks and title too.
    let frame_sizes = |s: &Scenario| {
        let plan = wmr_app::view::FramePlan::new(&s.simulation, &run, &s.render);
        let mut t = text_sizes(&plan.over);
        t.extend(text_sizes(&plan.legend_layer));
        t.extend(text_sizes(&plan.overlay(&run.trajectory, 0)));
        t
    };
    let (a, b) = (frame_sizes(&plain), frame_sizes(&big));
    assert!(!a.is_empty() && a.len() == b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| (y - 2.0 * x).abs() < 1e-4));
    // Out of range or not a number: a located error.
    for bad in ["font_scale = 0.0", "font_scale = 10.0", "font_scale = nan"] {
        let e = Scenario::parse(&src(bad), "f.toml", "f")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("key `render.font_scale`") && e.contains("0.25 to 4"),
            "{e}"
        );
    }
}

/// The tests of this module that need an adapter (the `gpu` target runs them).
pub(crate) const GPU: &[GpuTest] = &[
    GpuTest::new(
        "rendered_plots_show_their_curves_inside_the_axes_only",
        |ctx| plots_show_their_curves_inside_the_axes_only(&common::TestRenderer::gpu(ctx)),
    ),
    GpuTest::new("pursuit_path_plots_draw_the_waypoint_path", |ctx| {
        pursuit_path_plots_draw_the_waypoint_path_on(&[common::TestRenderer::gpu(ctx)])
    }),
];
