//! Where a golden set's masks find the elements wmr draws (`wmr_draw::view::elements`): each
//! picture is drawn by the CPU renderer with and without (or with another version of) the
//! element, and every pixel that differs lies inside the element's rectangle: a title of
//! another text in the title's band, the legend in its box, each run's robot in its box at
//! every frame, the figures' titles and legends in theirs.

use wmr_app::color::WHITE;
use wmr_app::draw::Primitive;
use wmr_app::kinematics::Run;
use wmr_app::raster::Canvas;
use wmr_app::raster::frames::render_frame_whole;
use wmr_app::scenario::Scenario;
use wmr_app::view::elements::{Element, PixelRect, figure_element_rects};
use wmr_app::view::{FramePlan, RunToDraw, plan_together, summary_plots};

fn scenario(title: Option<&str>, extra: &str) -> (Scenario, Run) {
    let title = title.map_or(String::new(), |t| format!("title = \"{t}\"\n"));
    let src = format!(
        "name = \"masked\"\n[robot]\nkind = \"differential\"\nwheel_radius = 0.2\nhalf_track = 0.5\n\
         [sim]\ndt = 0.1\n{extra}[[segment]]\nduration = 8.0\nwheel_speeds = [0.5, 0.2]\n\
         [render]\nsize = [240, 200]\nplot_size = [240, 180]\nstride = 20\n{title}"
    );
    let s = Scenario::parse(&src, "test.toml", "masked").unwrap();
    let run = s.simulation.run().unwrap();
    (s, run)
}

fn plan(s: &Scenario, run: &Run) -> FramePlan {
    FramePlan::new(&s.simulation, run, &s.render)
}

/// Every pixel where `a` and `b` differ, and how many.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> Vec<(u32, u32)> {
    assert_eq!(a.dimensions(), b.dimensions());
    a.enumerate_pixels()
        .filter(|(x, y, p)| b.get_pixel(*x, *y) != *p)
        .map(|(x, y, _)| (x, y))
        .collect()
}

fn inside(r: &[PixelRect], (x, y): (u32, u32)) -> bool {
    r.iter()
        .any(|&[rx, ry, w, h]| x >= rx && x < rx + w && y >= ry && y < ry + h)
}

fn assert_all_inside(diff: &[(u32, u32)], rects: &[PixelRect], what: &str) {
    assert!(
        diff.len() > 20,
        "{what}: the test changes pixels ({})",
        diff.len()
    );
    for &p in diff {
        assert!(inside(rects, p), "{what}: {p:?} changed outside {rects:?}");
    }
}

#[test]
fn the_title_band_holds_a_title_of_any_text_and_spans_the_frame() {
    let (a, run) = scenario(Some("t = {t} s"), "");
    let (b, _) = scenario(Some("A much longer title, gjpqy|, at {t} seconds"), "");
    let (pa, pb) = (plan(&a, &run), plan(&b, &run));
    let k = 2;
    let band = pa.element_rect(k, Element::Title).unwrap();
    assert_eq!(pb.element_rect(k, Element::Title), Some(band));
    assert_eq!(
        [band[0], band[1], band[2]],
        [0, 0, 240],
        "the whole width from the top"
    );
    let ia = render_frame_whole(&pa, &run.trajectory, k).unwrap();
    let ib = render_frame_whole(&pb, &run.trajectory, k).unwrap();
    assert_all_inside(&differing(&ia, &ib), &[band], "title");
    // The time is the title's `{t}`: the same band, and nothing without `{t}` or a title.
    assert_eq!(pa.element_rect(k, Element::Time), Some(band));
    let (c, _) = scenario(Some("no time here"), "");
    let pc = plan(&c, &run);
    assert_eq!(pc.element_rect(k, Element::Time), None);
    assert_eq!(pc.element_rect(k, Element::Title), Some(band));
    let (d, _) = scenario(None, "");
    let pd = plan(&d, &run);
    assert_eq!(pd.element_rect(k, Element::Title), None);
    assert_eq!(pd.element_rect(k, Element::Time), None);
}

#[test]
fn the_legend_rect_holds_the_legend() {
    let (s, run) = scenario(Some("t = {t} s"), "");
    let p = plan(&s, &run);
    let k = 1;
    let rect = p.element_rect(k, Element::Legend).unwrap();
    let with = render_frame_whole(&p, &run.trajectory, k).unwrap();
    // The same frame with every primitive wholly inside the legend's box left out.
    let mut without = p.clone();
    let area = p.legend.grown(3.0);
    without.legend_layer.retain(|q| {
        !q.bounds().is_some_and(|b| {
            b.x0 >= area.x0 && b.y0 >= area.y0 && b.x1 <= area.x1 && b.y1 <= area.y1
        })
    });
    assert!(without.legend_layer.is_empty() && !p.legend_layer.is_empty());
    let bare = render_frame_whole(&without, &run.trajectory, k).unwrap();
    assert_all_inside(&differing(&with, &bare), &[rect], "legend");
}

/// Frame `k` without the robots (the plan's own and its companions').
fn frame_without_robots(p: &FramePlan, run: &Run, k: usize) -> image::RgbaImage {
    let mut canvas = Canvas::new(p.width, p.height, WHITE).unwrap();
    canvas.draw(&p.under);
    for f in 0..=k {
        canvas.draw(&p.path_piece(f));
    }
    for c in &p.companions {
        let n = c.path_count[k] as usize;
        if n >= 2 {
            let points = c.path[..n].iter().map(|&q| p.map.apply(q)).collect();
            canvas
                .draw(&[Primitive::line(points, p.path_width_px, c.color).with_clip(p.axes.plot)]);
        }
    }
    canvas.draw(&p.over);
    canvas.draw(&p.overlay(&run.trajectory, k));
    canvas.draw(&p.legend_layer);
    canvas.to_image()
}

#[test]
fn the_robot_rect_holds_the_robot_at_each_frame() {
    let (s, run) = scenario(Some("t = {t} s"), "");
    let p = plan(&s, &run);
    let mut seen = Vec::new();
    for k in 0..p.rows.len() {
        let rect = p.element_rect(k, Element::Robot(0)).unwrap();
        let with = render_frame_whole(&p, &run.trajectory, k).unwrap();
        let bare = frame_without_robots(&p, &run, k);
        assert_all_inside(&differing(&with, &bare), &[rect], "robot");
        seen.push(rect);
    }
    seen.dedup();
    assert!(seen.len() > 1, "the rect follows the robot: {seen:?}");
    assert_eq!(p.element_rect(0, Element::Robot(1)), None, "one run only");
}

#[test]
fn runs_drawn_together_each_have_their_robot() {
    let (a, run_a) = scenario(Some("t = {t} s"), "");
    let (b, run_b) = scenario(
        None,
        "initial_pose = { x = 2.0, y = 0.0, psi_deg = 90.0 }\n",
    );
    let draw = [
        RunToDraw {
            name: "a",
            sim: &a.simulation,
            run: &run_a,
            cfg: &a.render,
        },
        RunToDraw {
            name: "b",
            sim: &b.simulation,
            run: &run_b,
            cfg: &b.render,
        },
    ];
    let t = plan_together(&draw);
    let k = 1;
    let (r0, r1) = (
        t.plan.element_rect(k, Element::Robot(0)).unwrap(),
        t.plan.element_rect(k, Element::Robot(1)).unwrap(),
    );
    assert_ne!(r0, r1);
    assert_eq!(t.plan.element_rect(k, Element::Robot(2)), None);
    let with = render_frame_whole(&t.plan, &t.first.trajectory, k).unwrap();
    let bare = frame_without_robots(&t.plan, &t.first, k);
    assert_all_inside(&differing(&with, &bare), &[r0, r1], "robots");
}

#[test]
fn the_figures_titles_and_legends_are_where_they_are_drawn() {
    let (a, run) = scenario(None, "");
    let mut b = a.clone();
    b.simulation.name = "another, longer name gjpqy".into();
    let plots = |s: &Scenario| summary_plots(&s.simulation, &run, &s.render, 240, 180);
    let (pa, pb) = (plots(&a), plots(&b));
    assert!(pa.len() >= 3);
    for (fa, fb) in pa.iter().zip(&pb) {
        let titles = figure_element_rects(&fa.figure, Element::Title);
        assert_eq!(titles.len(), fa.figure.axes.len(), "{}", fa.name);
        assert_eq!(titles, figure_element_rects(&fb.figure, Element::Title));
        let ia = wmr_app::raster::render_scene(&fa.figure.scene()).unwrap();
        let ib = wmr_app::raster::render_scene(&fb.figure.scene()).unwrap();
        assert_all_inside(&differing(&ia, &ib), &titles, fa.name);
        let legends = figure_element_rects(&fa.figure, Element::Legend);
        assert!(!legends.is_empty(), "{}", fa.name);
        let mut bare = fa.figure.clone();
        for ax in &mut bare.axes {
            ax.legend = false;
        }
        let ic = wmr_app::raster::render_scene(&bare.scene()).unwrap();
        assert_all_inside(&differing(&ia, &ic), &legends, fa.name);
        assert!(figure_element_rects(&fa.figure, Element::Time).is_empty());
        assert!(figure_element_rects(&fa.figure, Element::Robot(0)).is_empty());
    }
}
