//! Text measurement and glyph atlas (CPU side, no GPU). Font: DejaVu Sans (Bitstream
//! Vera licence, see assets/DejaVuSans-LICENSE.txt), embedded with include_bytes!.
//!
//! A text is shaped once ([`shape`]): a plain string is one line at one size; a TeX label
//! (`draw::tex`) is its runs one after another, each run's glyphs at the run's size, kerned
//! within the run, on the run's baseline (shifted by whole pixels so glyph texels still map 1:1
//! to pixels). Measurement ([`extent`]), the CPU and GPU placement ([`place_glyphs`],
//! [`layout_text`]) and the SVG's per-character positions all read that one shaping. The line
//! box (ascent, descent) is the main size's, so anchoring a label does not move with its
//! scripts.
use crate::draw::scene::{Anchor, HAnchor, VAnchor, Vertex};
use std::collections::HashMap;
use std::sync::OnceLock;

/// The embedded font file (DejaVu Sans), for backends that hand the font to another library.
pub static FONT_BYTES: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

pub fn font() -> &'static fontdue::Font {
    static FONT: OnceLock<fontdue::Font> = OnceLock::new();
    FONT.get_or_init(|| {
        // Substitutions only serve glyph-index rasterization, which wmr does not use; leaving
        // them out takes a fifth off loading the font, which every picture waits for.
        let settings = fontdue::FontSettings {
            load_substitutions: false,
            ..fontdue::FontSettings::default()
        };
        let load = || {
            fontdue::Font::from_bytes(FONT_BYTES, settings).expect("embedded DejaVuSans.ttf parses")
        };
        // fontdue loads on rayon threads: here on a pool of its own, entered from a plain
        // thread. Workers of the global pool (a sweep's variants) may be waiting for the font,
        // so the loading must neither need them nor run on one of them (a waiting worker
        // steals work, and stolen work that asks for the font would wait on itself).
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        std::thread::scope(|s| {
            s.spawn(
                || match rayon::ThreadPoolBuilder::new().num_threads(cores).build() {
                    Ok(pool) => pool.install(load),
                    Err(_) => load(),
                },
            )
            .join()
            .expect("loading the embedded font does not panic")
        })
    })
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextExtent {
    /// advance width of the whole string in px
    pub width: f32,
    /// distance baseline -> top of the line box (positive, px)
    pub ascent: f32,
    /// distance baseline -> bottom of the line box (negative, px)
    pub descent: f32,
}

/// Pen x offsets of each char (relative to the string origin) and the total advance.
/// This is the single source of truth for both measurement and layout.
pub fn pen_positions(text: &str, size_px: f32) -> (Vec<(char, f32)>, f32) {
    let f = font();
    let mut x = 0.0f32;
    let mut prev: Option<char> = None;
    let mut out = Vec::with_capacity(text.len());
    for c in text.chars() {
        if let Some(p) = prev {
            x += f.horizontal_kern(p, c, size_px).unwrap_or(0.0);
        }
        out.push((c, x));
        x += f.metrics(c, size_px).advance_width;
        prev = Some(c);
    }
    (out, x)
}

/// One glyph of a shaped text: its pen x (relative to the string origin), its size and how
/// many whole pixels its baseline sits above the line's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapedGlyph {
    pub c: char,
    pub pen: f32,
    pub size_px: f32,
    pub rise_px: f32,
}

/// The glyphs of `text` at `size_px` and the total advance: a plain line when `tex` is false,
/// MATLAB TeX's runs ([`crate::draw::tex::runs`]) when it is true.
pub fn shape(text: &str, size_px: f32, tex: bool) -> (Vec<ShapedGlyph>, f32) {
    let plain = || {
        vec![crate::draw::tex::Run {
            text: text.to_string(),
            scale: 1.0,
            rise: 0.0,
        }]
    };
    let runs = if tex {
        crate::draw::tex::runs(text)
    } else {
        plain()
    };
    let mut out = Vec::with_capacity(text.len());
    let mut x = 0.0f32;
    for run in runs {
        // A main-size run keeps the exact size (bytes of plain labels do not change).
        let size = if run.scale == 1.0 {
            size_px
        } else {
            size_px * run.scale
        };
        let rise_px = (run.rise * size_px).round();
        let (pens, advance) = pen_positions(&run.text, size);
        out.extend(pens.into_iter().map(|(c, pen)| ShapedGlyph {
            c,
            pen: x + pen,
            size_px: size,
            rise_px,
        }));
        x += advance;
    }
    (out, x)
}

/// Width in px of `text` at `size_px` (pure function, usable without a GPU).
pub fn measure_text(text: &str, size_px: f32) -> f32 {
    pen_positions(text, size_px).1
}

/// Width in px of the TeX label `text` at `size_px` (scripts smaller, Greek as its letters).
pub fn measure_label(text: &str, size_px: f32) -> f32 {
    shape(text, size_px, true).1
}

pub fn text_extent(text: &str, size_px: f32) -> TextExtent {
    extent(text, size_px, false)
}

/// The extent of `text` shaped as [`shape`] shapes it (TeX when `tex`); the line box is the
/// main size's.
pub fn extent(text: &str, size_px: f32, tex: bool) -> TextExtent {
    let lm = font()
        .horizontal_line_metrics(size_px)
        .expect("horizontal font");
    TextExtent {
        width: shape(text, size_px, tex).1,
        ascent: lm.ascent,
        descent: lm.descent,
    }
}

/// Offset from the anchor point to the string origin (left end of the baseline), in the
/// text's own (unrotated, y-down) frame.
pub fn anchor_offset(ext: &TextExtent, anchor: Anchor) -> [f32; 2] {
    let dx = match anchor.h {
        HAnchor::Left => 0.0,
        HAnchor::Center => -0.5 * ext.width,
        HAnchor::Right => -ext.width,
    };
    let dy = match anchor.v {
        VAnchor::Baseline => 0.0,
        VAnchor::Top => ext.ascent,
        VAnchor::Middle => 0.5 * (ext.ascent + ext.descent),
    };
    [dx, dy]
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlyphEntry {
    /// atlas rectangle (px)
    pub x: u32,
    pub y: u32,
    pub w: u32,
    pub h: u32,
    /// bitmap offset from the pen position: xmin right, ymin up (fontdue convention)
    pub xmin: i32,
    pub ymin: i32,
}

/// Shelf-packed R8 atlas. `dirty` tells the renderer to re-upload.
pub struct GlyphAtlas {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
    map: HashMap<(char, u32), GlyphEntry>,
    shelf_x: u32,
    shelf_y: u32,
    shelf_h: u32,
    pub dirty: bool,
    /// set when a glyph did not fit; the caller should clear() and lay out again
    pub overflowed: bool,
}

fn size_key(size_px: f32) -> u32 {
    (size_px * 4.0).round().max(1.0) as u32
}

impl GlyphAtlas {
    pub fn new(width: u32, height: u32) -> Self {
        GlyphAtlas {
            width,
            height,
            pixels: vec![0; (width * height) as usize],
            map: HashMap::new(),
            shelf_x: 1,
            shelf_y: 1,
            shelf_h: 0,
            dirty: true,
            overflowed: false,
        }
    }

    pub fn clear(&mut self) {
        self.pixels.fill(0);
        self.map.clear();
        self.shelf_x = 1;
        self.shelf_y = 1;
        self.shelf_h = 0;
        self.dirty = true;
        self.overflowed = false;
    }

    pub fn glyph_count(&self) -> usize {
        self.map.len()
    }

    /// Rasterize (once) and return the atlas entry for `c` at `size_px`.
    pub fn glyph(&mut self, c: char, size_px: f32) -> Option<GlyphEntry> {
        let key = (c, size_key(size_px));
        if let Some(e) = self.map.get(&key) {
            return Some(*e);
        }
        let (m, bitmap) = font().rasterize(c, raster_size(size_px).1);
        let (w, h) = (m.width as u32, m.height as u32);
        // 1 px gutter between glyphs so linear filtering never bleeds
        if self.shelf_x + w + 1 > self.width {
            self.shelf_y += self.shelf_h + 1;
            self.shelf_x = 1;
            self.shelf_h = 0;
        }
        if self.shelf_y + h + 1 > self.height || w + 2 > self.width {
            self.overflowed = true;
            return None;
        }
        let (x, y) = (self.shelf_x, self.shelf_y);
        for row in 0..h {
            let dst = ((y + row) * self.width + x) as usize;
            let src = (row * w) as usize;
            self.pixels[dst..dst + w as usize].copy_from_slice(&bitmap[src..src + w as usize]);
        }
        self.shelf_x += w + 1;
        self.shelf_h = self.shelf_h.max(h);
        self.dirty = true;
        let e = GlyphEntry {
            x,
            y,
            w,
            h,
            xmin: m.xmin,
            ymin: m.ymin,
        };
        self.map.insert(key, e);
        Some(e)
    }
}

/// The size glyphs of `size_px` are rasterized at (a quarter-pixel grid, so near sizes share
/// bitmaps), and its cache key.
pub fn raster_size(size_px: f32) -> (u32, f32) {
    let key = size_key(size_px);
    (key, key as f32 / 4.0)
}

/// One glyph's bitmap placed in a line of text: the top-left corner of its `w` x `h` bitmap
/// in whole pixels, in the text's own frame (x along the text, y down, origin at the
/// anchor point rounded to whole pixels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedGlyph {
    pub c: char,
    /// the size the glyph is drawn at (a script's is smaller than the text's)
    pub size_px: f32,
    pub x0: f32,
    pub y0: f32,
}

/// Where each glyph of `text` (TeX when `tex`) goes, given each glyph's bitmap at its size
/// (`w`, `h`, `xmin`, `ymin`, in fontdue's convention): the one placement rule both renderers
/// share, so a glyph's texels map 1:1 to pixels on the GPU and on the CPU alike. Glyphs with an
/// empty bitmap are left out.
pub fn place_glyphs(
    size_px: f32,
    text: &str,
    tex: bool,
    anchor: Anchor,
    mut bitmap: impl FnMut(char, f32) -> Option<(u32, u32, i32, i32)>,
) -> Vec<PlacedGlyph> {
    let (glyphs, width) = shape(text, size_px, tex);
    let mut ext = text_extent("", size_px);
    ext.width = width;
    let off = anchor_offset(&ext, anchor);
    glyphs
        .into_iter()
        .filter_map(|g| {
            let (w, h, xmin, ymin) = bitmap(g.c, g.size_px)?;
            if w == 0 || h == 0 {
                return None;
            }
            Some(PlacedGlyph {
                c: g.c,
                size_px: g.size_px,
                x0: (off[0] + g.pen).round() + xmin as f32,
                y0: off[1].round() - g.rise_px - (ymin as f32 + h as f32),
            })
        })
        .collect()
}

/// Maps a point of a text's own frame to pixels: the anchor `pos` rounded to whole pixels,
/// and for `rotate_90` turned counter-clockwise (text runs upwards, glyph tops point to -x).
pub fn text_to_px(pos: [f32; 2], rotate_90: bool, lx: f32, ly: f32) -> [f32; 2] {
    if rotate_90 {
        [pos[0].round() + ly, pos[1].round() - lx]
    } else {
        [pos[0].round() + lx, pos[1].round() + ly]
    }
}

/// Lay out a single line of text (TeX when `tex`) into textured quads (6 vertices per visible
/// glyph). The string origin is snapped to whole pixels so glyph texels map 1:1 to pixels.
#[allow(clippy::too_many_arguments)]
pub fn layout_text(
    atlas: &mut GlyphAtlas,
    pos: [f32; 2],
    size_px: f32,
    text: &str,
    tex: bool,
    color: [f32; 4],
    anchor: Anchor,
    rotate_90: bool,
    out: &mut Vec<Vertex>,
) {
    let (aw, ah) = (atlas.width as f32, atlas.height as f32);
    let mut entries = HashMap::new();
    let placed = place_glyphs(size_px, text, tex, anchor, |c, size| {
        let g = atlas.glyph(c, size)?;
        entries.insert((c, size_key(size)), g);
        Some((g.w, g.h, g.xmin, g.ymin))
    });
    let to_px = |lx: f32, ly: f32| text_to_px(pos, rotate_90, lx, ly);
    for p in placed {
        let g = entries[&(p.c, size_key(p.size_px))];
        let (x0, y0) = (p.x0, p.y0);
        let (x1, y1) = (x0 + g.w as f32, y0 + g.h as f32);
        let u0 = g.x as f32 / aw;
        let v0 = g.y as f32 / ah;
        let u1 = (g.x + g.w) as f32 / aw;
        let v1 = (g.y + g.h) as f32 / ah;
        let vertex = |pos, uv| Vertex {
            pos,
            uv,
            color,
            clip: crate::draw::scene::NO_CLIP,
        };
        let tl = vertex(to_px(x0, y0), [u0, v0]);
        let tr = vertex(to_px(x1, y0), [u1, v0]);
        let bl = vertex(to_px(x0, y1), [u0, v1]);
        let br = vertex(to_px(x1, y1), [u1, v1]);
        out.extend_from_slice(&[tl, bl, tr, tr, bl, br]);
    }
}

/// [`layout_text`] of a text primitive (nothing for another primitive).
pub fn layout_primitive(atlas: &mut GlyphAtlas, p: &crate::draw::Primitive, out: &mut Vec<Vertex>) {
    if let crate::draw::Primitive::Text {
        pos,
        size_px,
        text,
        tex,
        color,
        anchor,
        rotate_90,
        ..
    } = p
    {
        layout_text(
            atlas, *pos, *size_px, text, *tex, *color, *anchor, *rotate_90, out,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measure_is_additive_and_scales() {
        let w1 = measure_text("Hello", 20.0);
        let w2 = measure_text("Hello", 40.0);
        assert!(w1 > 30.0 && w1 < 80.0, "{w1}");
        assert!((w2 / w1 - 2.0).abs() < 0.02);
        assert_eq!(measure_text("", 12.0), 0.0);
        // "ii" is narrower than "WW"
        assert!(measure_text("ii", 16.0) < measure_text("WW", 16.0));
    }

    #[test]
    fn layout_covers_measured_width() {
        let mut atlas = GlyphAtlas::new(512, 512);
        let mut v = Vec::new();
        let a = Anchor::new(HAnchor::Left, VAnchor::Baseline);
        layout_text(
            &mut atlas,
            [10.0, 50.0],
            20.0,
            "Hxy",
            false,
            [1.0; 4],
            a,
            false,
            &mut v,
        );
        assert_eq!(v.len(), 18);
        let maxx = v.iter().map(|p| p.pos[0]).fold(f32::MIN, f32::max);
        let w = measure_text("Hxy", 20.0);
        assert!((maxx - (10.0 + w)).abs() < 3.0, "{maxx} vs {}", 10.0 + w);
        // 'H' sits on the baseline: its quad bottom is at y = 50
        assert_eq!(v[1].pos[1], 50.0);
        assert_eq!(atlas.glyph_count(), 3);
    }

    #[test]
    fn a_subscript_is_smaller_and_lower() {
        let (g, w) = shape("e_x", 20.0, true);
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].c, g[0].size_px, g[0].rise_px), ('e', 20.0, 0.0));
        assert_eq!(g[1].c, 'x');
        assert!((g[1].size_px - 14.0).abs() < 1e-4);
        assert!(g[1].rise_px < -3.0, "{:?}", g[1]);
        assert!(w < measure_text("ex", 20.0));
        // literal: three glyphs on one baseline
        let (lit, _) = shape("e_x", 20.0, false);
        assert_eq!(lit.len(), 3);
        assert!(lit.iter().all(|g| g.rise_px == 0.0 && g.size_px == 20.0));
        // placed: the x's bitmap ends below the e's
        let a = Anchor::new(HAnchor::Left, VAnchor::Baseline);
        let place = |tex| {
            place_glyphs(20.0, "e_x", tex, a, |c, size| {
                let (m, _) = font().rasterize(c, size);
                Some((m.width as u32, m.height as u32, m.xmin, m.ymin))
            })
        };
        let p = place(true);
        let bottom = |p: &PlacedGlyph| p.y0 + font().rasterize(p.c, p.size_px).0.height as f32;
        assert!(bottom(&p[1]) > bottom(&p[0]) + 2.0, "{p:?}");
        assert_eq!(place(false).len(), 3);
    }

    #[test]
    fn plain_text_shapes_as_before() {
        let (g, w) = shape("Wave, [m]", 16.3, true);
        let (pens, w0) = pen_positions("Wave, [m]", 16.3);
        assert_eq!(w, w0);
        assert!(g.iter().zip(&pens).all(|(g, p)| g.c == p.0 && g.pen == p.1));
    }
}
