//! The embedded CPU renderer: draws the same [`crate::draw::Primitive`]s as `render/` with
//! tiny-skia, a pure-Rust rasterizer, and the embedded font, so pictures come out on any
//! machine the binary runs on, with no driver and no system library.
//!
//! Filled polygons are filled paths, polylines are strokes with round joins and butt ends
//! (dashes split by the one [`crate::draw::scene::dash_polyline`]), text is the font's glyph
//! bitmaps placed by the one [`crate::draw::text::place_glyphs`] rule and blended 1:1 onto
//! whole pixels, clip rectangles keep the pixels whose centres they hold. Only rasterization
//! differs from the GPU path; the layout is the caller's. [`CpuRenderer`] is this renderer
//! behind [`crate::renderer::Renderer`]; [`frames`] renders a run's frames on all cores.
//! Deterministic: the same primitives give the same bytes on every machine and thread count
//! (no floating-point work depends on scheduling). Knows nothing of GPUs or files; of a run it
//! knows only the [`FramePlan`] that `view` lays out and the trajectory its overlay reads.

pub mod frames;

use std::collections::HashMap;

use tiny_skia::{
    FillRule, LineCap, LineJoin, Mask, Paint, Path, PathBuilder, Pixmap, Stroke, Transform,
};

use crate::draw::scene::dash_polyline;
use crate::draw::text::{PlacedGlyph, font, place_glyphs, raster_size, text_to_px};
use crate::draw::{Anchor, Primitive, Rect, Scene};
use crate::renderer::{FrameError, FrameSink, Renderer, SceneDrawer};
use crate::view::FramePlan;
use wmr_model::kinematics::Trajectory;

/// Largest side the CPU renderer draws (the scenario checks its own, smaller limit first).
pub use crate::renderer::{MAX_SIDE, RasterError};

/// The tiny-skia release the CPU renderer is built with (recorded with the images it draws).
pub const TINY_SKIA_VERSION: &str = "0.12";

/// The embedded CPU renderer, drawing a run's frames on `threads` workers (at least one; the
/// bytes are the same for any number).
#[derive(Clone, Copy, Debug)]
pub struct CpuRenderer {
    pub threads: usize,
}

impl Renderer for CpuRenderer {
    fn kind(&self) -> &'static str {
        "cpu"
    }

    fn description(&self) -> String {
        // No thread count: the images are the same bytes for any, and so is summary.json.
        format!("wmr CPU renderer (tiny-skia {TINY_SKIA_VERSION})")
    }

    fn max_side(&self) -> u32 {
        MAX_SIDE
    }

    fn frames(
        &self,
        plan: &FramePlan,
        traj: &Trajectory,
        sink: &dyn FrameSink,
    ) -> Result<(), FrameError> {
        frames::render(plan, traj, self.threads, sink)
    }

    fn scenes(&self, _: u32, _: u32, _: f32) -> Result<Box<dyn SceneDrawer + '_>, FrameError> {
        Ok(Box::new(Scenes))
    }

    fn parallel_scenes(&self) -> bool {
        true
    }
}

/// The CPU renderer's scene drawer: each scene on a canvas of its own.
struct Scenes;

impl SceneDrawer for Scenes {
    fn draw(&mut self, scene: &Scene) -> Result<image::RgbaImage, FrameError> {
        Ok(render_scene(scene)?)
    }
}

/// A glyph's coverage bitmap and its placement metrics (fontdue's convention).
struct Glyph {
    w: u32,
    h: u32,
    xmin: i32,
    ymin: i32,
    coverage: Vec<u8>,
}

/// An image being drawn: the pixels (premultiplied RGBA, as tiny-skia keeps them), the clip
/// masks made so far and the glyphs rasterized so far.
#[derive(Clone)]
pub struct Canvas {
    pixmap: Pixmap,
    /// Every pixel is opaque (an opaque background stays so under source-over drawing), so
    /// premultiplied and straight RGBA are the same bytes.
    opaque: bool,
    masks: HashMap<[u32; 4], Mask>,
    glyphs: HashMap<(char, u32), Option<std::sync::Arc<Glyph>>>,
}

/// Bounded caches: a long-lived canvas that meets ever new clips or glyph sizes starts again.
const MAX_CACHED: usize = 256;

impl Canvas {
    /// A `width` x `height` canvas filled with `background` (straight RGBA, 0..1).
    pub fn new(width: u32, height: u32, background: [f32; 4]) -> Result<Self, RasterError> {
        let size_error = RasterError::Size { width, height };
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(size_error);
        }
        let mut pixmap = Pixmap::new(width, height).ok_or(size_error)?;
        pixmap.fill(color(background));
        Ok(Self {
            pixmap,
            opaque: background[3] >= 1.0,
            masks: HashMap::new(),
            glyphs: HashMap::new(),
        })
    }

    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// Copies the pixels of `inside` within the pixel span `span` (x0, y0, x1, y1) and those
    /// of `outside` everywhere else (all three the same size).
    pub fn compose(&mut self, outside: &Canvas, inside: &Canvas, span: (u32, u32, u32, u32)) {
        let whole = (0, 0, self.width(), self.height());
        self.copy_outside(outside, whole, span);
        self.copy_inside(inside, span);
        self.opaque = outside.opaque && inside.opaque;
    }

    /// Copies `from`'s pixels within `span` (x0, y0, x1, y1).
    pub fn copy_inside(&mut self, from: &Canvas, span: (u32, u32, u32, u32)) {
        let (x0, y0, x1, y1) = span;
        let stride = self.width() as usize * 4;
        let (a, b) = (x0 as usize * 4, x1 as usize * 4);
        let src = from.pixmap.data();
        let dst = self.pixmap.data_mut();
        for y in y0 as usize..y1 as usize {
            let r = y * stride;
            dst[r + a..r + b].copy_from_slice(&src[r + a..r + b]);
        }
        self.opaque &= from.opaque;
    }

    /// Copies `from`'s pixels within `area` but outside `hole` (both spans).
    pub fn copy_outside(
        &mut self,
        from: &Canvas,
        area: (u32, u32, u32, u32),
        hole: (u32, u32, u32, u32),
    ) {
        let (ax0, ay0, ax1, ay1) = area;
        let (hx0, hy0, hx1, hy1) = hole;
        let stride = self.width() as usize * 4;
        let src = from.pixmap.data();
        let dst = self.pixmap.data_mut();
        let mut copy = |y: usize, x0: u32, x1: u32| {
            if x1 > x0 {
                let (a, b) = (y * stride + x0 as usize * 4, y * stride + x1 as usize * 4);
                dst[a..b].copy_from_slice(&src[a..b]);
            }
        };
        for y in ay0..ay1 {
            if (hy0..hy1).contains(&y) && hx1 > hx0 {
                copy(y as usize, ax0, ax1.min(hx0));
                copy(y as usize, ax0.max(hx1), ax1);
            } else {
                copy(y as usize, ax0, ax1);
            }
        }
        self.opaque &= from.opaque;
    }

    /// The pixels as straight RGBA bytes: the canvas's own when every pixel is opaque (then
    /// premultiplied and straight are the same), a converted copy otherwise.
    pub fn rgba(&self) -> std::borrow::Cow<'_, [u8]> {
        if self.opaque {
            std::borrow::Cow::Borrowed(self.pixmap.data())
        } else {
            let mut data = self.pixmap.data().to_vec();
            demultiply(&mut data);
            std::borrow::Cow::Owned(data)
        }
    }

    /// Draws `items` in order.
    pub fn draw(&mut self, items: &[Primitive]) {
        for item in items {
            self.draw_one(item);
        }
    }

    /// The pixels as straight (not premultiplied) RGBA.
    pub fn to_image(&self) -> image::RgbaImage {
        let mut data = self.pixmap.data().to_vec();
        if !self.opaque {
            demultiply(&mut data);
        }
        image::RgbaImage::from_raw(self.width(), self.height(), data)
            .expect("the buffer has the image's size")
    }

    fn draw_one(&mut self, item: &Primitive) {
        let clip = item.clip();
        match item {
            Primitive::FillPolygon {
                points, color: c, ..
            } => {
                if let Some(path) = polygon_path(points, true) {
                    let paint = paint(*c);
                    let mask = self.mask(clip);
                    self.pixmap.fill_path(
                        &path,
                        &paint,
                        FillRule::Winding,
                        Transform::identity(),
                        mask.as_ref(),
                    );
                    self.keep_mask(clip, mask);
                }
            }
            Primitive::Polyline {
                points,
                width_px,
                color: c,
                dash,
                closed,
                ..
            } => self.stroke(points, *width_px, *c, dash.as_deref(), *closed, clip),
            Primitive::Text {
                pos,
                size_px,
                text,
                tex,
                color: c,
                anchor,
                rotate_90,
                ..
            } => self.text(*pos, *size_px, (text, *tex), *c, *anchor, *rotate_90, clip),
        }
    }

    fn stroke(
        &mut self,
        points: &[[f32; 2]],
        width_px: f32,
        c: [f32; 4],
        dash: Option<&[f32]>,
        closed: bool,
        clip: Option<Rect>,
    ) {
        if !(width_px.is_finite() && width_px > 0.0) {
            return;
        }
        let pieces: Vec<(Vec<[f32; 2]>, bool)> = match dash {
            Some(pattern) => dash_polyline(points, pattern, closed)
                .into_iter()
                .map(|p| (p, false))
                .collect(),
            None => vec![(points.to_vec(), closed)],
        };
        let paint = paint(c);
        let stroke = Stroke {
            width: width_px,
            line_cap: LineCap::Butt,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        let mask = self.mask(clip);
        for (piece, closed) in pieces {
            if let Some(path) = polygon_path(&piece, closed) {
                self.pixmap.stroke_path(
                    &path,
                    &paint,
                    &stroke,
                    Transform::identity(),
                    mask.as_ref(),
                );
            }
        }
        self.keep_mask(clip, mask);
    }

    #[allow(clippy::too_many_arguments)]
    fn text(
        &mut self,
        pos: [f32; 2],
        size_px: f32,
        (text, tex): (&str, bool),
        c: [f32; 4],
        anchor: Anchor,
        rotate_90: bool,
        clip: Option<Rect>,
    ) {
        if !(size_px.is_finite() && size_px > 0.0) {
            return;
        }
        let mut bitmaps = HashMap::new();
        let placed = place_glyphs(size_px, text, tex, anchor, |ch, size| {
            let g = self.glyph(ch, size)?;
            let dims = (g.w, g.h, g.xmin, g.ymin);
            bitmaps.insert((ch, raster_size(size).0), g);
            Some(dims)
        });
        let clip = clip.unwrap_or(Rect::new(-1e9, -1e9, 1e9, 1e9));
        for p in placed {
            let g = &bitmaps[&(p.c, raster_size(p.size_px).0)];
            self.blit_glyph(g, p, pos, rotate_90, c, clip);
        }
    }

    /// Blends one glyph's coverage onto whole pixels as the GPU's shader and blend state do:
    /// premultiplied colour times coverage, then source-over.
    fn blit_glyph(
        &mut self,
        g: &Glyph,
        p: PlacedGlyph,
        pos: [f32; 2],
        rotate_90: bool,
        c: [f32; 4],
        clip: Rect,
    ) {
        let (w, h) = (self.width() as i64, self.height() as i64);
        let data = self.pixmap.data_mut();
        for row in 0..g.h {
            for col in 0..g.w {
                let cov = g.coverage[(row * g.w + col) as usize];
                if cov == 0 {
                    continue;
                }
                // The texel's top-left corner in the text frame, then the pixel it lands on.
                let (lx, ly) = (p.x0 + col as f32, p.y0 + row as f32);
                let [px, py] = if rotate_90 {
                    let q = text_to_px(pos, true, lx + 1.0, ly);
                    [q[0], q[1]]
                } else {
                    text_to_px(pos, false, lx, ly)
                };
                let (x, y) = (px as i64, py as i64);
                let centre = [px + 0.5, py + 0.5];
                if x < 0 || y < 0 || x >= w || y >= h || !inside(clip, centre) {
                    continue;
                }
                let alpha = c[3].clamp(0.0, 1.0) * f32::from(cov) / 255.0;
                let i = ((y * w + x) * 4) as usize;
                for k in 0..3 {
                    let src = c[k].clamp(0.0, 1.0) * alpha;
                    let dst = f32::from(data[i + k]) / 255.0;
                    data[i + k] = unorm(src + dst * (1.0 - alpha));
                }
                let dst_a = f32::from(data[i + 3]) / 255.0;
                data[i + 3] = unorm(alpha + dst_a * (1.0 - alpha));
            }
        }
    }

    fn glyph(&mut self, ch: char, size_px: f32) -> Option<std::sync::Arc<Glyph>> {
        let (key, size) = raster_size(size_px);
        if self.glyphs.len() >= MAX_CACHED {
            self.glyphs.clear();
        }
        self.glyphs
            .entry((ch, key))
            .or_insert_with(|| {
                let (m, coverage) = font().rasterize(ch, size);
                Some(std::sync::Arc::new(Glyph {
                    w: m.width as u32,
                    h: m.height as u32,
                    xmin: m.xmin,
                    ymin: m.ymin,
                    coverage,
                }))
            })
            .clone()
    }

    /// The mask of pixels whose centres lie in `clip` (taken out of the cache; hand it back
    /// with [`Canvas::keep_mask`]).
    fn mask(&mut self, clip: Option<Rect>) -> Option<Mask> {
        let clip = clip?;
        let key = clip.as_array().map(f32::to_bits);
        if let Some(m) = self.masks.remove(&key) {
            return Some(m);
        }
        let (w, h) = (self.width(), self.height());
        let mut mask = Mask::new(w, h)?;
        let (x0, y0, x1, y1) = pixel_span(clip, w, h);
        let data = mask.data_mut();
        for y in y0..y1 {
            let row = (y * w) as usize;
            data[row + x0 as usize..row + x1 as usize].fill(255);
        }
        Some(mask)
    }

    fn keep_mask(&mut self, clip: Option<Rect>, mask: Option<Mask>) {
        if let (Some(clip), Some(mask)) = (clip, mask) {
            if self.masks.len() >= MAX_CACHED {
                self.masks.clear();
            }
            self.masks.insert(clip.as_array().map(f32::to_bits), mask);
        }
    }
}

/// Premultiplied RGBA to straight RGBA in place; opaque pixels (all of them on an opaque
/// background) stay as they are.
fn demultiply(data: &mut [u8]) {
    for px in data.chunks_exact_mut(4) {
        let a = px[3];
        if a != 255 {
            let c = tiny_skia::PremultipliedColorU8::from_rgba(px[0], px[1], px[2], a)
                .map(|c| c.demultiply())
                .unwrap_or(tiny_skia::ColorU8::from_rgba(0, 0, 0, 0));
            px.copy_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
        }
    }
}

/// The whole pixels whose centres lie in `clip` (as the GPU's per-pixel clip test), as
/// (x0, y0, x1, y1) within a `w` x `h` image, x0 <= x1 and y0 <= y1.
pub fn pixel_span(clip: Rect, w: u32, h: u32) -> (u32, u32, u32, u32) {
    let edge = |v: f32, max: u32| {
        let e = (v - 0.5).ceil();
        if e.is_nan() {
            0
        } else {
            e.clamp(0.0, max as f32) as u32
        }
    };
    let (x0, y0) = (edge(clip.x0, w), edge(clip.y0, h));
    (x0, y0, edge(clip.x1, w).max(x0), edge(clip.y1, h).max(y0))
}

/// Whether a pixel centre lies in the rectangle, as the GPU's shader tests it.
fn inside(r: Rect, p: [f32; 2]) -> bool {
    p[0] >= r.x0 && p[1] >= r.y0 && p[0] < r.x1 && p[1] < r.y1
}

fn unorm(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn color(c: [f32; 4]) -> tiny_skia::Color {
    let [r, g, b, a] = c.map(|v| {
        if v.is_finite() {
            v.clamp(0.0, 1.0)
        } else {
            0.0
        }
    });
    tiny_skia::Color::from_rgba(r, g, b, a).unwrap_or(tiny_skia::Color::BLACK)
}

fn paint(c: [f32; 4]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(color(c));
    p.anti_alias = true;
    p
}

/// A path through `points` (closed when asked); `None` when it has no length to draw or a
/// coordinate is not finite.
fn polygon_path(points: &[[f32; 2]], closed: bool) -> Option<Path> {
    if points.len() < 2 || points.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let mut pb = PathBuilder::with_capacity(points.len() + 1, points.len() + 1);
    pb.move_to(points[0][0], points[0][1]);
    for p in &points[1..] {
        pb.line_to(p[0], p[1]);
    }
    if closed {
        pb.close();
    }
    pb.finish()
}

/// Renders a whole scene at once (plots, figures).
pub fn render_scene(scene: &Scene) -> Result<image::RgbaImage, RasterError> {
    let mut canvas = Canvas::new(scene.width, scene.height, scene.background)?;
    canvas.draw(&scene.items);
    Ok(canvas.to_image())
}
