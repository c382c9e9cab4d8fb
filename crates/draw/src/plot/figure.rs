//! A small plotting layer: figures of stacked axes holding line series (styles, markers) and
//! filled polygons, auto-ranged with round ticks or equal-scaled, with a legend placed where it
//! covers the least data. [`Figure::scene`] lays everything out as primitives; the renderer only
//! draws them. Generic plotting: it knows nothing of robots, runs, the GPU or files.

use super::axes::{AxesLayout, AxesSpec, Style};
use super::decimate;
use super::legend::{Cover, Legend, LegendEntry, LegendPlace, Swatch};
use super::line_spec::{LineSpec, LineSpecError, LineStyle, Marker};
use super::marker;
use super::ticks;
use crate::draw::{Primitive, Rect, Scene};
use wmr_base::color::{Rgba, WHITE, darker, matlab_color};

/// MATLAB's default colour order (R2014b on), for series given no colour.
pub const COLOR_ORDER: [Rgba; 7] = [
    [0.0, 0.447, 0.741, 1.0],
    [0.850, 0.325, 0.098, 1.0],
    [0.929, 0.694, 0.125, 1.0],
    [0.494, 0.184, 0.556, 1.0],
    [0.466, 0.674, 0.188, 1.0],
    [0.301, 0.745, 0.933, 1.0],
    [0.635, 0.078, 0.184, 1.0],
];

/// A line (and/or markers) through points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: Option<String>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// None: the next colour of [`COLOR_ORDER`].
    pub color: Option<Rgba>,
    pub style: LineStyle,
    pub marker: Option<Marker>,
    pub marker_fill: Option<Rgba>,
    /// Line width as a multiple of the style's data line width.
    pub width: f32,
}

impl Series {
    /// A series drawn as MATLAB would draw `plot(x, y, spec)`.
    pub fn new(
        label: Option<&str>,
        x: Vec<f64>,
        y: Vec<f64>,
        spec: &str,
    ) -> Result<Self, LineSpecError> {
        let s = LineSpec::parse(spec)?;
        Ok(Self {
            label: label.map(str::to_string),
            x,
            y,
            color: s.color,
            style: s.style,
            marker: s.marker,
            marker_fill: None,
            width: 1.0,
        })
    }

    pub fn with_color(mut self, c: Rgba) -> Self {
        self.color = Some(c);
        self
    }

    pub fn filled(mut self, c: Rgba) -> Self {
        self.marker_fill = Some(c);
        self
    }

    fn x_increases(&self) -> bool {
        self.x.windows(2).all(|w| w[1] >= w[0])
    }
}

/// A filled polygon in data coordinates (MATLAB's `fill`).
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    pub label: Option<String>,
    pub points: Vec<[f64; 2]>,
    pub fill: Rgba,
    /// Edge colour; None draws no edge.
    pub edge: Option<Rgba>,
}

/// One set of axes and what it shows.
#[derive(Clone, Debug, Default)]
pub struct Axes {
    pub title: Option<String>,
    pub xlabel: String,
    pub ylabel: String,
    /// Explicit limits [xmin, xmax, ymin, ymax]; None fits the data.
    pub limits: Option<[f64; 4]>,
    pub equal: bool,
    pub grid: bool,
    pub legend: bool,
    pub patches: Vec<Patch>,
    pub series: Vec<Series>,
}

/// A figure: axes stacked top to bottom.
#[derive(Clone, Debug)]
pub struct Figure {
    pub width: u32,
    pub height: u32,
    pub axes: Vec<Axes>,
    /// Text size factor (1: the usual size).
    pub font_scale: f32,
    /// Line width factor (1: the usual widths).
    pub line_width: f32,
}

fn extent(ax: &Axes) -> Option<[f64; 4]> {
    let mut e = [f64::MAX, f64::MIN, f64::MAX, f64::MIN];
    let mut any = false;
    let mut add = |x: f64, y: f64| {
        if x.is_finite() && y.is_finite() {
            e = [e[0].min(x), e[1].max(x), e[2].min(y), e[3].max(y)];
            any = true;
        }
    };
    for s in &ax.series {
        for (x, y) in s.x.iter().zip(&s.y) {
            add(*x, *y);
        }
    }
    for p in &ax.patches {
        for q in &p.points {
            add(q[0], q[1]);
        }
    }
    any.then_some(e)
}

impl Axes {
    /// The resolved layout of these axes inside `area`.
    pub fn layout(&self, area: Rect, style: Style) -> AxesLayout {
        let data = extent(self);
        let limits = self.limits.or_else(|| {
            if self.equal {
                return None;
            }
            data.map(|d| {
                let (x0, x1) = ticks::nice_limits(d[0], d[1], 7);
                // A little room above and below, so a curve lying on a round value (a constant
                // at the limit) is not hidden under the box.
                // (A constant gets its own symmetric range from `nice_limits`.)
                let pad = 0.01 * (d[3] - d[2]);
                let (y0, y1) = ticks::nice_limits(d[2] - pad, d[3] + pad, 7);
                [x0, x1, y0, y1]
            })
        });
        let spec = AxesSpec {
            data,
            limits,
            margin: 0.05,
            equal: self.equal,
            xlabel: self.xlabel.clone(),
            ylabel: self.ylabel.clone(),
            title: self.title.clone(),
            grid: self.grid,
        };
        AxesLayout::new(area, &spec, style)
    }

    /// Primitives of these axes: background, patches, series, frame, legend; returns where
    /// the legend went and its box (None without one).
    fn primitives(
        &self,
        area: Rect,
        style: Style,
        out: &mut Vec<Primitive>,
    ) -> Option<(LegendPlace, Rect)> {
        let layout = self.layout(area, style);
        out.extend(layout.background());
        let data_from = out.len();
        let mut legend = LegendInputs::default();
        for p in &self.patches {
            draw_patch(p, &layout, out, &mut legend);
        }
        let mut next_color = 0;
        for s in &self.series {
            let color = s.color.unwrap_or_else(|| {
                let c = COLOR_ORDER[next_color % COLOR_ORDER.len()];
                next_color += 1;
                c
            });
            draw_series(s, color, &layout, out, &mut legend);
        }
        let data = data_from..out.len();
        out.extend(layout.foreground());
        // The legend last, over every series and mark, where it hides the least of them.
        if self.legend && !legend.entries.is_empty() {
            let l = Legend::new(legend.entries, &layout);
            let mut cover = Cover::new(layout.plot);
            out[data].iter().for_each(|p| cover.add_primitive(p));
            let (place, rect) = l.place(&layout, &cover);
            out.extend(l.primitives(rect, &layout));
            return Some((place, rect));
        }
        None
    }
}

/// What drawing the data leaves for the legend: its entries.
#[derive(Default)]
struct LegendInputs {
    entries: Vec<LegendEntry>,
}

/// A filled patch with its edge, clipped to the plot.
fn draw_patch(p: &Patch, layout: &AxesLayout, out: &mut Vec<Primitive>, legend: &mut LegendInputs) {
    let clip = layout.plot;
    let pts: Vec<[f32; 2]> = p.points.iter().map(|q| layout.to_px(q[0], q[1])).collect();
    out.push(Primitive::FillPolygon {
        points: pts.clone(),
        color: p.fill,
        clip: Some(clip),
    });
    if let Some(edge) = p.edge {
        out.push(Primitive::Polyline {
            points: pts.clone(),
            width_px: layout.style.thin_px(0.75),
            color: edge,
            dash: None,
            closed: true,
            clip: Some(clip),
        });
    }
    if let Some(l) = &p.label {
        legend.entries.push(LegendEntry {
            label: l.clone(),
            swatch: Swatch::Patch { fill: p.fill },
        });
    }
}

/// The pixel points of a series worth drawing: one column's extremes for a curve over
/// increasing x, else points at least a quarter pixel apart; non-finite points dropped.
fn series_pixels(s: &Series, layout: &AxesLayout) -> Vec<[f32; 2]> {
    let keep: Vec<usize> = if s.x_increases() {
        decimate::by_columns(
            &s.x,
            &s.y,
            layout.xlim.0,
            layout.xlim.1,
            layout.plot.width().ceil() as usize,
        )
    } else {
        (0..s.x.len().min(s.y.len())).collect()
    };
    let px: Vec<[f32; 2]> = keep
        .iter()
        .filter(|&&i| s.x[i].is_finite() && s.y[i].is_finite())
        .map(|&i| layout.to_px(s.x[i], s.y[i]))
        .collect();
    if s.x_increases() {
        px
    } else {
        let k = decimate::by_distance_capped(&px, 0.25);
        k.into_iter().map(|i| px[i]).collect()
    }
}

/// A series' line and markers in `color`, clipped to the plot.
fn draw_series(
    s: &Series,
    color: Rgba,
    layout: &AxesLayout,
    out: &mut Vec<Primitive>,
    legend: &mut LegendInputs,
) {
    let (clip, style) = (layout.plot, &layout.style);
    let width = style.data_line_px * s.width;
    let px = series_pixels(s, layout);
    let dash = s.style.dash_pattern(width);
    if s.style != LineStyle::None && px.len() > 1 {
        out.push(Primitive::Polyline {
            points: px.clone(),
            width_px: width,
            color,
            dash: dash.clone(),
            closed: false,
            clip: Some(clip),
        });
    }
    if let Some(m) = s.marker {
        // Markers grow with the root of the line width factor, so a thick ring stays open.
        let size = 9.0 * style.unit * style.line_width.sqrt();
        let edge = (0.5 * width).max(1.0);
        // As MATLAB: a marker whose point is in the axes is drawn whole, over the box edge;
        // one whose point is outside is not drawn.
        let inside = |p: &[f32; 2]| {
            let e = 1e-3;
            (clip.x0 - e..=clip.x1 + e).contains(&p[0])
                && (clip.y0 - e..=clip.y1 + e).contains(&p[1])
        };
        for p in px.iter().filter(|p| inside(p)) {
            out.extend(marker::primitives(m, *p, size, edge, color, s.marker_fill));
        }
    }
    if let Some(l) = &s.label {
        let swatch = match s.marker {
            Some(marker) => Swatch::Marker {
                marker,
                color,
                width_px: width,
                fill: s.marker_fill,
                line: (s.style != LineStyle::None).then_some(dash),
            },
            None => Swatch::Line {
                color,
                width_px: width,
                dash,
            },
        };
        legend.entries.push(LegendEntry {
            label: l.clone(),
            swatch,
        });
    }
}

impl Figure {
    pub fn new(width: u32, height: u32, axes: Vec<Axes>) -> Self {
        Self {
            width,
            height,
            axes,
            font_scale: 1.0,
            line_width: 1.0,
        }
    }

    /// The axes' areas: equal bands from top to bottom, moved so stacked axes share their
    /// left edge ([`super::stack::areas`]).
    pub fn areas(&self) -> Vec<Rect> {
        super::stack::areas(self)
    }

    /// Text `font_scale` times its usual size (a slide seen from the back of a room).
    pub fn with_font_scale(mut self, font_scale: f32) -> Self {
        self.font_scale = font_scale;
        self
    }

    /// Lines (series, markers, grid, box, patch edges) `line_width` times their usual width.
    pub fn with_line_width(mut self, line_width: f32) -> Self {
        self.line_width = line_width;
        self
    }

    /// The sizes every axes of this figure is laid out with.
    pub fn style(&self) -> Style {
        Style::for_size(self.width, self.height / self.axes.len().max(1) as u32)
            .scaled_text(self.font_scale)
            .scaled_lines(self.line_width)
    }

    /// The resolved layout of each axes (data-to-pixel maps, ticks), as [`Figure::scene`] uses.
    pub fn layouts(&self) -> Vec<AxesLayout> {
        let style = self.style();
        self.axes
            .iter()
            .zip(self.areas())
            .map(|(ax, area)| ax.layout(area, style))
            .collect()
    }

    /// Where each axes' legend goes in [`Figure::scene`] (None for axes without one).
    pub fn legend_places(&self) -> Vec<Option<LegendPlace>> {
        self.legends()
            .into_iter()
            .map(|l| l.map(|(place, _)| place))
            .collect()
    }

    /// Each axes' legend place and box in pixels, as [`Figure::scene`] draws it (None for
    /// axes without one).
    pub fn legends(&self) -> Vec<Option<(LegendPlace, Rect)>> {
        let style = self.style();
        let mut scratch = Vec::new();
        self.axes
            .iter()
            .zip(self.areas())
            .map(|(ax, area)| ax.primitives(area, style, &mut scratch))
            .collect()
    }

    /// Everything to draw, in order, in pixels.
    pub fn scene(&self) -> Scene {
        let style = self.style();
        let mut items = Vec::new();
        for (ax, area) in self.axes.iter().zip(self.areas()) {
            ax.primitives(area, style, &mut items);
        }
        Scene {
            width: self.width,
            height: self.height,
            background: WHITE,
            items,
        }
    }
}

/// A colour by MATLAB letter, for callers that know the letter is valid.
pub fn letter(c: &str) -> Rgba {
    matlab_color(c).unwrap_or([0.0, 0.0, 0.0, 1.0])
}

/// An outline colour for a fill.
pub fn edge_of(fill: Rgba) -> Rgba {
    darker(fill, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(scene: &Scene) -> Vec<String> {
        scene
            .items
            .iter()
            .filter_map(|p| match p {
                Primitive::Text { text, .. } => Some(text.clone()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_constant_series_still_gets_an_axis_with_ticks() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let fig = Figure::new(
            800,
            600,
            vec![Axes {
                xlabel: "t, [s]".into(),
                ylabel: "v, [m/s]".into(),
                series: vec![Series::new(Some("v"), t.clone(), vec![0.0; 100], "b-").unwrap()],
                legend: true,
                grid: true,
                ..Default::default()
            }],
        );
        let ax = &fig.axes[0];
        let layout = ax.layout(fig.areas()[0], Style::for_size(800, 600));
        assert_eq!(layout.ylim, (-1.0, 1.0));
        assert!(layout.yticks.values.len() >= 3);
        assert_eq!(layout.xlim, (0.0, 10.0));
        let labels = texts(&fig.scene());
        assert!(labels.contains(&"v".to_string()) && labels.contains(&"t, [s]".to_string()));
    }

    #[test]
    fn long_series_are_decimated_but_keep_their_spike() {
        let n = 200_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y = vec![0.0; n];
        y[77_777] = 10.0;
        let fig = Figure::new(
            800,
            600,
            vec![Axes {
                series: vec![Series::new(None, t, y, "r-").unwrap()],
                ..Default::default()
            }],
        );
        let scene = fig.scene();
        let line = scene
            .items
            .iter()
            .find_map(|p| match p {
                Primitive::Polyline { points, color, .. } if *color == letter("r") => {
                    Some(points.clone())
                }
                _ => None,
            })
            .unwrap();
        assert!(line.len() < 4000, "{}", line.len());
        let top = line.iter().map(|p| p[1]).fold(f32::MAX, f32::min);
        let layout = fig.axes[0].layout(fig.areas()[0], Style::for_size(800, 600));
        assert!(
            (top - layout.to_px(77_777.0, 10.0)[1]).abs() < 0.5,
            "the spike's pixel survives"
        );
    }

    #[test]
    fn the_legend_avoids_the_data() {
        // A line along the top of the axes: the legend goes below it.
        let x: Vec<f64> = (0..=100).map(|i| i as f64).collect();
        let fig = Figure::new(
            800,
            600,
            vec![Axes {
                series: vec![
                    Series::new(Some("high"), x.clone(), vec![1.0; 101], "b-").unwrap(),
                    Series::new(Some("low"), vec![0.0, 100.0], vec![0.0, 0.2], "r--").unwrap(),
                ],
                legend: true,
                ..Default::default()
            }],
        );
        let layout = fig.axes[0].layout(fig.areas()[0], Style::for_size(800, 600));
        let scene = fig.scene();
        // The legend's white box: the last filled rectangle before the legend texts.
        let boxes: Vec<Vec<[f32; 2]>> = scene
            .items
            .iter()
            .filter_map(|p| match p {
                Primitive::FillPolygon { points, color, .. } if *color == WHITE => {
                    Some(points.clone())
                }
                _ => None,
            })
            .collect();
        let legend = boxes.last().unwrap();
        let high = layout.to_px(50.0, 1.0)[1];
        let top = legend.iter().map(|p| p[1]).fold(f32::MAX, f32::min);
        let bottom = legend.iter().map(|p| p[1]).fold(f32::MIN, f32::max);
        assert!(
            !(top <= high && high <= bottom),
            "legend covers the line at y = {high}: {top}..{bottom}"
        );
    }

    #[test]
    fn markers_and_patches_become_primitives() {
        let fig = Figure::new(
            400,
            300,
            vec![Axes {
                equal: true,
                patches: vec![Patch {
                    label: Some("MR".into()),
                    points: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
                    fill: letter("g"),
                    edge: Some(edge_of(letter("g"))),
                }],
                series: vec![Series::new(Some("start"), vec![0.5], vec![0.5], "ko").unwrap()],
                legend: true,
                ..Default::default()
            }],
        );
        let scene = fig.scene();
        let greens = scene
            .items
            .iter()
            .filter(|p| matches!(p, Primitive::FillPolygon { color, .. } if *color == letter("g")))
            .count();
        assert_eq!(greens, 2, "the patch and its legend swatch");
        let rings = scene.items.iter().filter(|p| matches!(p, Primitive::Polyline { closed: true, color, points, .. } if *color == letter("k") && points.len() == 20)).count();
        assert_eq!(rings, 2, "the marker and its legend swatch");
    }
}
