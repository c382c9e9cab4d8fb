//! One set of axes: data limits, the plot rectangle, ticks and labels, and the primitives that
//! draw the frame around the data. Pure layout: text is measured with the embedded font, but
//! nothing is drawn here, and nothing of robots, runs, the GPU or files is known.

use crate::draw::text::{measure_text, text_extent};
use crate::draw::{Anchor, HAnchor, Primitive, Rect, VAnchor};

use super::ticks::{self, Ticks, format_tick};
use wmr_base::color::{BLACK, Rgba, WHITE};

/// Sizes that scale with the image, so a plot reads the same at 800 and at 1600 px.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Pixels per layout unit: 1 at 800 px on the short side.
    pub unit: f32,
    pub font_px: f32,
    pub title_px: f32,
    pub axis_line_px: f32,
    pub data_line_px: f32,
    pub tick_len_px: f32,
    pub pad_px: f32,
    /// The factor every line width was scaled by (`[render] line_width`; 1: the usual widths),
    /// for the thin lines that derive their width from `unit`.
    pub line_width: f32,
    pub grid_color: Rgba,
    pub text_color: Rgba,
    pub face_color: Rgba,
}

impl Style {
    pub fn for_size(width: u32, height: u32) -> Self {
        // The geometric mean of the sides: 1 at 800 x 800, 0.87 at 800 x 600, 1.73 at 1600 x 1200.
        let unit = ((width as f32 * height as f32).sqrt() / 800.0).max(0.25);
        Self {
            unit,
            font_px: (17.0 * unit).max(9.0),
            title_px: (19.0 * unit).max(10.0),
            axis_line_px: (1.25 * unit).max(1.0),
            data_line_px: (2.0 * unit).max(1.0),
            tick_len_px: 7.0 * unit,
            pad_px: 8.0 * unit,
            line_width: 1.0,
            grid_color: [0.85, 0.85, 0.85, 1.0],
            text_color: [0.15, 0.15, 0.15, 1.0],
            face_color: WHITE,
        }
    }
}

impl Style {
    /// The same sizes with text (labels, ticks, legend, title) `font_scale` times as large.
    pub fn scaled_text(mut self, font_scale: f32) -> Self {
        self.font_px *= font_scale;
        self.title_px *= font_scale;
        self
    }

    /// The same sizes with every line (box, ticks, grid, data lines, outlines) `line_width`
    /// times as wide (a slide seen from the back of a room).
    pub fn scaled_lines(mut self, line_width: f32) -> Self {
        self.axis_line_px *= line_width;
        self.data_line_px *= line_width;
        self.line_width *= line_width;
        self
    }

    /// A thin line's width: `px` at 800 px on the short side, at least one pixel, times the
    /// line width factor (grid lines, outlines, marks).
    pub fn thin_px(&self, px: f32) -> f32 {
        (px * self.unit).max(1.0) * self.line_width
    }

    /// The box's and ticks' width in whole pixels (at least one), so they cover whole pixels.
    pub fn box_px(&self) -> f32 {
        self.axis_line_px.round().max(1.0)
    }
}

/// The nearest place to `v` where a line `width` whole pixels wide covers whole pixels: a
/// pixel centre (k + 0.5) for an odd width, a pixel edge for an even one.
pub fn snap(v: f32, width: f32) -> f32 {
    if (width.round() as i64) % 2 == 1 {
        v.floor() + 0.5
    } else {
        v.round()
    }
}

/// What the axes should show.
#[derive(Clone, Debug, Default)]
pub struct AxesSpec {
    /// Data extent to fit (min x, max x, min y, max y) when no explicit limits are given.
    pub data: Option<[f64; 4]>,
    /// Explicit limits [xmin, xmax, ymin, ymax] (MATLAB's `axis([...])`).
    pub limits: Option<[f64; 4]>,
    /// Fraction of the data span added on each side when fitting.
    pub margin: f64,
    /// Equal scale on both axes (MATLAB's `axis equal`).
    pub equal: bool,
    pub xlabel: String,
    pub ylabel: String,
    pub title: Option<String>,
    pub grid: bool,
}

/// The resolved axes: where the plot area is and what data range it shows.
#[derive(Clone, Debug)]
pub struct AxesLayout {
    pub style: Style,
    pub plot: Rect,
    pub xlim: (f64, f64),
    pub ylim: (f64, f64),
    pub xticks: Ticks,
    pub yticks: Ticks,
    pub xlabel: String,
    pub ylabel: String,
    pub title: Option<String>,
    pub grid: bool,
}

fn max_ticks_for(len_px: f32, per_tick_px: f32) -> usize {
    ((len_px / per_tick_px).floor() as usize).clamp(2, 11)
}

/// The most ticks (up to `start`) whose labels fit along `len_px` with a gap between them.
fn fitting_ticks(
    lo: f64,
    hi: f64,
    start: usize,
    len_px: f32,
    style: &Style,
    horizontal: bool,
) -> Ticks {
    let mut count = start;
    loop {
        let t = ticks::ticks(lo, hi, count);
        if count <= 2 || t.values.len() < 2 {
            return t;
        }
        let spacing = len_px / ((hi - lo) / t.step) as f32;
        let need = if horizontal {
            t.values
                .iter()
                .map(|&v| measure_text(&format_tick(v, t.step), style.font_px))
                .fold(0.0, f32::max)
                + 1.5 * style.font_px
        } else {
            2.0 * style.font_px
        };
        if spacing >= need {
            return t;
        }
        count -= 1;
    }
}

/// The limits before `axis equal`: explicit ones, else the data's with a margin (the same on
/// both axes when equal), else the unit square.
fn initial_limits(spec: &AxesSpec) -> ((f64, f64), (f64, f64)) {
    match (spec.limits, spec.data) {
        (Some(l), _) => ((l[0], l[1]), (l[2], l[3])),
        (None, Some(d)) => {
            let (x0, x1) = ticks::data_range(d[0], d[1]);
            let (y0, y1) = ticks::data_range(d[2], d[3]);
            let (mx, my) = if spec.equal {
                let m = spec.margin * (x1 - x0).max(y1 - y0);
                (m, m)
            } else {
                (spec.margin * (x1 - x0), spec.margin * (y1 - y0))
            };
            ((x0 - mx, x1 + mx), (y0 - my, y1 + my))
        }
        (None, None) => ((0.0, 1.0), (0.0, 1.0)),
    }
}

/// The plot box's top, bottom and right edges inside `area`: room above for the title, below
/// for the x tick labels and the x label, right for a tick label's overhang.
fn fixed_edges(area: Rect, spec: &AxesSpec, style: &Style) -> (f32, f32, f32) {
    let lm = text_extent("0", style.font_px);
    let line_h = lm.ascent - lm.descent;
    let top = area.y0
        + style.pad_px
        + spec.title.as_ref().map_or(0.5 * line_h, |_| {
            let t = text_extent("Tg", style.title_px);
            (t.ascent - t.descent) + style.pad_px
        });
    let bottom =
        area.y1 - (style.pad_px + 2.0 * line_h + style.tick_len_px.max(0.0) * 0.5 + style.pad_px);
    let right = area.x1 - style.pad_px - 0.6 * measure_text("0.00", style.font_px);
    (top, bottom, right)
}

/// Width left of the plot box for the y tick labels `yt` and the y label.
fn y_label_space(yt: &Ticks, style: &Style) -> f32 {
    let lm = text_extent("0", style.font_px);
    let line_h = lm.ascent - lm.descent;
    let label_w = yt
        .values
        .iter()
        .map(|&v| measure_text(&format_tick(v, yt.step), style.font_px))
        .fold(0.0, f32::max);
    style.pad_px + line_h + 1.5 * style.pad_px + label_w
}

type Interval = (f64, f64);

/// MATLAB's `axis equal` in `plot`: with explicit limits keep them and shrink the box about
/// its centre, else keep the box and widen the short range about its centre.
fn equalize(
    plot: Rect,
    xlim: Interval,
    ylim: Interval,
    keep_limits: bool,
) -> (Rect, Interval, Interval) {
    let (xs, ys) = (xlim.1 - xlim.0, ylim.1 - ylim.0);
    let (pw, ph) = (plot.width() as f64, plot.height() as f64);
    let scale = (pw / xs).min(ph / ys);
    if keep_limits {
        let (w, h) = ((xs * scale) as f32, (ys * scale) as f32);
        let cx = 0.5 * (plot.x0 + plot.x1);
        let cy = 0.5 * (plot.y0 + plot.y1);
        let shrunk = Rect::new(cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h);
        (shrunk, xlim, ylim)
    } else {
        let (nx, ny) = (pw / scale, ph / scale);
        let (cx, cy) = (0.5 * (xlim.0 + xlim.1), 0.5 * (ylim.0 + ylim.1));
        (
            plot,
            (cx - 0.5 * nx, cx + 0.5 * nx),
            (cy - 0.5 * ny, cy + 0.5 * ny),
        )
    }
}

impl AxesLayout {
    /// Lays out axes inside `area` (the part of the figure they may use).
    pub fn new(area: Rect, spec: &AxesSpec, style: Style) -> Self {
        let (mut xlim, mut ylim) = initial_limits(spec);
        let (top, bottom, right) = fixed_edges(area, spec, &style);
        let mut left = area.x0 + 4.0 * style.font_px;
        let mut plot;
        let mut xt;
        let mut yt;
        // Tick labels decide the left margin, which decides the plot size, which decides how
        // many ticks fit: iterate until the margin settles.
        let mut pass = 0;
        loop {
            plot = Rect::new(left, top, right, bottom);
            if spec.equal {
                (plot, xlim, ylim) = equalize(plot, xlim, ylim, spec.limits.is_some());
            }
            xt = fitting_ticks(
                xlim.0,
                xlim.1,
                max_ticks_for(plot.width(), 3.0 * style.font_px),
                plot.width(),
                &style,
                true,
            );
            yt = fitting_ticks(
                ylim.0,
                ylim.1,
                max_ticks_for(plot.height(), 2.5 * style.font_px),
                plot.height(),
                &style,
                false,
            );
            let need = area.x0 + y_label_space(&yt, &style);
            pass += 1;
            if (left - need).abs() < 0.5 || pass >= 4 {
                break;
            }
            left = need;
        }
        Self {
            style,
            plot,
            xlim,
            ylim,
            xticks: xt,
            yticks: yt,
            xlabel: spec.xlabel.clone(),
            ylabel: spec.ylabel.clone(),
            title: spec.title.clone(),
            grid: spec.grid,
        }
    }

    /// Data to pixel (y up in data, down in pixels).
    pub fn to_px(&self, x: f64, y: f64) -> [f32; 2] {
        let p = &self.plot;
        let fx = (x - self.xlim.0) / (self.xlim.1 - self.xlim.0);
        let fy = (y - self.ylim.0) / (self.ylim.1 - self.ylim.0);
        [
            p.x0 + (fx as f32) * p.width(),
            p.y1 - (fy as f32) * p.height(),
        ]
    }

    /// Pixels per data unit along x and y.
    pub fn px_per_unit(&self) -> (f64, f64) {
        (
            self.plot.width() as f64 / (self.xlim.1 - self.xlim.0),
            self.plot.height() as f64 / (self.ylim.1 - self.ylim.0),
        )
    }

    /// The affine map data -> px as (sx, sy, ox, oy): px = (sx x + ox, sy y + oy).
    pub fn affine(&self) -> [f32; 4] {
        let (sx, sy) = self.px_per_unit();
        let ox = self.plot.x0 as f64 - self.xlim.0 * sx;
        let oy = self.plot.y1 as f64 + self.ylim.0 * sy;
        [sx as f32, -(sy as f32), ox as f32, oy as f32]
    }

    fn tick_px(&self) -> (Vec<f32>, Vec<f32>) {
        let xs = self
            .xticks
            .values
            .iter()
            .map(|&v| self.to_px(v, self.ylim.0)[0])
            .collect();
        let ys = self
            .yticks
            .values
            .iter()
            .map(|&v| self.to_px(self.xlim.0, v)[1])
            .collect();
        (xs, ys)
    }

    /// What goes under the data: the white axes face and the grid.
    pub fn background(&self) -> Vec<Primitive> {
        let p = self.plot;
        let s = &self.style;
        // The figure is cleared to white; a white face needs no rectangle of its own (a full
        // rectangle costs a software rasterizer as much as the rest of a frame).
        let mut out = Vec::new();
        if s.face_color != WHITE {
            out.push(Primitive::rect(p.x0, p.y0, p.x1, p.y1, s.face_color));
        }
        if self.grid {
            let (xs, ys) = self.tick_px();
            let w = s.thin_px(0.75);
            for x in xs {
                out.push(Primitive::line(vec![[x, p.y0], [x, p.y1]], w, s.grid_color).with_clip(p));
            }
            for y in ys {
                out.push(Primitive::line(vec![[p.x0, y], [p.x1, y]], w, s.grid_color).with_clip(p));
            }
        }
        out
    }

    /// What goes over the data: box, inward ticks, tick labels, axis labels and title.
    pub fn foreground(&self) -> Vec<Primitive> {
        let s = &self.style;
        let mut out = Vec::new();
        let (xs, ys) = self.tick_px();
        self.push_tick_marks(&xs, &ys, &mut out);
        let b = self.box_rect();
        out.push(Primitive::Polyline {
            points: vec![[b.x0, b.y0], [b.x1, b.y0], [b.x1, b.y1], [b.x0, b.y1]],
            width_px: s.box_px(),
            color: BLACK,
            dash: None,
            closed: true,
            clip: None,
        });
        self.push_tick_labels(&xs, &ys, &mut out);
        self.push_axis_labels(&mut out);
        if let Some(t) = &self.title {
            out.push(self.title_primitive(t));
        }
        out
    }

    /// The box as drawn: the plot rectangle with its edges moved (by half a pixel at most) to
    /// where a line [`Style::box_px`] wide covers whole pixels, so every edge is crisp.
    pub fn box_rect(&self) -> Rect {
        let (p, w) = (self.plot, self.style.box_px());
        Rect::new(snap(p.x0, w), snap(p.y0, w), snap(p.x1, w), snap(p.y1, w))
    }

    /// Inward ticks on all four sides, at the tick positions `xs`, `ys` (pixels), snapped
    /// like the box.
    fn push_tick_marks(&self, xs: &[f32], ys: &[f32], out: &mut Vec<Primitive>) {
        let (b, s) = (self.box_rect(), &self.style);
        let (tl, w) = (s.tick_len_px, s.box_px());
        for x in xs.iter().map(|&x| snap(x, w)) {
            out.push(Primitive::line(vec![[x, b.y1], [x, b.y1 - tl]], w, BLACK));
            out.push(Primitive::line(vec![[x, b.y0], [x, b.y0 + tl]], w, BLACK));
        }
        for y in ys.iter().map(|&y| snap(y, w)) {
            out.push(Primitive::line(vec![[b.x0, y], [b.x0 + tl, y]], w, BLACK));
            out.push(Primitive::line(vec![[b.x1, y], [b.x1 - tl, y]], w, BLACK));
        }
    }

    /// The tick values below the box and left of it.
    fn push_tick_labels(&self, xs: &[f32], ys: &[f32], out: &mut Vec<Primitive>) {
        let p = self.plot;
        let s = &self.style;
        for (v, x) in self.xticks.values.iter().zip(xs) {
            out.push(Primitive::text(
                [*x, p.y1 + 0.6 * s.pad_px],
                s.font_px,
                &format_tick(*v, self.xticks.step),
                s.text_color,
                Anchor::new(HAnchor::Center, VAnchor::Top),
            ));
        }
        for (v, y) in self.yticks.values.iter().zip(ys) {
            out.push(Primitive::text(
                [p.x0 - 0.75 * s.pad_px, *y],
                s.font_px,
                &format_tick(*v, self.yticks.step),
                s.text_color,
                Anchor::new(HAnchor::Right, VAnchor::Middle),
            ));
        }
    }

    /// The x label under the tick labels, the y label (rotated) left of them.
    fn push_axis_labels(&self, out: &mut Vec<Primitive>) {
        let p = self.plot;
        let s = &self.style;
        let lm = text_extent("0", s.font_px);
        let line_h = lm.ascent - lm.descent;
        if !self.xlabel.is_empty() {
            out.push(Primitive::label(
                [
                    0.5 * (p.x0 + p.x1),
                    p.y1 + 0.6 * s.pad_px + line_h + 0.6 * s.pad_px,
                ],
                s.font_px,
                &self.xlabel,
                s.text_color,
                Anchor::new(HAnchor::Center, VAnchor::Top),
            ));
        }
        if !self.ylabel.is_empty() {
            let label_w = self
                .yticks
                .values
                .iter()
                .map(|&v| measure_text(&format_tick(v, self.yticks.step), s.font_px))
                .fold(0.0, f32::max);
            out.push(Primitive::Text {
                pos: [
                    p.x0 - 0.75 * s.pad_px - label_w - 0.75 * s.pad_px,
                    0.5 * (p.y0 + p.y1),
                ],
                size_px: s.font_px,
                text: self.ylabel.clone(),
                tex: true,
                color: s.text_color,
                anchor: Anchor::new(HAnchor::Center, VAnchor::Baseline),
                rotate_90: true,
                clip: None,
            });
        }
    }

    /// The title alone, for frames whose title changes (it shows the time).
    pub fn title_primitive(&self, text: &str) -> Primitive {
        let s = &self.style;
        Primitive::label(
            [
                0.5 * (self.plot.x0 + self.plot.x1),
                self.plot.y0 - 0.75 * s.pad_px,
            ],
            s.title_px,
            text,
            s.text_color,
            Anchor::new(HAnchor::Center, VAnchor::Baseline),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(limits: Option<[f64; 4]>, equal: bool) -> AxesSpec {
        AxesSpec {
            data: Some([0.0, 4.0, 0.0, 1.0]),
            limits,
            margin: 0.05,
            equal,
            xlabel: "x, [m]".into(),
            ylabel: "y, [m]".into(),
            title: None,
            grid: true,
        }
    }

    #[test]
    fn equal_scale_with_explicit_limits_shrinks_the_box() {
        let style = Style::for_size(800, 600);
        let a = AxesLayout::new(
            Rect::new(0.0, 0.0, 800.0, 600.0),
            &spec(Some([-1.0, 3.0, -1.0, 3.0]), true),
            style,
        );
        let (sx, sy) = a.px_per_unit();
        assert!((sx - sy).abs() < 1e-3, "{sx} {sy}");
        assert!((a.plot.width() - a.plot.height()).abs() < 0.01);
        assert_eq!(a.xlim, (-1.0, 3.0));
        assert_eq!(a.to_px(-1.0, -1.0), [a.plot.x0, a.plot.y1]);
        assert_eq!(
            a.xticks.values,
            vec![-1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
                .into_iter()
                .filter(|v| a.xticks.values.contains(v))
                .collect::<Vec<_>>()
        );
        assert!(a.xticks.values.contains(&0.0) && a.xticks.values.contains(&2.0));
    }

    #[test]
    fn equal_scale_when_fitting_widens_the_short_range() {
        let style = Style::for_size(800, 800);
        let a = AxesLayout::new(Rect::new(0.0, 0.0, 800.0, 800.0), &spec(None, true), style);
        let (sx, sy) = a.px_per_unit();
        assert!((sx - sy).abs() / sx < 1e-4, "{sx} {sy}");
        // All data inside with its margin.
        assert!(a.xlim.0 <= -0.2 + 1e-9 && a.xlim.1 >= 4.2 - 1e-9);
        assert!(a.ylim.0 < 0.0 && a.ylim.1 > 1.0);
    }

    #[test]
    fn nothing_leaves_the_figure_and_labels_do_not_overlap() {
        for (w, h) in [(800u32, 600u32), (1600, 1200), (801, 600), (400, 300)] {
            let style = Style::for_size(w, h);
            let a = AxesLayout::new(
                Rect::new(0.0, 0.0, w as f32, h as f32),
                &spec(None, false),
                style,
            );
            let fg = a.foreground();
            let mut x_label_boxes: Vec<(f32, f32)> = Vec::new();
            for p in &fg {
                if let Primitive::Text {
                    pos,
                    size_px,
                    text,
                    anchor,
                    rotate_90,
                    ..
                } = p
                {
                    let ext = text_extent(text, *size_px);
                    let off = crate::draw::text::anchor_offset(&ext, *anchor);
                    let (x0, x1, y0, y1) = if *rotate_90 {
                        (
                            pos[0] + off[1] - ext.ascent,
                            pos[0] + off[1] - ext.descent,
                            pos[1] - off[0] - ext.width,
                            pos[1] - off[0],
                        )
                    } else {
                        (
                            pos[0] + off[0],
                            pos[0] + off[0] + ext.width,
                            pos[1] + off[1] - ext.ascent,
                            pos[1] + off[1] - ext.descent,
                        )
                    };
                    assert!(
                        x0 >= 0.0 && y0 >= 0.0 && x1 <= w as f32 && y1 <= h as f32,
                        "`{text}` at {w}x{h} leaves the figure: {x0} {y0} {x1} {y1}"
                    );
                    if !*rotate_90 && anchor.v == VAnchor::Top && pos[1] < a.plot.y1 + size_px {
                        x_label_boxes.push((x0, x1));
                    }
                }
            }
            x_label_boxes.sort_by(|a, b| a.0.total_cmp(&b.0));
            for pair in x_label_boxes.windows(2) {
                assert!(
                    pair[0].1 <= pair[1].0,
                    "x tick labels overlap at {w}x{h}: {pair:?}"
                );
            }
            // Fonts scale with the image.
            let unit = (w as f32 * h as f32).sqrt() / 800.0;
            assert!((style.font_px - 17.0 * unit).abs() < 1e-3 || style.font_px == 9.0);
        }
    }
}
