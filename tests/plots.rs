//! Summary plots: laid out, rendered and read back.

mod common;

use wmr::plot::figure::COLOR_ORDER;
use wmr::scenario::RenderSettings;
use wmr::scenario::Scenario;
use wmr::view::summary::{summary_plots, wheel_labels};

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
    for renderer in common::TestRenderer::all() {
        plots_show_their_curves_inside_the_axes_only(&renderer);
    }
}

fn plots_show_their_curves_inside_the_axes_only(renderer: &common::TestRenderer) {
    let s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let run = s.simulation.run().unwrap();
    let traj = &run.trajectory;
    for (w, h) in [(800u32, 600u32), (1600, 1200)] {
        let plots = summary_plots(&s.simulation, &run, &RenderSettings::default(), w, h);
        let style = wmr::plot::Style::for_size(w, h);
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
                // The robot at the start, filled with its body colour 'g'.
                let c = layout.to_px(0.5, 0.5);
                let green = (-3i32..=3).any(|d| {
                    img.get_pixel((c[0] as i32 + d) as u32, (c[1] as i32 - 12) as u32)
                        .0
                        == [0, 255, 0, 255]
                });
                assert!(green, "no robot at the start at {w}x{h}");
            }
        }
    }
}

/// The wheel-speed plot's legend place for `lecture10-spiral` with `speeds` instead of its
/// `[0.5, 0.2]`.
fn spiral_wheels_legend(speeds: &str, (w, h): (u32, u32)) -> wmr::plot::legend::LegendPlace {
    let b = wmr::scenario::builtin::ALL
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
    let wheels = plots.iter().find(|p| p.name == "wheels").unwrap();
    wheels.figure.legend_places()[0].unwrap()
}

#[test]
fn the_wheels_legend_stays_put_when_a_wheel_speed_changes_by_one_percent() {
    // At the default plot size the 0.5 rad/s line lies on the northeast box's lower edge:
    // 1 % up or down slid it under or out of the box, and the legend jumped to the east.
    for size in [(800, 600), (1600, 1200)] {
        let nominal = spiral_wheels_legend("[0.5, 0.2]", size);
        for speeds in [
            "[0.505, 0.2]",
            "[0.495, 0.2]",
            "[0.5, 0.202]",
            "[0.5, 0.198]",
        ] {
            assert_eq!(
                spiral_wheels_legend(speeds, size),
                nominal,
                "{speeds} at {size:?}"
            );
        }
    }
}

#[test]
fn the_wheels_legend_leaves_a_line_that_runs_under_it() {
    // 6 % faster, the left wheel's line runs through the northeast box: the legend moves.
    use wmr::plot::legend::LegendPlace;
    assert_eq!(
        spiral_wheels_legend("[0.5, 0.2]", (800, 600)),
        LegendPlace::NorthEast
    );
    assert_ne!(
        spiral_wheels_legend("[0.53, 0.2]", (800, 600)),
        LegendPlace::NorthEast
    );
}
