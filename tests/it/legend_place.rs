//! Legends drawn last and placed where they hide no line (issue 29): the lecture's and the
//! integrators' `twist.png` and pure pursuit's frames, drawn by the CPU renderer. Inside the
//! legend's box (`wmr_draw::view::elements`' legend rectangle) a picture drawn without the
//! legend shows only background and grid (the legend hides nothing), and inside the box itself
//! the picture drawn with it shows no colour of a line or mark but in the swatches' column (the
//! legend is drawn over everything, the lookahead circle included).

use crate::common;
use wmr_app::draw::Rect;
use wmr_app::kinematics::Integrator;
use wmr_app::plot::Figure;
use wmr_app::raster::render_scene;
use wmr_app::scenario::Scenario;
use wmr_app::view::elements::{Element, PixelRect, figure_element_rects};
use wmr_app::view::together_plots::together_plots;
use wmr_app::view::{FramePlan, RunToDraw, summary_plots};

/// Whether a pixel is background or grid: a grey no darker than the grid's (0.85) over white.
fn background_or_grid(p: &image::Rgba<u8>) -> bool {
    let [r, g, b, _] = p.0;
    r == g && g == b && r >= 210
}

/// Whether a pixel shows a colour (a line, a mark, a fill of a series): its channels differ.
fn coloured(p: &image::Rgba<u8>) -> bool {
    let [r, g, b, _] = p.0;
    r.max(g).max(b) - r.min(g).min(b) > 24
}

/// The pixels of `r` in `img` that fail `ok`, except those in columns `skip` (half-open).
fn failing(
    img: &image::RgbaImage,
    [x, y, w, h]: PixelRect,
    skip: (u32, u32),
    ok: impl Fn(&image::Rgba<u8>) -> bool,
) -> Vec<(u32, u32)> {
    (y..y + h)
        .flat_map(|j| (x..x + w).map(move |i| (i, j)))
        .filter(|&(i, _)| !(skip.0..skip.1).contains(&i))
        .filter(|&(i, j)| !ok(img.get_pixel(i, j)))
        .collect()
}

/// The pixels wholly inside `r`.
fn interior(r: Rect) -> PixelRect {
    let (x0, y0) = (r.x0.ceil() as u32, r.y0.ceil() as u32);
    let (x1, y1) = (r.x1.floor() as u32, r.y1.floor() as u32);
    [x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0)]
}

/// The swatches' column of a legend box: from its left edge to where the labels start.
fn swatch_columns(r: Rect, font_px: f32) -> (u32, u32) {
    let end = r.x0 + 0.6 * font_px + 2.2 * font_px + 0.3 * font_px;
    (r.x0.floor() as u32, end.ceil() as u32)
}

/// Checks `fig` (one axes with a legend): without the legend its box shows only background
/// and grid; with it, no colour outside the swatches. `strict` checks the mask's rectangle
/// (the box, its outline and anti-aliasing); otherwise the box's inside only (a legend that
/// only just fits between two lines).
fn assert_legend_hides_nothing(fig: &Figure, what: &str, strict: bool) {
    let (_, rect) = fig.legends()[0].unwrap_or_else(|| panic!("{what}: a legend"));
    let mask = figure_element_rects(fig, Element::Legend)[0];
    let area = if strict { mask } else { interior(rect) };
    let mut bare = fig.clone();
    bare.axes[0].legend = false;
    let without = render_scene(&bare.scene()).unwrap();
    let hidden = failing(&without, area, (0, 0), background_or_grid);
    assert!(
        hidden.is_empty(),
        "{what}: the legend at {rect:?} hides {} pixels of lines, first {:?}",
        hidden.len(),
        &hidden[..hidden.len().min(5)]
    );
    let with = render_scene(&fig.scene()).unwrap();
    let font_px = fig.layouts()[0].style.font_px;
    let over = failing(&with, interior(rect), swatch_columns(rect, font_px), |p| {
        !coloured(p)
    });
    assert!(
        over.is_empty(),
        "{what}: colour over the legend at {over:?}"
    );
}

fn twist(plots: Vec<wmr_app::view::SummaryPlot>) -> Figure {
    plots
        .into_iter()
        .find(|p| p.name == "twist")
        .expect("a twist plot")
        .figure
}

#[test]
fn the_lecture_twist_legend_leaves_the_u_line_visible() {
    // u = 0.07 runs along the top of the plot, through the northeast corner's box; the band
    // between 0.0 and 0.06 is empty: the legend goes there.
    let s = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let run = s.simulation.run().unwrap();
    for (w, h) in [(800, 600), (1600, 1200)] {
        let fig = twist(summary_plots(&s.simulation, &run, &s.render, w, h));
        assert_legend_hides_nothing(&fig, &format!("lecture twist at {w}x{h}"), true);
        let (_, rect) = fig.legends()[0].unwrap();
        let layout = &fig.layouts()[0];
        let u = layout.to_px(50.0, 0.07)[1];
        assert!(rect.y0 > u, "below the u line: {rect:?}, u at {u}");
        // Right-aligned as the northeast corner: the free place nearest it.
        let inset = 0.6 * layout.style.font_px;
        assert!((rect.x1 - (layout.plot.x1 - inset)).abs() < 0.5, "{rect:?}");
    }
}

#[test]
fn the_integrators_twist_legend_of_nine_entries_hides_no_line() {
    let base = Scenario::from_path_or_builtin("lecture10-spiral").unwrap();
    let runs: Vec<(Scenario, wmr_app::kinematics::Run, String)> =
        [Integrator::Euler, Integrator::Rk4, Integrator::Exact]
            .into_iter()
            .map(|i| {
                let mut s = base.clone();
                s.simulation.integrator = i;
                let run = s.simulation.run().unwrap();
                let name = format!("lecture10-spiral ({})", i.name());
                (s, run, name)
            })
            .collect();
    let draw: Vec<RunToDraw<'_>> = runs
        .iter()
        .map(|(s, r, name)| RunToDraw {
            name,
            sim: &s.simulation,
            run: r,
            cfg: &s.render,
        })
        .collect();
    let fig = twist(together_plots(&draw, 800, 600));
    assert_eq!(
        fig.axes[0]
            .series
            .iter()
            .filter(|s| s.label.is_some())
            .count(),
        9
    );
    assert_legend_hides_nothing(&fig, "integrators' twist", false);
}

/// Frame `k` of `plan`, every layer drawn whole.
fn frame(plan: &FramePlan, traj: &wmr_app::kinematics::Trajectory, k: usize) -> image::RgbaImage {
    wmr_app::raster::frames::render_frame_whole(plan, traj, k).unwrap()
}

#[test]
fn pure_pursuit_frames_draw_the_legend_over_the_lookahead_circle_and_hide_nothing() {
    let s = Scenario::from_path_or_builtin("pucp-pursuit").unwrap();
    let run = s.simulation.run().unwrap();
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    let frames = plan.rows.len();
    let mask = plan.element_rect(0, Element::Legend).unwrap();
    let mut bare = plan.clone();
    bare.legend_layer.clear();
    let swatches = swatch_columns(plan.legend, plan.axes.style.font_px);
    for k in (0..frames).step_by(7).chain([frames - 1]) {
        let without = frame(&bare, &run.trajectory, k);
        let hidden = failing(&without, mask, (0, 0), background_or_grid);
        assert!(hidden.is_empty(), "frame {k}: the legend hides {hidden:?}");
        let with = frame(&plan, &run.trajectory, k);
        let over = failing(&with, interior(plan.legend), swatches, |p| !coloured(p));
        assert!(
            over.is_empty(),
            "frame {k}: colour over the legend at {over:?}"
        );
    }
}

#[test]
fn a_lookahead_circle_running_through_the_legend_is_drawn_under_it() {
    // Text twice as large (a projector): no place is free of the run, and the lookahead
    // circle passes through the legend's box in the middle frames. The legend hides it
    // there, swatches and labels whole, in the frames as both renderers compose them.
    let mut s = Scenario::from_path_or_builtin("pucp-pursuit").unwrap();
    s.render.font_scale = 2.0;
    s.render.stride = 8;
    let run = s.simulation.run().unwrap();
    let plan = FramePlan::new(&s.simulation, &run, &s.render);
    let mask = plan.element_rect(0, Element::Legend).unwrap();
    let swatches = swatch_columns(plan.legend, plan.axes.style.font_px);
    let mut bare = plan.clone();
    bare.legend_layer.clear();
    let composed = common::TestRenderer::cpu().frames(&plan, &run.trajectory);
    let mut crossed = 0;
    for (k, img) in composed.iter().enumerate() {
        let without = frame(&bare, &run.trajectory, k);
        let red = failing(&without, mask, swatches, |p| {
            !(p.0[0] > 200 && p.0[1] < 120 && p.0[2] < 120)
        });
        crossed += usize::from(!red.is_empty());
        let over = failing(img, interior(plan.legend), swatches, |p| !coloured(p));
        assert!(
            over.is_empty(),
            "frame {k}: colour over the legend at {over:?}"
        );
    }
    assert!(
        crossed > 2,
        "the circle crosses the box in {crossed} frames"
    );
}
