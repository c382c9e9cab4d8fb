//! Plot and frame details a projected picture shows (issue 29): `[render] line_width` widening
//! every line of frames and plots, stacked axes sharing their left and right edges, markers
//! drawn whole at the axes box, and one crisp black pixel for each edge of the box. Drawn with
//! the CPU renderer and read back pixel by pixel.

use crate::common::TestRenderer;
use wmr_app::plot::figure::COLOR_ORDER;
use wmr_app::plot::{Axes, Figure, Series};
use wmr_app::scenario::Scenario;
use wmr_app::view::summary::summary_plots;
use wmr_app::view::sweep_plots::{Column, sweep_plots};

/// How much of pixel `(x, y)` is covered by a saturated blue-ish colour over white or grey:
/// blue minus red, 0 for white, grey and black.
fn blue_excess(img: &image::RgbaImage, x: i64, y: i64) -> f64 {
    if x < 0 || y < 0 || x >= img.width() as i64 || y >= img.height() as i64 {
        return 0.0;
    }
    let p = img.get_pixel(x as u32, y as u32).0;
    (f64::from(p[2]) - f64::from(p[0])).max(0.0) / 255.0
}

/// The blue coverage summed down column `x` from `y0` to `y1`: a line's thickness in pixels
/// (over the column's length, along its direction).
fn column_coverage(img: &image::RgbaImage, x: i64, y0: i64, y1: i64) -> f64 {
    (y0..=y1).map(|y| blue_excess(img, x, y)).sum()
}

fn scenario(name: &str, render: &str) -> Scenario {
    let s = wmr_app::scenario::builtin::find(name).unwrap().source;
    // The `[render]` table is the file's last: the keys join it.
    Scenario::parse(&format!("{s}\n{render}\n"), "f.toml", "f").unwrap()
}

#[test]
fn line_width_widens_the_path_of_frames() {
    let thickness = |render: &str| {
        let mut s = scenario("lecture10-straight", render);
        s.render.stride = 1000;
        let run = s.simulation.run().unwrap();
        let plan = wmr_app::view::FramePlan::new(&s.simulation, &run, &s.render);
        let frames = TestRenderer::cpu().frames(&plan, &run.trajectory);
        let last = frames.last().unwrap();
        // A quarter of the way along the path (45 degrees from (0.5, 0.5)), clear of the
        // robot at its end.
        let (a, b) = (run.trajectory.pose[0], *run.trajectory.pose.last().unwrap());
        let p = plan
            .axes
            .to_px(a.x + 0.25 * (b.x - a.x), a.y + 0.25 * (b.y - a.y));
        let (x, y) = (p[0] as i64, p[1] as i64);
        (plan.path_width_px, column_coverage(last, x, y - 20, y + 20))
    };
    let (w1, t1) = thickness("");
    let (w3, t3) = thickness("line_width = 3");
    assert!((w3 - 3.0 * w1).abs() < 1e-4, "{w1} -> {w3}");
    // A 45-degree line w px wide covers w * sqrt(2) px of a column.
    assert!(
        (t1 - w1 as f64 * 2f64.sqrt()).abs() < 0.6,
        "{t1} px for {w1}"
    );
    assert!((t3 / t1 - 3.0).abs() < 0.3, "{t1} px -> {t3} px");
    // Every outline of the robot is widened too.
    let outlines = |render: &str| {
        let s = scenario("lecture10-straight", render);
        let run = s.simulation.run().unwrap();
        let plan = wmr_app::view::FramePlan::new(&s.simulation, &run, &s.render);
        let widths: Vec<f32> = plan
            .robot
            .parts
            .iter()
            .filter_map(|p| p.outline.map(|o| o.1))
            .collect();
        (widths, plan.axes.style)
    };
    let ((a, sa), (b, sb)) = (outlines(""), outlines("line_width = 3"));
    assert!(!a.is_empty() && a.len() == b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| (y - 3.0 * x).abs() < 1e-4));
    assert!((sb.axis_line_px - 3.0 * sa.axis_line_px).abs() < 1e-4);
    assert!((sb.thin_px(0.75) - 3.0 * sa.thin_px(0.75)).abs() < 1e-4);
}

/// A figure of one blue horizontal line at y = 0.5 over x in 0..10, `line_width` wide.
fn flat_line(line_width: f32) -> Figure {
    Figure::new(
        800,
        600,
        vec![Axes {
            grid: true,
            series: vec![
                Series::new(None, vec![0.0, 10.0], vec![0.5, 0.5], "b-").unwrap(),
                Series::new(None, vec![0.0, 10.0], vec![0.0, 1.0], "r:").unwrap(),
            ],
            ..Default::default()
        }],
    )
    .with_line_width(line_width)
}

#[test]
fn line_width_widens_the_series_box_and_grid_of_plots() {
    let thickness = |lw: f32| {
        let fig = flat_line(lw);
        let layout = &fig.layouts()[0];
        let img = TestRenderer::cpu().scene(&fig.scene(), layout.style.title_px);
        let p = layout.to_px(2.5, 0.5);
        let (x, y) = (p[0] as i64, p[1] as i64);
        (column_coverage(&img, x, y - 20, y + 20), layout.style)
    };
    let ((t1, s1), (t3, s3)) = (thickness(1.0), thickness(3.0));
    assert!((t1 - f64::from(s1.data_line_px)).abs() < 0.3, "{t1} {s1:?}");
    assert!((t3 / t1 - 3.0).abs() < 0.3, "{t1} px -> {t3} px");
    assert!((s3.axis_line_px - 3.0 * s1.axis_line_px).abs() < 1e-4);
    assert_eq!(s3.box_px(), (3.0 * s1.axis_line_px).round());
    // Summary plots take the factor from `[render]`.
    let s = scenario("lecture10-spiral", "line_width = 2.5");
    assert_eq!(s.render.line_width, 2.5);
    let run = s.simulation.run().unwrap();
    for p in summary_plots(&s.simulation, &run, &s.render, 800, 600) {
        assert_eq!(p.figure.line_width, 2.5, "{}", p.name);
    }
}

#[test]
fn line_width_out_of_range_is_refused_with_its_key() {
    for bad in ["line_width = 0.1", "line_width = 9.0", "line_width = nan"] {
        let s = wmr_app::scenario::builtin::find("lecture10-spiral")
            .unwrap()
            .source;
        let e = Scenario::parse(&format!("{s}\n{bad}\n"), "f.toml", "f")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("key `render.line_width`")
                && e.contains("0.25 to 8")
                && e.contains("f.toml:"),
            "{e}"
        );
    }
}

#[test]
fn stacked_axes_share_their_left_and_right_edges() {
    let mut stacked = 0;
    for name in [
        "synchro-square",
        "pucp-profile",
        "mecanum-square",
        "car-circle",
        "swerve-diagonal",
        "lecture10-tracking",
    ] {
        let s = Scenario::from_path_or_builtin(name).unwrap();
        let run = s.simulation.run().unwrap();
        for p in summary_plots(&s.simulation, &run, &s.render, 800, 600) {
            let rects: Vec<_> = p
                .figure
                .layouts()
                .iter()
                .filter(|_| p.figure.axes.len() > 1)
                .map(|l| (l.plot, l.box_rect()))
                .collect();
            if rects.is_empty() {
                continue;
            }
            stacked += 1;
            let (first, first_box) = rects[0];
            for (r, b) in &rects {
                assert!(
                    (r.x0 - first.x0).abs() < 1e-3 && (r.x1 - first.x1).abs() < 1e-3,
                    "{name} {}: {first:?} and {r:?}",
                    p.name
                );
                assert!(b.x0 == first_box.x0 && b.x1 == first_box.x1);
            }
        }
    }
    assert!(stacked >= 2, "stacked figures seen: {stacked}");
    // The synchro drive's wheels: speeds and steering, whose tick labels differ in width.
    let s = Scenario::from_path_or_builtin("synchro-square").unwrap();
    let run = s.simulation.run().unwrap();
    let plots = summary_plots(&s.simulation, &run, &s.render, 800, 600);
    let wheels = plots.iter().find(|p| p.name == "wheels").unwrap();
    assert_eq!(wheels.figure.axes.len(), 2);
}

#[test]
fn a_marker_at_the_x_maximum_is_drawn_whole() {
    let col = |name, cells: &[&'static str]| Column {
        name,
        cells: cells.to_vec(),
    };
    let plots = sweep_plots(
        &[col("robot.wheel_radius", &["1", "2", "3", "4"])],
        &[col("path_length_m", &["1", "2", "3", "3"])],
    );
    let fig = &plots[0].figure;
    assert_eq!(
        fig.axes[0].series[0].marker,
        Some(wmr_app::plot::Marker::Circle)
    );
    let layout = &fig.layouts()[0];
    let img = TestRenderer::cpu().scene(&fig.scene(), layout.style.title_px);
    let c = layout.to_px(4.0, 3.0);
    assert!(
        (c[0] - layout.plot.x1).abs() < 0.01,
        "{c:?} {:?}",
        layout.plot
    );
    let (cx, cy) = (c[0].round() as i64, c[1].round() as i64);
    // The ring's colour right of its centre (past the box) and above it (inside): a quarter
    // each of a round ring, the line (coming from the left) in neither.
    let mass = |xs: std::ops::RangeInclusive<i64>, ys: std::ops::RangeInclusive<i64>| {
        let mut m = 0.0;
        for x in xs {
            for y in ys.clone() {
                m += blue_excess(&img, x, y);
            }
        }
        m
    };
    let right = mass(cx + 2..=cx + 8, cy - 8..=cy + 8);
    let top = mass(cx - 8..=cx + 8, cy - 8..=cy - 2);
    assert!(top > 1.0, "the marker is drawn: {top}");
    assert!(right > 0.6 * top, "right of the box {right}, above {top}");
    assert!(
        COLOR_ORDER[0][2] > COLOR_ORDER[0][0],
        "the first colour is blue-ish"
    );
}

/// Pixels across the box edge at `at` (x for a vertical edge, y for a horizontal one), from
/// `from` to `to` along the other axis: how many are near-black.
fn dark_run(img: &image::RgbaImage, vertical: bool, at: i64, across: (i64, i64)) -> Vec<i64> {
    (across.0..=across.1)
        .filter(|&k| {
            let (x, y) = if vertical { (k, at) } else { (at, k) };
            let p = img.get_pixel(x as u32, y as u32).0;
            p[0] < 40 && p[1] < 40 && p[2] < 40
        })
        .collect()
}

/// Pixels across an edge that are neither near-black nor white-ish: a grey, smeared edge.
fn greys(img: &image::RgbaImage, vertical: bool, at: i64, across: (i64, i64)) -> usize {
    (across.0..=across.1)
        .filter(|&k| {
            let (x, y) = if vertical { (k, at) } else { (at, k) };
            let p = img.get_pixel(x as u32, y as u32).0;
            (40..200).contains(&p[0])
        })
        .count()
}

#[test]
fn each_edge_of_the_box_is_one_crisp_black_pixel() {
    for (w, h) in [(800u32, 600u32), (801, 601), (640, 480)] {
        let mut fig = flat_line(1.0);
        fig.width = w;
        fig.height = h;
        let layout = &fig.layouts()[0];
        let img = TestRenderer::cpu().scene(&fig.scene(), layout.style.title_px);
        let b = layout.box_rect();
        // Between the first two ticks along each edge: no tick mark, no data there.
        let mid = |t: &[f32]| ((t[0] + t[1]) / 2.0) as i64;
        let xs: Vec<f32> = layout
            .xticks
            .values
            .iter()
            .map(|&v| layout.to_px(v, 0.0)[0])
            .collect();
        let ys: Vec<f32> = layout
            .yticks
            .values
            .iter()
            .map(|&v| layout.to_px(0.0, v)[1])
            .collect();
        let (along_x, along_y) = (mid(&xs[1..]), mid(&ys[1..]));
        for (edge, vertical, at, pos) in [
            ("left", true, along_y, b.x0),
            ("right", true, along_y, b.x1),
            ("top", false, along_x, b.y0),
            ("bottom", false, along_x, b.y1),
        ] {
            let p = pos.floor() as i64;
            let across = (p - 4, p + 4);
            let run = dark_run(&img, vertical, at, across);
            assert_eq!(run, vec![p], "{w}x{h}: the {edge} edge at {pos}");
            assert_eq!(greys(&img, vertical, at, across), 0, "{w}x{h}: {edge} edge");
        }
    }
}
