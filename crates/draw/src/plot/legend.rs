//! Legends: entries with swatches, placed in the first free place (one that covers no data),
//! corners first, and where every place covers some data, in the preferred corner unless
//! another place covers clearly less (a rule with a margin, so a small change of the data
//! cannot move them).
//! Layout in pixels over an [`AxesLayout`]; it knows nothing of runs, robots or files.

use crate::draw::text::{measure_label, text_extent};
use crate::draw::{Anchor, HAnchor, Primitive, VAnchor};

use super::axes::AxesLayout;
use crate::draw::Rect;
use wmr_base::color::{BLACK, Rgba, WHITE, darker};

/// How an entry's sample is drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum Swatch {
    /// A short line in the series' colour, width and dash.
    Line {
        color: Rgba,
        width_px: f32,
        dash: Option<Vec<f32>>,
    },
    /// A filled patch with a darker edge (for filled polygons such as the robot body).
    Patch { fill: Rgba },
    /// A line (or none, when `line` is None) with a marker in its middle.
    Marker {
        marker: super::line_spec::Marker,
        color: Rgba,
        width_px: f32,
        fill: Option<Rgba>,
        line: Option<Option<Vec<f32>>>,
    },
    /// A pose mark ([`super::marker::pose`]) pointing right, with a darker edge.
    Pose { fill: Rgba, width_px: f32 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub swatch: Swatch,
}

/// Where a legend may go inside the plot area: MATLAB's compass places.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LegendPlace {
    NorthEast,
    NorthWest,
    SouthEast,
    SouthWest,
    North,
    South,
    East,
    West,
}

impl LegendPlace {
    /// Every place, in order of preference ([`Legend::best_place`] keeps the first whose
    /// coverage is within its margin of the least): MATLAB's default northeast, then the other
    /// corners (northwest, southeast, southwest), then the middles of the edges (north, south,
    /// east, west), which cover more of a plot's interior.
    pub const ALL: [Self; 8] = [
        Self::NorthEast,
        Self::NorthWest,
        Self::SouthEast,
        Self::SouthWest,
        Self::North,
        Self::South,
        Self::East,
        Self::West,
    ];

    /// MATLAB's name for the place (`legend('Location', ...)`).
    pub fn name(self) -> &'static str {
        match self {
            Self::NorthEast => "northeast",
            Self::NorthWest => "northwest",
            Self::SouthEast => "southeast",
            Self::SouthWest => "southwest",
            Self::North => "north",
            Self::South => "south",
            Self::East => "east",
            Self::West => "west",
        }
    }
}

/// Side, in pixels, of the cells [`Legend::coverage`] counts: the plots' samples lie at most
/// 4 px apart along their curves, so a curve occupies about one cell per 4 px of its length
/// however densely its data were sampled.
const CELL_PX: f32 = 4.0;

/// How much coverage a place may have beyond the least-covered place's and still be kept, as
/// a share of the coverage of a curve crossing the whole box at full depth (see
/// [`Legend::best_place`]): a tenth of it. That is a curve hidden at full depth under a tenth
/// of the box's width, or a curve crossing the whole box about a third of the ramp deep (the
/// weight is squared). Below it the preferred corner stays where no place is free: a line
/// grazing the box's edge, in a plot with data under every place, does not move the legend
/// for a 1 % change of the data.
pub const MARGIN_CROSSING: f32 = 0.1;

/// How much more than the least-covered place, as a multiple of its coverage, a place may
/// cover and still be kept: when data lie under every place, the preferred one stays unless
/// it covers a quarter more than the best (plus the crossing margin).
pub const MARGIN_RATIO: f32 = 0.25;

/// A pose mark's edge colour as a share of its fill (see [`Swatch::Pose`]).
pub const POSE_EDGE: f32 = 0.45;

/// A legend's size, and its primitives once placed.
pub struct Legend {
    pub entries: Vec<LegendEntry>,
    pub size: (f32, f32),
    /// How far, in pixels, a free place's box keeps from every sample (see
    /// [`Legend::is_free`]).
    pub clearance: f32,
    font_px: f32,
    row_h: f32,
    swatch_w: f32,
    pad: f32,
}

impl Legend {
    pub fn new(entries: Vec<LegendEntry>, axes: &AxesLayout) -> Self {
        let s = &axes.style;
        let font_px = s.font_px;
        let ext = text_extent("Ag", font_px);
        let row_h = 1.35 * (ext.ascent - ext.descent);
        let swatch_w = 2.2 * font_px;
        let pad = 0.6 * font_px;
        let text_w = entries
            .iter()
            .map(|e| measure_label(&e.label, font_px))
            .fold(0.0, f32::max);
        let size = (
            pad + swatch_w + pad + text_w + pad,
            pad * 0.6 + row_h * entries.len() as f32 + pad * 0.6,
        );
        Self {
            entries,
            size,
            // Samples lie at most CELL_PX apart along a curve, so a curve whose samples all
            // keep that far from the box does not cross it; the rest is half a thick data
            // line and its anti-aliasing.
            clearance: CELL_PX + 1.5 * s.unit,
            font_px,
            row_h,
            swatch_w,
            pad,
        }
    }

    /// The legend's box at `place` inside the plot area.
    pub fn rect_at(&self, axes: &AxesLayout, place: LegendPlace) -> Rect {
        use LegendPlace::*;
        let p = axes.plot;
        let inset = 0.6 * self.font_px;
        let (w, h) = self.size;
        let (cx, cy) = (0.5 * (p.x0 + p.x1), 0.5 * (p.y0 + p.y1));
        let x = match place {
            NorthWest | SouthWest | West => p.x0 + inset,
            North | South => cx - 0.5 * w,
            NorthEast | SouthEast | East => p.x1 - inset - w,
        };
        let y = match place {
            SouthEast | SouthWest | South => p.y1 - inset - h,
            East | West => cy - 0.5 * h,
            NorthEast | NorthWest | North => p.y0 + inset,
        };
        Rect::new(x, y, x + w, y + h)
    }

    /// How much of `data_px` the box at each place of [`LegendPlace::ALL`] covers, in
    /// [`CELL_PX`] cells: each cell of the box holding a sample counts once, by its depth in
    /// the box, from 0 on the edge to 1 half the box's height (or more) inside. Counting cells
    /// rather than samples makes a curve count by its length, not by how densely it was
    /// sampled. The weight is the depth's share of that ramp, squared: a curve sliding under
    /// the box raises the count gradually, not by a whole row of samples at once when it
    /// crosses the edge, and a curve grazing the frame counts little against one hidden deep.
    pub fn coverage(&self, axes: &AxesLayout, data_px: &[[f32; 2]]) -> [f32; 8] {
        LegendPlace::ALL.map(|place| {
            let r = self.rect_at(axes, place);
            let ramp = (0.5 * r.height().min(r.width())).max(1.0);
            let mut cells: Vec<(i32, i32)> = data_px
                .iter()
                .filter(|&&q| r.contains(q))
                .map(|q| {
                    (
                        ((q[0] - r.x0) / CELL_PX).floor() as i32,
                        ((q[1] - r.y0) / CELL_PX).floor() as i32,
                    )
                })
                .collect();
            cells.sort_unstable();
            cells.dedup();
            cells
                .iter()
                .map(|&(i, j)| {
                    let x = (r.x0 + (i as f32 + 0.5) * CELL_PX).min(r.x1);
                    let y = (r.y0 + (j as f32 + 0.5) * CELL_PX).min(r.y1);
                    let depth = (x - r.x0).min(r.x1 - x).min(y - r.y0).min(r.y1 - y);
                    let w = (depth / ramp).clamp(0.0, 1.0);
                    w * w
                })
                .sum()
        })
    }

    /// Whether the box at `place` is free: no sample of `data_px` lies in it or within
    /// [`Legend::clearance`] of it, so it hides no curve sampled every [`CELL_PX`] or closer.
    pub fn is_free(&self, axes: &AxesLayout, place: LegendPlace, data_px: &[[f32; 2]]) -> bool {
        let r = self.rect_at(axes, place).grown(self.clearance);
        !data_px.iter().any(|&q| r.contains(q))
    }

    /// Where the legend goes: the first free place ([`Legend::is_free`]) in
    /// [`LegendPlace::ALL`]'s order of preference (MATLAB's default, northeast, first, then
    /// the other corners), so the legend never hides data when it need not. Where every place
    /// covers some data: the first place in that order whose [`Legend::coverage`] is within a
    /// margin of the least any place has. The margin is [`MARGIN_CROSSING`] of what a curve crossing
    /// the whole box at full depth would cover (the box's width in cells) plus [`MARGIN_RATIO`] times
    /// that least coverage. So a place is given up only when it covers clearly more than
    /// another: a curve running deep under it, not a curve grazing its edge or a few samples
    /// more. Because coverage moves gradually with the data and the choice changes only where
    /// a place's coverage crosses that margin, a small change of the data keeps the legend
    /// where it was unless the data really move under it. Ties go by the order.
    pub fn best_place(&self, axes: &AxesLayout, data_px: &[[f32; 2]]) -> LegendPlace {
        if let Some(&free) = LegendPlace::ALL
            .iter()
            .find(|&&p| self.is_free(axes, p, data_px))
        {
            return free;
        }
        let cover = self.coverage(axes, data_px);
        let least = cover.iter().copied().fold(f32::INFINITY, f32::min);
        let crossing = self.size.0 / CELL_PX;
        let margin = MARGIN_CROSSING * crossing + MARGIN_RATIO * least;
        LegendPlace::ALL
            .iter()
            .zip(cover)
            .find(|&(_, c)| c <= least + margin)
            .map_or(LegendPlace::NorthEast, |(&p, _)| p)
    }

    /// An entry's sample between x = `sx0` and `sx1` on the row centred at `cy` (pixels).
    fn swatch(
        &self,
        swatch: &Swatch,
        (sx0, sx1, cy): (f32, f32, f32),
        unit: f32,
        out: &mut Vec<Primitive>,
    ) {
        let swatch_line =
            |color: Rgba, width_px: f32, dash: Option<Vec<f32>>| Primitive::Polyline {
                points: vec![[sx0, cy], [sx1, cy]],
                width_px,
                color,
                dash,
                closed: false,
                clip: None,
            };
        match swatch {
            Swatch::Line {
                color,
                width_px,
                dash,
            } => out.push(swatch_line(*color, *width_px, dash.clone())),
            Swatch::Marker {
                marker,
                color,
                width_px,
                fill,
                line,
            } => {
                if let Some(dash) = line {
                    out.push(swatch_line(*color, *width_px, dash.clone()));
                }
                out.extend(super::marker::primitives(
                    *marker,
                    [0.5 * (sx0 + sx1), cy],
                    0.55 * self.row_h,
                    (0.5 * width_px).max(1.0),
                    *color,
                    *fill,
                ));
            }
            Swatch::Pose { fill, width_px } => out.extend(super::marker::pose(
                [0.5 * (sx0 + sx1), cy],
                0.0,
                0.9 * self.row_h,
                *width_px,
                *fill,
                darker(*fill, POSE_EDGE),
            )),
            Swatch::Patch { fill } => {
                let hh = 0.32 * self.row_h;
                out.push(Primitive::rect(sx0, cy - hh, sx1, cy + hh, *fill));
                out.push(Primitive::Polyline {
                    points: vec![
                        [sx0, cy - hh],
                        [sx1, cy - hh],
                        [sx1, cy + hh],
                        [sx0, cy + hh],
                    ],
                    width_px: (0.75 * unit).max(1.0),
                    color: darker(*fill, 0.55),
                    dash: None,
                    closed: true,
                    clip: None,
                });
            }
        }
    }

    /// The legend drawn in `rect`: a framed white box, one row per entry.
    pub fn primitives(&self, rect: Rect, axes: &AxesLayout) -> Vec<Primitive> {
        let s = &axes.style;
        let mut out = vec![
            Primitive::rect(rect.x0, rect.y0, rect.x1, rect.y1, WHITE),
            Primitive::Polyline {
                points: vec![
                    [rect.x0, rect.y0],
                    [rect.x1, rect.y0],
                    [rect.x1, rect.y1],
                    [rect.x0, rect.y1],
                ],
                width_px: (0.75 * s.unit).max(1.0),
                color: [0.15, 0.15, 0.15, 1.0],
                dash: None,
                closed: true,
                clip: None,
            },
        ];
        for (i, e) in self.entries.iter().enumerate() {
            let cy = rect.y0 + 0.6 * self.pad + self.row_h * (i as f32 + 0.5);
            let sx0 = rect.x0 + self.pad;
            let sx1 = sx0 + self.swatch_w;
            self.swatch(&e.swatch, (sx0, sx1, cy), s.unit, &mut out);
            out.push(Primitive::label(
                [sx1 + self.pad, cy],
                self.font_px,
                &e.label,
                BLACK,
                Anchor::new(HAnchor::Left, VAnchor::Middle),
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{AxesSpec, Style};

    fn axes() -> AxesLayout {
        AxesLayout::new(
            Rect::new(0.0, 0.0, 800.0, 800.0),
            &AxesSpec {
                limits: Some([0.0, 10.0, 0.0, 10.0]),
                equal: true,
                grid: true,
                ..Default::default()
            },
            Style::for_size(800, 800),
        )
    }

    fn entries() -> Vec<LegendEntry> {
        vec![
            LegendEntry {
                label: "MR".into(),
                swatch: Swatch::Patch {
                    fill: [0.0, 1.0, 0.0, 1.0],
                },
            },
            LegendEntry {
                label: "Path".into(),
                swatch: Swatch::Line {
                    color: [0.0, 0.0, 1.0, 1.0],
                    width_px: 2.0,
                    dash: None,
                },
            },
        ]
    }

    #[test]
    fn places_in_matlab_order_of_preference() {
        let names: Vec<_> = LegendPlace::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(
            names,
            [
                "northeast",
                "northwest",
                "southeast",
                "southwest",
                "north",
                "south",
                "east",
                "west"
            ]
        );
    }

    #[test]
    fn empty_plot_gets_the_matlab_default_corner() {
        let a = axes();
        let l = Legend::new(entries(), &a);
        assert_eq!(l.best_place(&a, &[]), LegendPlace::NorthEast);
        let r = l.rect_at(&a, LegendPlace::NorthEast);
        assert!(r.x1 < a.plot.x1 && r.y0 > a.plot.y0 && r.x0 > 0.5 * (a.plot.x0 + a.plot.x1));
    }

    #[test]
    fn legend_moves_away_from_data() {
        let a = axes();
        let l = Legend::new(entries(), &a);
        // Data filling the upper right quarter and the lower left: the free corner is NW or SE.
        let mut pts = Vec::new();
        for i in 0..50 {
            for j in 0..50 {
                let (x, y) = (5.0 + 0.1 * i as f64, 5.0 + 0.1 * j as f64);
                pts.push(a.to_px(x, y));
                pts.push(a.to_px(x - 5.0, y - 5.0));
            }
        }
        let place = l.best_place(&a, &pts);
        assert_eq!(place, LegendPlace::NorthWest);
        let r = l.rect_at(&a, place);
        assert_eq!(pts.iter().filter(|&&q| r.contains(q)).count(), 0);
    }

    /// Samples every pixel along a horizontal line at pixel row `y` across the plot.
    fn row_of_samples(a: &AxesLayout, y: f32) -> Vec<[f32; 2]> {
        let p = a.plot;
        (0..p.width() as usize)
            .map(|i| [p.x0 + i as f32, y])
            .collect()
    }

    /// Samples every 4 px over the whole plot except a `w` x `h` box of the northeast corner:
    /// data under every place but the corner.
    fn all_but_the_corner(a: &AxesLayout, w: f32, h: f32) -> Vec<[f32; 2]> {
        let p = a.plot;
        let mut pts = Vec::new();
        let (mut x, mut y) = (p.x0 + 2.0, p.y0 + 2.0);
        while y < p.y1 {
            while x < p.x1 {
                if !(x > p.x1 - w && y < p.y0 + h) {
                    pts.push([x, y]);
                }
                x += 4.0;
            }
            (x, y) = (p.x0 + 2.0, y + 4.0);
        }
        pts
    }

    #[test]
    fn a_curve_grazing_the_preferred_box_does_not_move_it_when_no_place_is_free() {
        let a = axes();
        let l = Legend::new(entries(), &a);
        let r = l.rect_at(&a, LegendPlace::NorthEast);
        // Data everywhere but the corner's box and a band below it, and a line from just
        // outside to a few pixels inside the box's lower edge, sampled densely: every shift
        // keeps the legend in the corner.
        let rest = all_but_the_corner(&a, a.plot.x1 - r.x0 + 40.0, r.y1 - a.plot.y0 + 40.0);
        for dy in [-3.0, -1.0, -0.5, 0.0, 0.5, 1.0, 3.0] {
            let mut pts = row_of_samples(&a, r.y1 - dy);
            pts.extend(&rest);
            assert!(LegendPlace::ALL.iter().all(|&p| !l.is_free(&a, p, &pts)));
            assert_eq!(
                l.best_place(&a, &pts),
                LegendPlace::NorthEast,
                "{dy} px inside"
            );
        }
    }

    #[test]
    fn a_line_under_the_preferred_corner_sends_the_legend_to_a_free_corner() {
        let a = axes();
        let l = Legend::new(entries(), &a);
        let ne = l.rect_at(&a, LegendPlace::NorthEast);
        // A diagonal from the plot's middle through the northeast corner's box: only grazing
        // it or deep inside, the legend leaves for the next free corner, northwest, and its
        // box keeps clear of the line.
        let p = a.plot;
        let mid = [0.5 * (p.x0 + p.x1), 0.5 * (p.y0 + p.y1)];
        for target in [[ne.x0 + 1.0, ne.y1 - 1.0], [0.5 * (ne.x0 + ne.x1), ne.y0]] {
            let n = 400;
            let pts: Vec<[f32; 2]> = (0..=n)
                .map(|i| {
                    let t = i as f32 / n as f32;
                    [
                        mid[0] + t * (target[0] - mid[0]),
                        mid[1] + t * (target[1] - mid[1]),
                    ]
                })
                .collect();
            assert!(!l.is_free(&a, LegendPlace::NorthEast, &pts));
            let place = l.best_place(&a, &pts);
            assert_eq!(place, LegendPlace::NorthWest, "line to {target:?}");
            let r = l.rect_at(&a, place);
            assert!(pts.iter().all(|&q| !r.contains(q)));
        }
    }

    #[test]
    fn a_curve_under_the_preferred_box_moves_it() {
        let a = axes();
        let l = Legend::new(entries(), &a);
        let r = l.rect_at(&a, LegendPlace::NorthEast);
        // A line through the box's middle (the northwest box covers it too): the legend goes
        // to the first place that leaves it visible.
        let pts = row_of_samples(&a, 0.5 * (r.y0 + r.y1));
        let place = l.best_place(&a, &pts);
        assert_eq!(place, LegendPlace::SouthEast);
        let r = l.rect_at(&a, place);
        assert_eq!(pts.iter().filter(|&&q| r.contains(q)).count(), 0);
        // So does a patch of data deep inside the corner's box (a third of its width), sampled
        // sparsely, though the rest of the plot is empty.
        let ne = l.rect_at(&a, LegendPlace::NorthEast);
        let (cx, cy) = (0.5 * (ne.x0 + ne.x1), 0.5 * (ne.y0 + ne.y1));
        let blob: Vec<[f32; 2]> = (0..(ne.width() / 12.0) as usize)
            .flat_map(|i| {
                (0..3).map(move |j| {
                    [
                        cx + 4.0 * i as f32 - ne.width() / 6.0,
                        cy + 4.0 * (j as f32 - 1.0),
                    ]
                })
            })
            .collect();
        assert_ne!(l.best_place(&a, &blob), LegendPlace::NorthEast);
    }

    #[test]
    fn sampling_density_does_not_change_the_coverage() {
        let a = axes();
        let l = Legend::new(entries(), &a);
        let r = l.rect_at(&a, LegendPlace::NorthEast);
        let y = 0.5 * (r.y0 + r.y1);
        let sparse: Vec<[f32; 2]> = (0..200).map(|i| [a.plot.x0 + 4.0 * i as f32, y]).collect();
        let dense: Vec<[f32; 2]> = (0..8000).map(|i| [a.plot.x0 + 0.1 * i as f32, y]).collect();
        let (cs, cd) = (l.coverage(&a, &sparse)[0], l.coverage(&a, &dense)[0]);
        assert!(cs > 0.0 && (cs - cd).abs() <= 0.1 * cd, "{cs} vs {cd}");
    }

    #[test]
    fn legend_box_fits_its_labels() {
        let a = axes();
        let l = Legend::new(entries(), &a);
        let r = l.rect_at(&a, LegendPlace::NorthEast);
        let prims = l.primitives(r, &a);
        for p in &prims {
            if let Primitive::Text {
                pos, text, size_px, ..
            } = p
            {
                assert!(pos[0] + measure_label(text, *size_px) <= r.x1, "{text}");
                assert!(pos[1] > r.y0 && pos[1] < r.y1);
            }
        }
        assert_eq!(
            prims
                .iter()
                .filter(|p| matches!(p, Primitive::Text { .. }))
                .count(),
            2
        );
    }
}
