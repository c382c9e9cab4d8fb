//! The one rectangle type of the drawing vocabulary: an axis-aligned box in pixels, used for
//! layout areas (axes, legends), clip rectangles and the renderer's redraw rectangles.

/// Axis-aligned rectangle in pixels: x0, y0 (top-left, inclusive), x1, y1 (exclusive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x0: f32,
    pub y0: f32,
    pub x1: f32,
    pub y1: f32,
}

impl Rect {
    pub const fn new(x0: f32, y0: f32, x1: f32, y1: f32) -> Self {
        Self { x0, y0, x1, y1 }
    }

    /// The square of half-side `r` about `c`.
    pub fn around(c: [f32; 2], r: f32) -> Self {
        Self::new(c[0] - r, c[1] - r, c[0] + r, c[1] + r)
    }

    /// The smallest rectangle holding every point (`None` for no points).
    pub fn bounding(points: impl IntoIterator<Item = [f32; 2]>) -> Option<Self> {
        points.into_iter().fold(None, |acc, p| {
            let r = Self::new(p[0], p[1], p[0], p[1]);
            Some(acc.map_or(r, |a: Self| a.union(r)))
        })
    }

    pub fn width(&self) -> f32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> f32 {
        self.y1 - self.y0
    }

    pub fn contains(&self, p: [f32; 2]) -> bool {
        p[0] >= self.x0 && p[0] <= self.x1 && p[1] >= self.y0 && p[1] <= self.y1
    }

    /// Whether the interiors overlap (touching edges do not).
    pub fn intersects(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// Whether they overlap or touch.
    pub fn meets(&self, o: &Rect) -> bool {
        self.x0 <= o.x1 && o.x0 <= self.x1 && self.y0 <= o.y1 && o.y0 <= self.y1
    }

    pub fn union(self, o: Rect) -> Rect {
        Rect::new(
            self.x0.min(o.x0),
            self.y0.min(o.y0),
            self.x1.max(o.x1),
            self.y1.max(o.y1),
        )
    }

    /// The part both cover (empty, x1 <= x0 or y1 <= y0, when they do not overlap).
    pub fn intersection(self, o: Rect) -> Rect {
        Rect::new(
            self.x0.max(o.x0),
            self.y0.max(o.y0),
            self.x1.min(o.x1),
            self.y1.min(o.y1),
        )
    }

    /// Grown by `pad` on every side.
    pub fn grown(self, pad: f32) -> Rect {
        Rect::new(self.x0 - pad, self.y0 - pad, self.x1 + pad, self.y1 + pad)
    }

    /// [x0, y0, x1, y1], the layout shaders read.
    pub fn as_array(&self) -> [f32; 4] {
        [self.x0, self.y0, self.x1, self.y1]
    }

    /// Integer scissor rect (x, y, w, h) clamped to the target; None when empty.
    pub fn to_scissor(&self, width: u32, height: u32) -> Option<[u32; 4]> {
        let x0 = self.x0.floor().clamp(0.0, width as f32) as u32;
        let y0 = self.y0.floor().clamp(0.0, height as f32) as u32;
        let x1 = self.x1.ceil().clamp(0.0, width as f32) as u32;
        let y1 = self.y1.ceil().clamp(0.0, height as f32) as u32;
        if x1 <= x0 || y1 <= y0 {
            None
        } else {
            Some([x0, y0, x1 - x0, y1 - y0])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Rect;

    #[test]
    fn union_grow_and_overlap() {
        let a = Rect::new(0.0, 0.0, 10.0, 10.0);
        let b = Rect::new(10.0, 5.0, 20.0, 8.0);
        assert_eq!(a.union(b), Rect::new(0.0, 0.0, 20.0, 10.0));
        assert!(!a.intersects(&b) && a.meets(&b));
        assert_eq!(a.grown(1.0), Rect::new(-1.0, -1.0, 11.0, 11.0));
        assert_eq!(Rect::around([5.0, 5.0], 2.0), Rect::new(3.0, 3.0, 7.0, 7.0));
        assert_eq!(
            Rect::bounding([[1.0, 4.0], [3.0, -2.0]]),
            Some(Rect::new(1.0, -2.0, 3.0, 4.0))
        );
        assert_eq!(Rect::bounding([]), None);
    }
}
