//! MATLAB conventions: TeX labels (`e_x`, `\psi`) in the CPU renderer and the SVG, names that
//! stay literal, colours as RGB triples, and the title's `{t:.1f}` (issue 29, item 5).

use crate::common::TestRenderer;
use crate::common::gpu_tests::GpuTest;
use wmr_app::draw::tex::escape;
use wmr_app::draw::{Anchor, HAnchor, Primitive, Scene, VAnchor};
use wmr_app::scenario::{Scenario, ScenarioError};

const BLACK: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

fn one(p: Primitive) -> Scene {
    Scene {
        width: 240,
        height: 80,
        background: [1.0; 4],
        items: vec![p],
    }
}

fn at_left(text: &str, tex: bool) -> Primitive {
    let a = Anchor::new(HAnchor::Left, VAnchor::Baseline);
    if tex {
        Primitive::label([20.0, 50.0], 24.0, text, BLACK, a)
    } else {
        Primitive::text([20.0, 50.0], 24.0, text, BLACK, a)
    }
}

/// The box of the inked pixels: (x0, y0, x1, y1), inclusive.
fn ink(img: &image::RgbaImage) -> (u32, u32, u32, u32) {
    let mut b = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0[0] < 160 {
            b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
        }
    }
    assert!(b.0 <= b.2, "nothing drawn");
    b
}

fn cpu(p: Primitive) -> image::RgbaImage {
    TestRenderer::cpu().scene(&one(p), 24.0)
}

#[test]
fn psi_is_one_greek_letter_not_four_characters() {
    psi_on(&TestRenderer::cpu());
}

fn psi_on(r: &TestRenderer) {
    let draw = |p| r.scene(&one(p), 24.0);
    let greek = draw(at_left(r"\psi", true));
    let literal = draw(at_left(r"\psi", false));
    assert_ne!(greek, literal);
    let (g, l) = (ink(&greek), ink(&literal));
    let (gw, lw) = (g.2 - g.0 + 1, l.2 - l.0 + 1);
    assert!(3 * gw < 2 * lw, "ψ is {gw} px wide, `\\psi` {lw} px");
    // The same letter typed as Unicode draws the same pixels.
    assert_eq!(greek, draw(at_left("ψ", false)));
}

#[test]
fn a_subscript_is_smaller_and_lower() {
    subscript_on(&TestRenderer::cpu());
}

fn subscript_on(r: &TestRenderer) {
    let cpu = |p| r.scene(&one(p), 24.0);
    let sub = cpu(at_left("e_x", true));
    let literal = cpu(at_left("e_x", false));
    let (s, l) = (ink(&sub), ink(&literal));
    // No underscore: narrower than "e_x", and the x reaches below the baseline (y = 50).
    assert!(s.2 < l.2, "{s:?} vs {l:?}");
    assert!(s.3 >= 52, "the subscript's bottom is at y = {}", s.3);
    // The underscore of the literal sits below the baseline too, but the columns of the x
    // hold ink below the baseline only in the subscript: e alone ends where x starts.
    let e_end = ink(&cpu(at_left("e", true))).2;
    let low_ink = (e_end + 2..=s.2).any(|x| sub.get_pixel(x, 53).0[0] < 160);
    assert!(low_ink, "the x of e_x is not lowered");
    // The x is smaller than a full-size x.
    let full_x = ink(&cpu(at_left("x", true)));
    let sub_x_w = s.2 - (e_end + 1);
    assert!(sub_x_w < full_x.2 - full_x.0, "{sub_x_w} vs {full_x:?}");
}

#[test]
fn the_svg_holds_the_letter_and_a_shifted_smaller_run() {
    let svg = wmr_app::vector::svg::to_svg(&one(at_left(r"e_\psi, [rad]", true)));
    let texts: Vec<&str> = svg.lines().filter(|l| l.starts_with("<text")).collect();
    assert_eq!(texts.len(), 3, "{svg}");
    assert!(texts[0].ends_with(">e</text>"), "{}", texts[0]);
    assert!(texts[1].ends_with(">ψ</text>"), "{}", texts[1]);
    assert!(texts[2].ends_with(">, [rad]</text>"), "{}", texts[2]);
    let attr = |l: &str, name: &str| -> f32 {
        let i = l.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        l[i..].split('"').next().unwrap().parse().unwrap()
    };
    assert!(attr(texts[1], "y") > attr(texts[0], "y") + 3.0, "{svg}");
    assert!(attr(texts[1], "font-size") < 0.75 * attr(texts[0], "font-size"));
    assert_eq!(attr(texts[2], "y"), attr(texts[0], "y"));
    // A plain text stays one element.
    let plain = wmr_app::vector::svg::to_svg(&one(at_left("e_x", false)));
    assert_eq!(plain.matches("<text").count(), 1);
    assert!(plain.contains(">e_x</text>"));
}

fn scenario(name: &str, render: &str) -> Result<Scenario, ScenarioError> {
    let src = format!(
        "[robot]\nkind = \"differential\"\nwheel_radius = 0.1\nhalf_track = 0.2\n\
         [sim]\ndt = 0.1\n[[segment]]\nduration = 2.0\nwheel_speeds = [1.0, 0.5]\n\
         [render]\n{render}"
    );
    Scenario::parse(&src, "case.toml", name)
}

#[test]
fn a_run_name_with_underscores_stays_literal() {
    let s = scenario("pure_pursuit", "").unwrap();
    let run = s.simulation.run().unwrap();
    let plots = wmr_app::view::summary_plots(&s.simulation, &run, &s.render, 400, 300);
    let mut titles = 0;
    for p in &plots {
        for item in p.figure.scene().items {
            if let Primitive::Text { text, tex, .. } = &item
                && text.contains("pursuit")
            {
                assert!(tex, "a title is a label");
                let runs = wmr_app::draw::tex::runs(text);
                assert_eq!(runs.len(), 1, "{text}: {runs:?}");
                assert!(runs[0].text.starts_with("pure_pursuit: "), "{runs:?}");
                titles += 1;
            }
        }
    }
    assert!(titles >= 3, "{titles} titles name the run");
    // Drawn: the escaped name draws what the literal text draws.
    let title = at_left(&escape("pure_pursuit"), true);
    assert_eq!(cpu(title), cpu(at_left("pure_pursuit", false)));
}

#[test]
fn colours_are_names_or_rgb_triples_in_0_to_1() {
    let s = scenario("c", "body_color = [0.2, 0.6, 0.2]\npath_color = \"k\"\n").unwrap();
    assert_eq!(s.render.body_color, [0.2, 0.6, 0.2, 1.0]);
    assert_eq!(s.render.path_color, [0.0, 0.0, 0.0, 1.0]);
    let s = scenario("c", "reference_color = [1, 0, 0, 0.5]\n").unwrap();
    assert_eq!(s.render.reference_color, [1.0, 0.0, 0.0, 0.5]);
    for (value, fragment) in [
        ("[0.2, 0.6]", "got 2 numbers"),
        ("[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]", "got 6 numbers"),
        ("[0.2, 1.5, 0.2]", "got 1.5"),
        ("[0.2, -0.1, 0.2]", "from 0 to 1"),
        ("\"grean\"", "not a MATLAB colour"),
    ] {
        let e = scenario("c", &format!("body_color = {value}\n")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("render.body_color"), "{e}");
        assert_eq!((e.line, e.column), (Some(11), Some(14)), "{e}");
        assert!(e.message.contains(fragment), "{value}: {e}");
    }
    let e = scenario("c", "body_color = 3\n").unwrap_err();
    assert_eq!(e.line, Some(11), "{e}");
    assert!(e.message.contains("RGB triple"), "{e}");
}

#[test]
fn the_title_formats_the_time_and_refuses_unknown_placeholders() {
    let s = scenario("c", "title = \"t = {t:.2f} s, {{x}}\"\nstride = 5\n").unwrap();
    let run = s.simulation.run().unwrap();
    let plan = wmr_app::view::FramePlan::new(&s.simulation, &run, &s.render);
    let Some(Primitive::Text { text, tex, .. }) = plan.title_primitive(&run.trajectory, 2) else {
        panic!("no title");
    };
    assert_eq!(text, "t = 1.00 s, {x}");
    assert!(tex);
    let s = scenario("c", "title = \"t = {t} s\"\nstride = 5\n").unwrap();
    let plan = wmr_app::view::FramePlan::new(&s.simulation, &run, &s.render);
    let title = plan.title_primitive(&run.trajectory, 2);
    assert!(matches!(title, Some(Primitive::Text { text, .. }) if text == "t = 1.0 s"));
    for bad in ["{x}", "{t:q}", "{t:.12f}", "a } b"] {
        let e = scenario("c", &format!("title = \"{bad}\"\n")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("render.title"), "{e}");
        assert_eq!((e.line, e.column), (Some(11), Some(9)), "{e}");
        assert!(
            e.message.contains("placeholder") || e.message.contains("lone"),
            "{e}"
        );
    }
}

/// The GPU renderer places the same runs (one placement rule, `draw::text::place_glyphs`).
pub(crate) const GPU: &[GpuTest] = &[
    GpuTest::new("gpu_psi_is_one_greek_letter", |ctx| {
        psi_on(&TestRenderer::gpu(ctx))
    }),
    GpuTest::new("gpu_subscript_is_smaller_and_lower", |ctx| {
        subscript_on(&TestRenderer::gpu(ctx))
    }),
];
