//! Where wmr draws the parts of its pictures that a golden set's `[[mask]]` can name, in
//! pixels, from the same layout the pictures are drawn with: the title, the legend, the time
//! and a run's robot in frame k of a [`FramePlan`], the titles and legends of a summary
//! [`Figure`]. Pure layout (nothing is drawn); it knows nothing of manifests or files.
//!
//! - The title is its whole band across the picture (the axes' area above the plot box), so
//!   a title of another text, and so of another width, is still covered; the box is not.
//! - The frames show the time only in the title's `{t}`: the time is the title's band in
//!   frames whose title has `{t}`, and nothing elsewhere (the figures have no time text).
//! - The legend is its framed box, outline included.
//! - A robot is the bounding box of its outline at the frame's pose (steered wheels
//!   included), [`ROBOT_MARGIN_PX`] wider on each side, within the plot it is clipped to.
//!   The figures draw no robot a mask names.

use super::frame_plan::{FramePlan, placed_parts};
use crate::draw::{Primitive, Rect};
use crate::plot::{AxesLayout, Figure};

/// A part of a picture a mask can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Element {
    Title,
    Legend,
    Time,
    /// The robot of run `i` of the frames: 0 the plan's own run, `i` its companion `i - 1`
    /// (runs drawn together, [`FramePlan::companions`]).
    Robot(usize),
}

/// Pixels a robot's mask reaches past its outline's bounding box on each side.
pub const ROBOT_MARGIN_PX: f32 = 3.0;

/// A pixel rectangle `[x, y, width, height]`.
pub type PixelRect = [u32; 4];

/// The pixels a rectangle touches, in a `width` x `height` picture; `None` when none.
pub fn pixel_rect(r: Rect, width: u32, height: u32) -> Option<PixelRect> {
    let side = |a: f32, b: f32, max: u32| {
        let lo = a.floor().clamp(0.0, max as f32) as u32;
        let hi = b.ceil().clamp(0.0, max as f32) as u32;
        (lo < hi).then_some((lo, hi - lo))
    };
    if ![r.x0, r.y0, r.x1, r.y1].iter().all(|v| v.is_finite()) {
        return None;
    }
    let (x, w) = side(r.x0, r.x1, width)?;
    let (y, h) = side(r.y0, r.y1, height)?;
    Some([x, y, w, h])
}

/// The title band of axes laid out in `area`: `area`'s whole width, from its top down to the
/// last pixel row above the plot box's line, or to the bottom of the title's line of text
/// (descenders and anti-aliasing) where that is lower (small pictures, whose title runs into
/// the box); `None` for axes without a title.
pub fn title_band(axes: &AxesLayout, area: Rect, width: u32, height: u32) -> Option<PixelRect> {
    axes.title.as_ref()?;
    let above_box = (axes.plot.y0 - 0.5 * axes.style.axis_line_px).floor();
    let text_bottom = match axes.title_primitive("Tg") {
        Primitive::Text { pos, size_px, .. } => {
            (pos[1] - crate::draw::text::text_extent("Tg", size_px).descent + 1.0).ceil()
        }
        _ => above_box,
    };
    let top = area.y0.floor();
    let r = Rect::new(area.x0, top, area.x1, above_box.max(text_bottom).max(top));
    pixel_rect(r, width, height)
}

/// A legend's box, its outline and anti-aliasing included.
fn legend_box(rect: Rect, axes: &AxesLayout) -> Rect {
    rect.grown(0.5 * (0.75 * axes.style.unit).max(1.0) + 1.0)
}

impl FramePlan {
    /// Where frame `frame` draws `element`, in pixels; `None` where it draws none (no title,
    /// no `{t}` in it, no such run, a robot outside the plot).
    pub fn element_rect(&self, frame: usize, element: Element) -> Option<PixelRect> {
        let (w, h) = (self.width, self.height);
        let whole = Rect::new(0.0, 0.0, w as f32, h as f32);
        match element {
            Element::Title => title_band(&self.axes, whole, w, h),
            Element::Time => self
                .title
                .as_deref()
                .filter(|t| wmr_model::scenario::title::shows_time(t))
                .and_then(|_| title_band(&self.axes, whole, w, h)),
            Element::Legend => pixel_rect(legend_box(self.legend, &self.axes), w, h),
            Element::Robot(i) => self.robot_rect(frame, i),
        }
    }

    /// The bounding box of run `run`'s robot at frame `frame` (see [`Element::Robot`]).
    fn robot_rect(&self, frame: usize, run: usize) -> Option<PixelRect> {
        let clip = self.axes.plot;
        let parts = match run {
            0 => {
                let pose = *self.frame_poses.get(frame)?;
                let mut parts = self.robot.parts.clone();
                if let Some(angles) = self.steering.get(frame) {
                    parts.extend(self.robot.steered_parts(angles));
                }
                placed_parts(&parts, pose, &self.map, clip)
            }
            i => {
                let c = self.companions.get(i - 1)?;
                let pose = *c.frame_poses.get(frame)?;
                let mut parts = c.robot.parts.clone();
                if let Some(angles) = c.steering.get(frame) {
                    parts.extend(c.robot.steered_parts(angles));
                }
                placed_parts(&parts, pose, &self.map, clip)
            }
        };
        let b = parts
            .iter()
            .filter_map(Primitive::bounds)
            .reduce(Rect::union)?
            .grown(ROBOT_MARGIN_PX)
            .intersection(clip);
        if b.x0 >= b.x1 || b.y0 >= b.y1 {
            return None;
        }
        pixel_rect(b, self.width, self.height)
    }
}

/// Where `fig` draws `element`, in pixels: the title band and legend box of each of its axes
/// that has one; nothing for the time or a robot (the figures draw neither as an element).
pub fn figure_element_rects(fig: &Figure, element: Element) -> Vec<PixelRect> {
    let (w, h) = (fig.width, fig.height);
    let layouts = fig.layouts();
    match element {
        Element::Title => layouts
            .iter()
            .zip(fig.areas())
            .filter_map(|(l, area)| title_band(l, area, w, h))
            .collect(),
        Element::Legend => layouts
            .iter()
            .zip(fig.legends())
            .filter_map(|(l, legend)| legend.and_then(|(_, r)| pixel_rect(legend_box(r, l), w, h)))
            .collect(),
        Element::Time | Element::Robot(_) => Vec::new(),
    }
}

#[cfg(test)]
#[path = "elements_tests.rs"]
mod tests;
