//! The element rectangles' layout, without drawing (`tests/it/mask_elements.rs` draws the
//! pictures and checks that each element's pixels lie inside its rectangle).

use super::*;
use wmr_model::kinematics::Run;
use wmr_model::scenario::Scenario;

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

#[test]
fn at_800_px_the_title_band_ends_at_the_box() {
    let (mut a, run) = scenario(Some("t = {t} s"), "");
    (a.render.width, a.render.height) = (800, 800);
    let p = plan(&a, &run);
    let band = p.element_rect(0, Element::Title).unwrap();
    assert_eq!([band[0], band[1], band[2]], [0, 0, 800]);
    let line_top = p.axes.plot.y0 - 0.5 * p.axes.style.axis_line_px;
    // At most the row the box's line starts in (its anti-aliasing), never the line itself.
    assert!(
        band[3] <= line_top.ceil() as u32 && band[3] + 2 > line_top as u32,
        "{band:?} {line_top}"
    );
}

#[test]
fn the_time_is_the_titles_band_where_the_title_shows_it() {
    let (a, run) = scenario(Some("t = {t} s"), "");
    let band = plan(&a, &run).element_rect(1, Element::Title).unwrap();
    assert_eq!(plan(&a, &run).element_rect(1, Element::Time), Some(band));
    let (c, _) = scenario(Some("no time here"), "");
    let pc = plan(&c, &run);
    assert_eq!(pc.element_rect(1, Element::Time), None);
    assert_eq!(pc.element_rect(1, Element::Title), Some(band));
    let (d, _) = scenario(None, "");
    let pd = plan(&d, &run);
    assert_eq!(pd.element_rect(1, Element::Title), None);
    assert_eq!(pd.element_rect(1, Element::Time), None);
    assert!(pd.element_rect(1, Element::Legend).is_some());
    assert!(pd.element_rect(1, Element::Robot(0)).is_some());
    assert_eq!(pd.element_rect(1, Element::Robot(1)), None, "one run only");
}

#[test]
fn pixel_rects_cover_the_pixels_touched_within_the_picture() {
    let r = |x0, y0, x1, y1| Rect::new(x0, y0, x1, y1);
    assert_eq!(
        pixel_rect(r(1.5, 2.2, 3.1, 4.0), 10, 10),
        Some([1, 2, 3, 2])
    );
    assert_eq!(
        pixel_rect(r(-5.0, -5.0, 50.0, 3.0), 10, 10),
        Some([0, 0, 10, 3])
    );
    assert_eq!(pixel_rect(r(12.0, 0.0, 15.0, 3.0), 10, 10), None);
    assert_eq!(pixel_rect(r(f32::NAN, 0.0, 1.0, 1.0), 10, 10), None);
}
