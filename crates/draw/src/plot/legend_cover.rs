//! What a legend would hide: the cells of a plot box that drawn lines, marks and fills cover,
//! each line as wide as it is drawn (plus its anti-aliasing), kept as a summed-area table so
//! any rectangle's covered cells are counted in constant time. [`super::Legend::place`] scores
//! its candidate boxes with it. Pure geometry in pixels: it knows nothing of runs, robots,
//! renderers or files.

use crate::draw::{Primitive, Rect};

/// Most cells along either side of the grid: a larger plot gets larger cells, so the grid
/// (two 4-byte tables) stays within a few MiB however large the picture.
pub const MAX_CELLS_PER_SIDE: usize = 1024;

/// How far, in pixels, a line's anti-aliasing reaches past half its width.
pub const AA_PX: f32 = 1.0;

/// The cells of a plot box that something drawn covers. Add lines, fills and dots, then ask
/// how many covered cells a rectangle holds ([`Cover::covered`]).
#[derive(Clone, Debug)]
pub struct Cover {
    area: Rect,
    cell: f32,
    cols: usize,
    rows: usize,
    /// Per row, +1 where a covered span starts and -1 one past its end (`cols + 1` a row).
    diff: Vec<i32>,
    /// The summed-area table of covered cells, `(rows + 1) x (cols + 1)`, built on first
    /// use after the last addition.
    table: std::cell::OnceCell<Vec<u32>>,
}

impl Cover {
    /// An empty cover of `area` (the plot box, pixels).
    pub fn new(area: Rect) -> Self {
        let (w, h) = (area.width().max(0.0), area.height().max(0.0));
        let longest = if w.is_finite() && h.is_finite() {
            w.max(h)
        } else {
            0.0
        };
        let cell = (longest / MAX_CELLS_PER_SIDE as f32).max(1.0);
        let cols = ((w / cell).ceil() as usize).clamp(1, MAX_CELLS_PER_SIDE);
        let rows = ((h / cell).ceil() as usize).clamp(1, MAX_CELLS_PER_SIDE);
        Self {
            area,
            cell,
            cols,
            rows,
            diff: vec![0; rows * (cols + 1)],
            table: std::cell::OnceCell::new(),
        }
    }

    /// The side of a cell, in pixels (1 for plots up to [`MAX_CELLS_PER_SIDE`] px).
    pub fn cell_px(&self) -> f32 {
        self.cell
    }

    /// The centre of row `j`, in pixels.
    fn row_y(&self, j: usize) -> f32 {
        self.area.y0 + (j as f32 + 0.5) * self.cell
    }

    /// The rows whose centres lie between `y0` and `y1`, as a half-open range.
    fn rows_between(&self, y0: f32, y1: f32) -> std::ops::Range<usize> {
        let lo = ((y0 - self.area.y0) / self.cell - 0.5).ceil();
        let hi = ((y1 - self.area.y0) / self.cell - 0.5).floor() + 1.0;
        let clamp = |v: f32| v.clamp(0.0, self.rows as f32) as usize;
        clamp(lo)..clamp(hi).max(clamp(lo))
    }

    /// The columns whose centres lie between `x0` and `x1`, as a half-open range.
    fn cols_between(&self, x0: f32, x1: f32) -> std::ops::Range<usize> {
        let lo = ((x0 - self.area.x0) / self.cell - 0.5).ceil();
        let hi = ((x1 - self.area.x0) / self.cell - 0.5).floor() + 1.0;
        let clamp = |v: f32| v.clamp(0.0, self.cols as f32) as usize;
        clamp(lo)..clamp(hi).max(clamp(lo))
    }

    /// Marks the cells of row `j` whose centres lie between `x0` and `x1`.
    fn span(&mut self, j: usize, x0: f32, x1: f32) {
        if x0.is_nan() || x1.is_nan() || x0 > x1 {
            return;
        }
        let c = self.cols_between(x0, x1);
        if c.start < c.end {
            let row = j * (self.cols + 1);
            self.diff[row + c.start] += 1;
            self.diff[row + c.end] -= 1;
            self.table.take();
        }
    }

    /// The radius a line of width `width_px` covers about its centre line: half its width,
    /// its anti-aliasing, and at least most of a cell, so a thin line marks every cell it
    /// crosses.
    fn radius(&self, width_px: f32) -> f32 {
        (0.5 * width_px.max(0.0) + AA_PX).max(0.75 * self.cell)
    }

    /// A line through `points` drawn `width_px` wide (closed: back to the first point).
    pub fn add_line(&mut self, points: &[[f32; 2]], width_px: f32, closed: bool) {
        let r = self.radius(width_px);
        for w in points.windows(2) {
            self.capsule(w[0], w[1], r);
        }
        if closed && points.len() > 2 {
            self.capsule(points[points.len() - 1], points[0], r);
        }
        if let [p] = points {
            self.capsule(*p, *p, r);
        }
    }

    /// A dot of radius `radius_px` (a data point, a marker's extent).
    pub fn add_dot(&mut self, p: [f32; 2], radius_px: f32) {
        let r = (radius_px.max(0.0) + AA_PX).max(0.75 * self.cell);
        self.capsule(p, p, r);
    }

    /// A filled polygon (convex, or star-shaped: each row covers from its first crossing to
    /// its last), its anti-aliased edge included.
    pub fn add_fill(&mut self, points: &[[f32; 2]]) {
        if points.len() < 3
            || points
                .iter()
                .any(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return;
        }
        let (y0, y1) = points
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
        for j in self.rows_between(y0, y1) {
            let y = self.row_y(j);
            let (mut lo, mut hi) = (f32::MAX, f32::MIN);
            for (k, a) in points.iter().enumerate() {
                let b = points[(k + 1) % points.len()];
                if (a[1] <= y && y <= b[1]) || (b[1] <= y && y <= a[1]) {
                    let d = b[1] - a[1];
                    // An edge along the row covers from one end to the other.
                    let (x0, x1) = match d.abs() < 1e-6 {
                        true => (a[0].min(b[0]), a[0].max(b[0])),
                        false => {
                            let x = a[0] + (y - a[1]) / d * (b[0] - a[0]);
                            (x, x)
                        }
                    };
                    (lo, hi) = (lo.min(x0), hi.max(x1));
                }
            }
            self.span(j, lo, hi);
        }
        self.add_line(points, 0.0, true);
    }

    /// Whatever `p` draws: a line as wide as it is drawn (a dashed one as if solid), a fill,
    /// nothing for text.
    pub fn add_primitive(&mut self, p: &Primitive) {
        match p {
            Primitive::Polyline {
                points,
                width_px,
                closed,
                ..
            } => self.add_line(points, *width_px, *closed),
            Primitive::FillPolygon { points, .. } => self.add_fill(points),
            Primitive::Text { .. } => {}
        }
    }

    /// The cells within `r` of the segment from `a` to `b`.
    fn capsule(&mut self, a: [f32; 2], b: [f32; 2], r: f32) {
        if !(a.iter().chain(&b).all(|v| v.is_finite()) && r.is_finite()) {
            return;
        }
        let (y0, y1) = (a[1].min(b[1]) - r, a[1].max(b[1]) + r);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        for j in self.rows_between(y0, y1) {
            let y = self.row_y(j);
            let (mut lo, mut hi) = (f32::MAX, f32::MIN);
            for c in [a, b] {
                let h = r * r - (y - c[1]) * (y - c[1]);
                if h >= 0.0 {
                    let s = h.sqrt();
                    (lo, hi) = (lo.min(c[0] - s), hi.max(c[0] + s));
                }
            }
            if len > 1e-6 {
                let (ux, uy) = (dx / len, dy / len);
                // Along the segment: 0 <= (x - ax) ux + (y - ay) uy <= len; across it:
                // |-(x - ax) uy + (y - ay) ux| <= r. Each bounds x linearly.
                let along = linear_range(ux, (y - a[1]) * uy, 0.0, len);
                let across = linear_range(-uy, (y - a[1]) * ux, -r, r);
                if let (Some(p), Some(q)) = (along, across) {
                    let (s0, s1) = (p.0.max(q.0), p.1.min(q.1));
                    if s0 <= s1 {
                        (lo, hi) = (lo.min(a[0] + s0), hi.max(a[0] + s1));
                    }
                }
            }
            self.span(j, lo, hi);
        }
    }

    fn table(&self) -> &[u32] {
        self.table.get_or_init(|| {
            let (cols, rows) = (self.cols, self.rows);
            let mut t = vec![0u32; (rows + 1) * (cols + 1)];
            for j in 0..rows {
                let (mut run, mut line) = (0i32, 0u32);
                for i in 0..cols {
                    run += self.diff[j * (cols + 1) + i];
                    line += u32::from(run > 0);
                    t[(j + 1) * (cols + 1) + i + 1] = t[j * (cols + 1) + i + 1] + line;
                }
            }
            t
        })
    }

    /// How many covered cells have their centres inside `r`.
    pub fn covered(&self, r: Rect) -> u32 {
        let (c, w) = (self.cols_between(r.x0, r.x1), self.rows_between(r.y0, r.y1));
        if c.start >= c.end || w.start >= w.end {
            return 0;
        }
        let t = self.table();
        let at = |j: usize, i: usize| t[j * (self.cols + 1) + i];
        at(w.end, c.end) + at(w.start, c.start) - at(w.start, c.end) - at(w.end, c.start)
    }

    /// The covered cells of `r`, each weighted by its depth in `r`: from 1/`rings`² on the edge
    /// to 1 at `ramp` pixels (or more) inside, growing with the square of the depth, in
    /// `rings` steps. A line grazing the edge counts little against one hidden deep inside,
    /// and a line sliding under the box raises the count gradually.
    pub fn weighted(&self, r: Rect, ramp: f32, rings: usize) -> f32 {
        let rings = rings.max(1);
        let step = ramp.max(0.0) / rings as f32;
        let mut total = 0.0;
        let mut below = 0.0;
        for k in 0..rings {
            let w = ((k + 1) as f32 / rings as f32).powi(2);
            let inner = r.grown(-(k as f32) * step);
            if inner.x0 > inner.x1 || inner.y0 > inner.y1 {
                break;
            }
            total += (w - below) * self.covered(inner) as f32;
            below = w;
        }
        total
    }
}

/// The x (relative to the segment's start) where `lo <= k x + m <= hi`: `None` when none,
/// all x (as wide a range as f32 holds) when `k` is 0 and `m` is within.
fn linear_range(k: f32, m: f32, lo: f32, hi: f32) -> Option<(f32, f32)> {
    if k.abs() < 1e-9 {
        return (lo <= m && m <= hi).then_some((f32::MIN, f32::MAX));
    }
    let (p, q) = ((lo - m) / k, (hi - m) / k);
    Some((p.min(q), p.max(q)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cover() -> Cover {
        Cover::new(Rect::new(10.0, 20.0, 410.0, 320.0))
    }

    #[test]
    fn a_horizontal_line_covers_its_width_and_anti_aliasing() {
        let mut c = cover();
        c.add_line(&[[10.0, 100.0], [410.0, 100.0]], 2.0, false);
        // Half the width plus the anti-aliasing each side: rows with centres 98..102.
        assert_eq!(c.covered(Rect::new(100.0, 90.0, 200.0, 110.0)), 100 * 4);
        assert_eq!(c.covered(Rect::new(100.0, 102.1, 200.0, 110.0)), 0);
        assert_eq!(c.covered(Rect::new(100.0, 90.0, 200.0, 97.9)), 0);
    }

    #[test]
    fn a_diagonal_crossing_a_box_is_counted_by_its_length_not_its_samples() {
        let (mut sparse, mut dense) = (cover(), cover());
        sparse.add_line(&[[20.0, 30.0], [400.0, 310.0]], 2.0, false);
        let pts: Vec<[f32; 2]> = (0..=1000)
            .map(|i| {
                let t = i as f32 / 1000.0;
                [20.0 + 380.0 * t, 30.0 + 280.0 * t]
            })
            .collect();
        dense.add_line(&pts, 2.0, false);
        let r = Rect::new(150.0, 100.0, 300.0, 250.0);
        let (a, b) = (sparse.covered(r), dense.covered(r));
        assert!(a > 0 && a.abs_diff(b) <= a / 50, "{a} vs {b}");
        // Wider lines cover more.
        let mut wide = cover();
        wide.add_line(&[[20.0, 30.0], [400.0, 310.0]], 8.0, false);
        assert!(wide.covered(r) > 2 * a);
    }

    #[test]
    fn fills_cover_their_inside_and_dots_their_disc() {
        let mut c = cover();
        c.add_fill(&[
            [100.0, 100.0],
            [200.0, 100.0],
            [200.0, 200.0],
            [100.0, 200.0],
        ]);
        assert_eq!(
            c.covered(Rect::new(120.0, 120.0, 180.0, 180.0)),
            60 * 60,
            "the inside"
        );
        c.add_dot([300.0, 250.0], 3.0);
        let n = c.covered(Rect::new(290.0, 240.0, 310.0, 260.0));
        // A disc of radius 4 (3 and the anti-aliasing): about 50 cells.
        assert!((40..=60).contains(&n), "{n}");
        assert_eq!(c.covered(Rect::new(230.0, 30.0, 400.0, 230.0)), 0);
    }

    #[test]
    fn depth_weighting_counts_an_edge_line_less_than_a_deep_one() {
        let mut edge = cover();
        let mut deep = cover();
        let r = Rect::new(100.0, 100.0, 300.0, 200.0);
        edge.add_line(&[[10.0, 101.0], [410.0, 101.0]], 2.0, false);
        // In the middle of the box, half its height from every edge.
        deep.add_line(&[[150.0, 150.0], [250.0, 150.0]], 2.0, false);
        let (e, d) = (edge.weighted(r, 50.0, 8), deep.weighted(r, 50.0, 8));
        assert!(e > 0.0 && e < 0.1 * d, "{e} vs {d}");
        assert!((d - deep.covered(r) as f32).abs() < 1e-3);
    }

    #[test]
    fn huge_plots_get_bounded_grids_and_nonsense_is_ignored() {
        let mut c = Cover::new(Rect::new(0.0, 0.0, 20000.0, 5000.0));
        assert!(c.cell_px() > 19.0 && c.cols <= MAX_CELLS_PER_SIDE);
        c.add_line(&[[f32::NAN, 0.0], [10.0, 10.0]], 2.0, false);
        c.add_line(&[[0.0, 0.0], [f32::INFINITY, 10.0]], 2.0, false);
        c.add_fill(&[[0.0, 0.0], [f32::NAN, 1.0], [3.0, 3.0]]);
        assert_eq!(c.covered(Rect::new(0.0, 0.0, 20000.0, 5000.0)), 0);
        let e = Cover::new(Rect::new(5.0, 5.0, 5.0, 5.0));
        assert_eq!(e.covered(Rect::new(0.0, 0.0, 10.0, 10.0)), 0);
    }
}
