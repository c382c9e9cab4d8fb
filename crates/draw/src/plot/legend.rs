//! Legends: entries with swatches in a framed box, and where the box goes. As MATLAB's
//! `'best'`, it searches many places inside the axes (the corners, the middles of the edges and
//! a grid of positions between) and scores each by what it would hide: the cells of the plot
//! that the drawn lines, marks and fills cover, each line as wide as it is drawn
//! ([`Cover`]). It takes a place that hides nothing when there is one (corners first, then the
//! place nearest the preferred corner, northeast); where every place hides something, the
//! preferred place unless another hides clearly less (a rule with a margin, so a small change
//! of the data cannot move it). Layout in pixels over an [`AxesLayout`]; it knows nothing of
//! runs, robots or files.

use crate::draw::text::{measure_label, text_extent};
use crate::draw::{Anchor, HAnchor, Primitive, VAnchor};

use super::axes::AxesLayout;
use crate::draw::Rect;
use wmr_base::color::{BLACK, Rgba, WHITE, darker};

#[path = "legend_cover.rs"]
pub mod cover;
pub use cover::Cover;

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

/// Where a legend went inside the plot area: one of MATLAB's compass places, or elsewhere
/// (`Best`, a place of the search's grid that is none of them).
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
    Best,
}

impl LegendPlace {
    /// The compass places: MATLAB's default northeast, then the other corners (northwest,
    /// southeast, southwest), the order in which [`Legend::place`] prefers corners, then the
    /// middles of the edges (north, south, east, west).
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
            Self::Best => "best",
        }
    }

    /// 0 to 3 for the corners in order of preference, 4 for any other place.
    fn corner_rank(self) -> u8 {
        match self {
            Self::NorthEast => 0,
            Self::NorthWest => 1,
            Self::SouthEast => 2,
            Self::SouthWest => 3,
            _ => 4,
        }
    }
}

/// How much coverage a place may have beyond the least-covered place's and still be kept, as
/// a share of the coverage of a data line crossing the whole box at full depth (see
/// [`Legend::place`]): a tenth of it. That is a line hidden at full depth under a tenth of
/// the box's width, or a line crossing the whole box about a third of the ramp deep (the
/// weight is squared). Below it the preferred corner stays where no place is free: a line
/// grazing the box's edge, in a plot with data under every place, does not move the legend
/// for a 1 % change of the data.
pub const MARGIN_CROSSING: f32 = 0.1;

/// How much more than the least-covered place, as a multiple of its coverage, a place may
/// cover and still be kept: when data lie under every place, the preferred one stays unless
/// it covers a quarter more than the best (plus the crossing margin).
pub const MARGIN_RATIO: f32 = 0.25;

/// The gap a free place keeps from every line where the plot has room for it, as a share of
/// the font size (a quarter: about 4 px at 800 x 800); where none has, a place that merely
/// touches no line is taken.
pub const CLEARANCE_FONT: f32 = 0.25;

/// The step of the search's grid of places, as a share of the font size (half: about 8 px
/// at 800 x 800). Where no place of that grid is free, every cell's place is tried, so a
/// legend that only just fits between two lines still finds the gap.
pub const GRID_FONT: f32 = 0.5;

/// Depth steps of [`Cover::weighted`]'s ramp.
const RINGS: usize = 8;

/// A pose mark's edge colour as a share of its fill (see [`Swatch::Pose`]).
pub const POSE_EDGE: f32 = 0.45;

/// A legend's size, and its primitives once placed.
pub struct Legend {
    pub entries: Vec<LegendEntry>,
    pub size: (f32, f32),
    /// How far, in pixels, a free place's box keeps from every covered cell where the plot
    /// has room for it (see [`CLEARANCE_FONT`]).
    pub clearance: f32,
    font_px: f32,
    row_h: f32,
    swatch_w: f32,
    pad: f32,
}

/// A place the search tries: its box, and how it ranks.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    place: LegendPlace,
    rect: Rect,
    /// Squared distance, in pixels, from the preferred (northeast) box.
    dist2: f32,
}

impl Candidate {
    /// Whether `self` is preferred to `o`: a corner (in [`LegendPlace::ALL`]'s order) before
    /// any other place, then the nearer to the preferred corner; ties keep the first tried.
    fn before(&self, o: &Candidate) -> bool {
        let (a, b) = (self.place.corner_rank(), o.place.corner_rank());
        a < b || (a == b && self.dist2 < o.dist2)
    }
}

/// The preferred of `cands` (see [`Candidate::before`]).
fn preferred(cands: impl Iterator<Item = Candidate>) -> Option<Candidate> {
    cands.fold(None, |best, c| match best {
        Some(b) if !c.before(&b) => Some(b),
        _ => Some(c),
    })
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
            clearance: CLEARANCE_FONT * font_px,
            font_px,
            row_h,
            swatch_w,
            pad,
        }
    }

    /// The box's top-left corner at the west and east places (x) and at the north and south
    /// places (y), and at the middles (`mid`): a margin inside the plot area.
    fn origins(&self, axes: &AxesLayout) -> ([f32; 3], [f32; 3]) {
        let p = axes.plot;
        let inset = 0.6 * self.font_px;
        let (w, h) = self.size;
        let x = [p.x0 + inset, 0.5 * (p.x0 + p.x1 - w), p.x1 - inset - w];
        let y = [p.y0 + inset, 0.5 * (p.y0 + p.y1 - h), p.y1 - inset - h];
        (x, y)
    }

    fn box_at(&self, x: f32, y: f32) -> Rect {
        Rect::new(x, y, x + self.size.0, y + self.size.1)
    }

    /// The legend's box at a compass place inside the plot area; `None` for
    /// [`LegendPlace::Best`], which has no box of its own ([`Legend::place`] gives it).
    pub fn rect_at(&self, axes: &AxesLayout, place: LegendPlace) -> Option<Rect> {
        use LegendPlace::*;
        let (x, y) = self.origins(axes);
        let i = match place {
            NorthWest | SouthWest | West => 0,
            North | South => 1,
            NorthEast | SouthEast | East => 2,
            Best => return None,
        };
        let j = match place {
            NorthEast | NorthWest | North => 0,
            East | West => 1,
            _ => 2,
        };
        Some(self.box_at(x[i], y[j]))
    }

    /// The places the search tries: the compass places, then a grid of boxes `step` px
    /// apart from the west to the east places and from the north to the south places.
    fn candidates<'a>(
        &'a self,
        axes: &'a AxesLayout,
        step: f32,
    ) -> impl Iterator<Item = Candidate> + 'a {
        let (x, y) = self.origins(axes);
        let ne = [x[2], y[0]];
        let dist2 = move |r: Rect| (r.x0 - ne[0]).powi(2) + (r.y0 - ne[1]).powi(2);
        let count = |a: f32, b: f32| {
            let n = ((b - a).abs() / step.max(0.25)).ceil();
            if n.is_finite() {
                n.min(1e5) as usize
            } else {
                0
            }
        };
        let (nx, ny) = (count(x[0], x[2]), count(y[0], y[2]));
        let compass = LegendPlace::ALL.into_iter().filter_map(move |place| {
            let rect = self.rect_at(axes, place)?;
            Some(Candidate {
                place,
                rect,
                dist2: dist2(rect),
            })
        });
        let lerp = |a: f32, b: f32, i: usize, n: usize| match n {
            0 => a,
            n => a + (b - a) * i as f32 / n as f32,
        };
        let grid = (0..=ny).flat_map(move |j| {
            (0..=nx).map(move |i| {
                let rect = self.box_at(lerp(x[2], x[0], i, nx), lerp(y[0], y[2], j, ny));
                Candidate {
                    place: LegendPlace::Best,
                    rect,
                    dist2: dist2(rect),
                }
            })
        });
        compass.chain(grid)
    }

    /// Where the legend goes, and its box, given what the plot draws (`cover`, of the plot
    /// box). First a place of the search's grid ([`GRID_FONT`]) whose box, grown by
    /// [`Legend::clearance`], covers no cell; else one whose box itself covers none, on a grid
    /// of every cell. Of those the preferred: a corner in [`LegendPlace::ALL`]'s order, then
    /// the nearest to the northeast corner, MATLAB's default. So the legend hides no line
    /// when there is room for it anywhere.
    ///
    /// Where every place hides something: the preferred place whose coverage
    /// ([`Cover::weighted`]: covered cells by their depth in the box, from the edge to half
    /// the box's height) is within a margin of the least any place of the grid has. The margin
    /// is [`MARGIN_CROSSING`] of what a data line crossing the whole box at full depth covers
    /// plus [`MARGIN_RATIO`] times that least coverage. So a place is given up only when it
    /// covers clearly more than another: a line running deep under it, not a line grazing its
    /// edge or a few cells more, and a small change of the data keeps the legend where it was
    /// unless the data really move under it.
    pub fn place(&self, axes: &AxesLayout, cover: &Cover) -> (LegendPlace, Rect) {
        let chosen = |c: Candidate| (c.place, c.rect);
        let step = (GRID_FONT * self.font_px).max(cover.cell_px());
        let roomy = self
            .candidates(axes, step)
            .filter(|c| cover.covered(c.rect.grown(self.clearance)) == 0);
        if let Some(c) = preferred(roomy) {
            return chosen(c);
        }
        let tight = self
            .candidates(axes, cover.cell_px())
            .filter(|c| cover.covered(c.rect) == 0);
        if let Some(c) = preferred(tight) {
            return chosen(c);
        }
        let (w, h) = self.size;
        let ramp = (0.5 * h.min(w)).max(1.0);
        let scored: Vec<(Candidate, f32)> = self
            .candidates(axes, step)
            .map(|c| (c, cover.weighted(c.rect, ramp, RINGS)))
            .collect();
        let least = scored.iter().map(|s| s.1).fold(f32::INFINITY, f32::min);
        let cell = cover.cell_px();
        let crossing = w * (axes.style.data_line_px + 2.0 * cover::AA_PX) / (cell * cell);
        let margin = MARGIN_CROSSING * crossing + MARGIN_RATIO * least;
        preferred(
            scored
                .into_iter()
                .filter(|&(_, s)| s <= least + margin)
                .map(|(c, _)| c),
        )
        .map_or_else(
            || {
                let place = LegendPlace::NorthEast;
                let rect = self.rect_at(axes, place).unwrap_or(axes.plot);
                (place, rect)
            },
            chosen,
        )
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
#[path = "legend_tests.rs"]
mod tests;
