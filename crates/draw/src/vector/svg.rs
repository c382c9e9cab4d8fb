//! A [`Scene`] as SVG text: the second backend of the drawing vocabulary, beside the CPU and
//! GPU rasterizers, so a plot stays sharp at any size.
//!
//! Each primitive becomes the SVG element that draws what `raster/` draws: filled polygons are
//! `<polygon>`s (non-zero fill, tiny-skia's winding rule), polylines are `<polyline>`s (closed
//! ones `<polygon>`s) stroked with round joins and butt ends, dashed ones a `<path>` of the
//! dashes `draw::scene::dash_polyline` cuts for the rasterizer, text is `<text>` in the embedded font with one x per character (a TeX label's
//! sub- and superscripts a `<text>` each, at their size and baseline). Clip rectangles are
//! `<clipPath>`s snapped to the pixel grid as the rasterizer's per-pixel-centre test snaps them
//! (`raster::pixel_span`), and consecutive primitives sharing one share a `<g>`.
//!
//! Text lands where the PNG's glyphs land: the rasterizer puts each glyph's pen at the anchor
//! rounded to whole pixels plus the rounded pen offset from `draw::text::place_glyphs`'s rules
//! (same anchor offsets, same kerned advances), baseline likewise, at the quarter-pixel size it
//! rasterizes (`draw::text::raster_size`); the SVG gives every character that x and the
//! baseline that y, so a viewer's own shaping cannot move them.
//!
//! Numbers are written with at most three decimals (a thousandth of a pixel), trailing zeros and
//! signs of zero dropped, so the same scene gives the same bytes on every machine.

use std::collections::HashMap;
use std::fmt::Write;

use crate::draw::scene::dash_polyline;
use crate::draw::text::{anchor_offset, raster_size, shape, text_extent};
use crate::draw::{Primitive, Rect, Scene};

/// The family of the font wmr embeds (`assets/fonts/DejaVuSans.ttf`), as its name table says.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// A coordinate or length, compactly: at most three decimals, no trailing zeros, no `-0`.
/// (Two are not enough: tiny-skia samples edges on a quarter-pixel grid, and an edge moved by
/// 0.005 px across a sample changes a pixel's coverage by a quarter.)
pub fn num(v: f32) -> String {
    let r = (f64::from(v) * 1000.0).round() / 1000.0;
    if r == 0.0 || !r.is_finite() {
        "0".to_string()
    } else {
        format!("{r}")
    }
}

/// A colour's RGB as `#rrggbb` (8 bits a channel, as the PNG holds it).
fn hex(c: [f32; 4]) -> String {
    let [r, g, b] = [c[0], c[1], c[2]].map(unorm);
    format!("#{r:02x}{g:02x}{b:02x}")
}

fn unorm(v: f32) -> u8 {
    if v.is_finite() {
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    } else {
        0
    }
}

/// ` NAME-opacity="A"` when the colour is not opaque (three decimals: finer than 8 bits).
fn opacity(name: &str, c: [f32; 4]) -> String {
    let a = if c[3].is_finite() {
        c[3].clamp(0.0, 1.0)
    } else {
        0.0
    };
    if a >= 1.0 {
        return String::new();
    }
    let a = (f64::from(a) * 1000.0).round() / 1000.0;
    format!(" {name}-opacity=\"{a}\"")
}

pub use wmr_base::markup::escape;

/// `x0,y0 x1,y1 ...`; `None` when a coordinate is not finite (the rasterizer draws nothing then).
fn points_attr(points: &[[f32; 2]]) -> Option<String> {
    let mut s = String::with_capacity(points.len() * 12);
    for (i, p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return None;
        }
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{},{}", num(p[0]), num(p[1]));
    }
    Some(s)
}

/// The whole pixels a clip keeps, as a rectangle on the pixel grid (`None`: it keeps none).
fn snapped(clip: Rect, width: u32, height: u32) -> Option<[u32; 4]> {
    let (x0, y0, x1, y1) = crate::raster::pixel_span(clip, width, height);
    (x1 > x0 && y1 > y0).then_some([x0, y0, x1, y1])
}

/// Where a primitive is clipped: not at all, to a pixel rectangle, or away entirely.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Clip {
    None,
    Pixels([u32; 4]),
    Everything,
}

fn clip_of(p: &Primitive, width: u32, height: u32) -> Clip {
    match p.clip() {
        None => Clip::None,
        Some(c) => snapped(c, width, height).map_or(Clip::Everything, Clip::Pixels),
    }
}

/// The scene as a standalone SVG document, `width` x `height` px.
pub fn to_svg(scene: &Scene) -> String {
    let (w, h) = (scene.width, scene.height);
    let clips: Vec<Clip> = scene.items.iter().map(|p| clip_of(p, w, h)).collect();
    let mut ids: HashMap<[u32; 4], usize> = HashMap::new();
    let mut defs = String::new();
    for c in &clips {
        if let Clip::Pixels(r) = *c
            && !ids.contains_key(&r)
        {
            let id = ids.len();
            ids.insert(r, id);
            let _ = writeln!(
                defs,
                "<clipPath id=\"c{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>",
                r[0],
                r[1],
                r[2] - r[0],
                r[3] - r[1]
            );
        }
    }
    let mut out = String::with_capacity(256 + 64 * scene.items.len());
    let _ = writeln!(
        out,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" \
         width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"{FONT_FAMILY}, sans-serif\" \
         fill=\"none\" stroke-linejoin=\"round\" xml:space=\"preserve\">"
    );
    if !defs.is_empty() {
        let _ = write!(out, "<defs>\n{defs}</defs>\n");
    }
    if scene.background[3] > 0.0 {
        let bg = scene.background;
        let _ = writeln!(
            out,
            "<rect width=\"{w}\" height=\"{h}\" fill=\"{}\"{}/>",
            hex(bg),
            opacity("fill", bg)
        );
    }
    let mut open = Clip::None;
    for (item, clip) in scene.items.iter().zip(clips) {
        if clip == Clip::Everything {
            continue;
        }
        if clip != open {
            if open != Clip::None {
                out.push_str("</g>\n");
            }
            if let Clip::Pixels(r) = clip {
                let _ = writeln!(out, "<g clip-path=\"url(#c{})\">", ids[&r]);
            }
            open = clip;
        }
        element(item, &mut out);
    }
    if open != Clip::None {
        out.push_str("</g>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// One primitive's element (nothing when the rasterizer would draw nothing).
fn element(item: &Primitive, out: &mut String) {
    match item {
        Primitive::FillPolygon { points, color, .. } => {
            if points.len() < 3 {
                return;
            }
            if let Some(pts) = points_attr(points) {
                let _ = writeln!(
                    out,
                    "<polygon points=\"{pts}\" fill=\"{}\"{}/>",
                    hex(*color),
                    opacity("fill", *color)
                );
            }
        }
        Primitive::Polyline {
            points,
            width_px,
            color,
            dash,
            closed,
            ..
        } => polyline(points, *width_px, *color, dash.as_deref(), *closed, out),
        Primitive::Text {
            pos,
            size_px,
            text,
            tex,
            color,
            anchor,
            rotate_90,
            ..
        } => {
            let spec = TextSpec {
                pos: *pos,
                size_px: *size_px,
                tex: *tex,
                color: *color,
                anchor: *anchor,
                rotate_90: *rotate_90,
            };
            text_element(&spec, text, out);
        }
    }
}

fn polyline(
    points: &[[f32; 2]],
    width_px: f32,
    color: [f32; 4],
    dash: Option<&[f32]>,
    closed: bool,
    out: &mut String,
) {
    if points.len() < 2 || !(width_px.is_finite() && width_px > 0.0) {
        return;
    }
    if !points.iter().flatten().all(|v| v.is_finite()) {
        return;
    }
    let stroke = format!(
        "stroke=\"{}\"{} stroke-width=\"{}\"",
        hex(color),
        opacity("stroke", color),
        num(width_px)
    );
    let Some(pattern) = dash else {
        let pts = points_attr(points).unwrap_or_default();
        let tag = if closed { "polygon" } else { "polyline" };
        let _ = writeln!(out, "<{tag} points=\"{pts}\" {stroke}/>");
        return;
    };
    // Dashes as the rasterizer cuts them (one rule, no drift between two dashers' sums): one
    // path, a subpath a dash.
    let mut d = String::new();
    for run in dash_polyline(points, pattern, closed) {
        for (i, p) in run.iter().enumerate() {
            let _ = write!(
                d,
                "{}{},{}",
                if i == 0 { "M" } else { "L" },
                num(p[0]),
                num(p[1])
            );
        }
    }
    if !d.is_empty() {
        let _ = writeln!(out, "<path d=\"{d}\" {stroke}/>");
    }
}

/// How a text primitive is drawn, all but its string.
struct TextSpec {
    pos: [f32; 2],
    size_px: f32,
    tex: bool,
    color: [f32; 4],
    anchor: crate::draw::Anchor,
    rotate_90: bool,
}

/// One `<text>` per run of glyphs on one size and baseline (a plain text is one run; a TeX
/// label's scripts are runs of their own), each character starting where the rasterizer puts
/// its pen: x and y in the text's own frame (origin at the anchor rounded to whole pixels,
/// turned for `rotate_90`).
fn text_element(t: &TextSpec, text: &str, out: &mut String) {
    let finite = t.pos.iter().all(|v| v.is_finite());
    if text.is_empty() || !finite || !(t.size_px.is_finite() && t.size_px > 0.0) {
        return;
    }
    let (glyphs, width) = shape(text, t.size_px, t.tex);
    let mut ext = text_extent("", t.size_px);
    ext.width = width;
    let off = anchor_offset(&ext, t.anchor);
    let (ox, oy) = (t.pos[0].round(), t.pos[1].round());
    let (base_x, base_y, transform) = if t.rotate_90 {
        let tr = format!(
            " transform=\"translate({} {}) rotate(-90)\"",
            num(ox),
            num(oy)
        );
        (0.0, 0.0, tr)
    } else {
        (ox, oy, String::new())
    };
    let mut rest = &glyphs[..];
    while let Some(first) = rest.first() {
        let n = rest
            .iter()
            .take_while(|g| g.size_px == first.size_px && g.rise_px == first.rise_px)
            .count();
        let (run, tail) = rest.split_at(n);
        rest = tail;
        let xs: Vec<String> = run
            .iter()
            .map(|g| num(base_x + (off[0] + g.pen).round()))
            .collect();
        let chars: String = run.iter().map(|g| g.c).collect();
        let _ = writeln!(
            out,
            "<text{transform} x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{}\"{}>{}</text>",
            xs.join(" "),
            num(base_y + off[1].round() - first.rise_px),
            num(raster_size(first.size_px).1),
            hex(t.color),
            opacity("fill", t.color),
            escape(&chars)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::{Anchor, HAnchor, VAnchor};

    fn scene(items: Vec<Primitive>) -> Scene {
        Scene {
            width: 100,
            height: 80,
            background: [1.0; 4],
            items,
        }
    }

    #[test]
    fn numbers_are_compact_and_signless_at_zero() {
        assert_eq!(num(12.0), "12");
        assert_eq!(num(12.3456), "12.346");
        assert_eq!(num(-0.0004), "0");
        assert_eq!(num(-3.5), "-3.5");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(f32::NAN), "0");
    }

    #[test]
    fn markup_and_control_characters_are_escaped_one_for_one() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;"
        );
        assert_eq!(escape("x\u{1}y").chars().count(), 3);
        assert_eq!(escape("ψ, [rad]"), "ψ, [rad]");
    }

    #[test]
    fn each_primitive_becomes_its_element() {
        let mut line = Primitive::line(vec![[1.0, 2.0], [30.5, 2.0]], 1.5, [1.0, 0.0, 0.0, 0.5]);
        if let Primitive::Polyline { dash, .. } = &mut line {
            *dash = Some(vec![6.0, 3.0]);
        }
        let items = vec![
            Primitive::rect(0.0, 0.0, 10.0, 10.0, [0.0, 0.0, 1.0, 1.0]),
            line.with_clip(Rect::new(0.4, 0.6, 50.5, 40.0)),
            Primitive::text(
                [20.2, 30.0],
                13.0,
                "a<b",
                [0.0, 0.0, 0.0, 1.0],
                Anchor::new(HAnchor::Left, VAnchor::Baseline),
            ),
        ];
        let svg = to_svg(&scene(items));
        assert!(svg.contains("<polygon points=\"0,0 10,0 10,10 0,10\" fill=\"#0000ff\"/>"));
        // Pixel centres 0.5.. are inside x >= 0.4, the first centre inside y >= 0.6 is 1.5.
        assert!(
            svg.contains("<clipPath id=\"c0\"><rect x=\"0\" y=\"1\" width=\"50\" height=\"39\"/>")
        );
        assert!(svg.contains(
            "<path d=\"M1,2L7,2M10,2L16,2M19,2L25,2M28,2L30.5,2\" stroke=\"#ff0000\" stroke-opacity=\"0.5\" stroke-width=\"1.5\"/>"
        ), "{svg}");
        let text_line = svg.lines().find(|l| l.starts_with("<text")).unwrap();
        assert!(text_line.starts_with("<text x=\"20 "), "{text_line}");
        assert!(
            text_line.contains("y=\"30\" font-size=\"13\""),
            "{text_line}"
        );
        assert!(text_line.ends_with(">a&lt;b</text>"), "{text_line}");
        assert_eq!(svg.matches("<g clip-path").count(), 1);
    }

    #[test]
    fn pens_follow_the_rasterizers_rule() {
        let a = Anchor::new(HAnchor::Right, VAnchor::Top);
        let (size, text, pos) = (16.3f32, "Wave", [200.4f32, 40.6f32]);
        let mut out = String::new();
        let spec = TextSpec {
            pos,
            size_px: size,
            tex: false,
            color: [0.0, 0.0, 0.0, 1.0],
            anchor: a,
            rotate_90: false,
        };
        text_element(&spec, text, &mut out);
        let ext = text_extent(text, size);
        let off = anchor_offset(&ext, a);
        let (pens, _) = crate::draw::text::pen_positions(text, size);
        let want: Vec<String> = pens
            .iter()
            .map(|(_, p)| num(200.0 + (off[0] + p).round()))
            .collect();
        assert!(out.contains(&format!("x=\"{}\"", want.join(" "))), "{out}");
        assert!(
            out.contains(&format!("y=\"{}\"", num(41.0 + off[1].round()))),
            "{out}"
        );
        // 16.3 px glyphs are rasterized at 16.25 px.
        assert!(out.contains("font-size=\"16.25\""), "{out}");
    }

    #[test]
    fn rotated_text_turns_about_the_rounded_anchor() {
        let mut p = Primitive::text(
            [10.6, 50.2],
            12.0,
            "y",
            [0.0, 0.0, 0.0, 1.0],
            Anchor::new(HAnchor::Center, VAnchor::Baseline),
        );
        if let Primitive::Text { rotate_90, .. } = &mut p {
            *rotate_90 = true;
        }
        let svg = to_svg(&scene(vec![p]));
        assert!(
            svg.contains("transform=\"translate(11 50) rotate(-90)\""),
            "{svg}"
        );
    }

    #[test]
    fn what_the_rasterizer_skips_is_left_out() {
        let items = vec![
            Primitive::line(vec![[0.0, 0.0], [f32::NAN, 1.0]], 1.0, [0.0; 4]),
            Primitive::line(vec![[0.0, 0.0], [5.0, 1.0]], 0.0, [0.0; 4]),
            Primitive::line(vec![[0.0, 0.0], [5.0, 1.0]], 1.0, [0.0; 4])
                .with_clip(Rect::new(10.0, 10.0, 10.2, 20.0)),
            Primitive::text(
                [1.0, 1.0],
                0.0,
                "x",
                [0.0; 4],
                Anchor::new(HAnchor::Left, VAnchor::Top),
            ),
        ];
        let svg = to_svg(&scene(items));
        assert!(!svg.contains("<polyline") && !svg.contains("<text") && !svg.contains("<g"));
    }

    #[test]
    fn the_same_scene_gives_the_same_bytes() {
        let items = vec![
            Primitive::line(vec![[0.0, 0.0], [5.0, 1.0]], 1.0, [0.0, 0.0, 0.0, 1.0])
                .with_clip(Rect::new(0.0, 0.0, 50.0, 50.0)),
            Primitive::line(vec![[0.0, 0.0], [5.0, 1.0]], 1.0, [0.0, 0.0, 0.0, 1.0])
                .with_clip(Rect::new(0.0, 0.0, 40.0, 50.0)),
        ];
        let s = scene(items);
        assert_eq!(to_svg(&s), to_svg(&s));
        assert!(to_svg(&s).contains("id=\"c1\""));
    }
}
