//! Backend-independent scene description and CPU tessellation (no GPU here, so this
//! module and its tests run without a GPU).

use super::Rect;

/// Vertex as consumed by `shaders/scene.wgsl` and written by the compute shaders.
/// `uv.x < 0` means "solid colour"; otherwise `uv` addresses the glyph atlas.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub pos: [f32; 2],
    pub uv: [f32; 2],
    /// straight (non-premultiplied) RGBA
    pub color: [f32; 4],
    /// x0, y0, x1, y1 in px: fragments whose pixel centre lies outside are discarded.
    /// (Exact clipping; the scissor alone leaks half a pixel on lavapipe with MSAA.)
    pub clip: [f32; 4],
}

pub const SOLID_UV: [f32; 2] = [-1.0, -1.0];
pub const NO_CLIP: [f32; 4] = [-1.0e9, -1.0e9, 1.0e9, 1.0e9];

impl Vertex {
    pub fn solid(pos: [f32; 2], color: [f32; 4]) -> Self {
        Vertex {
            pos,
            uv: SOLID_UV,
            color,
            clip: NO_CLIP,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HAnchor {
    Left,
    Center,
    Right,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VAnchor {
    Top,
    Middle,
    Baseline,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Anchor {
    pub h: HAnchor,
    pub v: VAnchor,
}

impl Anchor {
    pub const fn new(h: HAnchor, v: VAnchor) -> Self {
        Anchor { h, v }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// Convex polygon (triangle fan from the first point; also correct for polygons that
    /// are star-shaped w.r.t. point 0). Pixel coordinates, y down.
    FillPolygon {
        points: Vec<[f32; 2]>,
        color: [f32; 4],
        clip: Option<Rect>,
    },
    /// Thick line: one quad per segment, round joins (disc at each interior vertex),
    /// butt ends. `dash` = on/off lengths in px, repeated.
    Polyline {
        points: Vec<[f32; 2]>,
        width_px: f32,
        color: [f32; 4],
        dash: Option<Vec<f32>>,
        closed: bool,
        clip: Option<Rect>,
    },
    /// Single-line text. `rotate_90` rotates counter-clockwise (reads bottom-to-top,
    /// as for a y-axis label); the anchor is applied in the text's own frame. `tex`: the text
    /// is a label in MATLAB's TeX subset (`draw::tex`: titles, axis labels, legend entries);
    /// otherwise it is drawn as written (tick labels).
    Text {
        pos: [f32; 2],
        size_px: f32,
        text: String,
        tex: bool,
        color: [f32; 4],
        anchor: Anchor,
        rotate_90: bool,
        clip: Option<Rect>,
    },
}

impl Primitive {
    pub fn clip(&self) -> Option<Rect> {
        match self {
            Primitive::FillPolygon { clip, .. }
            | Primitive::Polyline { clip, .. }
            | Primitive::Text { clip, .. } => *clip,
        }
    }

    pub fn rect(x0: f32, y0: f32, x1: f32, y1: f32, color: [f32; 4]) -> Primitive {
        Primitive::FillPolygon {
            points: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
            color,
            clip: None,
        }
    }

    pub fn line(points: Vec<[f32; 2]>, width_px: f32, color: [f32; 4]) -> Primitive {
        Primitive::Polyline {
            points,
            width_px,
            color,
            dash: None,
            closed: false,
            clip: None,
        }
    }

    pub fn text(
        pos: [f32; 2],
        size_px: f32,
        text: &str,
        color: [f32; 4],
        anchor: Anchor,
    ) -> Primitive {
        Primitive::Text {
            pos,
            size_px,
            text: text.to_string(),
            tex: false,
            color,
            anchor,
            rotate_90: false,
            clip: None,
        }
    }

    /// A label in MATLAB's TeX subset (a title, an axis label, a legend entry): `e_x` has a
    /// subscript, `\psi` is ψ. Names put into a label go through `draw::tex::escape`.
    pub fn label(
        pos: [f32; 2],
        size_px: f32,
        text: &str,
        color: [f32; 4],
        anchor: Anchor,
    ) -> Primitive {
        let mut p = Primitive::text(pos, size_px, text, color, anchor);
        if let Primitive::Text { tex, .. } = &mut p {
            *tex = true;
        }
        p
    }

    /// A box holding every pixel the primitive may touch (anti-aliasing and rounding
    /// included), inside its clip; `None` when it has no finite extent.
    pub fn bounds(&self) -> Option<Rect> {
        let b = match self {
            Primitive::FillPolygon { points, .. } => {
                Rect::bounding(points.iter().copied())?.grown(1.0)
            }
            Primitive::Polyline {
                points, width_px, ..
            } => Rect::bounding(points.iter().copied())?.grown(0.5 * width_px.max(0.0) + 1.0),
            Primitive::Text {
                pos,
                size_px,
                text,
                tex,
                anchor,
                rotate_90,
                ..
            } => {
                let ext = super::text::extent(text, *size_px, *tex);
                let off = super::text::anchor_offset(&ext, *anchor);
                // Glyph bitmaps may reach a little past the advance and the line box.
                let pad = 0.25 * size_px + 2.0;
                let (lx0, lx1) = (off[0] - pad, off[0] + ext.width + pad);
                let (ly0, ly1) = (off[1] - ext.ascent - pad, off[1] - ext.descent + pad);
                let corners = [(lx0, ly0), (lx1, ly0), (lx0, ly1), (lx1, ly1)]
                    .map(|(x, y)| super::text::text_to_px(*pos, *rotate_90, x, y));
                Rect::bounding(corners)?
            }
        };
        if ![b.x0, b.y0, b.x1, b.y1].iter().all(|v| v.is_finite()) {
            return None;
        }
        Some(match self.clip() {
            Some(c) => b.intersection(c),
            None => b,
        })
    }

    pub fn with_clip(mut self, c: Rect) -> Primitive {
        match &mut self {
            Primitive::FillPolygon { clip, .. }
            | Primitive::Polyline { clip, .. }
            | Primitive::Text { clip, .. } => *clip = Some(c),
        }
        self
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    /// Straight (non-premultiplied) RGBA, values written to the image unchanged.
    pub background: [f32; 4],
    pub items: Vec<Primitive>,
}

// ---------------------------------------------------------------------------------------
// Tessellation

/// Triangle fan of a convex polygon.
pub fn tessellate_polygon(points: &[[f32; 2]], color: [f32; 4], out: &mut Vec<Vertex>) {
    if points.len() < 3 {
        return;
    }
    let p0 = points[0];
    for w in points[1..].windows(2) {
        out.push(Vertex::solid(p0, color));
        out.push(Vertex::solid(w[0], color));
        out.push(Vertex::solid(w[1], color));
    }
}

fn push_disc(c: [f32; 2], r: f32, color: [f32; 4], out: &mut Vec<Vertex>) {
    // segments grow with radius; circumscribed polygon so the quad ends are covered
    let n = ((r * 2.0).ceil() as usize).clamp(8, 32);
    let rr = r / (std::f32::consts::PI / n as f32).cos();
    for j in 0..n {
        let t0 = std::f32::consts::TAU * j as f32 / n as f32;
        let t1 = std::f32::consts::TAU * (j + 1) as f32 / n as f32;
        out.push(Vertex::solid(c, color));
        out.push(Vertex::solid(
            [c[0] + rr * t0.cos(), c[1] + rr * t0.sin()],
            color,
        ));
        out.push(Vertex::solid(
            [c[0] + rr * t1.cos(), c[1] + rr * t1.sin()],
            color,
        ));
    }
}

/// Thick polyline without dashes: segment quads + round joins. With an opaque colour
/// there are no gaps or visible overlaps; with alpha < 1 the joins are blended twice.
pub fn tessellate_solid_line(
    points: &[[f32; 2]],
    width: f32,
    color: [f32; 4],
    closed: bool,
    out: &mut Vec<Vertex>,
) {
    if points.len() < 2 || width <= 0.0 {
        return;
    }
    let hw = 0.5 * width;
    let n = points.len();
    let nseg = if closed { n } else { n - 1 };
    for i in 0..nseg {
        let a = points[i];
        let b = points[(i + 1) % n];
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if len < 1e-6 {
            continue;
        }
        let nx = -d[1] / len * hw;
        let ny = d[0] / len * hw;
        let a0 = [a[0] + nx, a[1] + ny];
        let a1 = [a[0] - nx, a[1] - ny];
        let b0 = [b[0] + nx, b[1] + ny];
        let b1 = [b[0] - nx, b[1] - ny];
        for p in [a0, a1, b0, b0, a1, b1] {
            out.push(Vertex::solid(p, color));
        }
    }
    // joins: interior vertices, plus all vertices for closed lines
    let joins: Box<dyn Iterator<Item = usize>> = if closed {
        Box::new(0..n)
    } else {
        Box::new(1..n - 1)
    };
    if hw >= 0.75 {
        for i in joins {
            push_disc(points[i], hw, color, out);
        }
    }
}

/// Split a polyline into dash runs. `pattern` = [on, off, on, off, ...] in px.
pub fn dash_polyline(points: &[[f32; 2]], pattern: &[f32], closed: bool) -> Vec<Vec<[f32; 2]>> {
    let mut pts: Vec<[f32; 2]> = points.to_vec();
    if closed && !pts.is_empty() {
        pts.push(pts[0]);
    }
    let total: f32 = pattern.iter().sum();
    if pattern.is_empty() || total <= 0.0 || pattern.iter().any(|v| *v < 0.0) {
        return vec![pts];
    }
    let mut runs = Vec::new();
    let mut cur: Vec<[f32; 2]> = Vec::new();
    let mut idx = 0usize; // index into pattern
    let mut left = pattern[0]; // length left in current pattern entry
    let mut on = true;
    if !pts.is_empty() {
        cur.push(pts[0]);
    }
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let mut t = 0.0f32; // distance travelled along this segment
        while len - t > left {
            t += left;
            let p = [a[0] + d[0] * t / len, a[1] + d[1] * t / len];
            if on {
                cur.push(p);
                if cur.len() >= 2 {
                    runs.push(std::mem::take(&mut cur));
                }
                cur.clear();
            } else {
                cur.clear();
                cur.push(p);
            }
            on = !on;
            idx = (idx + 1) % pattern.len();
            left = pattern[idx];
        }
        left -= len - t;
        if on {
            cur.push(b);
        }
    }
    if on && cur.len() >= 2 {
        runs.push(cur);
    }
    runs
}

pub fn tessellate_polyline(
    points: &[[f32; 2]],
    width: f32,
    color: [f32; 4],
    dash: Option<&[f32]>,
    closed: bool,
    out: &mut Vec<Vertex>,
) {
    match dash {
        Some(pattern) => {
            for run in dash_polyline(points, pattern, closed) {
                tessellate_solid_line(&run, width, color, false, out);
            }
        }
        None => tessellate_solid_line(points, width, color, closed, out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_len(r: &[[f32; 2]]) -> f32 {
        r.windows(2)
            .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
            .sum()
    }

    #[test]
    fn dashes_have_pattern_lengths() {
        let runs = dash_polyline(&[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]], &[3.0, 2.0], false);
        // 20 px of line, period 5 -> dashes at 0-3, 5-8, 10-13 (starts at the corner), 15-18
        assert_eq!(runs.len(), 4);
        for r in &runs {
            assert!((run_len(r) - 3.0).abs() < 1e-4, "{r:?}");
        }
        assert_eq!(runs[2], vec![[10.0, 0.0], [10.0, 3.0]]);
        let bent = dash_polyline(
            &[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]],
            &[12.0, 100.0],
            false,
        );
        assert_eq!(bent, vec![vec![[0.0, 0.0], [10.0, 0.0], [10.0, 2.0]]]);
    }

    #[test]
    fn scissor_clamps() {
        assert_eq!(
            Rect::new(-5.0, 10.2, 50.5, 900.0).to_scissor(100, 100),
            Some([0, 10, 51, 90])
        );
        assert_eq!(
            Rect::new(200.0, 0.0, 300.0, 10.0).to_scissor(100, 100),
            None
        );
    }

    #[test]
    fn polygon_fan_count() {
        let mut v = Vec::new();
        tessellate_polygon(
            &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [-0.5, 0.5]],
            [1.0; 4],
            &mut v,
        );
        assert_eq!(v.len(), 9);
    }
}
